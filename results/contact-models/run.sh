#!/usr/bin/env bash
# Rolling resistance (CDT, mu_r = 0.1) against LIGGGHTS 3.8 on the same settled bed
# (README.md). From the repository root: results/contact-models/run.sh (needs
# `apt-get install liggghts` and `cargo build --release -p silodem`). Cases: rest, the
# 28 mm orifice with the bottom at rest; turning, the bottom turning at 1 Hz from the
# opening; 40, a 40 mm orifice in the same plate, at rest (CASES="40 ..." runs only those).
# The bed and Q use the hopper comparison's scripts (results/hopper/liggghts/bed.py,
# compare.py).
set -euo pipefail
cd "$(dirname "$0")"
silodem=${SILODEM:-../../target/release/silodem}
peer=../hopper/liggghts
mkdir -p work
python3 annulus.py
# 1. The bed: silodem pours and settles 3000 spheres behind the plugged orifice.
[ -s work/fill/particles_opening.csv ] || "$silodem" run fill.toml --out work/fill --quiet
python3 "$peer/bed.py" work/fill/particles_opening.csv bed -0.05,0.05,-0.05,0.05
read -ra cases <<< "${CASES:-rest turning 40}"
# The case's suffix of file and folder names (compare.py's CASE).
suffix() { case $1 in rest) echo "" ;; turning) echo "-turning" ;; 40) echo "40" ;; esac; }
for c in "${cases[@]}"; do
    case=$(suffix "$c")
    # 2. silodem from the bed, the orifice open at t = 0, 1 s.
    rm -rf "work/silodem$case"
    "$silodem" run "discharge$case.toml" --out "work/silodem$case" --quiet
    # 3. LIGGGHTS from the same bed, 1 s = 200 000 steps of 5e-6 s.
    turn=0; [ "$c" = turning ] && turn=1
    plate=annulus.stl; [ "$c" = 40 ] && plate=annulus40.stl
    w=work/liggghts$case
    rm -rf "$w" && mkdir -p "$w"
    cp silo.liggghts "$plate" bed.data "$w/"
    (cd "$w" && liggghts -var BED bed.data -var STEPS 200000 -var TURN "$turn" \
        -var PLATE "$plate" -in silo.liggghts > log.txt 2>&1) || { tail -30 "$w/log.txt"; exit 1; }
    mkdir -p "outputs/silodem$case" "outputs/liggghts$case"
    cp "work/silodem$case/summary.json" "work/silodem$case/discharge.csv" "outputs/silodem$case/"
    cp "work/liggghts$case/out.txt" "work/liggghts$case/log.txt" "outputs/liggghts$case/"
done
# 4. Q of both on the same window, from the kept outputs of every case.
{ echo "## 28 mm orifice, bottom at rest"; echo; python3 "$peer/compare.py" outputs; echo
  echo "## 28 mm orifice, bottom turning at 1 Hz"; echo; python3 "$peer/compare.py" outputs -turning; echo
  echo "## 40 mm orifice, bottom at rest"; echo; python3 "$peer/compare.py" outputs 40; } | tee comparison.md
# 5. The control, silodem only: the 28 mm case at rest without rolling resistance.
[ -n "${CASES:-}" ] || {
    rm -rf work/silodem-control
    "$silodem" run discharge-control.toml --out work/silodem-control --quiet
    mkdir -p outputs/silodem-control
    cp work/silodem-control/summary.json work/silodem-control/discharge.csv outputs/silodem-control/
}
