#!/usr/bin/env python3
"""The tuned-baseline table of docs/when-options-help.md, from scratch.

usage: tuned_baseline.py SUBGOAL OUT [--threads N]

Primitives and options each get the same search: every learner setting of GRID (step size,
epsilon, initial Q; all constant over the run) is trained on the development maps rooms-v1 seeds
0..4 (10 seeded goals each, 5 runs x 200 episodes) under the goal-only regime, and each
configuration (primitives; ground-truth options in a mode) keeps the setting with its lowest mean
steps per episode, averaged over the development tasks. Then each configuration runs once with its
own best setting on the held-out test maps rooms-v1 seeds 1000000..1000019 (10 seeded goals each,
10 runs), and the table compares options against primitives task by task: the geometric mean over
tasks of (steps per episode with the options, their best setting) / (with primitives, their best
setting), with its 95% Student-t interval over tasks. Nothing is chosen on the test maps.
An existing OUT/<run>/results.json is reused."""
import itertools, json, math, os, subprocess, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from when_options_help import geomean_interval  # noqa: E402

GRID = {'learning-rate': ['0.1', '0.5'], 'epsilon': ['0.05', '0.1', '0.2'], 'initial-q': ['0', '1']}
MODES = {
    'nearest 6, as actions': ['--initiation', 'nearest', '--k', '6'],
    'room, interrupted': ['--initiation', 'room', '--interrupt'],
}
LEARNERS = ['smdp-q', 'intra-option-q']
DEV = ['--envs', 'rooms-v1:seeds=0..4', '--goal-sweep', '10', '--runs', '5']
TEST = ['--envs', 'rooms-v1:seeds=1000000..1000019', '--goal-sweep', '10', '--runs', '10']


def train(binary, out, args, threads):
    if not os.path.exists(os.path.join(out, 'results.json')):
        subprocess.run([binary, 'train', '--regime', 'goal-only', '--sources', 'none', '--learner', ','.join(LEARNERS),
                        '--option-policy', 'task-independent', '--threads', threads, *args, '--no-progress',
                        '--format', 'csv', '--out', out], check=True, stdout=subprocess.DEVNULL)
    return json.load(open(os.path.join(out, 'results.json')))


def areas(doc, options_from, learner):
    """(env, task) -> mean steps per episode over the runs."""
    return {(env['env'], r['task']): r['area_under_curve']['mean'] for env in doc['envs'] for r in env['results']
            if r['options_from'] == options_from and r['learner'] == learner}


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    binary, out = os.path.abspath(sys.argv[1]), sys.argv[2]
    threads = sys.argv[sys.argv.index('--threads') + 1] if '--threads' in sys.argv else '0'
    settings = [dict(zip(GRID, values)) for values in itertools.product(*GRID.values())]
    flags = lambda s: [a for k, v in s.items() for a in ('--' + k, v)]  # noqa: E731
    name = lambda s: ', '.join(f'{k} {v}' for k, v in s.items())  # noqa: E731
    print(f'| mode | learner | primitives: best setting (dev) | options: best setting (dev) | test tasks | '
          f'geo-mean ratio [95%], each at its best |')
    print('|---|---|---|---|---|---|')
    for mode, mode_flags in MODES.items():
        tag = mode.replace(', ', '-').replace(' ', '-')
        dev = [train(binary, os.path.join(out, f'dev-{tag}-{i}'), [*DEV, *flags(s), *mode_flags], threads)
               for i, s in enumerate(settings)]
        for learner in LEARNERS:
            def best(options_from):
                means = [sum(a.values()) / len(a) for a in (areas(d, options_from, learner) for d in dev)]
                return min(range(len(settings)), key=lambda i: means[i])
            bp, bo = best('primitives'), best('ground-truth')
            test_p = train(binary, os.path.join(out, f'test-{tag}-{bp}'), [*TEST, *flags(settings[bp]), *mode_flags],
                           threads)
            test_o = train(binary, os.path.join(out, f'test-{tag}-{bo}'), [*TEST, *flags(settings[bo]), *mode_flags],
                           threads)
            p, o = areas(test_p, 'primitives', learner), areas(test_o, 'ground-truth', learner)
            ratios = [o[k] / p[k] for k in p if k in o]
            g, lo, hi = geomean_interval(ratios)
            print(f'| {mode} | {learner} | {name(settings[bp])} | {name(settings[bo])} | {len(ratios)} | '
                  f'{g:.3f} [{lo:.3f}, {hi:.3f}] |')


if __name__ == '__main__':
    main()
