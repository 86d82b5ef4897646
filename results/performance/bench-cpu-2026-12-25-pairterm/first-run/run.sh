#!/bin/sh
# The build before this work (0b30cae), the build before the PairTerm change
# (2f4e3d9) and this one (da0d5f6), alternately, three rounds, at the four
# sizes of `rbc-sph bench --backend cpu` (each build at its default
# sort_every). Binaries built with `cargo build --release` at each commit.
for r in 1 2 3; do
  for b in 0b30cae 2f4e3d9 da0d5f6; do
    echo "== round $r build $b"
    /tmp/tr/rbc-$b bench --backend cpu --scales 1,2,4,9 --json bench-$b-$r.json
  done
done
