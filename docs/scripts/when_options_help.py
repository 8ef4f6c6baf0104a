#!/usr/bin/env python3
"""The measured tables of docs/when-options-help.md, from scratch.

usage: when_options_help.py SUBGOAL OUT [--quick] [--threads N]

For every regime (goal-only, step-cost, sutton-1999, default), option usage mode and map set, runs
`subgoal train --regime R --sources S --option-policy task-independent --goal-sweep N` with the
mode's flags; per (regime, mode, learner, map set, options from) the geometric mean over tasks of
(steps per episode with the options) / (with primitives), with its 95% Student-t interval over
tasks (tasks are the units), pooled over the maps of a set; OUT/rows.csv holds every cell with the
task count and the goals beaten. Prints two markdown tables: the ground truth's ratio per regime,
mode, learner and map set; and, per regime and learner, the mode with the lowest ground-truth
ratio on four-rooms (the design map) with every option set under it on the held-out test maps.
Chance level 1 (no gain) and the `random` source; the ground truth is the ceiling the detectors
are read against.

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


def fmt(cell):
    g, lo, hi = cell
    mark = ' **faster**' if round(hi, 3) < 1 else (' slower' if round(lo, 3) > 1 else '')
    return f'{g:.3f} [{lo:.3f}, {hi:.3f}]{mark}'


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    binary, out = os.path.abspath(sys.argv[1]), sys.argv[2]
    quick = '--quick' in sys.argv[3:]
    threads = sys.argv[sys.argv.index('--threads') + 1] if '--threads' in sys.argv else '0'
    os.makedirs(out, exist_ok=True)
    map_sets = {'four-rooms': MAP_SETS['four-rooms']} if quick else MAP_SETS
    runs = '3' if quick else '10'
    learners = ['smdp-q', 'intra-option-q']
    cells = {}  # (regime, mode, learner, maps, options_from) -> (geomean, lo, hi, tasks, beats)
    for regime in REGIMES:
        for mode, flags in MODES.items():
            for maps, (envs, goals) in map_sets.items():
                tag = f"{regime}-{mode.replace(', ', '-').replace(' ', '-')}-{maps.replace(' ', '-')}"
                sources = 'betweenness,free-energy,random' if not quick else 'none'
                doc = train(binary, os.path.join(out, tag),
                            ['--regime', regime, '--envs', envs, '--goal-sweep', goals, '--runs', runs,
                             '--sources', sources, '--learner', ','.join(learners),
                             '--option-policy', 'task-independent', '--threads', threads, *flags])
                for (options_from, learner), (ratios, beats) in rows_of(doc).items():
                    cells[(regime, mode, learner, maps, options_from)] = (*geomean_interval(ratios), len(ratios),
                                                                          beats[0])
    with open(os.path.join(out, 'rows.csv'), 'w') as f:
        f.write('regime,mode,learner,maps,options_from,geomean_ratio,lo,hi,tasks,beats\n')
        for key, v in cells.items():
            f.write(','.join(f'"{k}"' for k in key) + ',' + ','.join(f'{x:.6g}' for x in v) + '\n')
    # Table 1: the ground truth's geometric-mean ratio per regime, mode, learner and map set.
    columns = [(learner, maps) for learner in learners for maps in map_sets]
    print('| regime | mode | ' + ' | '.join(f'{learner}, {maps}' for learner, maps in columns) + ' |')
    print('|---|---|' + '---|' * len(columns))
    for regime in REGIMES:
        for mode in MODES:
            row = [fmt(cells[(regime, mode, learner, maps, 'ground-truth')][:3]) for learner, maps in columns]
            print(f'| {regime} | {mode} | ' + ' | '.join(row) + ' |')
    if quick:
        return
    # Table 2: per regime and learner, the mode with the lowest ground-truth ratio on four-rooms (the
    # design map), and every option set under it on the held-out rooms-v1 test maps.
    print()
    print('| regime | learner | mode (chosen on four-rooms) | ground-truth | betweenness | free-energy | random | '
          'betweenness / ground-truth gain |')
    print('|---|---|---|---|---|---|---|---|')
    for regime in REGIMES:
        for learner in learners:
            mode = min(MODES, key=lambda m: cells[(regime, m, learner, 'four-rooms', 'ground-truth')][0])
            test = {src: cells[(regime, mode, learner, 'rooms-v1 test 20', src)]
                    for src in ('ground-truth', 'betweenness', 'free-energy', 'random')}
            gt_gain, bt_gain = 1 - test['ground-truth'][0], 1 - test['betweenness'][0]
            share = f'{bt_gain / gt_gain:.2f}' if gt_gain > 0 else 'no gain to share'
            print(f'| {regime} | {learner} | {mode} | ' + ' | '.join(fmt(test[s][:3]) for s in test) +
                  f' | {share} |')


if __name__ == '__main__':
    main()
