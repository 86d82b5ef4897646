#!/usr/bin/env bash
# EDAC's background push weighed by the rest volumes m/ρ0 or the summed m/ρ
# (docs/schemes.md, "The push's volumes"): Taylor-Green at 50 x 50 and
# 100 x 100, and the steady channel flows at 20, 40 and 80 across. About 15
# minutes on two cores; the table by
# python3 docs/scripts/push_volume_table.py runs/push-volume.
set -euo pipefail
RBC=${RBC:-target/release/rbc-sph}
OUT=${OUT:-runs/push-volume}
mkdir -p "$OUT"
run() { local name=$1; shift; "$RBC" run "$@" --backend cpu --frames 0 --out "$OUT/$name" --force >/dev/null 2>&1; }
for v in rest summed; do
  edac=(--set fluid.scheme=edac --set fluid.transport_volume=$v)
  run "taylor-green-50-$v" cases/taylor-green.toml --set resolution.dx=0.02 "${edac[@]}"
  run "taylor-green-100-$v" cases/taylor-green.toml "${edac[@]}"
  # dx and the periodic length at 20, 40 and 80 particles across (as tests/validation.rs).
  for res in "20 0.05 0.4" "40 0.025 0.25" "80 0.0125 0.125"; do
    read -r n dx len <<<"$res"
    for flow in poiseuille couette; do
      run "$flow-$n-$v" "cases/$flow.toml" --set resolution.dx=$dx --set domain.length=$len "${edac[@]}"
    done
  done
done
