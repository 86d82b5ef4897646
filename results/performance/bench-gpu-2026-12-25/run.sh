#!/bin/sh
# rbc-sph bench --backend gpu --scales 1,9 on lavapipe, the build before the
# GPU path's rework (e7ca99e) and this one (eb28320) alternately, twice.
set -e
for round in 1 2; do
  for b in e7ca99e eb28320; do
    /tmp/tr/rbc-$b bench --backend gpu --scales 1,9 --json gpu-$b-$round.json > gpu-$b-$round.txt 2>&1
  done
done
