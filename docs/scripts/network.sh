#!/usr/bin/env bash
# The runs of docs/network.md, into results/network/ (their summaries,
# metrics and figures; frames of the stenosis and the loop into docs/).
# About 45 min on two cores, most of it the asymmetric loop to t = 200.
set -euo pipefail
bin=${BIN:-target/release/rbc-sph}
out=${OUT:-runs/network}
res=results/network
mkdir -p "$out" "$res"
run() { # name scene [args...]
  local name=$1 scene=$2; shift 2
  "$bin" run "$scene" --out "$out/$name" --force "$@"
  cp "$out/$name/summary.json" "$res/$name-summary.json"
  cp "$out/$name/metrics.csv" "$res/$name-metrics.csv"
  case $name in loop-*) gzip -9 -f "$res/$name-metrics.csv" ;; esac
}
run poiseuille-mask cases/network/poiseuille-mask.toml
run poiseuille cases/poiseuille.toml
run stenosis-coarse cases/network/stenosis-coarse.toml --frames 16
run loop-asymmetric cases/network/loop-asymmetric.toml --set run.until=200 --frames 40
run loop-symmetric cases/network/loop-symmetric.toml --frames 12
for name in stenosis-coarse loop-asymmetric loop-symmetric; do
  "$bin" figure "$out/$name"
done
cp "$out/stenosis-coarse/frames/frame_000045.png" docs/network-stenosis.png
cp "$out/loop-asymmetric/frames/frame_002000.png" docs/network-loop-asymmetric.png
cp "$out/loop-asymmetric/split.png" docs/network-split-asymmetric.png
cp "$out/loop-symmetric/split.png" docs/network-split-symmetric.png
