#!/usr/bin/env bash
# The periodic slot bin against LIGGGHTS 3.8 on the same settled bed (README.md). From
# the repository root: results/slot-bin/liggghts/run.sh  (needs `apt-get install liggghts`
# and `cargo build --release -p silodem`). The bed is the hopper comparison's bed.py's,
# the Q estimate its compare.py's: the same script for both comparisons.
set -euo pipefail
cd "$(dirname "$0")"
silodem=${SILODEM:-../../../target/release/silodem}
hopper=../../hopper/liggghts
mkdir -p work
python3 make_stl.py
# 1. The bed: silodem pours and settles 1600 spheres in the bin (fill.toml).
[ -s work/fill/particles_opening.csv ] || "$silodem" run fill.toml --out work/fill --quiet
python3 "$hopper/bed.py" work/fill/particles_opening.csv bed -0.03,0.03,-0.012,0.012
# 2. silodem from the bed, the slot open at t = 0, 1 s (timed: the wall clock of the run).
rm -rf work/silodem
/usr/bin/time -f "silodem wall %e s" "$silodem" run discharge.toml --out work/silodem --quiet
# 3. LIGGGHTS from the same bed, 1 s = 200 000 steps of 5e-6 s, one core.
rm -rf work/liggghts && mkdir -p work/liggghts
cp slot.liggghts floor.stl bed.data work/liggghts/
(cd work/liggghts && liggghts -var BED bed.data -var STEPS 200000 -in slot.liggghts \
    > log.txt 2>&1) || { tail -30 work/liggghts/log.txt; exit 1; }
grep "Loop time" work/liggghts/log.txt
# 4. Q of both on the same window; keep what the comparison read.
python3 "$hopper/compare.py" work | tee comparison.md
mkdir -p outputs/silodem outputs/liggghts
cp work/silodem/summary.json work/silodem/discharge.csv outputs/silodem/
cp work/liggghts/out.txt work/liggghts/log.txt outputs/liggghts/
