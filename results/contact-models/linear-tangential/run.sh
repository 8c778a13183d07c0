#!/usr/bin/env bash
# silodem against LAMMPS (Debian's 20220106 build, `pair_style granular`) on the same
# settled bed, through the 40 mm orifice (README.md here). From the repository root:
#   results/contact-models/linear-tangential/run.sh
# LAW=mindlin (default): silodem's default law, Hertz-Mindlin, against LAMMPS' `tangential
# mindlin`: the check of the geometry and of the damping mapping. LAW=linear: Hertz with
# a linear tangential spring in both: silodem's discharge-linear*.toml (`[contact]
# tangential = { model = "linear", stiffness = K }`, the slot this comparison is for)
# against LAMMPS' `tangential linear_history K`, K read from discharge-linear.toml.
# CASES="rest turning" by default; turning: the bottom turns at 1 Hz from t = 0.
# SEED=N (default 1): the bed settled with the fill scene's top-level seed = N instead of
# 1 (a second, independent bed), everything else the same; its scenes, bed and work in
# work/seedN/, its outputs in outputs/seedN/ and comparison*-seedN.md. SEED=1 does what
# the script did before.
# Each run one after the other (run the script under `taskset -c N` for one core).
# The bed comes from silodem (fill.toml), written for both codes by the hopper
# comparison's bed.py; Q of both by its compare.py, on the same window. Needs
# `apt-get install lammps` and `cargo build --release -p silodem`.
set -euo pipefail
cd "$(dirname "$0")"
silodem=${SILODEM:-../../../target/release/silodem}
peer=../../hopper/liggghts
law=${LAW:-mindlin}
# k_t of the linear case, N/m: the one of discharge-linear.toml (README.md says why).
kt=$(sed -n 's/^tangential = { model = "linear", stiffness = \([^ ]*\) }$/\1/p' discharge-linear.toml)
seed=${SEED:-1}
[[ $seed =~ ^[0-9]+$ ]] || { echo "SEED must be a whole number" >&2; exit 2; }
# Where this bed's scenes and bed are (here for seed 1), its work and its outputs.
if [ "$seed" = 1 ]; then
    at=. work=work outputs=outputs seedtag=""
else
    at=work/seed$seed work=work/seed$seed outputs=outputs/seed$seed seedtag=-seed$seed
    mkdir -p "$at"
    sed "s/^seed = 1$/seed = $seed/" fill.toml > "$at/fill.toml"
    grep -q "^seed = $seed$" "$at/fill.toml" || { echo "fill.toml has no seed = 1 line" >&2; exit 1; }
    cp discharge*.toml "$at/"
fi
mkdir -p "$work"
# 1. The bed: silodem pours and settles 3000 spheres behind the plugged orifice.
[ -s "$work/fill/particles_opening.csv" ] || "$silodem" run "$at/fill.toml" --out "$work/fill" --quiet
(cd "$at" && python3 "$OLDPWD/$peer/bed.py" "$OLDPWD/$work/fill/particles_opening.csv" bed -0.05,0.05,-0.05,0.05)
# The LAMMPS constants from silodem's law (mapping.py): EPRIME, XGT, MU, KNSIDE, ...
eval "$(python3 mapping.py 2> /dev/null | awk '{print $1 "=" $2}')"
case $law in
    mindlin) tang=mindlin ktp=NULL kts=$KTSIDE ktb=$KTBOT tag="" ;;
    # A constant k_t has no sqrt(R_e d), so no curvature to undo on the walls.
    linear) [ -n "$kt" ] || { echo "no k_t in discharge-linear.toml" >&2; exit 1; }
        tang=linear_history ktp=$kt kts=$kt ktb=$kt tag="-linear" ;;
    *) echo "LAW is mindlin or linear, not $law" >&2; exit 1 ;;
esac
read -ra cases <<< "${CASES:-rest turning}"
for c in "${cases[@]}"; do
    case $c in rest) sfx="" turn=0 ;; turning) sfx="-turning" turn=1 ;;
        *) echo "a case is rest or turning, not $c" >&2; exit 1 ;; esac
    t=$tag$sfx
    w=$work/lammps$t
    rm -rf "$w" "$work/silodem$t" && mkdir -p "$w"
    cp silo.lammps "$at/bed.data" "$w/"
    # 2. silodem and 3. LAMMPS (1 s = 200 000 steps of 5e-6 s) from the same bed, the
    # orifice open at t = 0.
    s0=$SECONDS
    "$silodem" run "$at/discharge$t.toml" --out "$work/silodem$t" --quiet
    s1=$SECONDS
    (cd "$w" && lmp -var BED bed.data -var STEPS 200000 -var TURN "$turn" -var TANG "$tang" \
        -var KTP "$ktp" -var KTS "$kts" -var KTB "$ktb" -var KNS "$KNSIDE" -var KNB "$KNBOT" \
        -var EPRIME "$EPRIME" -var XGT "$XGT" -var MU "$MU" -in silo.lammps > log.txt 2>&1) \
        || { tail -30 "$w/log.txt"; exit 1; }
    s2=$SECONDS
    echo "${t:-rest}: silodem $((s1 - s0)) s, LAMMPS $((s2 - s1)) s (wall clock)" | tee "$w/time.txt"
    mkdir -p "$outputs/silodem$t" "$outputs/lammps$t"
    cp "$work/silodem$t/summary.json" "$work/silodem$t/discharge.csv" "$outputs/silodem$t/"
    cp "$w/out.txt" "$w/log.txt" "$w/time.txt" "$outputs/lammps$t/"
done
# 4. Q of both on the same window, from the kept outputs: compare.py reads
# DIR/liggghtsCASE/out.txt, here LAMMPS' file of the same form (time, spheres out).
q() {
    local d
    d=$(mktemp -d)
    ln -s "$PWD/$outputs/silodem$1" "$d/silodem$1"
    ln -s "$PWD/$outputs/lammps$1" "$d/liggghts$1"
    python3 "$peer/compare.py" "$d" "$1" | sed 's/LIGGGHTS 3.8/LAMMPS 2022/'
    rm -r "$d"
}
out=comparison$tag$seedtag.md
: > "$out"
for c in rest turning; do
    case $c in rest) sfx="" h="bottom at rest" ;; turning) sfx="-turning" h="bottom turning at 1 Hz" ;; esac
    [ -f "$outputs/lammps$tag$sfx/out.txt" ] || continue
    { echo "## $law law, 40 mm orifice, $h${seedtag:+, bed of seed $seed}"; echo; q "$tag$sfx"; echo; } | tee -a "$out"
done
