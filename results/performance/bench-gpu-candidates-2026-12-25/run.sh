#!/bin/bash
for r in 1 2; do for b in rbc-e7ca99e rbc-cand; do
  echo "## round $r $b $(date -u +%H:%M:%S)"
  timeout 1200 /tmp/tr/$b bench --backend gpu --scales 1,9 --json /tmp/gpubench/$b-round$r.json 2>&1 | grep particle-steps
done; done
