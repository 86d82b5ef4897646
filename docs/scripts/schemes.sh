#!/usr/bin/env bash
# The schemes beside each other (docs/schemes.md): every run of that page,
# into runs/schemes/. About two hours on two cores; RBC=path to the binary.
set -euo pipefail
RBC=${RBC:-target/release/rbc-sph}
OUT=${OUT:-runs/schemes}
mkdir -p "$OUT"
run() { local name=$1; shift; "$RBC" run "$@" --frames 0 --out "$OUT/$name" --force; }

# Taylor-Green at Re = 100, 100 x 100: what each scheme costs and gets.
"$RBC" sweep cases/taylor-green.toml --vary fluid.scheme=paper,transport-velocity,edac \
  --backend cpu --out "$OUT/tg-sweep"
for s in paper transport-velocity edac; do
  run "tg-$s" cases/taylor-green.toml --backend cpu --set fluid.scheme=$s
done
run tg-edac-gpu cases/taylor-green.toml --backend gpu --set fluid.scheme=edac
# The exact channel flows, steady, 40 across.
for f in poiseuille couette; do
  for s in paper edac; do run "$f-$s" "cases/$f.toml" --backend cpu --set fluid.scheme=$s; done
done
# The shear cell: the coarse twin and the default scene.
for s in paper edac; do run "shear-coarse-$s" cases/shear-coarse.toml --backend cpu --set fluid.scheme=$s; done
run shear-coarse-transport-velocity cases/shear-coarse.toml --backend cpu --set fluid.scheme=transport-velocity
run shear-edac cases/shear.toml --backend cpu --set fluid.scheme=edac
# The circular ring's coarse twin (the default resolution takes hours here).
run ring-coarse-edac cases/ring-circle.toml --backend cpu --set resolution.dx=0.2 \
  --set cell.0.nodes=32 --set fluid.scheme=edac
# Every hard case with EDAC.
"$RBC" validate --hard --backend cpu --set fluid.scheme=edac | tee "$OUT/hard-edac.md"
# δ-SPH (docs/schemes.md, "δ-SPH"): the shear cell with its default ε₊ and
# without, the exact flows, Taylor-Green (and δ+-SPH), the ring's coarse
# twin, every hard case.
run shear-delta cases/shear.toml --backend cpu --set fluid.scheme=delta-sph
run shear-delta-eps0 cases/shear.toml --backend cpu --set fluid.scheme=delta-sph \
  --set fluid.artificial_stress_positive=0
for f in poiseuille couette taylor-green; do
  run "$f-delta" "cases/$f.toml" --backend cpu --set fluid.scheme=delta-sph
done
run tg-delta-shift4 cases/taylor-green.toml --backend cpu --set fluid.scheme=delta-sph \
  --set fluid.shifting=4
run ring-coarse-delta cases/ring-circle.toml --backend cpu --set resolution.dx=0.2 \
  --set cell.0.nodes=32 --set fluid.scheme=delta-sph
"$RBC" validate --hard --backend cpu --set fluid.scheme=delta-sph | tee "$OUT/hard-delta.md"
