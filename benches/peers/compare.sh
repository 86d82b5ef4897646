#!/usr/bin/env bash
# PySPH beside rbc-sph on this machine, in one run: steady Poiseuille
# (error and wall time) and Taylor-Green throughput at 40,000 particles.
#
#   benches/peers/compare.sh [OUT_DIR]      (default runs/peers)
#
# Installs PySPH 1.0b2 into ~/.cache/pysph-venv on first use (about 3 minutes
# on 2 cores, pins in benches/peers/requirements-pysph.txt), builds rbc-sph,
# runs PySPH's own shipped examples and our cases at matching particle counts,
# and writes OUT_DIR/peers.json and OUT_DIR/peers.md (also printed).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="${1:-$root/runs/peers}"
venv="${PYSPH_VENV:-$HOME/.cache/pysph-venv}"
py="$venv/bin/python"
mkdir -p "$out"

if ! "$py" -c "import pysph" 2>/dev/null; then
  echo "installing PySPH into $venv" >&2
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q -U pip wheel setuptools
  "$venv/bin/pip" install -q -r "$here/requirements-pysph.txt"
  "$venv/bin/pip" install -q --no-build-isolation pysph==1.0b2
fi
(cd "$root" && cargo build --release -q)
bin="$root/target/release/rbc-sph"
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-2}"

across=40
# PySPH compiles each example's kernels on first use; a short warm-up run
# keeps that out of the timed ones.
(cd "$out" && "$py" "$here/pysph_case.py" taylor-green 50 2 >/dev/null 2>&1) || true

echo "PySPH Poiseuille, $across across, to steady state" >&2
(cd "$out" && "$py" "$here/pysph_case.py" poiseuille $across | tail -1) > "$out/pysph-poiseuille.json"
echo "PySPH Taylor-Green wcsph + cubic spline, 200 x 200, 150 steps" >&2
(cd "$out" && "$py" "$here/pysph_case.py" taylor-green 200 150 | tail -1) > "$out/pysph-tg.json"

# Ours: the Poiseuille case at the same width, spacing and periodic length
# (0.4 L, 16 dx: the same 800 particles with walls), to steady state.
echo "rbc-sph Poiseuille, $across across" >&2
"$bin" run "$root/cases/poiseuille.toml" --backend cpu --out "$out/ours-poiseuille" --force \
  --frames 0 --set domain.length=0.4 >"$out/ours-poiseuille.log" 2>&1
# And at 30 across (12 dx periodic length), the coarsest of ours below
# PySPH's 40-across error.
echo "rbc-sph Poiseuille, 30 across" >&2
"$bin" run "$root/cases/poiseuille.toml" --backend cpu --out "$out/ours-poiseuille-30" --force \
  --frames 0 --set domain.length=0.4 --set resolution.dx=0.03333333333333333 \
  >"$out/ours-poiseuille-30.log" 2>&1
# Taylor-Green at 200 x 200 (40,000 particles), about 150 steps.
echo "rbc-sph Taylor-Green, 200 x 200" >&2
"$bin" run "$root/cases/taylor-green.toml" --backend cpu --out "$out/ours-tg" --force \
  --frames 0 --set resolution.dx=0.005 --until 0.02 \
  --set run.observe_every=0.02 >"$out/ours-tg.log" 2>&1

python3 - "$out" <<'PY'
import json, sys, os
out = sys.argv[1]
load = lambda f: json.load(open(os.path.join(out, f)))
pp, pt = load("pysph-poiseuille.json"), load("pysph-tg.json")
op, ot = load("ours-poiseuille/summary.json"), load("ours-tg/summary.json")
op30 = load("ours-poiseuille-30/summary.json")
rows = [
    ("Poiseuille to steady, 40 across", "PySPH 1.0b2 (TVF, OpenMP 2 threads)",
     pp["particles"], pp["steps"], pp["seconds"], pp["particle_steps_per_second"], pp["error"]),
    ("Poiseuille to steady, 40 across", "rbc-sph " + op["adapter"],
     op["particles"], op["steps"], op["wall_seconds"], op["particle_steps_per_second"],
     op["metrics"]["linf_error"]),
    ("Poiseuille to steady, 30 across", "rbc-sph " + op30["adapter"],
     op30["particles"], op30["steps"], op30["wall_seconds"], op30["particle_steps_per_second"],
     op30["metrics"]["linf_error"]),
    ("Taylor-Green 200 x 200", "PySPH 1.0b2 (wcsph + cubic, OpenMP 2 threads)",
     pt["particles"], pt["steps"], pt["seconds"], pt["particle_steps_per_second"], None),
    ("Taylor-Green 200 x 200", "rbc-sph " + ot["adapter"],
     ot["particles"], ot["steps"], ot["wall_seconds"], ot["particle_steps_per_second"], None),
]
md = ["| case | code | particles | steps | wall s | particle-steps/s | steady L∞ error |",
      "|---|---|---|---|---|---|---|"]
for c, code, n, st, s, ps, e in rows:
    md.append(f"| {c} | {code} | {n:,} | {st:,} | {s:.1f} | {ps:.3g} | "
              + ("-" if e is None else f"{100*e:.3f} %") + " |")
# The cheapest of our runs that reaches PySPH's error.
ok = [o for o in (op30, op) if o["metrics"]["linf_error"] <= pp["error"]]
best = min(ok, key=lambda o: o["wall_seconds"]) if ok else op
ratio_t = pp["seconds"] / best["wall_seconds"]
ratio_ps = ot["particle_steps_per_second"] / pt["particle_steps_per_second"]
md.append("")
md.append(f"Poiseuille: rbc-sph reaches {100*best['metrics']['linf_error']:.3f} % "
          f"(PySPH {100*pp['error']:.3f} %) in 1/{ratio_t:.1f} of PySPH's wall time "
          f"(target: at most 1/5); at PySPH's resolution, 40 across, "
          f"{100*op['metrics']['linf_error']:.3f} % in 1/{pp['seconds'] / op['wall_seconds']:.1f}.")
md.append(f"Taylor-Green at 40,000 particles: rbc-sph {ratio_ps:.2f}x PySPH's "
          f"particle-steps per second (target: 5x).")
text = "\n".join(md)
print(text)
open(os.path.join(out, "peers.md"), "w").write(text + "\n")
json.dump({"pysph": {"poiseuille": pp, "taylor_green": pt},
           "rbc_sph": {"poiseuille": {k: op[k] for k in ("particles", "steps", "wall_seconds", "particle_steps_per_second", "adapter")} | {"error": op["metrics"]["linf_error"]},
                       "poiseuille_30": {k: op30[k] for k in ("particles", "steps", "wall_seconds", "particle_steps_per_second", "adapter")} | {"error": op30["metrics"]["linf_error"]},
                       "taylor_green": {k: ot[k] for k in ("particles", "steps", "wall_seconds", "particle_steps_per_second", "adapter")}},
           "ratios": {"poiseuille_time": ratio_t, "taylor_green_throughput": ratio_ps}},
          open(os.path.join(out, "peers.json"), "w"), indent=1)
PY
