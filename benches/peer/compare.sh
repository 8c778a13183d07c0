#!/usr/bin/env bash
# Speed of silodem against LIGGGHTS 3.8 (Debian package `liggghts`) on the same settled
# random bed: the silo is filled and settled by silodem (benches/examples/peer_bed.rs),
# written as a LAMMPS data file, and both codes start from it with the orifice D = 20 mm
# open and the bottom turning at 1 Hz (E = 3e9 Pa, nu = 0.3, e_n = 0.9, mu = 0.5,
# dt = 1e-6 s; LIGGGHTS: benches/peer/silo.liggghts, silodem: benches/examples/peer_speed.rs).
# Each round runs LIGGGHTS, then silodem (deterministic fixed-point, then float sums),
# each pinned to one core; the best of the rounds is kept for each.
#
# Usage (from the repository root):
#   benches/peer/compare.sh [--steps N] [--warmup N] [--rounds N] [--scenes paper,small]
#                           [--core C] [--rebuild-beds] [--baseline PEER_SPEED]
#                           [--law hertz|cdt|sjkr|epsd2] [--cores 1|2]
# Defaults: 2000 timed steps after 200 warm-up steps, 3 rounds, both scenes, core 0.
# Scenes: paper = 30 144 spheres in R_c = 9.5 cm, small = 3 000 spheres in R_c = 4 cm.
# --baseline: the peer_speed binary of another build (e.g. an older commit's
# target/release/examples/peer_speed), run in every round right after this one (fixed
# sums, row silodem-base-fixed), so a kernel change is measured against both in one sitting.
# --law: both codes under Hertz-Mindlin (default) or with CDT rolling resistance (mu_r = 0.1),
# SJKR cohesion (k_c = 1e5 J/m3) or EPSD2 rolling resistance (mu_r = 0.1) added, on the same (Hertz-settled) beds; not with
# --baseline, whose build may not know the law.
# --cores 2: silodem in 2 domains (threads, peer_speed domains:2, its hash checked against
# the serial run's) against LIGGGHTS on 2 MPI ranks (mpirun; processors 2 1 1, the box
# split in two along x), both pinned to cores 0 and 1 together (--core is then unused);
# the wall-clock ratio is the measure (the CPU columns are then LIGGGHTS' rank 0 and
# silodem's whole process, so their ratio is not printed); fixed sums only, not with
# --baseline.
# The beds are cached under target/peer-beds/ (made when absent: minutes for the paper's).
#
# Wall time is LIGGGHTS's "Loop time" and silodem's clock around its timed steps; CPU time
# is the process's (LIGGGHTS) or thread's (silodem) time on a core over the same steps, from
# /proc/.../schedstat, which other jobs on a shared machine disturb much less.
set -euo pipefail
steps=2000
warmup=200
rounds=3
scenes=paper,small
core=0
rebuild=
baseline=
law=hertz
cores=1
while [ $# -gt 0 ]; do
    case "$1" in
        --steps) steps=$2; shift 2 ;;
        --warmup) warmup=$2; shift 2 ;;
        --rounds) rounds=$2; shift 2 ;;
        --scenes) scenes=$2; shift 2 ;;
        --core) core=$2; shift 2 ;;
        --rebuild-beds) rebuild=1; shift ;;
        --baseline) baseline=$(realpath "$2"); shift 2 ;;
        --law) law=$2; shift 2 ;;
        --cores) cores=$2; shift 2 ;;
        *) sed -n '2,/^set -e/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 2 ;;
    esac
done
command -v liggghts >/dev/null || { echo "install LIGGGHTS first: apt-get install -y liggghts"; exit 1; }
case $law in hertz) law_n=0 ;; cdt) law_n=1 ;; sjkr) law_n=2 ;; epsd2) law_n=3 ;; *) echo "--law: $law is not hertz, cdt, sjkr or epsd2"; exit 2 ;; esac
[ "$law" != hertz ] && [ -n "$baseline" ] && { echo "--law $law: not with --baseline"; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
target=${CARGO_TARGET_DIR:-target}
beds=$target/peer-beds
mkdir -p "$beds"
pin=()
mpi=()
modes=(fixed float)
domains=()
case $cores in
    1) command -v taskset >/dev/null && pin=(taskset -c "$core") ;;
    2) [ -z "$baseline" ] || { echo "--cores 2: not with --baseline"; exit 2; }
       command -v mpirun >/dev/null || { echo "--cores 2 needs mpirun (apt-get install -y openmpi-bin)"; exit 1; }
       command -v taskset >/dev/null && pin=(taskset -c 0,1)
       mpi=(mpirun --allow-run-as-root --oversubscribe -np 2)
       modes=(fixed)
       domains=(domains:2) ;;
    *) echo "--cores is 1 or 2"; exit 2 ;;
esac
cargo build --release -q -p silodem-benches --example peer_bed --example peer_speed
bin=$target/release/examples
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

scene_n() { case $1 in paper) echo 30144 ;; small) echo 3000 ;; *) echo "unknown scene $1" >&2; exit 2 ;; esac; }
scene_rc() { case $1 in paper) echo 0.095 ;; small) echo 0.04 ;; esac; }

# The bottom: an annulus from the orifice's edge (r = 10 mm) to R_c + 5 mm at z = 0, a fan
# of 64 sectors of two triangles each, normals up.
annulus() {
    awk -v ri=0.01 -v ro="$1" -v nt=64 'BEGIN {
        pi = atan2(0, -1); print "solid annulus"
        for (a = 0; a < nt; a++) {
            t0 = 2 * pi * a / nt; t1 = 2 * pi * (a + 1) / nt
            x0 = ri * cos(t0); y0 = ri * sin(t0); x1 = ro * cos(t0); y1 = ro * sin(t0)
            x2 = ro * cos(t1); y2 = ro * sin(t1); x3 = ri * cos(t1); y3 = ri * sin(t1)
            f = "facet normal 0 0 1\nouter loop\nvertex %.9e %.9e 0\nvertex %.9e %.9e 0\nvertex %.9e %.9e 0\nendloop\nendfacet\n"
            printf f, x0, y0, x1, y1, x2, y2
            printf f, x0, y0, x2, y2, x3, y3
        }
        print "endsolid annulus" }'
}

# LIGGGHTS's CPU time: silo.liggghts calls this (via `shell`) around the timed run.
cat > "$work/cpu.sh" <<'SH'
#!/bin/sh
p=$PPID
[ "$(cat /proc/$p/comm)" = liggghts ] || p=$(cut -d" " -f4 /proc/$p/stat)
cut -d" " -f1 /proc/$p/schedstat >> cpu.txt
SH
chmod +x "$work/cpu.sh"
cp "$here/silo.liggghts" "$work/"

IFS=, read -r -a list <<< "$scenes"
for s in "${list[@]}"; do
    n=$(scene_n "$s"); rc=$(scene_rc "$s")
    bed=$beds/$s.data
    if [ -n "$rebuild" ] || [ ! -s "$bed" ]; then
        echo "making the $s bed ($n spheres, R_c = $rc m) with silodem: $bed"
        t0=$(date +%s)
        "${pin[@]}" "$bin/peer_bed" "$n" "$rc" "$bed.tmp" 2> "$beds/$s.log"
        mv "$bed.tmp" "$bed"
        echo "  done in $(( $(date +%s) - t0 )) s (log: $beds/$s.log)"
    fi
    annulus "$(awk -v r="$rc" 'BEGIN { print r + 0.005 }')" > "$work/annulus-$s.stl"
done

echo "timing: $warmup warm-up + $steps timed steps, $rounds rounds, $cores core(s), ${pin[*]:-unpinned}; load average: $(cut -d' ' -f1-3 /proc/loadavg)"
[ -n "$baseline" ] && echo "baseline: another build's peer_speed (--baseline), fixed sums, run after this build's in every round"
echo "each run: N, wall s, CPU s, candidate pairs, pair contacts, neighbour builds (timed steps)"
results=$work/results.txt
: > "$results"
for round in $(seq 1 "$rounds"); do
    for s in "${list[@]}"; do
        rc=$(scene_rc "$s")
        run=$work/run-$s
        rm -rf "$run"; mkdir -p "$run"
        cp "$work/silo.liggghts" "$work/cpu.sh" "$run/"
        cp "$work/annulus-$s.stl" "$run/annulus.stl"
        bedabs=$(realpath "$beds/$s.data")
        (cd "$run" && "${pin[@]}" "${mpi[@]}" liggghts -var BED "$bedabs" -var RC "$rc" \
            -var STEPS "$steps" -var WARMUP "$warmup" -var LAW "$law_n" -var PX "$cores" \
            -in silo.liggghts > log.txt 2>&1) \
            || { tail -20 "$run/log.txt"; exit 1; }
        [ -n "${KEEP_LOG:-}" ] && cp "$run/log.txt" "$KEEP_LOG.$s.$round"
        awk -v s="$s" -v steps="$steps" '
            /^Loop time of/ { wall = $4; n = $12 }
            /^Total # of neighbors/ { pairs = $NF }
            /^Neighbor list builds/ { builds = $NF }
            $1 ~ /^[0-9]+$/ && NF == 3 { cs = $3 }
            END {
                getline c0 < "'"$run"'/cpu.txt"; getline c1 < "'"$run"'/cpu.txt"
                printf "%s LIGGGHTS %d %.6f %.6f %d %d %d\n", s, n, wall, (c1 - c0) * 1e-9, pairs, cs / 2, builds
            }' "$run/log.txt" >> "$results"
        echo "round $round $s LIGGGHTS: $(tail -n 1 "$results" | cut -d' ' -f3-)"
        "${pin[@]}" "$bin/peer_speed" "$beds/$s.data" "$rc" "$steps" "$warmup" "law:$law" \
            "${domains[@]}" "${modes[@]}" > "$run/silodem.txt"
        awk -v s="$s" '{
            for (i = 1; i <= NF; i++) v[$i] = $(i + 2)
            printf "%s silodem-%s %d %s %s %d %d %d\n", s, substr($2, 1, length($2) - 1), v["N"], v["time"], v["cpu"], v["pairs"], v["contacts"], v["builds"]
        }' "$run/silodem.txt" >> "$results"
        echo "round $round $s silodem: $(tail -n "${#modes[@]}" "$results" | cut -d' ' -f2- | tr '\n' ' ')"
        if [ -n "$baseline" ]; then
            "${pin[@]}" "$baseline" "$beds/$s.data" "$rc" "$steps" "$warmup" fixed > "$run/base.txt"
            awk -v s="$s" '{
                for (i = 1; i <= NF; i++) v[$i] = $(i + 2)
                printf "%s silodem-base-fixed %d %s %s %d %d %d\n", s, v["N"], v["time"], v["cpu"], v["pairs"], v["contacts"], v["builds"]
            }' "$run/base.txt" >> "$results"
            echo "round $round $s baseline: $(tail -n 1 "$results" | cut -d' ' -f2- )"
        fi
    done
done

echo
echo "best of $rounds, $steps timed steps after $warmup warm-up; ns per candidate pair and per pair contact:"
echo "time of a whole step / count at the end of the run; ratio = silodem / LIGGGHTS in particle-steps/s"
echo
awk -v steps="$steps" -v cores="$cores" '
    { k = $1 " " $2; if (!(k in wall) || $4 < wall[k]) wall[k] = $4; if (!(k in cpu) || $5 < cpu[k]) cpu[k] = $5
      n[k] = $3; pairs[k] = $6; cont[k] = $7; builds[k] = $8; if (!($1 in seen)) { seen[$1] = 1; order[++ns] = $1 } }
    END {
        h = "%-6s %-14s %6s %7s %7s %6s | %9s %7s %7s %5s | %9s %7s %7s %5s\n"
        printf h, "", "", "", "", "", "", "wall", "", "", "", "CPU", "", "", ""
        printf h, "scene", "code", "N", "pairs", "contact", "builds", "psteps/s", "ns/pair", "ns/cont", "ratio", "psteps/s", "ns/pair", "ns/cont", "ratio"
        split("LIGGGHTS silodem-fixed silodem-float silodem-base-fixed", codes, " ")
        for (i = 1; i <= ns; i++) {
            s = order[i]; l = s " LIGGGHTS"
            for (c = 1; c <= 4; c++) {
                k = s " " codes[c]; if (!(k in wall)) continue
                rw = (l in wall) ? sprintf("%.2f", wall[l] / wall[k]) : "-"
                rc = (l in cpu) && cores == 1 ? sprintf("%.2f", cpu[l] / cpu[k]) : "-"
                printf "%-6s %-14s %6d %7d %7d %6d | %9.3e %7.1f %7.1f %5s | %9.3e %7.1f %7.1f %5s\n", s, codes[c], n[k],
                    pairs[k], cont[k], builds[k],
                    n[k] * steps / wall[k], wall[k] / steps / pairs[k] * 1e9, wall[k] / steps / cont[k] * 1e9, rw,
                    n[k] * steps / cpu[k], cpu[k] / steps / pairs[k] * 1e9, cpu[k] / steps / cont[k] * 1e9, rc
            }
            f = s " silodem-fixed"; g = s " silodem-float"
            if ((f in wall) && (g in wall))
                printf "%-6s silodem fixed/float time = %.3f (wall), %.3f (CPU)\n", s, wall[f] / wall[g], cpu[f] / cpu[g]
            b = s " silodem-base-fixed"
            if ((f in wall) && (b in wall))
                printf "%-6s silodem fixed / baseline fixed time = %.3f (wall), %.3f (CPU)\n", s, wall[f] / wall[b], cpu[f] / cpu[b]
        }
    }' "$results"
