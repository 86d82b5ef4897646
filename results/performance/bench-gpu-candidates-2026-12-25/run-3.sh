#!/bin/bash
# A third round with the final build (lists over two buffers at 1M), then its Plan counts.
out=/work/main/results/performance/bench-gpu-candidates-2026-12-25
for b in rbc-e7ca99e rbc-597bda5; do
  echo "## round 3 $b $(date -u +%H:%M:%S)"
  timeout 1200 /tmp/tr/$b bench --backend gpu --scales 1,9 --json $out/$b-round3.json 2>&1 | grep particle-steps
done
echo "## plan rbc-597bda5 $(date -u +%H:%M:%S)"
timeout 1200 /tmp/tr/rbc-597bda5 bench --plan --json $out/plan-597bda5.json 2>&1 | grep "dependent GPU operations"
