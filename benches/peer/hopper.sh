#!/usr/bin/env bash
# Speed of silodem against LIGGGHTS 3.8 (Debian package `liggghts`) on a mesh scene: the
# hopper of results/hopper/liggghts/ (3000 spheres of 5.8 mm settled by silodem in a cone
# that both codes read from one STL file, E = 3e7 Pa, dt = 5e-6 s, the orifice open at
# t = 0), each code from the same bed for the same number of steps, one after the other,
# pinned to one core. The inputs are the comparison's own (discharge*.toml for silodem,
# hopper.liggghts for LIGGGHTS), so both do the work whose Q that folder compares.
#
# Usage (from the repository root):
#   benches/peer/hopper.sh [--steps N] [--rounds N] [--core C] [--cases LIST] [--cores 2]
#                          [--baseline SILODEM]
# Defaults: 20000 steps (0.1 s after the opening), 3 rounds, core 0, cases "rest,turning"
# (45°, the hopper at rest and turning at 1 Hz); also 60 and 60-turning (the 60° hopper).
# --cores 2: silodem on 2 domains (threads) against LIGGGHTS on 2 MPI ranks (mpirun,
# the box split in two along x), pinned to cores 0 and 1 together.
# --baseline: the silodem binary of another build (an older commit's release build), run
# on the same inputs after this build in every round; its time and the ratio of the two
# builds' times are reported beside LIGGGHTS'.
#
# Each process is timed whole (/usr/bin/time: elapsed and user + system CPU), start-up
# included for both (reading the bed and the meshes: well under a second of either); the
# best round of each is kept. ratio = LIGGGHTS time / silodem time for the same steps.
set -euo pipefail
steps=20000
rounds=3
core=0
cases=rest,turning
cores=1
baseline=
while [ $# -gt 0 ]; do
    case "$1" in
        --steps) steps=$2; shift 2 ;;
        --rounds) rounds=$2; shift 2 ;;
        --core) core=$2; shift 2 ;;
        --cases) cases=$2; shift 2 ;;
        --cores) cores=$2; shift 2 ;;
        --baseline) baseline=$(realpath "$2"); shift 2 ;;
        *) sed -n '2,/^set -e/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 2 ;;
    esac
done
command -v liggghts >/dev/null || { echo "install LIGGGHTS first: apt-get install -y liggghts"; exit 1; }
[ -x /usr/bin/time ] || { echo "needs /usr/bin/time (apt-get install -y time)"; exit 1; }
root=$(pwd)
inputs=$root/results/hopper/liggghts
target=${CARGO_TARGET_DIR:-target}
cargo build --release -q -p silodem
silodem=$root/$target/release/silodem
pin=()
mpi=()
case $cores in
    1) command -v taskset >/dev/null && pin=(taskset -c "$core") ;;
    2) command -v taskset >/dev/null && pin=(taskset -c 0,1)
       command -v mpirun >/dev/null || { echo "--cores 2 needs mpirun (apt-get install -y openmpi-bin)"; exit 1; }
       mpi=(mpirun --allow-run-as-root --oversubscribe -np 2) ;;
    *) echo "--cores is 1 or 2"; exit 2 ;;
esac
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$inputs"/*.toml "$inputs"/*.stl "$inputs"/*.csv "$inputs"/hopper.liggghts "$inputs"/bed.py "$work/"
cd "$work"
# LAMMPS data files of the committed beds (bed.py reads the columns id, radius, x, y, z).
python3 bed.py bed.csv bed > /dev/null
python3 bed.py bed60.csv bed60 > /dev/null

# timed LABEL COMMAND...: "elapsed cpu" of the whole process, its output in LABEL.log.
timed() {
    local label=$1
    shift
    /usr/bin/time -f "%e %U %S" -o "$label.time" "${pin[@]}" "$@" > "$label.log" 2>&1 \
        || { tail -20 "$label.log"; exit 1; }
    awk '{ printf "%s %.3f\n", $1, $2 + $3 }' "$label.time"
}

echo "hopper: $steps steps from the settled bed, $rounds rounds, $cores core(s), ${pin[*]:-unpinned}; load average: $(cut -d' ' -f1-3 /proc/loadavg)"
printf '%-12s %-9s %10s %10s\n' case code "wall s" "CPU s"
results=()
for case in ${cases//,/ }; do
    case $case in
        rest) scene=discharge.toml; g=""; turn=0 ;;
        turning) scene=discharge-turning.toml; g=""; turn=1 ;;
        60) scene=discharge60.toml; g=60; turn=0 ;;
        60-turning) scene=discharge60-turning.toml; g=60; turn=1 ;;
        *) echo "unknown case $case (rest, turning, 60, 60-turning)"; exit 2 ;;
    esac
    best_l=; best_lc=; best_s=; best_sc=; best_b=; best_bc=
    for r in $(seq "$rounds"); do
        read -r lw lc < <(timed "liggghts-$case-$r" "${mpi[@]}" liggghts -var BED "bed$g.data" \
            -var HOPPER "hopper$g.stl" -var STEPS "$steps" -var TURN "$turn" -var PX "$cores" \
            -log none -in hopper.liggghts)
        rm -rf "out-$case"
        read -r sw sc < <(timed "silodem-$case-$r" "$silodem" run "$scene" --quiet \
            --max-steps "$steps" --domains "$cores" --out "out-$case")
        printf '%-12s %-9s %10s %10s   (round %s)\n' "$case" LIGGGHTS "$lw" "$lc" "$r"
        printf '%-12s %-9s %10s %10s   (round %s)\n' "$case" silodem "$sw" "$sc" "$r"
        if [ -n "$baseline" ]; then
            rm -rf "base-$case"
            read -r bw bc < <(timed "baseline-$case-$r" "$baseline" run "$scene" --quiet \
                --max-steps "$steps" --domains "$cores" --out "base-$case")
            printf '%-12s %-9s %10s %10s   (round %s)\n' "$case" baseline "$bw" "$bc" "$r"
            best_b=$(python3 -c "print(min(x for x in [$bw, ${best_b:-$bw}]))")
            best_bc=$(python3 -c "print(min(x for x in [$bc, ${best_bc:-$bc}]))")
        fi
        best_l=$(python3 -c "print(min(x for x in [$lw, ${best_l:-$lw}]))")
        best_lc=$(python3 -c "print(min(x for x in [$lc, ${best_lc:-$lc}]))")
        best_s=$(python3 -c "print(min(x for x in [$sw, ${best_s:-$sw}]))")
        best_sc=$(python3 -c "print(min(x for x in [$sc, ${best_sc:-$sc}]))")
    done
    grep -q '"steps": '"$steps" "out-$case/summary.json" \
        || { echo "silodem did not run $steps steps"; exit 1; }
    results+=("$(python3 -c "print(f'$case: best of $rounds, LIGGGHTS {$best_l:.2f} s ({$best_lc:.2f} s CPU), silodem {$best_s:.2f} s ({$best_sc:.2f} s CPU): ratio {$best_l / $best_s:.2f} (wall), {$best_lc / $best_sc:.2f} (CPU)')")")
    if [ -n "$baseline" ]; then
        same=$(python3 -c "import json; h = [json.load(open(f'{d}/summary.json'))['state_hash'] for d in ('out-$case', 'base-$case')]; print('the same state hash' if h[0] == h[1] else f'state hashes differ: {h[0]} / {h[1]}')")
        results+=("$(python3 -c "print(f'$case: baseline {$best_b:.2f} s ({$best_bc:.2f} s CPU); this build / baseline time {$best_s / $best_b:.3f} (wall), {$best_sc / $best_bc:.3f} (CPU); LIGGGHTS / baseline {$best_l / $best_b:.2f} (wall), {$best_lc / $best_bc:.2f} (CPU); $same')")")
    fi
done
echo
printf '%s\n' "${results[@]}"
