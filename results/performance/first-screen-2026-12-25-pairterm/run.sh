#!/bin/sh
# The README's first-screen shear run to kt = 1 (frames included), the build
# before the CPU work (0b30cae) and this one alternately, four times.
for r in 1 2 3 4; do
  for b in 0b30cae head3; do
    rm -rf /tmp/fs-$b
    /usr/bin/time -f "round $r build $b wall %e s" /tmp/tr/rbc-$b run ../../../cases/shear.toml --until 1 --out /tmp/fs-$b > /dev/null 2>> times.txt
  done
done
