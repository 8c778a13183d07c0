#!/usr/bin/env bash
# Side-by-side speed of LIGGGHTS 3.8 (Debian package `liggghts`) and silodem on the same
# packed paper silo, one core each, run one after the other in this script.
# Usage: benches/peer/compare.sh [STEPS]   (from the repository root)
set -euo pipefail
steps=${1:-1000}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
command -v liggghts >/dev/null || { echo "install LIGGGHTS first: apt-get install -y liggghts"; exit 1; }
# The bottom: a 0.2 m × 0.2 m square plate at z = 0 (two triangles), rotated by fix move/mesh.
cat > "$work/plate.stl" <<'STL'
solid plate
facet normal 0 0 1
outer loop
vertex -0.1 -0.1 0
vertex 0.1 -0.1 0
vertex 0.1 0.1 0
endloop
endfacet
facet normal 0 0 1
outer loop
vertex -0.1 -0.1 0
vertex 0.1 0.1 0
vertex -0.1 0.1 0
endloop
endfacet
endsolid plate
STL
cp "$here/silo.liggghts" "$work/"
(cd "$work" && liggghts -var STEPS "$steps" -in silo.liggghts > log.txt 2>&1) || { tail -20 "$work/log.txt"; exit 1; }
[ -n "${KEEP_LOG:-}" ] && cp "$work/log.txt" "$KEEP_LOG"
line=$(grep -E "^Loop time of .* for $steps steps with" "$work/log.txt" | tail -n 1)
lt=$(echo "$line" | awk '{print $4}')
atoms=$(echo "$line" | grep -Eo 'with [0-9]+ atoms' | awk '{print $2}')
lig=$(awk -v n="$atoms" -v s="$steps" -v t="$lt" 'BEGIN { printf "%.3e", n * s / t }')
echo "LIGGGHTS 3.8: $atoms atoms, $steps steps in $lt s: $lig particle-steps/s"
cargo run --release -q -p silodem-benches --example silo_speed -- 30144 "$steps" | tee "$work/silodem.txt"
sd=$(grep -Eo 'fixed: [0-9.e+]+' "$work/silodem.txt" | awk '{print $2}')
awk -v a="$sd" -v b="$lig" 'BEGIN { printf "ratio silodem (deterministic) / LIGGGHTS = %.2f\n", a / b }'
