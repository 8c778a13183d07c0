#!/usr/bin/env bash
# The hopper against LIGGGHTS 3.8 on the same settled beds (README.md). From the
# repository root: results/hopper/liggghts/run.sh  (needs `apt-get install liggghts`).
# Cases: "" the 45° hopper at rest, -turning the same turning at 1 Hz, 60 the 60° hopper
# at rest, 60-turning the 60° hopper turning at 1 Hz.
set -euo pipefail
cd "$(dirname "$0")"
silodem=${SILODEM:-../../../target/release/silodem}
mkdir -p work
python3 make_stl.py
# 1. The beds: silodem pours and settles 3000 spheres in each hopper (fill*.toml).
for g in "" 60; do
    [ -s "work/fill$g/particles_opening.csv" ] || "$silodem" run "fill$g.toml" --out "work/fill$g" --quiet
    python3 bed.py "work/fill$g/particles_opening.csv" "bed$g"
done
for case in "" -turning 60 60-turning; do
    # 2. silodem from the bed, the orifice open at t = 0, 1 s.
    rm -rf "work/silodem$case"
    "$silodem" run "discharge$case.toml" --out "work/silodem$case" --quiet
    # 3. LIGGGHTS from the same bed, 1 s = 200 000 steps of 5e-6 s.
    turn=0; case $case in *-turning) turn=1 ;; esac
    g=""; case $case in 60*) g=60 ;; esac
    w=work/liggghts$case
    rm -rf "$w" && mkdir -p "$w"
    cp hopper.liggghts "hopper$g.stl" annulus.stl "bed$g.data" "$w/"
    (cd "$w" && liggghts -var BED "bed$g.data" -var HOPPER "hopper$g.stl" -var STEPS 200000 \
        -var TURN "$turn" -in hopper.liggghts > log.txt 2>&1) || { tail -30 "$w/log.txt"; exit 1; }
done
# 4. Q of both on the same window; keep what the comparison read.
{ echo "## 45°, at rest"; echo; python3 compare.py work; echo
  echo "## 45°, turning at 1 Hz"; echo; python3 compare.py work -turning; echo
  echo "## 60°, at rest"; echo; python3 compare.py work 60; echo
  echo "## 60°, turning at 1 Hz"; echo; python3 compare.py work 60-turning; } | tee comparison.md
for case in "" -turning 60 60-turning; do
    mkdir -p "outputs/silodem$case" "outputs/liggghts$case"
    cp "work/silodem$case/summary.json" "work/silodem$case/discharge.csv" "outputs/silodem$case/"
    cp "work/liggghts$case/out.txt" "work/liggghts$case/log.txt" "outputs/liggghts$case/"
done
