#!/usr/bin/env python3
"""Markdown tables from `subgoal compare --out DIR` results.json: mean [lo, hi], the CLI's 95% intervals
(Student-t for means over runs, Wilson for doorway_hit_r1).
usage: tables.py long DIR [SOURCES]      one row per (room, slip, source): all metrics
       tables.py wide DIR METRIC SOURCES  one row per (room, slip), one column per source
       tables.py summary DIR METRICS SOURCES  per source, each metric's unweighted mean over rooms of the
                                           room means, at each slip level (p0 / p1 / ...)
       tables.py pair DIR_A DIR_B SOURCE METRICS  one row per (room, slip): METRIC in A | in B"""
import json, sys
def pm(iv, nd=2):
    if iv is None or iv.get('n', 0) == 0 or iv['mean'] != iv['mean']: return 'n/a'
    if iv.get('lo') is None or iv.get('hi') is None: return f"{iv['mean']:.{nd}f}"
    return f"{iv['mean']:.{nd}f} [{iv['lo']:.{nd}f}, {iv['hi']:.{nd}f}]"
d = json.load(open(sys.argv[2] + '/results.json')); rows = d['metrics']
short = lambda e: e.replace('-v1', '')
NAME = {'f1_r0': 'F1@0', 'f1_r1': 'F1@1', 'precision_r1': 'P@1', 'recall_r0': 'R@0', 'doorway_hit_r1': 'hit@1', 'detected': 'subgoals'}
if sys.argv[1] == 'long':
    keep = sys.argv[3].split(',') if len(sys.argv) > 3 else None
    print('| room | p | source | F1@0 | P@0 | R@0 | F1@1 | P@1 | R@1 | path-R@1 | hit@1 | subgoals | latency@1 (persistent) |')
    print('|' + '---|' * 13)
    for r in rows:
        if keep and r['source'] not in keep: continue
        lat = pm(r['latency_r1'], 1) + f" ({100 * r['latency_defined_fraction']:.0f}%)" if r['latency_defined_fraction'] > 0 else 'never'
        print(f"| {short(r['env'])} | {r['slip']} | {r['source']} | {pm(r['f1_r0'])} | {pm(r['precision_r0'])} | {pm(r['recall_r0'])} | "
              f"{pm(r['f1_r1'])} | {pm(r['precision_r1'])} | {pm(r['recall_r1'])} | {pm(r['path_recall_r1'])} | {pm(r['doorway_hit_r1'])} | "
              f"{pm(r['detected'], 1)} | {lat} |")
elif sys.argv[1] == 'wide':
    metric, srcs = sys.argv[3], sys.argv[4].split(',')
    table = {(r['env'], r['slip'], r['source']): r for r in rows}
    keys = list(dict.fromkeys((r['env'], r['slip']) for r in rows))
    print('| room | p | ' + ' | '.join(srcs) + ' |'); print('|---|---|' + '---|' * len(srcs))
    for env, slip in keys:
        print(f'| {short(env)} | {slip} | ' + ' | '.join(pm(table[(env, slip, s)][metric]) for s in srcs) + ' |')
elif sys.argv[1] == 'summary':
    metrics, srcs = sys.argv[3].split(','), sys.argv[4].split(',')
    slips = list(dict.fromkeys(r['slip'] for r in rows))
    mean = lambda s, m, p: (lambda v: sum(v) / len(v))([r[m]['mean'] for r in rows if r['slip'] == p and r['source'] == s])
    print('| source | ' + ' | '.join(f'{NAME.get(m, m)}, p = ' + ' / '.join(str(p) for p in slips) for m in metrics) + ' |')
    print('|---|' + '---|' * len(metrics))
    for s_ in srcs:
        print(f'| {s_} | ' + ' | '.join(' / '.join(f"{mean(s_, m, p):.{1 if m == 'detected' else 2}f}" for p in slips) for m in metrics) + ' |')
else:
    b = json.load(open(sys.argv[3] + '/results.json'))['metrics']; src, metrics = sys.argv[4], sys.argv[5].split(',')
    A = {(r['env'], r['slip']): r for r in rows if r['source'] == src}
    B = {(r['env'], r['slip']): r for r in b if r['source'] == src}
    print('| room | p | ' + ' | '.join(f'{NAME.get(m, m)} A | {NAME.get(m, m)} B' for m in metrics) + ' |'); print('|---|---|' + '---|---|' * len(metrics))
    for k in A:
        print(f'| {short(k[0])} | {k[1]} | ' + ' | '.join(f'{pm(A[k][m], 1 if m == "detected" else 2)} | {pm(B[k][m], 1 if m == "detected" else 2)}' for m in metrics) + ' |')
