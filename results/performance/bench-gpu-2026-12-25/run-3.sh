#!/bin/sh
# A third round: the build before the GPU path's rework (e7ca99e), the
# build before the guard's band test (1fc61c6) and this one (844c1c6), in a row.
set -e
for b in e7ca99e 1fc61c6 844c1c6; do
  /tmp/tr/rbc-$b bench --backend gpu --scales 1,9 --json gpu-$b-3.json > gpu-$b-3.txt 2>&1
done
