#!/bin/bash
# usage: alt.sh rounds scales bin1 bin2 ...
rounds=$1; scales=$2; shift 2
for r in $(seq $rounds); do for b in "$@"; do
  printf "%s " "$b"; $b bench --backend cpu --scales $scales 2>&1 | grep "particle-steps" | awk '{printf "%s %s  ", $2, $8}'; echo
done; done
