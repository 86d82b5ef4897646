# #38: the CPU bench, the build before the CPU work (0b30cae) and this one, alternately, twice.
set -u
OUT=runs/bench38; mkdir -p $OUT
BASE=/tmp/wk/base/target/release/rbc-sph; NEW=target/release/rbc-sph
for r in 1 2; do
  $BASE bench --backend cpu --json $OUT/cpu-base-$r.json > $OUT/cpu-base-$r.txt 2>&1
  $NEW bench --backend cpu --json $OUT/cpu-new-$r.json > $OUT/cpu-new-$r.txt 2>&1
done
python3 - <<'PY'
import json
b=[json.load(open(f'runs/bench38/cpu-base-{r}.json')) for r in (1,2)]
n=[json.load(open(f'runs/bench38/cpu-new-{r}.json')) for r in (1,2)]
print('| particles | before | this build | ratio |'); print('|---|---|---|---|')
for i,row in enumerate(n[0]):
    bb=[x[i]['particle_steps_per_second'] for x in b]; nn=[x[i]['particle_steps_per_second'] for x in n]
    print(f"| {row['particles']:,} | {bb[0]:.2e}, {bb[1]:.2e} | {nn[0]:.2e}, {nn[1]:.2e} | {nn[0]/bb[0]:.2f}, {nn[1]/bb[1]:.2f} |")
for x in n[0]: print(x['particles'], x['steps'], x['sort_every'])
for x in b[0]: print(x['particles'], x['steps'], x['sort_every'])
PY
