#!/usr/bin/env python3
"""Do two fixel binaries give the same answers on the bundled examples?

Runs closure, elastic, design, regions, vgrip, deform and unilateral with
--json on every bundled example with each binary and compares the JSON
(fields named like times are dropped). Use it before and after a refactor
that should change no output:

    python3 bench/compare_outputs.py OLD/fixel NEW/fixel

Prints one line per run (same / DIFF, both exit codes) and a count; exits 1
when any run differs. For a run that differs it prints where: every
non-numeric difference (a verdict, an index, a length) by its path, and the
largest numeric difference relative to the largest number of the document
(rounding noise is ~1e-16 there). With --rtol X, runs whose only
differences are numbers within X of that scale count as the same (`~same`).
"""
import glob, json, subprocess, sys, os
args = sys.argv[1:]
rtol = None
if '--rtol' in args:
    i = args.index('--rtol'); rtol = float(args[i+1]); del args[i:i+2]
base, new = args[0], args[1]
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
def numbers(v):
    if isinstance(v, bool): return []
    if isinstance(v, (int, float)): return [abs(v)]
    if isinstance(v, dict): return [x for y in v.values() for x in numbers(y)]
    if isinstance(v, list): return [x for y in v for x in numbers(y)]
    return []
def diffs(a, b, path, out):
    """Appends (path, kind, size) for every difference of a and b."""
    num = lambda x: isinstance(x, (int, float)) and not isinstance(x, bool)
    if num(a) and num(b):
        if a != b: out.append((path, 'number', abs(a - b)))
    elif isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b: out.append((path + '.' + k, 'missing', None))
            else: diffs(a[k], b[k], path + '.' + k, out)
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)): diffs(x, y, f'{path}[{i}]', out)
    elif a != b:
        out.append((path, 'value', None))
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
    d = []
    if not same:
        diffs(list(outs[0][:2]), list(outs[1][:2]), "", d)
    scale = max(numbers(outs[0][1]) + [1e-300])
    worst = max([x[2] for x in d if x[1] == 'number'] + [0.0]) / scale
    other = [x[0] for x in d if x[1] != 'number']
    close = not same and not other and rtol is not None and worst <= rtol
    bad += not (same or close)
    tag = 'same ' if same else '~same' if close else 'DIFF '
    print(tag + ' ' + ' '.join(j[:2]).replace(ex+'/', ''), outs[0][0], outs[1][0])
    if not same:
        print(f'   numbers: {sum(x[1] == "number" for x in d)} differ, largest {worst:.1e} of the largest number')
        for o in other[:8]:
            print('   differs:', o)
        if other and not close:
            print('   base:', str(outs[0])[:300]); print('   new: ', str(outs[1])[:300])
print(f'{len(jobs)-bad} same{" (within --rtol)" if rtol is not None else ""}, {bad} different')
sys.exit(1 if bad else 0)
