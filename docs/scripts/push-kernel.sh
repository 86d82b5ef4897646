#!/usr/bin/env bash
# EDAC's background push on kernels of h_b = f h (docs/schemes.md, "The
# push's kernel"): Taylor-Green 100 x 100 and the steady channel flows at 40
# across for f = 0.5 ... 1, and the channel flows at 20 and 80 across for
# f = 0.5, 0.75, 1 beside the paper's scheme. About 15 minutes on two cores;
# the table by python3 docs/scripts/push_kernel_table.py runs/push-kernel.
set -euo pipefail
RBC=${RBC:-target/release/rbc-sph}
OUT=${OUT:-runs/push-kernel}
mkdir -p "$OUT"
run() { local name=$1; shift; "$RBC" run "$@" --backend cpu --frames 0 --out "$OUT/$name" --force >/dev/null; }
for f in 0.5 0.6 0.7 0.75 0.8 0.9 1; do
  run "taylor-green-$f" cases/taylor-green.toml --set fluid.scheme=edac --set fluid.transport_kernel=$f
done
# dx and the periodic length at 20, 40 and 80 particles across (as tests/validation.rs).
for res in "20 0.05 0.4" "40 0.025 0.25" "80 0.0125 0.125"; do
  read -r n dx len <<<"$res"
  fs="0.5 0.75 1"
  [ "$n" = 40 ] && fs="0.5 0.6 0.7 0.75 0.8 0.9 1"
  for flow in poiseuille couette; do
    set_res=(--set resolution.dx=$dx --set domain.length=$len)
    run "$flow-$n-paper" "cases/$flow.toml" "${set_res[@]}"
    for f in $fs; do
      run "$flow-$n-$f" "cases/$flow.toml" "${set_res[@]}" --set fluid.scheme=edac --set fluid.transport_kernel=$f
    done
  done
done
