#!/usr/bin/env python3
# summ.py A.json B.json [name]: mean Dice (evaluate's mean_dice), mean MSD and HD95 over the
# labels that have a distance in both; prints "name  A: d/m/h  B: d/m/h  flags"
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
name = sys.argv[3] if len(sys.argv) > 3 else ''
la = {l['label']: l for l in a['labels']}; lb = {l['label']: l for l in b['labels']}
common = [k for k in la if k in lb and la[k]['mean_surface_distance_mm'] is not None and lb[k]['mean_surface_distance_mm'] is not None]
def m(l, key): return sum(l[k][key] for k in common) / max(1, len(common))
da, db = a['mean_dice'], b['mean_dice']
ma, mb = m(la, 'mean_surface_distance_mm'), m(lb, 'mean_surface_distance_mm')
ha, hb = m(la, 'hd95_mm'), m(lb, 'hd95_mm')
flag = ''.join(['D' if db < da else '.', 'M' if mb > ma else '.', 'H' if hb > ha else '.'])
print(f"{name:24s} {da:.5f}/{ma:.4f}/{ha:.4f}  {db:.5f}/{mb:.4f}/{hb:.4f}  {flag}")
