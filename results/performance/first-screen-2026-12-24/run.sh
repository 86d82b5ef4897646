# The README's first-screen run (cases/shear.toml, here to kt = 1 with its frames): the build before
# the CPU work (0b30cae) and this one, alternately, twice; wall seconds of each whole command.
set -u
BASE=/tmp/wk/base-target/release/rbc-sph; NEW=target/release/rbc-sph
for r in 1 2; do
  for b in base new; do
    B=$BASE; [ $b = new ] && B=$NEW
    s=$(date +%s.%N); $B run cases/shear.toml --until 1 --out runs/first-$b --force > runs/first-$b.log 2>&1; e=$(date +%s.%N)
    echo "$b $r $(echo "$e - $s" | bc) s"
  done
done
