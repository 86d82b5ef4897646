# The README's first-screen run (cases/shear.toml, here to kt = 1 with its frames): the build before
# the CPU work (0b30cae) and this one (7587b5e), alternately, four times; wall seconds of each whole command.
set -u
BASE=/tmp/tr/rbc-0b30cae; NEW=/tmp/tr/rbc-head2
for r in 1 2 3 4; do
  for b in base new; do
    B=$BASE; [ $b = new ] && B=$NEW
    s=$(date +%s.%N); $B run cases/shear.toml --until 1 --out /tmp/first-$b --force > /tmp/first-$b.log 2>&1; e=$(date +%s.%N)
    echo "$b $r $(echo "$e - $s" | bc) s"
  done
done
