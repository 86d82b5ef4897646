#!/usr/bin/env bash
# What each scheme costs a step (docs/schemes.md): `rbc-sph bench` on the
# shear scene at the paper's resolution (13,104 particles), the schemes
# alternately, twice, on each backend, in one run. RBC=path to the binary.
set -euo pipefail
RBC=${RBC:-target/release/rbc-sph}
for round in 1 2; do
  for s in paper transport-velocity edac delta-sph; do
    "$RBC" bench --backend both --scales 1 --set fluid.scheme=$s
  done
done
