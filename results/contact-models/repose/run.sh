#!/usr/bin/env bash
# The angle of repose with rolling resistance (CDT, mu_r = 0.3, or EPSD2, mu_r = 0.3) against
# LIGGGHTS 3.8, from the same settled spheres (README.md). From the repository root:
# results/contact-models/repose/run.sh (needs `apt-get install liggghts` and `cargo build
# --release -p silodem`). The bed uses the hopper comparison's results/hopper/liggghts/bed.py.
# LAW=cdt (the default) runs the CDT case: fill.toml, heap.toml, heap-control.toml, bed.csv,
# outputs/ and work/{fill,silodem,liggghts,silodem-control}. LAW=epsd2 runs the EPSD2 case,
# all of its own in epsd2/: epsd2/fill.toml and epsd2/heap.toml (the CDT scenes with the
# rolling line and name changed), epsd2/bed.csv, epsd2/outputs/ and work/epsd2/; the control
# (no rolling resistance) is the CDT case's alone.
# SEED=N (default 1) settles the law's bed with the fill scene's top-level seed = N instead of
# 1, i.e. a second, independent bed; for N != 1 the case lives in $dir/seedN/ (bed.csv,
# bed.data, outputs/) and work/.../seedN/, where run.sh writes the copies of the law's fill
# and heap scenes it runs (only the fill's seed line and the heap's two paths changed); the
# control is the CDT case's at seed 1 alone. SEED=1 does what run.sh did before.
# CASES="silodem liggghts control" runs only those (default: all of the law's cases;
# CASES=none runs no case); angle.py and variants.py then measure the kept outputs of every
# case of both laws (the EPSD2 ones where they exist) into comparison.md.
set -euo pipefail
cd "$(dirname "$0")"
silodem=${SILODEM:-../../../target/release/silodem}
law=${LAW:-cdt}
case $law in
cdt) dir=.; work=work; all="silodem liggghts control" ;;
epsd2) dir=epsd2; work=work/epsd2; all="silodem liggghts" ;;
*) echo "LAW must be cdt or epsd2" >&2; exit 2 ;;
esac
seed=${SEED:-1}
fill=$dir/fill.toml; heap=$dir/heap.toml
if [ "$seed" != 1 ]; then
    [[ $seed =~ ^[0-9]+$ ]] || { echo "SEED must be a whole number" >&2; exit 2; }
    all=${all/ control/}; dir=$dir/seed$seed; work=$work/seed$seed; up=$(sed 's|[^/]*|..|g' <<< "$work")
    mkdir -p "$work" "$dir"
    sed 's/^seed = 1$/seed = '"$seed"'/' "$fill" > "$work/fill.toml"
    # The heap from this seed's bed and the same cylinder, the paths made relative to work/.
    sed -e 's|^csv = "bed.csv"$|csv = "'"$up/$dir"'/bed.csv"|' \
        -e 's|^stl = ".*cylinder.stl"$|stl = "'"$up"'/cylinder.stl"|' "$heap" > "$work/heap.toml"
    grep -q "^seed = $seed$" "$work/fill.toml" && grep -q "^csv = \"$up/$dir/bed.csv\"$" "$work/heap.toml" \
        && grep -q "^stl = \"$up/cylinder.stl\"$" "$work/heap.toml" || { echo "scene copy failed" >&2; exit 1; }
    fill=$work/fill.toml; heap=$work/heap.toml
fi
mkdir -p "$work"
python3 cylinder.py
# 1. The bed: silodem pours and settles 3000 spheres in the 40 mm cylinder.
[ -s "$work/fill/particles_opening.csv" ] || "$silodem" run "$fill" --out "$work/fill" --quiet
python3 ../../hopper/liggghts/bed.py "$work/fill/particles_opening.csv" "$dir/bed" -0.5,0.5,-0.5,0.5
# LIGGGHTS' box up to 0.5 m, for the lifted cylinder (3.5 s at 0.05 m/s: to 0.325 m).
sed -i 's/^.* zlo zhi$/-0.05 0.5 zlo zhi/' "$dir/bed.data"
read -ra cases <<< "${CASES:-$all}"
for c in "${cases[@]}"; do
    case $c in
    silodem|control)
        # 2. silodem from the bed, the cylinder lifted from t = 0, 3.5 s; the control
        #    without rolling resistance.
        scene=$heap; out=silodem
        if [ "$c" = control ]; then
            [ "$law" = cdt ] && [ "$seed" = 1 ] || { echo "the control is the CDT case's (LAW=cdt, SEED=1)" >&2; exit 2; }
            scene=heap-control.toml; out=silodem-control
        fi
        rm -rf "$work/$out"
        "$silodem" run "$scene" --out "$work/$out" --quiet
        python3 export.py "$dir/outputs/$out" 0.25 "$work/$out"/particles_0*.csv
        cp "$work/$out/summary.json" "$dir/outputs/$out/" ;;
    liggghts)
        # 3. LIGGGHTS from the same bed, 3.5 s = 700 000 steps of 5e-6 s, a dump every
        #    0.25 s.
        w=$work/liggghts
        rm -rf "$w" && mkdir -p "$w"
        cp heap.liggghts cylinder.stl "$dir/bed.data" "$w/"
        (cd "$w" && liggghts -var BED bed.data -var STEPS 700000 -var MUR 0.3 -var ROLL "$law" \
            -var DUMP 50000 -in heap.liggghts > log.txt 2>&1) || { tail -30 "$w/log.txt"; exit 1; }
        python3 export.py "$dir/outputs/liggghts" 0.25 $(ls "$w"/dump.*.txt | sort -t. -k2 -n)
        cp "$w/log.txt" "$w/ke.txt" "$dir/outputs/liggghts/" ;;
    esac
done
# 4. The angle of every case by the same script, from the kept final positions, and how
#    the two codes' difference depends on the script's window and ring width: the CDT case
#    (outputs/), then the EPSD2 case (epsd2/outputs/) once both of its codes have run.
{ echo "## The angle of repose (angle.py)"; echo; python3 angle.py outputs; echo
  echo "## Other windows and ring widths (variants.py)"; echo; python3 variants.py outputs
  if [ -s epsd2/outputs/silodem/final.csv ] && [ -s epsd2/outputs/liggghts/final.csv ]; then
      echo; echo "## EPSD2, mu_r = 0.3: the angle of repose (angle.py, epsd2/outputs)"; echo
      python3 angle.py epsd2/outputs silodem liggghts; echo
      echo "## EPSD2, mu_r = 0.3: other windows and ring widths (variants.py, epsd2/outputs)"
      echo; python3 variants.py epsd2/outputs
  fi
  # Then each other bed (SEED != 1) whose two codes have both run: EPSD2's, then CDT's.
  for o in epsd2/seed*/outputs seed*/outputs; do
      [ -s "$o/silodem/final.csv" ] && [ -s "$o/liggghts/final.csv" ] || continue
      l=CDT; [[ $o = epsd2/* ]] && l=EPSD2; s=${o%/outputs}; s=${s##*seed}
      echo; echo "## $l, mu_r = 0.3, bed of seed $s: the angle of repose (angle.py, $o)"; echo
      python3 angle.py "$o" silodem liggghts; echo
      echo "## $l, mu_r = 0.3, bed of seed $s: other windows and ring widths (variants.py, $o)"
      echo; python3 variants.py "$o"
  done; } | tee comparison.md
