#!/usr/bin/env bash
# run_variant.sh XSECT TAG ROOT CASE...: fair the exact outputs of $BASE/CASE (a sweep root)
# (copied once into ROOT/CASE) with XSECT (+ $FAIRARGS) as ROOT/CASE/TAG; print summ lines.
X=$1 TAG=$2 R=$3; shift 3
for c in "$@"; do
  mkdir -p $R/$c
  [ -d $R/$c/none ] || cp -r ${BASE:?set BASE to the root of a sweep made with the default binary}/$c/none $R/$c/none
  [ -f $R/$c/sections.json ] || { [ -f ${BASE:?set BASE to the root of a sweep made with the default binary}/$c/sections.json ] && cp ${BASE:?set BASE to the root of a sweep made with the default binary}/$c/sections.json $R/$c/; }
  [ -d $R/$c/ph ] || { [ -d ${BASE:?set BASE to the root of a sweep made with the default binary}/$c/ph ] && cp -r ${BASE:?set BASE to the root of a sweep made with the default binary}/$c/ph $R/$c/; }
  sec=$R/$c/sections.json; [ -f $sec ] || sec=$R/$c/ph/sections.json
  truth=$(python3 -c "import json;print(json.load(open('$R/$c/none/ev.json'))['truth'])")
  rm -rf $R/$c/$TAG
  /usr/bin/time -f "%e %U %M" -o $R/$c/$TAG.time $X fair $R/$c/none -o $R/$c/$TAG --sections $sec -q ${FAIRARGS:-} >/dev/null 2>&1
  $X validate $R/$c/$TAG --sections $sec > $R/$c/$TAG/val.txt 2>&1 || echo "$c $TAG INVALID"
  if [ -d $R/$c/ph ]; then $X evaluate $R/$c/$TAG --truth $truth --spacing 1 --json $R/$c/$TAG/ev.json >/dev/null 2>&1
  else $X evaluate $R/$c/$TAG --truth $truth --json $R/$c/$TAG/ev.json >/dev/null 2>&1; fi
  python3 $(dirname $0)/summ.py $R/$c/none/ev.json $R/$c/$TAG/ev.json "$c" | tr -d '\n'; echo "  $(cat $R/$c/$TAG.time)"
done
