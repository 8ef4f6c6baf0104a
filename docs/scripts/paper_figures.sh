#!/bin/sh
# Regenerates the figures of docs/paper-results.md into docs/images/paper, from the repository root:
#   SUBGOAL=$PWD/build/apps/subgoal sh docs/scripts/paper_figures.sh
# The same commands as run_all.sh (seed 1, run 0), restricted to the sources each image shows;
# a run's experience does not depend on the other sources, so the panels are those of run_all.sh.
set -e
SUBGOAL=${SUBGOAL:-$PWD/build/apps/subgoal}; DEST=${DEST:-$PWD/docs/images/paper}; OUT=${OUT:-$PWD/out/paper-figures}
mkdir -p "$DEST" "$OUT"
for e in two-rooms three-rooms four-rooms transfer-rooms teleport-rooms hallway nine-rooms; do
  $SUBGOAL detect --env $e --source free-energy --slip 0.33 --episodes 50 --seed 1 --out $OUT/det5-$e > /dev/null
  cp $OUT/det5-$e/heatmap-free-energy.png "$DEST/fig5-$e.png"; done
$SUBGOAL detect --env two-rooms --source free-energy --slip 0.33 --episodes 50 --seed 1 --schedule paper-literal --out $OUT/det5lit > /dev/null
cp $OUT/det5lit/heatmap-free-energy.png "$DEST/schedule-paper-literal-two-rooms.png"
for spec in "two-rooms 50" "three-rooms 80" "four-rooms 40"; do set -- $spec
  $SUBGOAL detect --env $1 --source free-energy --slip 0.5 --episodes $2 --seed 1 --out $OUT/det8-$1 > /dev/null
  cp $OUT/det8-$1/heatmap-free-energy.png "$DEST/fig8-$1-p0.5.png"; done
$SUBGOAL compare --envs all --sources free-energy,visit-frequency --slips 0,0.33,0.5 --runs 1 --no-progress --out $OUT/fig9 > /dev/null
for e in two-rooms three-rooms four-rooms transfer-rooms teleport-rooms hallway nine-rooms; do
  cp $OUT/fig9/figure-$e-v1-p0.33.png "$DEST/fig9-$e-p0.33.png"; done
cp $OUT/fig9/figure-two-rooms-v1-p0.png "$DEST/fig9-two-rooms-p0.png"
cp $OUT/fig9/figure-two-rooms-v1-p0.5.png "$DEST/fig9-two-rooms-p0.5.png"
$SUBGOAL compare --envs two-rooms,hallway --sources free-energy,free-energy-rate,free-energy-entry,free-energy-entry-rate \
  --slips 0.33 --runs 1 --no-progress --out $OUT/variants > /dev/null
cp $OUT/variants/figure-two-rooms-v1-p0.33.png "$DEST/variants-two-rooms-p0.33.png"
cp $OUT/variants/figure-hallway-v1-p0.33.png "$DEST/variants-hallway-p0.33.png"
# The tutorial's figure (docs/tutorial.md).
$SUBGOAL detect --env two-rooms --episodes 50 --seed 1 --out $OUT/tutorial > /dev/null
cp $OUT/tutorial/heatmap-free-energy.png "$DEST/../two-rooms-seed1.png"
echo "wrote the figures of docs/paper-results.md to $DEST"
