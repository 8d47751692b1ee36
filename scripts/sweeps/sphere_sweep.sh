#!/usr/bin/env bash
# sphere_sweep.sh XSECT ROOT [subset]: the 37-case four-sphere sweep of docs/fairing.md
# ("Four-sphere sweep"); subset "fan" = the 12 fans + 6 oblique + par_c4/c11 + orth g24.
X=$1 R=$2; H=$(dirname $0); sub=${3:-all}
if [ $sub = all ]; then
for s in 2 3 4 5 6 7; do for c in 8 20 35; do $H/sphere_case.sh $X $R obl_s${s}_c$c oblique $s $c; done; done
fi
for s in 2 3 4 5; do for c in 6 14 25; do $H/sphere_case.sh $X $R fan_s${s}_c$c fan $s $c; done; done
for c in 4 7 11 25; do $H/sphere_case.sh $X $R par_c$c parallel 1 $c; done
for g in 16 24 40; do $H/sphere_case.sh $X $R orth_g$g orthogonal 1 $g; done
