#!/usr/bin/env python3
"""The measured tables of docs/sources/relative-novelty.md, docs/sources/q-cut.md and the overview of
docs/sources/README.md, from scratch.
usage: source_tables.py relative-novelty|q-cut|overview SUBGOAL OUT
Runs the page's `subgoal compare` commands (the source and `random` on the same experience, so
the random rows are the chance level of the same runs) into OUT and prints the page's tables:
mean [95% interval] over runs as the CLI reports it (Student-t for means, clipped to [0, 1] or
[0, inf)), and per room the chance precision@1 (the share of non-goal free cells within one cell of
a bottleneck: the precision@1 of uniformly random cells, whatever their number; analyze.py chance).
`overview` runs every source on every built-in room (20 runs from seed 1000, p = 0.33; the runs of
the test `overview: every source on every room`, whose printed means it gives) and prints one table
per metric, `random` the chance level of the same runs, `oracle` the ceiling.
relative-novelty and q-cut take a few seconds, and docs/scripts/check_doc_numbers.py reruns them and
compares with the pages; overview takes about 20 s, and its page names the commit it was measured on."""
import json, os, subprocess, sys

def pm(iv, nd=2):
    if iv is None or iv.get('n', 0) == 0 or iv['mean'] != iv['mean']: return 'n/a'
    if iv.get('lo') is None or iv.get('hi') is None or iv['lo'] != iv['lo']: return f"{iv['mean']:.{nd}f}"
    return f"{iv['mean']:.{nd}f} [{iv['lo']:.{nd}f}, {iv['hi']:.{nd}f}]"

def chance_precision(text):
    rows = [l for l in text.split('\n') if l and l[0] == '#']
    free = {(r, c) for r, l in enumerate(rows) for c, ch in enumerate(l) if ch != '#'}
    goal = next((r, c) for r, l in enumerate(rows) for c, ch in enumerate(l) if ch == 'G')
    truth = [tuple(map(int, l.split()[1:][i:i + 2])) for l in text.split('\n') if l.startswith('bottleneck')
             for i in range(0, len(l.split()) - 1, 2)]
    near = [c for c in free if c != goal and any(max(abs(c[0] - t[0]), abs(c[1] - t[1])) <= 1 for t in truth)]
    return len(near), len(free) - 1

def compare(binary, out, args):
    if not os.path.exists(os.path.join(out, 'results.json')):
        subprocess.run([binary, 'compare', *args, '--no-progress', '--out', out], check=True, stdout=subprocess.DEVNULL)
    return json.load(open(os.path.join(out, 'results.json')))

def table(sets, source, metrics):
    """sets: [(label, results)]; one row per (room, setting), then random on the first setting's runs."""
    head = '| room | setting | ' + ' | '.join(n for n, _, _ in metrics) + ' | chance P@1 |'
    print(head); print('|' + '---|' * (3 + len(metrics)))
    envs = list(dict.fromkeys(r['env'] for r in sets[0][1]['metrics']))
    maps = {m['name']: m['text'] for m in sets[0][1]['config']['maps']}
    means = {label: {k: [] for _, k, _ in metrics} for label, _ in sets + [('random', None)]}
    for env in envs:
        near, pool = chance_precision(maps[env])
        rows = [(label, next(r for r in d['metrics'] if r['env'] == env and r['source'] == source)) for label, d in sets]
        rows.append(('`random` (chance)', next(r for r in sets[0][1]['metrics'] if r['env'] == env and r['source'] == 'random')))
        for label, r in rows:
            print(f"| {env.replace('-v1', '')} | {label} | " + ' | '.join(pm(r[k], nd) for _, k, nd in metrics)
                  + f' | {near}/{pool} = {near / pool:.2f} |')
            for _, k, _ in metrics: means[label if label in means else 'random'][k].append(r[k]['mean'])
    if len(envs) < 2: return
    print(); print('| mean over rooms | ' + ' | '.join(n for n, _, _ in metrics) + ' |'); print('|' + '---|' * (1 + len(metrics)))
    for label, v in means.items():
        print(f'| {label} | ' + ' | '.join(f'{sum(v[k]) / len(v[k]):.{nd}f}' for _, k, nd in metrics) + ' |')

def main():
    what, binary, out = sys.argv[1], os.path.abspath(sys.argv[2]), os.path.abspath(sys.argv[3])
    os.makedirs(out, exist_ok=True)
    metrics = [('R@1', 'recall_r1', 2), ('P@1', 'precision_r1', 2), ('subgoals', 'detected', 1)]
    if what == 'relative-novelty':
        sets = [(f'`{rule}`', compare(binary, os.path.join(out, 'rn-' + rule),
                                      ['--envs', 'all', '--sources', 'relative-novelty,random', '--runs', '20', '--slips', '0.33',
                                       '--param', 'relative-novelty.rule=' + rule]))
                for rule in ('likelihood-ratio', 'fraction')]
        table(sets, 'relative-novelty', metrics)
    elif what == 'q-cut':
        for envs, runs, tag in (('four-rooms', '30', 'q4'), ('all', '20', 'qall')):
            sets = [(f'{cuts}, {bumps}', compare(binary, os.path.join(out, f'{tag}-{cuts}-{bumps}'),
                                                 ['--envs', envs, '--sources', 'q-cut,random', '--runs', runs, '--slips', '0.33',
                                                  '--param', 'q-cut.cuts=' + cuts, '--param', 'q-cut.bumps=' + bumps]))
                    for cuts in ('basic', 'segmented') for bumps in ('include', 'exclude')]
            m = metrics[:2] + [('P@0', 'precision_r0', 2)] + ([('R@0', 'recall_r0', 2)] if envs == 'four-rooms' else []) + metrics[2:]
            table(sets, 'q-cut', m); print()
    elif what == 'overview':
        d = compare(binary, os.path.join(out, 'overview'), ['--envs', 'all', '--sources', 'all', '--slips', '0.33', '--runs', '20',
                                                            '--seed', '1000'])
        envs = list(dict.fromkeys(r['env'] for r in d['metrics']))
        sources = list(dict.fromkeys(r['source'] for r in d['metrics']))
        rows = {(r['env'], r['source']): r for r in d['metrics']}
        for name, k, nd in metrics:
            print(f'{name}, mean [95% interval] over the 20 runs:'); print()
            print('| source | ' + ' | '.join(e.replace('-v1', '') for e in envs) + ' |'); print('|' + '---|' * (1 + len(envs)))
            for s in sources:
                label = {'random': '`random` (chance)', 'oracle': '`oracle` (ceiling)'}.get(s, f'`{s}`')
                print(f'| {label} | ' + ' | '.join(pm(rows[(e, s)][k], nd) for e in envs) + ' |')
            print()
    else:
        sys.exit(__doc__)

if __name__ == '__main__':
    main()
