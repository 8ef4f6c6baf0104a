#!/usr/bin/env python3
"""The measured tables of docs/when-options-help.md, from scratch.

usage: when_options_help.py SUBGOAL OUT [--quick] [--threads N]

For every regime (goal-only, step-cost, sutton-1999, default), option usage mode and map set, runs
`subgoal train --regime R --sources S --option-policy task-independent --goal-sweep N` with the
mode's flags, and prints one markdown row per (regime, mode, learner, map set, options from): the
tasks compared, how many the options beat (95% intervals of the mean steps per episode apart), and
the geometric mean over tasks of (steps per episode with the options) / (with primitives), with
its 95% Student-t interval over tasks (tasks are the units). Chance level 1 (no gain); the
ground-truth row is the ceiling the detectors' rows are read against.

Map sets: four-rooms (every goal; the map the modes were designed on), nine-rooms (a seeded sample
of 30 goals) and rooms-v1 test maps 1000000..1000019 (10 seeded goals each; held out: nothing here
was chosen on them). --quick: four-rooms only, 3 runs (the check in the test suite).
An existing OUT/<run>/results.json is reused, so the script can be rerun on finished runs."""
import json, math, os, subprocess, sys

REGIMES = ['goal-only', 'step-cost', 'sutton-1999', 'default']
MODES = {  # name -> train flags (all with task-independent policies)
    'room, as actions': ['--initiation', 'room'],
    'room, interrupted': ['--initiation', 'room', '--interrupt'],
    'room, exploration only': ['--initiation', 'room', '--option-use', 'exploration'],
    'nearest 6, as actions': ['--initiation', 'nearest', '--k', '6'],
}
MAP_SETS = {  # name -> (envs, goal-sweep size, seed)
    'four-rooms': ('four-rooms', 'all'),
    'nine-rooms': ('nine-rooms', '30'),
    'rooms-v1 test 20': ('rooms-v1:seeds=1000000..1000019', '10'),
}


def t975(df):
    """The 97.5% quantile of Student's t with df degrees of freedom (Cornish-Fisher expansion around
    the normal quantile; within 0.003 of the exact value for df >= 5 and 1e-4 for df >= 10; the
    task counts here are at least 20)."""
    z = 1.959963984540054
    return (z + (z ** 3 + z) / (4 * df) + (5 * z ** 5 + 16 * z ** 3 + 3 * z) / (96 * df ** 2)
            + (3 * z ** 7 + 19 * z ** 5 + 17 * z ** 3 - 15 * z) / (384 * df ** 3))


def geomean_interval(ratios):
    logs = [math.log(r) for r in ratios if r > 0 and math.isfinite(r)]
    n = len(logs)
    mean = sum(logs) / n
    if n < 2:
        return math.exp(mean), float('nan'), float('nan')
    sd = math.sqrt(sum((x - mean) ** 2 for x in logs) / (n - 1))
    half = t975(n - 1) * sd / math.sqrt(n)
    return math.exp(mean), math.exp(mean - half), math.exp(mean + half)


def train(binary, out, args):
    if not os.path.exists(os.path.join(out, 'results.json')):
        subprocess.run([binary, 'train', *args, '--no-progress', '--format', 'csv', '--out', out], check=True,
                       stdout=subprocess.DEVNULL)
    return json.load(open(os.path.join(out, 'results.json')))


def rows_of(doc):
    """(options_from, learner) -> (ratios over every task of every map, beats)."""
    pooled = {}
    for env in doc['envs']:
        for row in env['goal_sweep']:
            key = (row['options_from'], row['learner'])
            ratios, beats = pooled.setdefault(key, ([], [0]))
            ratios.extend(r for r in row['ratio'] if r is not None)
            beats[0] += row['beats']
    return pooled


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    binary, out = os.path.abspath(sys.argv[1]), sys.argv[2]
    quick = '--quick' in sys.argv[3:]
    threads = sys.argv[sys.argv.index('--threads') + 1] if '--threads' in sys.argv else '0'
    os.makedirs(out, exist_ok=True)
    map_sets = {'four-rooms': MAP_SETS['four-rooms']} if quick else MAP_SETS
    runs = '3' if quick else '10'
    print('| regime | mode | learner | maps | options from | tasks | beat primitives | geo-mean ratio [95%] |')
    print('|---|---|---|---|---|---|---|---|')
    for regime in REGIMES:
        for mode, flags in MODES.items():
            for maps, (envs, goals) in map_sets.items():
                tag = f"{regime}-{mode.replace(', ', '-').replace(' ', '-')}-{maps.replace(' ', '-')}"
                sources = 'betweenness,free-energy,random' if not quick else 'none'
                doc = train(binary, os.path.join(out, tag),
                            ['--regime', regime, '--envs', envs, '--goal-sweep', goals, '--runs', runs,
                             '--sources', sources, '--learner', 'smdp-q,intra-option-q',
                             '--option-policy', 'task-independent', '--threads', threads, *flags])
                for (options_from, learner), (ratios, beats) in rows_of(doc).items():
                    g, lo, hi = geomean_interval(ratios)
                    print(f'| {regime} | {mode} | {learner} | {maps} | {options_from} | {len(ratios)} | {beats[0]} | '
                          f'{g:.3f} [{lo:.3f}, {hi:.3f}] |')


if __name__ == '__main__':
    main()
