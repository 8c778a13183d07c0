#!/usr/bin/env bash
# Run each fuzz target for a short time (default 30 s) from its committed seed corpus.
# Prints one line per target and a closing `test result:` line counting targets whose
# run found nothing (passed) or crashed (failed). Exit status 1 on any finding.
set -u
cd "$(dirname "$0")"
secs=${1:-30}
targets=(contact_detection wall_geometry scene_parser checkpoint_loader)
passed=0
failed=0
for t in "${targets[@]}"; do
    mkdir -p "corpus/$t"
    log=$(mktemp)
    if RUSTC_BOOTSTRAP=1 cargo fuzz run "$t" "corpus/$t" -- -max_total_time="$secs" >"$log" 2>&1; then
        runs=$(grep -Eo 'Done [0-9]+ runs' "$log" | tail -n 1)
        echo "fuzz $t: ${runs:-done} in ${secs} s, no finding"
        passed=$((passed + 1))
    else
        tail -n 40 "$log"
        echo "fuzz $t: FOUND A FAILURE (artifacts under fuzz/artifacts/$t)"
        failed=$((failed + 1))
    fi
    rm -f "$log"
done
status=ok
[ "$failed" -gt 0 ] && status=FAILED
echo "test result: $status. $passed passed; $failed failed; 0 ignored; 0 measured; 0 filtered out"
[ "$failed" -eq 0 ]
