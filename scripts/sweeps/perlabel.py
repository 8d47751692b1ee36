#!/usr/bin/env python3
# perlabel.py NONE.json OTHER.json [n]: labels sorted by MSD change (other - none)
import json, sys
a=json.load(open(sys.argv[1])); b=json.load(open(sys.argv[2])); n=int(sys.argv[3]) if len(sys.argv)>3 else 6
lb={l['label']:l for l in b['labels']}
rows=[]
for l in a['labels']:
    m=lb[l['label']]
    if l['mean_surface_distance_mm'] is None or m['mean_surface_distance_mm'] is None: continue
    rows.append((m['mean_surface_distance_mm']-l['mean_surface_distance_mm'], l['label'], l['truth_voxels'], l['reconstruction_voxels'], m['reconstruction_voxels'], l['dice'], m['dice'], l['mean_surface_distance_mm'], m['mean_surface_distance_mm']))
rows.sort()
print(f"{len(rows)} labels, mean dMSD {sum(r[0] for r in rows)/len(rows):+.4f}; worse: {sum(1 for r in rows if r[0]>0)}")
print("dMSD label truth_vox rec_vox(exact) rec_vox(other) dice dice msd msd")
for r in rows[:n]+[None]+rows[-n:]:
    print('...' if r is None else " ".join(f"{x:.3f}" if isinstance(x,float) else str(x) for x in r))
