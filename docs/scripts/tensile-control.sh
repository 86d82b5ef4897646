#!/usr/bin/env bash
# δ-SPH with shifting and Sun et al.'s tensile-instability control against
# the kernel's width (docs/schemes.md, "δ-SPH in Taylor-Green: the kernel's
# width"): Taylor-Green at 100 × 100, the channel flows at 40 across and the
# coarse shear twin, each on the CPU, two runs at a time on one thread each;
# then Taylor-Green at h/dx = 1.6 on the GPU. Summaries into
# results/schemes/tensile/ (about 12 minutes on two cores). RBC=path to the
# binary; ONLY=a regular expression of the run names to make (then no GPU run).
set -euo pipefail
RBC=${RBC:-target/release/rbc-sph}
OUT=results/schemes/tensile
mkdir -p "$OUT"
D="--set fluid.scheme=delta-sph"
S="--set fluid.shifting=4"
T="--set fluid.tensile_control=true"
hd() { echo "--set resolution.h_over_dx=$1"; }
# name | scene | overrides
RUNS="
tg-delta-1.2|taylor-green|$D
tg-delta-tic-1.2|taylor-green|$D $T
tg-delta-shift-1.2|taylor-green|$D $S
tg-delta-shift-tic-1.2|taylor-green|$D $S $T
tg-delta-shift-tic-1.4|taylor-green|$D $S $T $(hd 1.4)
tg-delta-shift-tic-velocity-1.4|taylor-green|$D $S $T $(hd 1.4) --set fluid.shift_velocity=true
tg-paper-shift-1.6|taylor-green|$S $(hd 1.6)
tg-delta-shift-1.6|taylor-green|$D $S $(hd 1.6)
tg-delta-shift-tic-1.6|taylor-green|$D $S $T $(hd 1.6)
tg-delta-shift-tic-2.0|taylor-green|$D $S $T $(hd 2.0)
shear-coarse-delta-tic|shear-coarse|$D $T
shear-coarse-delta-shift|shear-coarse|$D $S
shear-coarse-delta-shift-tic|shear-coarse|$D $S $T
shear-coarse-delta-shift-tic-1.6|shear-coarse|$D $S $T $(hd 1.6)
shear-coarse-delta-shift-tic-away|shear-coarse|$D $S $T --set fluid.shift_near_membrane=false
shear-coarse-delta-shift-tic-away-1.6|shear-coarse|$D $S $T --set fluid.shift_near_membrane=false $(hd 1.6)
shear-coarse-delta-1.6|shear-coarse|$D $(hd 1.6)
shear-coarse-paper-1.6|shear-coarse|$(hd 1.6)
"
for h in 1.2 1.3 1.4 1.5 1.6; do
  for f in poiseuille couette; do
    RUNS+="$f-paper-$h|$f|$(hd $h)
$f-delta-shift-tic-$h|$f|$D $S $T $(hd $h)
"
  done
done
run_one() {
  IFS='|' read -r name scene ov <<<"$1"
  [ -z "$name" ] && return 0
  RAYON_NUM_THREADS=1 "$RBC" run "cases/$scene.toml" --backend cpu --frames 0 $ov \
    --out "/tmp/tensile/$name" --force >"/tmp/tensile/$name.log" 2>&1
  cp "/tmp/tensile/$name/summary.json" "$OUT/$name-summary.json"
  cp "/tmp/tensile/$name/metrics.csv" "$OUT/$name-metrics.csv"
}
export -f run_one
export RBC OUT
mkdir -p /tmp/tensile
printf '%s\n' "$RUNS" | grep . | grep -E "^(${ONLY:-.*})\|" | xargs -P 2 -I{} bash -c 'run_one "$@"' _ {}
[ -n "${ONLY:-}" ] && exit 0
"$RBC" run cases/taylor-green.toml --backend gpu --frames 0 $D $S $T $(hd 1.6) \
  --out /tmp/tensile/tg-delta-shift-tic-1.6-gpu --force >/tmp/tensile/tg-gpu.log 2>&1
cp /tmp/tensile/tg-delta-shift-tic-1.6-gpu/summary.json "$OUT/tg-delta-shift-tic-1.6-gpu-summary.json"
cp /tmp/tensile/tg-delta-shift-tic-1.6-gpu/metrics.csv "$OUT/tg-delta-shift-tic-1.6-gpu-metrics.csv"
