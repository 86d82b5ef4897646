#!/bin/sh
# Calls done again (skin_redone) and wall seconds of the coarse scenes, the
# build before the guard's band test (1fc61c6) and after it (f2b4f60), each
# backend at its default resolution.sort_every, one run each, in a row.
for c in shear-coarse:1.0 channel-coarse:0.5 contraction-coarse:0.3 suspension/channel-coarse:0.5; do
  name=${c%%:*}; t=${c##*:}
  for b in 1fc61c6 f2b4f60; do for be in cpu gpu; do
    out=$(echo $name | tr / _)-$b-$be
    /usr/bin/time -f "%e" -o $out.time rbc-sph-$b run cases/$name.toml --backend $be --until $t --frames 0 --out /tmp/$out --force > $out.log 2>&1
    echo "$name $b $be: $(grep -o 'sorted every [0-9]* evaluations; [0-9]* observation' $out.log) intervals done again, wall $(cat $out.time) s"
  done; done
done
