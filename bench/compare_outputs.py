#!/usr/bin/env python3
"""Do two fixel binaries give the same answers on the bundled examples?

Runs closure, elastic, design, regions, vgrip, deform and unilateral with
--json on every bundled example with each binary and compares the JSON
(fields named like times are dropped). Use it before and after a refactor
that should change no output:

    python3 bench/compare_outputs.py OLD/fixel NEW/fixel

Prints one line per run (same / DIFF, both exit codes) and a count; exits 1
when any run differs.
"""
import glob, json, subprocess, sys, os
base, new = sys.argv[1], sys.argv[2]
ex = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'examples'))
jobs = []
for f in sorted(glob.glob(ex+'/grasps/*')): jobs.append(['closure', f, '--json'])
for f in sorted(glob.glob(ex+'/elastic/*')): jobs.append(['elastic', f, '--json'])
for f in sorted(glob.glob(ex+'/design/*')): jobs.append(['design', f, '--json'])
for n in ['ellipse.json','fourier12.json','spline.json','superellipse.toml','trefoil.json','hexagon.json']:
    jobs.append(['regions', ex+'/parts/'+n, '--json'])
for n in ['vgrip_bracket.json','vgrip_convex_square.json','vgrip_star.toml','vgrip_two_holes.json','c_shape.json']:
    jobs.append(['vgrip', ex+'/parts/'+n, '--json'])
for n in ['foam_block.json','plate_with_hole.json','c_shape.json']:
    jobs.append(['deform', ex+'/parts/'+n, '--json'])
for n in ['sheet_small_bracket.json','sheet_door_panel.json']:
    jobs.append(['unilateral', ex+'/parts/'+n, '--json', '--quiet'])
TIME = ('time', 'secs', 'seconds', 'elapsed', '_ms', 'cpu')
def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if not any(t in k.lower() for t in TIME)}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v
bad = 0
for j in jobs:
    outs = []
    for b in (base, new):
        p = subprocess.run([b] + j, capture_output=True, text=True, timeout=600)
        try:
            o = strip(json.loads(p.stdout)) if p.stdout.strip() else None
        except Exception:
            o = p.stdout
        outs.append((p.returncode, o, p.stderr.strip()[-300:]))
    same = outs[0][:2] == outs[1][:2]
    bad += not same
    print(('same ' if same else 'DIFF ') + ' '.join(j[:2]).replace(ex+'/', ''), outs[0][0], outs[1][0])
    if not same:
        print('   base:', str(outs[0])[:400]); print('   new: ', str(outs[1])[:400])
print(f'{len(jobs)-bad} same, {bad} different')
sys.exit(1 if bad else 0)
