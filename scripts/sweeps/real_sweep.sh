#!/usr/bin/env bash
# real_sweep.sh XSECT ROOT: ten slicings of the frog, TotalSegmentator and CGAL liver label maps
X=$1 R=$2; D=${XSECT_DATA:-$(cd "$(dirname "$0")/../../.." && pwd)/shared/data}; H=$(dirname $0)
F=$D/labelmaps/frog_vtk/frogtissue.mhd; TS=$D/labelmaps/totalsegmentator/example_seg_fast_force_split.nii.gz
L=$D/labelmaps/cgal/cgal_liver.inr.gz
$H/real_case.sh $X $R frog_ob20s4 $F --planes oblique --count 20 --spacing 4
$H/real_case.sh $X $R frog_ob6s4 $F --planes oblique --count 6 --spacing 4
$H/real_case.sh $X $R frog_fan8s4 $F --planes fan --count 8 --spacing 4
$H/real_case.sh $X $R frog_par12s2 $F --planes parallel --count 12 --spacing 2
$H/real_case.sh $X $R frog_orth3s3 $F --planes orthogonal --spacing 3
$H/real_case.sh $X $R ts_fan6 $TS --planes fan --count 6
$H/real_case.sh $X $R ts_ob10 $TS --planes oblique --count 10
$H/real_case.sh $X $R ts_par8 $TS --planes parallel --count 8
$H/real_case.sh $X $R liver_ob6 $L --planes oblique --count 6 --spacing 2
$H/real_case.sh $X $R liver_fan8 $L --planes fan --count 8 --spacing 2
