#!/bin/sh
# The GPU checks in one go, for a machine with a hardware GPU (README
# "Speed"): the stage-by-stage and whole-run parity tests, the sorting-less-
# often run against its CPU twin, then the throughput of both backends at
# ~12k, 50k, 200k and 1M particles with the grid sorted before every
# evaluation and once every eight steps, and each paper scene's dispatches
# and stage shares. Results go to OUT (default: the current directory) as
# JSON beside a log.
#
# Usage, from the repository root after `cargo build --release --tests`:
#   benches/gpu-check.sh [OUT]
set -eu
out=${1:-.}
mkdir -p "$out"
bin=target/release
newest() { ls -t "$bin"/deps/"$1"-* | grep -v '\.d$' | head -n 1; }
{
    "$bin/rbc-sph" bench --backend gpu --scales 1 --sort-every 1
    "$(newest gpu_parity)" --test-threads 1
    "$(newest skin)" --test-threads 1 sorting_every_eight
    "$bin/rbc-sph" bench --backend both --sort-every 1,16 --json "$out/bench-gpu.json"
    "$bin/rbc-sph" bench --plan --sort-every 1 --json "$out/plan-gpu.json"
    "$bin/rbc-sph" bench --plan --sort-every 16 --json "$out/plan-gpu-sort16.json"
} 2>&1 | tee "$out/gpu-check.log"
