#!/usr/bin/env python3
"""The measured numbers of docs/held-out.md, from scratch.

usage: held_out.py touching SUBGOAL OUT     (about 1 s)
       held_out.py protocols SUBGOAL OUT [--quick]
       held_out.py table SUBGOAL OUT        (about 10 min on 2 cores: the held-out benchmark)
       held_out.py heading-table SUBGOAL OUT

touching  Generates the maps of seeds 0..999 (`subgoal compare --envs rooms-v1:seeds=0..999
          --sources oracle --runs 1 --episodes 1 --slips 0`, whose manifest holds every map's text
          and ground-truth groups, the `bottleneck` lines) and counts the seeds where two different
          ground-truth groups touch (two cells, one of each, within one cell of each other, a
          diagonal at a wall corner), and the oracle's recall@0 over the 1000 maps and over those
          seeds (pooled by the CLI: mean over maps of the per-map recall).
table     Runs the page's `subgoal compare --envs rooms-v1:test --sources all --runs 3` once per slip
          (0, 0.33, 0.5; each slip's rows are identical to those of the three-slip command, only
          the column padding of the stdout differs) into OUT/p<slip> and prints the page's table
          from the runs' pooled.csv: every cell as the CLI prints it, mean [95% interval over
          maps], the chance columns the count-matched chance level of the same runs.
heading-table  The same on the heading family's test maps, `--envs heading:rooms-v1:test`
          (docs/heading-rooms.md).
protocols The same command under every experience protocol (`--experience NAME`, docs/experience.md;
          `task` is the `table` runs, reused) into OUT/<protocol>/p<slip>, and prints one F1 table per
          protocol, the robustness table (each source's worst F1@1 over the protocols, per slip) and
          the F1@1 means by protocol (about 5 x the `table` time). `protocols --quick` runs 2 test maps, 1 run, 3 sources.
An existing OUT/<run>/results.json is reused, so `table` can be rerun on finished runs."""
import csv, json, os, subprocess, sys

def compare(binary, out, args):
    if not os.path.exists(os.path.join(out, 'results.json')):
        subprocess.run([binary, 'compare', *args, '--no-progress', '--out', out], check=True, stdout=subprocess.DEVNULL)
    return out

def groups(text):
    return [[tuple(map(int, l.split()[1:][i:i + 2])) for i in range(0, len(l.split()) - 1, 2)]
            for l in text.split('\n') if l.startswith('bottleneck')]

def touching(binary, out):
    d = json.load(open(os.path.join(compare(binary, os.path.join(out, 'seeds-0-999'),
                                            ['--envs', 'rooms-v1:seeds=0..999', '--sources', 'oracle', '--runs', '1',
                                             '--episodes', '1', '--slips', '0']), 'results.json')))
    seeds = []
    for m in d['config']['maps']:
        g = groups(m['text'])
        if any(max(abs(a[0] - b[0]), abs(a[1] - b[1])) <= 1
               for i in range(len(g)) for j in range(i + 1, len(g)) for a in g[i] for b in g[j]):
            seeds.append(m['name'])
    r0 = {r['env']: r['recall_r0']['mean'] for r in d['metrics'] if r['source'] == 'oracle'}
    below = sorted(e for e, v in r0.items() if v < 1)
    print(f"maps: {len(d['config']['maps'])}; seeds with two ground-truth groups touching: {len(seeds)}")
    print(f'oracle recall@0: {sum(r0.values()) / len(r0):.3f} over all maps, '
          f'{sum(r0[s] for s in seeds) / len(seeds):.3f} over those seeds; maps with recall@0 < 1: {len(below)}, '
          f"all of them among those seeds: {'yes' if set(below) <= set(seeds) else 'no'}")

def cell(rows, metric, nd=2):
    mean, lo, hi = (float(rows[metric][k]) for k in ('mean', 'lo', 'hi'))
    return f'{mean:.{nd}f} [{lo:.{nd}f}, {hi:.{nd}f}]'  # printf's rounding, as the CLI's table

def table(binary, out, envs='rooms-v1:test'):
    cols = [('F1@0', 'f1_r0'), ('F1@1', 'f1_r1'), ('P@1', 'precision_r1'), ('R@1', 'recall_r1')]
    print('| p | source | ' + ' | '.join(f'{n} | chance' for n, _ in cols) + ' | path-R@1 | subgoals |')
    print('|' + '---|' * (2 + 2 * len(cols) + 2))
    for p in ('0', '0.33', '0.5'):
        run = compare(binary, os.path.join(out, 'p' + p), ['--envs', envs, '--sources', 'all', '--slips', p, '--runs', '3'])
        order = json.load(open(os.path.join(run, 'results.json')))['config']['sources']
        order = [s if isinstance(s, str) else s.get('name') for s in order]
        by = {}
        for r in csv.DictReader(open(os.path.join(run, 'pooled.csv'))):
            by.setdefault(r['source'], {})[r['metric']] = r
        for s in order:
            rows = by[s]
            print(f'| {p} | `{s}` | ' + ' | '.join(f'{cell(rows, k)} | {cell(rows, "chance_" + k)}' for _, k in cols)
                  + f' | {cell(rows, "path_recall_r1")} | {cell(rows, "detected", 1)} |')

PROTOCOLS = ('task', 'random-walk', 'random-starts', 'multi-goal', 'explorer')

def pooled(run):
    order = [s if isinstance(s, str) else s.get('name')
             for s in json.load(open(os.path.join(run, 'results.json')))['config']['sources']]
    by = {}
    for r in csv.DictReader(open(os.path.join(run, 'pooled.csv'))):
        by.setdefault(r['source'], {})[r['metric']] = r
    return order, by

def protocols(binary, out, quick=False):
    args = (['--envs', 'rooms-v1:seeds=1000000..1000001', '--sources', 'free-energy,betweenness,random', '--runs', '1',
             '--episodes', '10'] if quick else ['--envs', 'rooms-v1:test', '--sources', 'all', '--runs', '3'])
    worst = {}  # (p, source) -> (F1@1 mean, cell text, protocol)
    means = {}  # (p, source, protocol) -> F1@1 mean
    for protocol in PROTOCOLS:
        print(f'\n**{protocol}**\n')
        print('| p | source | F1@0 | chance | F1@1 | chance | path-R@1 | subgoals |')
        print('|---|---|---|---|---|---|---|---|')
        for p in ('0', '0.33', '0.5'):
            # task is the default protocol: the `table` runs themselves (no --experience flag).
            where = os.path.join(out, 'p' + p) if protocol == 'task' and not quick else os.path.join(out, protocol, 'p' + p)
            extra = [] if protocol == 'task' else ['--experience', protocol]
            order, by = pooled(compare(binary, where, [*args, '--slips', p, *extra]))
            for s in order:
                rows = by[s]
                print(f'| {p} | `{s}` | {cell(rows, "f1_r0")} | {cell(rows, "chance_f1_r0")} | {cell(rows, "f1_r1")} | '
                      f'{cell(rows, "chance_f1_r1")} | {cell(rows, "path_recall_r1")} | {cell(rows, "detected", 1)} |')
                mean = float(rows['f1_r1']['mean'])
                means[p, s, protocol] = mean
                if (p, s) not in worst or mean < worst[p, s][0]:
                    worst[p, s] = (mean, cell(rows, 'f1_r1'), protocol)
    print('\n**Robustness: the worst F1@1 over the five protocols** (sorted by it within each slip)\n')
    print('| p | source | worst F1@1 | under |')
    print('|---|---|---|---|')
    for p in ('0', '0.33', '0.5'):
        for (q, s), (mean, text, protocol) in sorted(((k, v) for k, v in worst.items() if k[0] == p),
                                                    key=lambda kv: -kv[1][0]):
            print(f'| {p} | `{s}` | {text} | {protocol} |')
    print('\n**F1@1 by protocol** (means; the intervals are in the tables above)\n')
    print('| p | source | ' + ' | '.join(PROTOCOLS) + ' | worst |')
    print('|---|---|' + '---|' * (len(PROTOCOLS) + 1))
    for p in ('0', '0.33', '0.5'):
        for s in order:
            print(f'| {p} | `{s}` | ' + ' | '.join(f'{means[p, s, q]:.2f}' for q in PROTOCOLS)
                  + f' | {worst[p, s][0]:.2f} |')

def main():
    commands = {'touching': touching, 'table': table,
                'heading-table': lambda binary, out: table(binary, out, 'heading:rooms-v1:test'),
                'protocols': protocols}
    quick = sys.argv[4:] == ['--quick']
    if len(sys.argv) not in (4, 5) or sys.argv[1] not in commands or (len(sys.argv) == 5 and not quick) \
            or (quick and sys.argv[1] != 'protocols'):
        sys.exit(__doc__)
    binary, out = os.path.abspath(sys.argv[2]), os.path.abspath(sys.argv[3])
    os.makedirs(out, exist_ok=True)
    if quick:
        protocols(binary, out, quick=True)
    else:
        commands[sys.argv[1]](binary, out)

if __name__ == '__main__':
    main()
