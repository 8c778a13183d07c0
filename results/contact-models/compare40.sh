#!/usr/bin/env bash
# One contact model against LIGGGHTS 3.8 on the same settled bed, through the 40 mm
# orifice: the folder given (sjkr/, epsd2/, hooke/) holds fill.toml, discharge.toml,
# discharge-turning.toml, silo.liggghts and optionally discharge-control.toml, and gets work/,
# outputs/ and comparison.md (its run.sh calls this; its README says what is compared).
# Cases: rest, the 40 mm orifice with the bottom at rest; turning, the bottom turning at
# 1 Hz from the opening (CASES="turning" runs only that). The bottom's STL comes from
# annulus.py, the bed and Q from the hopper comparison's scripts
# (results/hopper/liggghts/bed.py, compare.py). Needs `apt-get install liggghts` and
# `cargo build --release -p silodem`.
set -euo pipefail
cd "$(dirname "$0")/$1"
silodem=${SILODEM:-../../../target/release/silodem}
peer=../../hopper/liggghts
mkdir -p work
(cd .. && python3 annulus.py)
# 1. The bed: silodem pours and settles 3000 spheres behind the plugged orifice.
[ -s work/fill/particles_opening.csv ] || "$silodem" run fill.toml --out work/fill --quiet
python3 "$peer/bed.py" work/fill/particles_opening.csv bed -0.05,0.05,-0.05,0.05
# ATOM_TYPES=2 (hooke/): the spheres are type 1, LIGGGHTS' walls type 2 (their damping
# differs).
[ "${ATOM_TYPES:-1}" = 1 ] || sed -i "s/^1 atom types$/${ATOM_TYPES} atom types/" bed.data
read -ra cases <<< "${CASES:-rest turning}"
suffix() { case $1 in rest) echo "" ;; turning) echo "-turning" ;; esac; }
for c in "${cases[@]}"; do
    case=$(suffix "$c")
    turn=0; [ "$c" = turning ] && turn=1
    w=work/liggghts$case
    rm -rf "$w" "work/silodem$case" && mkdir -p "$w"
    cp silo.liggghts ../annulus40.stl bed.data "$w/"
    # 2. silodem and 3. LIGGGHTS (1 s = 200 000 steps of 5e-6 s) from the same bed, the
    # orifice open at t = 0, side by side.
    "$silodem" run "discharge$case.toml" --out "work/silodem$case" --quiet &
    (cd "$w" && liggghts -var BED bed.data -var STEPS 200000 -var TURN "$turn" \
        -var PLATE annulus40.stl -in silo.liggghts > log.txt 2>&1) || { tail -30 "$w/log.txt"; exit 1; }
    wait
    mkdir -p "outputs/silodem$case" "outputs/liggghts$case"
    cp "work/silodem$case/summary.json" "work/silodem$case/discharge.csv" "outputs/silodem$case/"
    cp "$w/out.txt" "$w/log.txt" "outputs/liggghts$case/"
done
# 4. Q of both on the same window, from the kept outputs of every case.
{ echo "## 40 mm orifice, bottom at rest"; echo; python3 "$peer/compare.py" outputs; echo
  echo "## 40 mm orifice, bottom turning at 1 Hz"; echo; python3 "$peer/compare.py" outputs -turning; } | tee comparison.md
# 5. The control, silodem only, where the folder has one: the case at rest without the
# model compared.
[ -n "${CASES:-}" ] || [ ! -f discharge-control.toml ] || {
    rm -rf work/silodem-control
    "$silodem" run discharge-control.toml --out work/silodem-control --quiet
    mkdir -p outputs/silodem-control
    cp work/silodem-control/summary.json work/silodem-control/discharge.csv outputs/silodem-control/
}
