#!/usr/bin/env python3
"""Post-hoc numbers from `subgoal compare --out DIR` results.json (stdlib only).
usage: analyze.py study DIR      doorway hit / door cell / chance / precision (2-rooms)
       analyze.py goal DIR...    fraction of episodes that reach the goal, per room and slip
       analyze.py path DIR...    share of detected cells on a shortest start-goal path
       analyze.py chance DIR     count-matched chance: hit@1 of as many uniformly random non-goal cells
                                 as the source reported (hypergeometric, per run), and precision@1 of random cells
       analyze.py chancemean DIR the same, averaged over rooms (unweighted), per slip and source
       analyze.py cells DIR ENV R,C...  share of runs whose final subgoals contain each given cell
       analyze.py startroom DIR...  share of a run's subgoals in the start room (the cells reachable
                                 from the start without crossing a ground-truth bottleneck cell)"""
import json, math, sys
from collections import deque, defaultdict

def grid(text, plain=True):
    rows = [l for l in text.split('\n') if l and l[0] == '#']
    assert not plain or not any(l.split()[0] in ('transfer', 'teleport') for l in text.split('\n') if l.strip()), 'no teleports'
    free = {(r, c) for r, l in enumerate(rows) for c, ch in enumerate(l) if ch != '#'}
    find = lambda x: next((r, c) for r, l in enumerate(rows) for c, ch in enumerate(l) if ch == x)
    return free, find('S'), find('G')

def bfs(free, src):
    d = {src: 0}; q = deque([src])
    while q:
        r, c = q.popleft()
        for n in ((r-1, c), (r+1, c), (r, c-1), (r, c+1)):
            if n in free and n not in d: d[n] = d[(r, c)] + 1; q.append(n)
    return d

def t975(dof):
    """Two-sided 95% Student-t quantile: exact for dof <= 4, else the Cornish-Fisher expansion (error < 1e-4)."""
    if dof <= 4: return (12.706204736, 4.302652730, 3.182446305, 2.776445105)[dof - 1]
    z = 1.959963984540054; v = dof
    return (z + (z**3 + z) / (4 * v) + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * v**2)
            + (3 * z**7 + 19 * z**5 + 17 * z**3 - 15 * z) / (384 * v**3))

def ci(xs, lo=0.0, hi=math.inf):
    """Mean and Student-t 95% interval over runs, intersected with the metric's range [lo, hi]
    (the CLI's rule, specification.md "mean_interval"); every value here is >= 0."""
    n = len(xs); m = sum(xs) / n
    if n < 2: return f'{m:.3f} [n/a]'
    half = t975(n - 1) * math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1)) / math.sqrt(n)
    return f'{m:.3f} [{max(lo, m - half):.3f}, {min(hi, m + half):.3f}]'

def share(xs):
    """A mean of per-run shares (values in [0, 1]): Student-t, intersected with [0, 1]."""
    return ci(xs, 0.0, 1.0)

def wilson(xs):
    """Proportion of runs with a 0/1 outcome and its Wilson score 95% interval (the CLI's
    proportion_interval, specification.md): lower end exactly 0 at no successes, upper exactly 1 at n."""
    n = len(xs); k = sum(xs); assert all(x in (0.0, 1.0) for x in xs), 'Wilson needs 0/1 outcomes'
    if n == 0: return 'n/a'
    z = 1.959963984540054; p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    lo = 0.0 if k == 0 else max(0.0, centre - half); hi = 1.0 if k == n else min(1.0, centre + half)
    return f'{p:.3f} [{lo:.3f}, {hi:.3f}]'

def study(path):
    d = json.load(open(path + '/results.json'))
    free, s, g = grid(d['config']['maps'][0]['text'])
    door = (5, 6); near = [c for c in free if c != g and max(abs(c[0]-5), abs(c[1]-6)) <= 1]
    pool = len(free) - 1
    hit, cell, chance, prec, k = [], [], [], [], []
    for run in d['runs']:
        cells = [tuple(x) for x in run['sources']['free-energy']['subgoals']]
        ng = [c for c in cells if c != g]
        ok = [c for c in ng if max(abs(c[0]-5), abs(c[1]-6)) <= 1]
        hit.append(1.0 if ok else 0.0); cell.append(1.0 if door in cells else 0.0)
        prec.append(len(ok) / len(cells) if cells else 0.0); k.append(len(cells))
        chance.append(1 - math.comb(pool - len(near), len(ng)) / math.comb(pool, len(ng)))
    print(f"{d['config']['sarsa']}\nruns {len(hit)}  hit {wilson(hit)}  chance {share(chance)}  door cell {wilson(cell)}  "
          f"precision@1 {share(prec)}  subgoals {ci(k)}")

def goal(paths):
    for p in paths:
        d = json.load(open(p + '/results.json')); acc = defaultdict(list)
        for run in d['runs']:
            eps = run['episodes']
            acc[(run['env'], run['slip'])].append(sum(e['reached_goal'] for e in eps) / len(eps))
        for (env, slip), v in acc.items(): print(f'{p}  {env:18s} p={slip:<5} goal-reaching episodes {share(v)}')

def onpath(paths):
    for p in paths:
        d = json.load(open(p + '/results.json'))
        maps = {m['name']: grid(m['text']) for m in d['config']['maps']}
        acc = defaultdict(list); base = {}
        for run in d['runs']:
            free, s, g = maps[run['env']]
            ds, dg = bfs(free, s), bfs(free, g); L = ds[g]
            sp = {c for c in free if ds[c] + dg[c] == L and c != g}
            base[run['env']] = len(sp) / (len(free) - 1)
            for src, v in run['sources'].items():
                cells = [tuple(x) for x in v['subgoals']]
                if cells: acc[(run['env'], run['slip'], src)].append(sum(c in sp for c in cells) / len(cells))
        for (env, slip, src), v in acc.items():
            print(f'{env:16s} p={slip} {src:12s} on-shortest-path share {share(v)} (runs with detections {len(v)}; '
                  f'share of non-goal cells on a shortest path {base[env]:.3f})')

def chance(p, mean=False):
    d = json.load(open(p + '/results.json')); acc = defaultdict(list); info = {}
    for m in d['config']['maps']:
        free, s, g = grid(m['text'], plain=False)
        truth = [tuple(map(int, l.split()[1:][i:i+2])) for l in m['text'].split('\n') if l.startswith('bottleneck')
                 for i in range(0, len(l.split()) - 1, 2)]
        near = [c for c in free if c != g and any(max(abs(c[0]-t[0]), abs(c[1]-t[1])) <= 1 for t in truth)]
        info[m['name']] = (len(free) - 1, len(near), g)
    for run in d['runs']:
        pool, near, g = info[run['env']]
        for src, v in run['sources'].items():
            k = sum(tuple(c) != g for c in v['subgoals'])
            acc[(run['env'], run['slip'], src)].append(1 - math.comb(pool - near, k) / math.comb(pool, k))
    if mean:  # unweighted mean over rooms of the per-room means, per (slip, source)
        agg = defaultdict(list)
        for (env, slip, src), v in acc.items(): agg[(slip, src)].append(sum(v) / len(v))
        for (slip, src), v in agg.items(): print(f'p={slip:<5} {src:24s} room-mean count-matched chance hit@1 {sum(v)/len(v):.3f}')
        return
    for (env, slip, src), v in acc.items():
        pool, near, g = info[env]
        print(f'{env:18s} p={slip:<5} {src:24s} count-matched chance hit@1 {share(v)}   chance precision@1 {near}/{pool} = {near/pool:.3f}')

def cells(p, env, wanted):
    d = json.load(open(p + '/results.json')); acc = defaultdict(lambda: defaultdict(int)); n = defaultdict(int)
    wanted = [tuple(map(int, w.split(','))) for w in wanted]
    for run in d['runs']:
        if run['env'] != env: continue
        for src, v in run['sources'].items():
            got = {tuple(c) for c in v['subgoals']}; n[(run['slip'], src)] += 1
            for w in wanted: acc[(run['slip'], src)][w] += w in got
    for k in n: print(f'{env} p={k[0]:<5} {k[1]:24s} runs {n[k]:4d}  ' + '  '.join(f'{w}: {acc[k][w] / n[k]:.2f}' for w in wanted))

def startroom(paths):
    for p in paths:
        d = json.load(open(p + '/results.json')); room = {}; acc = defaultdict(list)
        for m in d['config']['maps']:
            free, s, g = grid(m['text'], plain=False)
            truth = {tuple(map(int, l.split()[1:][i:i+2])) for l in m['text'].split('\n') if l.startswith('bottleneck')
                     for i in range(0, len(l.split()) - 1, 2)}
            room[m['name']] = set(bfs(free - truth, s))
        for run in d['runs']:
            for src, v in run['sources'].items():
                if v['subgoals']: acc[(run['env'], run['slip'], src)].append(sum(tuple(c) in room[run['env']] for c in v['subgoals']) / len(v['subgoals']))
        for (env, slip, src), v in acc.items():
            print(f'{env:18s} p={slip:<5} {src:24s} share of subgoals in the start room {share(v)}  '
                  f'(start room: {len(room[env])} of {len(grid([m for m in d["config"]["maps"] if m["name"] == env][0]["text"], False)[0])} free cells)')

if __name__ == '__main__':
    {'study': lambda a: study(a[0]), 'goal': goal, 'path': onpath, 'chance': lambda a: chance(a[0]), 'chancemean': lambda a: chance(a[0], True),
     'cells': lambda a: cells(a[0], a[1], a[2:]), 'startroom': startroom}[sys.argv[1]](sys.argv[2:])
