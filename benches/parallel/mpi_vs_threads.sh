#!/usr/bin/env bash
# Serial, 2 threads and 2 MPI ranks on the same state, alternated, with the state hashes.
#
# Usage (from the repository root, Open MPI installed, see README "Past one machine"):
#   benches/parallel/mpi_vs_threads.sh SCENE.toml [--base-steps N] [--steps N] [--rounds N]
# Defaults: 60 000 steps to reach the state (run once, serially), 10 000 timed steps,
# 3 rounds.
#
# The scene is run serially for --base-steps and stopped there (a checkpoint). Each
# round then resumes that folder in each engine twice, for 2 000 and for 2 000 + --steps
# steps; the difference of the two wall times is the engine's time for --steps steps,
# without process start, mpirun's launch and the checkpoint read. Engines: serial
# (`--domains 1`), threads (`--domains 2`), `mpirun -n 2 ... --mpi`, and the same with
# `--mca mpi_yield_when_idle 1`. Each line ends with the final state hashes of the short
# and long resumes, which must be the same in every engine.
#
# The scene must have no [cg] table (ranks refuse it). Built here with
# `cargo build --release -p silodem --features mpi --target-dir target/mpi`.
set -euo pipefail
scene=${1:?usage: mpi_vs_threads.sh SCENE.toml [--base-steps N] [--steps N] [--rounds N]}
shift
base_steps=60000
steps=10000
rounds=3
while [ $# -gt 0 ]; do
    case $1 in
        --base-steps) base_steps=$2; shift 2 ;;
        --steps) steps=$2; shift 2 ;;
        --rounds) rounds=$2; shift 2 ;;
        *) echo "unknown option $1" >&2; exit 2 ;;
    esac
done
cargo build --release -q -p silodem --features mpi --target-dir target/mpi
bin=$(realpath target/mpi/release/silodem)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_btl_vader_single_copy_mechanism=none
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$bin" run "$scene" --max-steps "$base_steps" --out "$work/base" --quiet | tail -1 | sed "s| -> .*||"
echo "timing: $steps steps = resume (2000 + $steps) - resume 2000; load average: $(cut -d' ' -f1-3 /proc/loadavg)"

one() { # engine steps -> "wall_s hash"
    rm -rf "$work/x"
    cp -r "$work/base" "$work/x"
    local cmd
    case $1 in
        serial) cmd=("$bin" resume "$work/x" --max-steps "$2" --quiet --domains 1) ;;
        threads) cmd=("$bin" resume "$work/x" --max-steps "$2" --quiet --domains 2) ;;
        mpi) cmd=(mpirun --bind-to none -n 2 "$bin" resume "$work/x" --max-steps "$2" --quiet --mpi) ;;
        mpi-yield) cmd=(mpirun --bind-to none --mca mpi_yield_when_idle 1 -n 2 "$bin" resume "$work/x" --max-steps "$2" --quiet --mpi) ;;
    esac
    local t0 t1 out
    t0=$(date +%s.%N)
    out=$("${cmd[@]}" 2>/dev/null | tail -1)
    t1=$(date +%s.%N)
    echo "$(echo "$t1 - $t0" | bc) $(echo "$out" | grep -o 'state hash [0-9a-f]*' | cut -d' ' -f3)"
}

for r in $(seq "$rounds"); do
    for e in serial threads mpi mpi-yield; do
        read -r ta ha <<<"$(one $e 2000)"
        read -r tb hb <<<"$(one $e $((2000 + steps)))"
        printf "round %d %-9s %8.3f s  hashes %s %s\n" "$r" "$e" "$(echo "$tb - $ta" | bc)" "$ha" "$hb"
    done
done
