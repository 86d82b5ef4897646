#!/bin/sh
# rbc-sph bench --backend cpu (13k, 50k, 200k, 1M), the build before the
# CPU work (0b30cae) and this one (eb28320) alternately, twice.
set -e
for round in 1 2; do
  for b in 0b30cae eb28320; do
    /tmp/tr/rbc-$b bench --backend cpu --json cpu-$b-$round.json > cpu-$b-$round.txt 2>&1
  done
done
