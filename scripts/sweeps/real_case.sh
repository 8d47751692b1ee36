#!/usr/bin/env bash
# real_case.sh XSECT ROOT NAME TRUTH SLICE_ARGS...: slice TRUTH (label volume or mesh) with
# SLICE_ARGS, ingest --simplify 1, exact (none) in ROOT/NAME/none (reused when present), then
# `fair` (+ $FAIRARGS) into ROOT/NAME/$TAG, validate both, evaluate (truth's grid / $EVSP);
# prints summ.py's line.
set -euo pipefail
X=$1 R=$2 N=$3 T=$4; shift 4; TAG=${TAG:-light}
d=$R/$N; mkdir -p $d
ev() { if [ -n "${EVSP:-}" ]; then $X evaluate $1 --truth $T --spacing $EVSP --json $1/ev.json; else $X evaluate $1 --truth $T --json $1/ev.json; fi >/dev/null 2>&1; }
if [ ! -f $d/none/ev.json ]; then
  rm -rf $d/sl $d/none
  $X slice $T "$@" -o $d/sl >/dev/null 2>&1
  $X ingest $d/sl/frames.frames.json --simplify 1 -o $d/sections.json >/dev/null 2>&1
  $X reconstruct $d/sections.json -o $d/none --fair none >/dev/null 2>&1
  $X validate $d/none --sections $d/sections.json > $d/none/val.txt 2>&1 || echo "$N exact INVALID"
  ev $d/none
fi
rm -rf $d/$TAG
/usr/bin/time -f "%e %U %M" -o $d/$TAG.time $X fair $d/none -o $d/$TAG --sections $d/sections.json -q ${FAIRARGS:-} >/dev/null 2>&1
$X validate $d/$TAG --sections $d/sections.json > $d/$TAG/val.txt 2>&1 || echo "$N $TAG INVALID"
ev $d/$TAG
python3 $(dirname $0)/summ.py $d/none/ev.json $d/$TAG/ev.json "$N" | tr -d '\n'; echo "  $(cat $d/$TAG.time)"
