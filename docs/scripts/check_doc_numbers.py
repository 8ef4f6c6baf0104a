#!/usr/bin/env python3
"""Keeps the measured numbers of the docs true (docs/testing.md, "Numbers in the docs").

usage: check_doc_numbers.py SUBGOAL_BINARY [WORKDIR] [--only=commands|commits|quick|slow]

Three checks, all from the repository root (the script finds it from its own path):

commands  Every `subgoal compare|detect|train|options|continuous` command printed in a fenced block
          of a measured page (PAGES) still parses: the block's command lines (with their `for`
          loops and variable assignments) run in `sh` with the binary replaced by a wrapper that
          gives the real binary the command's own arguments with `--out` pointing at /dev/null.
          The CLI parses and validates every option first and refuses that --out (exit 2,
          "error: out: '/dev/null' ...") before any work, so a renamed or removed flag, a bad value or a misspelled
          source or room fails here with the CLI's own message. `mpirun ...` and `/usr/bin/time ...`
          prefixes are dropped; `[--flag value]` is tried without and with the bracket's content.
commits   Every slow page (SLOW_PAGES) names the commit its numbers were measured on
          ("commit `abc1234`" or "at `abc1234`"), and that commit exists in the repository
          when git is available.
quick     The quick tables are rerun in full (seconds each, in fresh directories) and every line
          they print must be a line of the page: docs/paper-results.md's Figure 5 and Figure 8
          blocks (goal-reaching, count-matched chance, the Figure 5 and Figure 8 tables), the
          tables of docs/sources/relative-novelty.md and docs/sources/q-cut.md
          (docs/scripts/source_tables.py), the 1999-setting ground-truth table of
          docs/goal-sweep.md (docs/scripts/train_table.py) and the touching-doorway count of
          docs/held-out.md (docs/scripts/held_out.py touching).
slow      (only with --only=slow; minutes) the tables of the slow pages that a script regenerates:
          docs/held-out.md's pooled table (held_out.py table, about 2.5 min) and the overview of
          docs/sources/README.md (source_tables.py overview, about 20 s), compared the same way.
Exit status 0 when every check passes, 1 otherwise (each failure printed)."""
import json, os, re, shlex, shutil, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPTS = os.path.join(ROOT, 'docs', 'scripts')
# Pages whose fenced blocks print commands behind measured numbers.
PAGES = ['docs/result-format.md', 'docs/performance.md', 'docs/downstream-results.md', 'docs/mpi.md',
         'docs/paper-results.md', 'docs/goal-sweep.md', 'docs/sutton-1999.md', 'docs/held-out.md',
         'docs/sources/relative-novelty.md', 'docs/sources/q-cut.md', 'docs/sources/eigenoptions.md', 'docs/sources/README.md',
         'docs/experience.md']
# Pages too slow to rerun in a test: they must name the commit they were measured on.
SLOW_PAGES = ['docs/result-format.md', 'docs/performance.md', 'docs/downstream-results.md', 'docs/mpi.md', 'docs/held-out.md',
              'docs/heading-rooms.md',
              'docs/sources/eigenoptions.md', 'docs/sources/README.md', 'docs/goal-sweep.md',
              'docs/paper-results.md']
COMMANDS = ('compare', 'detect', 'train', 'options', 'continuous')
TOKEN = re.compile(r'(?:^|(?<=[\s;(]))(?:\./)?(?:build/apps/subgoal|\$SUBGOAL|\$\{SUBGOAL\}|\$BIN|subgoal)\s+(?:\$A\b|'
                   + '|'.join(COMMANDS) + r')\b')
failures = []

def fail(message):
    failures.append(message); print('FAIL: ' + message, flush=True)

def fenced_blocks(text):
    """(first line number, lines) of every fenced block."""
    out, block, start = [], None, 0
    for i, line in enumerate(text.split('\n'), 1):
        if line.startswith('```'):
            if block is None: block, start = [], i + 1
            else: out.append((start, block)); block = None
        elif block is not None: block.append(line)
    return out

def script_of(lines):
    """The block's command lines as a shell script, or None when it runs no subgoal command."""
    joined, cur = [], ''
    for line in lines:
        if line.rstrip().endswith('\\'): cur += line.rstrip()[:-1] + ' '; continue
        joined.append(cur + line); cur = ''
    if cur: joined.append(cur)
    keep, found = [], 0
    for line in joined:
        s = line.strip()
        if s.startswith('#') or not s: continue
        m = TOKEN.search(s)
        if m:
            found += 1
            # drop what runs the command (mpirun, /usr/bin/time, a loop head on the same line stays)
            head = s[:m.start()]
            loop = re.match(r'^(.*?\bdo\s+)', head)
            body = s[m.start():]
            body = re.sub(r'^(?:\./)?(?:build/apps/subgoal|\$SUBGOAL|\$\{SUBGOAL\}|\$BIN|subgoal)', '"$SG"', body)
            body = re.sub(r'\s*#.*$', '', body)
            variants = [body]
            opt = re.search(r'\[(--[^\]]+)\]', body)
            if opt: variants = [body[:opt.start()] + body[opt.end():], body[:opt.start()] + opt.group(1) + body[opt.end():]]
            for v in variants: keep.append((loop.group(1) if loop else '') + v)
        elif re.match(r'^for\s.*?;\s*do\b', s):
            # a loop head; of what follows on its line only `set -- ...` (the loop's values) runs
            head, tail = re.match(r'^((?:for\s[^;]*;\s*do\b\s*)+)(.*)$', s).groups()
            head = head.strip()
            keep.append(head + (' ' + tail if tail.startswith('set -- ') else ''))
        elif re.match(r'^(do|done.*|[A-Za-z_][A-Za-z0-9_]*=\S.*|(/usr/bin/)?python3 -c .*)$', s):
            keep.append(s)
        elif re.search(r'(^|;)\s*done\s*$', s):
            keep.append('done')  # the end of a loop whose last line runs something else
    return '\n'.join(keep) + '\n' if found else None

WRAPPER = r'''#!/bin/sh
# The binary of a documented command: the same arguments, --out replaced by /dev/null.
log=$SG_LOG; real=$SG_REAL
n=$#; i=0; saw=0
for a in "$@"; do
  i=$((i + 1))
  if [ "$skip" = 1 ]; then set -- "$@" /dev/null; skip=0; continue; fi
  case "$a" in
    --out) set -- "$@" --out; skip=1; saw=1 ;;
    --out=*) set -- "$@" --out=/dev/null; saw=1 ;;
    --resume) ;;
    *) set -- "$@" "$a" ;;
  esac
done
shift $n
[ $saw = 1 ] || set -- "$@" --out /dev/null
err=$("$real" "$@" 2>&1 >/dev/null </dev/null); rc=$?
printf '%s\t%s\t%s\n' "$rc" "$(echo "$err" | head -1)" "$*" >> "$log"
exit 0
'''

def check_commands(binary, work):
    wrapper = os.path.join(work, 'sg-wrapper.sh')
    with open(wrapper, 'w') as f: f.write(WRAPPER)
    os.chmod(wrapper, 0o755)
    total = 0
    for page in PAGES:
        text = open(os.path.join(ROOT, page)).read()
        for start, lines in fenced_blocks(text):
            script = script_of(lines)
            if script is None: continue
            log = os.path.join(work, 'sg.log')
            if os.path.exists(log): os.remove(log)
            out = os.path.join(work, 'out'); os.makedirs(out, exist_ok=True)
            env = dict(os.environ, SG=wrapper, SG_REAL=binary, SG_LOG=log, OUT=out, SUBGOAL=wrapper, BIN=wrapper)
            for name in set(re.findall(r'\$(OUT_\w+)', script)): env[name] = os.path.join(out, name)
            subprocess.run(['sh', '-c', script], cwd=work, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
            runs = open(log).read().splitlines() if os.path.exists(log) else []
            if not runs: fail(f'{page}:{start}: the block runs no subgoal command in the harness:\n{script}')
            for run in runs:
                rc, first, args = run.split('\t', 2); total += 1
                # The only accepted outcome: everything parsed and validated, then --out refused.
                if not (rc == '2' and first.startswith("error: out: '/dev/null'")):
                    fail(f'{page}:{start}: `subgoal {args}` does not parse: exit {rc}: {first}')
    print(f'commands: {total} documented subgoal commands checked in {len(PAGES)} pages', flush=True)
    if total < 40: fail(f'commands: only {total} commands found; the extraction broke')

def check_commits():
    git = subprocess.run(['git', '-C', ROOT, 'rev-parse', '--git-dir'], capture_output=True).returncode == 0
    for page in SLOW_PAGES:
        text = open(os.path.join(ROOT, page)).read()
        hashes = set(re.findall(r'(?:commit|at|of)\s+`([0-9a-f]{7,40})`', text))
        if not hashes: fail(f'{page}: names no commit its numbers were measured on (commit `HASH`)'); continue
        if git:
            for h in sorted(hashes):
                if subprocess.run(['git', '-C', ROOT, 'cat-file', '-e', h + '^{commit}'], capture_output=True).returncode:
                    fail(f'{page}: commit `{h}` is not a commit of this repository')
    print(f'commits: {len(SLOW_PAGES)} slow pages checked' + ('' if git else ' (no git: existence not checked)'), flush=True)

def run(args, cwd):
    p = subprocess.run(args, cwd=cwd, capture_output=True, text=True)
    if p.returncode: fail(f'`{" ".join(args)}` exited {p.returncode}: {p.stderr.strip()[:400]}')
    return p.stdout

def expect_lines(page, produced, what):
    """Every non-empty line the script printed is a line of the page (the page shows the output)."""
    lines = set(open(os.path.join(ROOT, page)).read().split('\n'))
    produced = [l for l in produced.split('\n') if l.strip()]
    missing = [l for l in produced if l not in lines]
    if not produced: fail(f'{page}: {what} printed nothing')
    for l in missing[:10]: fail(f'{page}: {what}: this line is not on the page:\n    {l}')
    if len(missing) > 10: fail(f'{page}: {what}: {len(missing) - 10} more lines differ')
    print(f'quick: {page}: {what}: {len(produced) - len(missing)} of {len(produced)} lines match', flush=True)

def fresh(path):
    """An empty directory: the table scripts reuse finished runs they find, and a test must rerun them."""
    shutil.rmtree(path, ignore_errors=True); os.makedirs(path); return path

def check_quick(binary, work):
    py = sys.executable; an = os.path.join(SCRIPTS, 'analyze.py'); tb = os.path.join(SCRIPTS, 'tables.py')
    o = os.path.join(work, 'paper'); os.makedirs(o, exist_ok=True)
    # The exact commands of docs/scripts/run_all.sh for Figure 5 and Figure 8 (30 runs).
    base = [binary, 'compare', '--envs', 'all', '--sources', 'free-energy,oracle,random', '--slips', '0.33', '--runs', '30',
            '--episodes', '50', '--no-progress']
    run(base + ['--out', 'fig5'], o)
    run(base + ['--schedule', 'paper-literal', '--out', 'fig5-literal'], o)
    for env, eps in (('two-rooms', '50'), ('three-rooms', '80'), ('four-rooms', '40')):
        run([binary, 'compare', '--envs', env, '--sources', 'free-energy,oracle,random', '--slips', '0.5', '--runs', '30',
             '--episodes', eps, '--no-progress', '--out', 'fig8-' + env], o)
    page = 'docs/paper-results.md'
    expect_lines(page, run([py, an, 'goal', 'fig5', 'fig5-literal', 'fig8-two-rooms', 'fig8-three-rooms', 'fig8-four-rooms'], o),
                 'analyze.py goal (Figure 5, 8)')
    fe = lambda text: '\n'.join(l for l in text.split('\n') if l.split()[2:3] == ['free-energy'])  # the page's rows
    expect_lines(page, fe(run([py, an, 'chance', 'fig5'], o)), 'analyze.py chance fig5 (free-energy)')
    expect_lines(page, fe(run([py, an, 'chance', 'fig5-literal'], o)), 'analyze.py chance fig5-literal (free-energy)')
    expect_lines(page, run([py, tb, 'long', 'fig5'], o), 'tables.py long fig5')
    for env in ('two-rooms', 'three-rooms', 'four-rooms'):  # the page shows the tables without oracle rows
        expect_lines(page, '\n'.join(l for l in run([py, tb, 'long', 'fig8-' + env], o).split('\n') if '| oracle |' not in l),
                     f'tables.py long fig8-{env}')
    st = os.path.join(SCRIPTS, 'source_tables.py')
    for page, what in (('docs/sources/relative-novelty.md', 'relative-novelty'), ('docs/sources/q-cut.md', 'q-cut')):
        expect_lines(page, run([py, st, what, binary, fresh(os.path.join(work, what))], work), f'source_tables.py {what}')
    # docs/goal-sweep.md, the 1999 setting with ground-truth options (about 11 s): the table rows.
    gs = fresh(os.path.join(work, 'goal-sweep'))
    run([binary, 'train', '--preset', 'sutton-1999', '--goal-sweep', 'all', '--no-progress', '--out', gs], work)
    rows = '\n'.join(l for l in run([py, os.path.join(SCRIPTS, 'train_table.py'), os.path.join(gs, 'results.json')], work).split('\n')
                     if l.startswith('|'))
    expect_lines('docs/goal-sweep.md', rows, 'train_table.py (1999 setting, ground-truth options)')
    ho = os.path.join(SCRIPTS, 'held_out.py')
    expect_lines('docs/held-out.md', run([py, ho, 'touching', binary, fresh(os.path.join(work, 'held-out'))], work),
                 'held_out.py touching')

def check_slow(binary, work):
    py = sys.executable
    expect_lines('docs/held-out.md', run([py, os.path.join(SCRIPTS, 'held_out.py'), 'table', binary,
                                          fresh(os.path.join(work, 'held-out-table'))], work), 'held_out.py table')
    expect_lines('docs/sources/README.md', run([py, os.path.join(SCRIPTS, 'source_tables.py'), 'overview', binary,
                                                fresh(os.path.join(work, 'overview'))], work), 'source_tables.py overview')

def main():
    args = [a for a in sys.argv[1:] if not a.startswith('--only')]
    only = [a.split('=', 1)[1] for a in sys.argv[1:] if a.startswith('--only=')]
    if not args: print(__doc__); return 2
    binary = os.path.abspath(args[0])
    work = os.path.abspath(args[1]) if len(args) > 1 else tempfile.mkdtemp(prefix='doc-numbers-')
    os.makedirs(work, exist_ok=True)
    if not only or 'commands' in only: check_commands(binary, work)
    if not only or 'commits' in only: check_commits()
    if not only or 'quick' in only: check_quick(binary, work)
    if 'slow' in only: check_slow(binary, work)
    print(f'{len(failures)} failure(s)' if failures else 'all documented numbers checked: OK')
    return 1 if failures else 0

if __name__ == '__main__':
    sys.exit(main())
