#!/usr/bin/env bash
# sphere_case.sh XSECT ROOT NAME FAMILY SEED COUNT: phantom -> exact (none) in ROOT/NAME/none,
# reused when present; then `fair` with the binary's defaults (+ $FAIRARGS) into ROOT/NAME/$TAG
# (TAG default light); validate both; evaluate at 1 mm; prints summ.py's line (exact vs TAG).
set -euo pipefail
X=$1 R=$2 N=$3 F=$4 S=$5 C=$6; TAG=${TAG:-light}
d=$R/$N; mkdir -p $d
if [ ! -f $d/none/ev.json ]; then
  rm -rf $d/ph $d/none
  if [ $F = orthogonal ]; then n="--segments $C"; else n="--count $C"; fi
  $X phantom spheres --planes $F --seed $S $n -o $d/ph >/dev/null 2>&1
  $X reconstruct $d/ph/sections.json -o $d/none --fair none -q >/dev/null 2>&1
  $X validate $d/none --sections $d/ph/sections.json > $d/none/val.txt 2>&1 || { echo "$N exact INVALID"; }
  $X evaluate $d/none --truth $d/ph/truth.json --spacing 1 --json $d/none/ev.json >/dev/null 2>&1
fi
rm -rf $d/$TAG
/usr/bin/time -f "%e %U %M" -o $d/$TAG.time $X fair $d/none -o $d/$TAG --sections $d/ph/sections.json -q ${FAIRARGS:-} >/dev/null 2>&1
$X validate $d/$TAG --sections $d/ph/sections.json > $d/$TAG/val.txt 2>&1 || { echo "$N $TAG INVALID"; }
$X evaluate $d/$TAG --truth $d/ph/truth.json --spacing 1 --json $d/$TAG/ev.json >/dev/null 2>&1
python3 $(dirname $0)/summ.py $d/none/ev.json $d/$TAG/ev.json "$N" | tr -d '\n'; echo "  $(cat $d/$TAG.time)"
