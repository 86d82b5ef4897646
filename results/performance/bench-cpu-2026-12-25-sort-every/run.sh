#!/bin/sh
# The CPU path's K after the guard's band test (commit b04587b), twice in a row.
for r in 1 2; do rbc-sph bench --backend cpu --scales 1,9 --sort-every 16,32,64 > round-$r.txt 2>&1; done
