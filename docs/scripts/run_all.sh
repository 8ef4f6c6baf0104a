#!/bin/sh
# Every number on docs/paper-results.md, from scratch, from the repository root:
#   OUT=$PWD/out/paper sh docs/scripts/run_all.sh
# SUBGOAL = the CLI (absolute path), OUT = scratch dir, A = the directory of analyze.py and tables.py
# (default: this script's directory). SCALE=small runs every command with 2-3 runs and few episodes
# (the test suite's smoke run: same commands and scripts, numbers not comparable to the page).
set -e
A=${A:-$(cd "$(dirname "$0")" && pwd)}
SUBGOAL=${SUBGOAL:-$PWD/build/apps/subgoal}; OUT=${OUT:-$PWD/out/paper}; PY=${PYTHON:-python3}
if [ "${SCALE:-full}" = small ]; then R20=2 R30=2 R200=3 R1000=3 E=--episodes=8; else R20=20 R30=30 R200=200 R1000=1000 E=; fi
mkdir -p $OUT; cd $OUT
# Figure 5
$SUBGOAL compare --envs all --sources free-energy,oracle,random --slips 0.33 --runs $R30 --episodes 50 --out $OUT/fig5 > fig5.txt
for e in two-rooms three-rooms four-rooms transfer-rooms teleport-rooms hallway nine-rooms; do
  $SUBGOAL detect --env $e --source free-energy --slip 0.33 --episodes 50 --seed 1 --out $OUT/det5-$e > det5-$e.txt; done
# Schedules
$SUBGOAL compare --envs all --sources free-energy,oracle,random --slips 0.33 --runs $R30 --episodes 50 --schedule paper-literal --out $OUT/fig5-literal > fig5-literal.txt
$SUBGOAL detect --env two-rooms --source free-energy --slip 0.33 --episodes 50 --seed 1 --schedule paper-literal --out $OUT/det5lit-two-rooms > det5lit.txt
# Figure 8
for spec in "two-rooms 50" "three-rooms 80" "four-rooms 40"; do set -- $spec
  $SUBGOAL compare --envs $1 --sources free-energy,oracle,random --slips 0.5 --runs $R30 --episodes $2 --out $OUT/fig8-$1 > fig8-$1.txt
  $SUBGOAL compare --envs $1 --sources free-energy,random --slips 0.5 --runs $R200 --episodes $2 --out $OUT/fig8big-$1 > fig8big-$1.txt
  $SUBGOAL detect --env $1 --source free-energy --slip 0.5 --episodes $2 --seed 1 --out $OUT/det8-$1 > det8-$1.txt; done
# Figure 9 and robustness
$SUBGOAL compare --envs all --sources free-energy,visit-frequency,betweenness,oracle,random --slips 0,0.1,0.33,0.5 --runs $R20 $E --out $OUT/fig9 > fig9.txt
# Variants (same seeds, so the same experience as fig9)
$SUBGOAL compare --envs all --sources free-energy,free-energy-rate,free-energy-entry,free-energy-entry-rate,visit-frequency,oracle,random --slips 0,0.1,0.33,0.5 --runs $R20 $E --out $OUT/variants > variants.txt
# Doorway hit-rate study via the CLI (the slow test's seeds 1..1000)
for s in default paper-literal; do
  $SUBGOAL compare --envs two-rooms --sources free-energy,random --slips 0.33 --runs $R1000 --episodes 50 --schedule $s --out $OUT/study-$s > study-$s.txt; done
# Derived numbers
{
echo "### fig5 long"; $PY $A/tables.py long fig5
echo "### fig5 chance"; $PY $A/analyze.py chance fig5
echo "### fig5 startroom"; $PY $A/analyze.py startroom fig5
for e in transfer-rooms-v1 teleport-rooms-v1; do echo "### cells $e"; $PY $A/analyze.py cells fig5 $e 4,4 8,8 5,6; $PY $A/analyze.py cells fig9 $e 4,4 8,8 5,6; done
echo "### goal"; $PY $A/analyze.py goal fig5 fig5-literal fig8-two-rooms fig8-three-rooms fig8-four-rooms fig9
echo "### schedule pair"; $PY $A/tables.py pair fig5 fig5-literal free-energy f1_r1,precision_r1,doorway_hit_r1,f1_r0,detected
echo "### fig5-literal chance"; $PY $A/analyze.py chance fig5-literal
for e in two-rooms three-rooms four-rooms; do
  echo "### fig8 $e"; $PY $A/tables.py long fig8-$e; $PY $A/analyze.py chance fig8-$e; $PY $A/analyze.py path fig8-$e
  echo "### fig8big $e"; $PY $A/tables.py long fig8big-$e; $PY $A/analyze.py chance fig8big-$e; $PY $A/analyze.py path fig8big-$e
  echo "### fig8big startroom $e"; $PY $A/analyze.py startroom fig8big-$e; done
for m in f1_r1 doorway_hit_r1 f1_r0; do echo "### fig9 wide $m"; $PY $A/tables.py wide fig9 $m free-energy,visit-frequency,betweenness,random
  done
echo "### fig9 summary"; $PY $A/tables.py summary fig9 f1_r1,doorway_hit_r1,f1_r0 free-energy,visit-frequency,betweenness,random
V=free-energy,free-energy-rate,free-energy-entry,free-energy-entry-rate,random
for m in f1_r1 recall_r0; do echo "### variants wide $m"; $PY $A/tables.py wide variants $m $V; done
echo "### variants summary"; $PY $A/tables.py summary variants f1_r1,precision_r1,doorway_hit_r1,f1_r0,recall_r0,detected $V
echo "### variants chancemean"; $PY $A/analyze.py chancemean variants
for s in default paper-literal; do echo "### study $s"; $PY $A/analyze.py study study-$s; done
} > derived.md
# Every section was written and none of the scripts failed silently.
for h in "fig5 long" "fig9 summary" "variants chancemean" "study paper-literal"; do
  grep -q "^### $h" derived.md || { echo "run_all.sh: section '$h' missing from $OUT/derived.md" >&2; exit 1; }; done
[ "$(grep -c '^| ' derived.md)" -gt 100 ] || { echo "run_all.sh: too few table rows in $OUT/derived.md" >&2; exit 1; }
echo "wrote $OUT/derived.md"
