#!/bin/bash
# rbc-sph bench --backend cpu --scales 1,2,4,9: the build before the CPU work (0b30cae) and this one, alternately, twice.
for r in 1 2; do for b in rbc-0b30cae rbc-head2; do
  echo "## round $r $b $(date -u +%H:%M:%S)"
  timeout 1200 /tmp/tr/$b bench --backend cpu --scales 1,2,4,9 2>&1 | grep particle-steps
done; done
