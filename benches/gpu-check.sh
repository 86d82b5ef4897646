#!/usr/bin/env bash
# The GPU checks in one go, for a machine with a hardware GPU and perhaps no
# network: binaries built beforehand and carried, each item under its own
# timeout, a summary line per item, results as JSON under OUT.
#
#   preflight  the adapter (stops unless it is a hardware GPU; records
#              nvidia-smi where present)
#   parity     the stage-by-stage and whole-run parity tests
#   skin       the sorting-less-often run against its CPU twin
#   bench      the GPU at ~13k and ~1M particles (scales 1 and 9), sorting
#              every evaluation and every 4 and 16, twice
#   plan       each paper scene's dependent GPU operations a step and
#              device-time stage shares, at each scene's default K
#   gap        the time of one of 1,000 dependent, empty dispatches (the
#              floor under each dispatch of a step)
#
# Build first, where cargo works (`cargo build --release --bins --tests`),
# then run from the repository root:
#   benches/gpu-check.sh [OUT]          (BIN=target/release by default)
# The whole stays under 6 minutes on one H100 by the timeouts below.
set -u -o pipefail
out=${1:-gpu-check-out}
bin=${BIN:-target/release}
mkdir -p "$out"
summary="$out/summary.json"
echo "[" > "$summary"
first=1
failed=0

newest() { ls -t "$bin"/deps/"$1"-* 2>/dev/null | grep -v '\.d$' | head -n 1; }

# item NAME SECONDS COMMAND...: run under a timeout, log, one summary line.
item() {
    local name=$1 limit=$2
    shift 2
    local t0 rc
    t0=$(date +%s)
    timeout "$limit" "$@" > "$out/$name.log" 2>&1
    rc=$?
    local secs=$(( $(date +%s) - t0 ))
    echo "gpu-check: $name exit $rc in ${secs} s (limit $limit s)"
    [ $first -eq 1 ] || echo "," >> "$summary"
    first=0
    printf '{"item": "%s", "exit": %d, "seconds": %d, "limit": %d}' \
        "$name" "$rc" "$secs" "$limit" >> "$summary"
    [ "$rc" -eq 0 ] || failed=1
    return "$rc"
}

if command -v nvidia-smi > /dev/null; then
    nvidia-smi > "$out/nvidia-smi.txt" 2>&1
fi
if ! item preflight 30 "$bin/rbc-sph" bench --backend gpu --scales 1 --sort-every 1 \
        --json "$out/preflight.json"; then
    echo "]" >> "$summary"
    echo "gpu-check: no GPU backend runs here; stopping"
    exit 2
fi
if grep -q 'Cpu)' "$out/preflight.json"; then
    echo "]" >> "$summary"
    echo "gpu-check: the adapter is a software one ($(grep -o '"adapter": *"[^"]*"' "$out/preflight.json" | head -n 1)); stopping"
    exit 2
fi
item parity 120 "$(newest gpu_parity)" --test-threads 1
item skin 40 "$(newest skin)" --test-threads 1 sorting_every_eight
item bench 120 "$bin/rbc-sph" bench --backend gpu --scales 1,9,1,9 --sort-every 1,4,16 \
    --json "$out/bench-gpu.json"
item plan 40 "$bin/rbc-sph" bench --plan --json "$out/plan-gpu.json"
item gap 10 "$bin/rbc-sph" bench --dispatch-gap --json "$out/dispatch-gap.json"
echo "]" >> "$summary"
cat "$out"/preflight.log
exit $failed
