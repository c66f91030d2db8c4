#!/usr/bin/env python3
"""The Python package in process against scipy and against the CLI's batch path.

On one seeded numpy batch of random grasps (the generator of
closure_vs_scipy.py: 7 frictionless contacts on a sphere by default, about
3/4 form closed; with --kind friction 4 Coulomb contacts, --mu 0.5,
--edges 8) this script times, in alternation over --repeat rounds:

- ``fixel.closure(points, normals, only="closure")`` and ``only="epsilon"``
  and the full report, in this process, on all cores (and on one thread);
- ``scipy.optimize.linprog(method="highs")`` on the same closure LP and
  scipy's ``ConvexHull`` (qhull) epsilon, on the next 1/--repeat of the
  batch (only the scipy call is timed: its matrices are built beforehand);
- ``fixel closure --batch FILE --json --only closure`` / ``--only epsilon``
  (the CLI, a whole process: start-up, JSON in and out).

It checks that the verdicts, margins and epsilons agree with scipy's
(outside a band of --band around the closure boundary) and prints the
ratios. Exit 1 on a disagreement, or when a --min-* target is missed.

Usage: python3 bench/python_inprocess.py [-n N] [--repeat R] [--kind friction] [--fixel PATH]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.optimize import linprog

sys.path.insert(0, str(Path(__file__).resolve().parent))
import closure_vs_scipy as ref  # noqa: E402

import fixel  # noqa: E402


def timed(f) -> float:
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-n", type=int, default=100_000, help="grasps (default 100000)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--repeat", type=int, default=5, help="alternated rounds (default 5)")
    ap.add_argument("--contacts", type=int, default=None, help="contacts per grasp (default 7; 4 for --kind friction)")
    ap.add_argument("--kind", choices=["frictionless", "friction"], default="frictionless",
                    help="3-D frictionless (default) or 3-D Coulomb contacts")
    ap.add_argument("--mu", type=float, default=0.5, help="friction coefficient for --kind friction")
    ap.add_argument("--edges", type=int, default=8, help="cone edges for --kind friction (default 8)")
    ap.add_argument("--fixel", default="target/release/fixel", help="the CLI, for the batch-path comparison")
    ap.add_argument("--band", type=float, default=1e-7, help="closure-boundary band |t*| <= band not counted")
    ap.add_argument("--min-linprog-ratio", type=float, default=None)
    ap.add_argument("--min-qhull-ratio", type=float, default=None)
    return ap.parse_args(argv)


def main(argv=None) -> int:
    args = parse_args(argv)
    gen_args = ["-n", str(args.n), "--seed", str(args.seed), "--kind", args.kind]
    if args.contacts is not None:
        gen_args += ["--contacts", str(args.contacts)]
    if args.kind == "friction":
        gen_args += ["--mu", str(args.mu), "--edges", str(args.edges)]
    gen = ref.parse_args(gen_args)
    args.contacts = gen.contacts
    rng = np.random.default_rng(args.seed)
    grasps, mu = ref.make_batch(gen, rng)
    P = np.ascontiguousarray([g[0] for g in grasps], dtype=np.float64)
    N = np.ascontiguousarray([g[1] for g in grasps], dtype=np.float64)
    mats = [ref.wrench_matrix(p, n, mu, gen.edges) for p, n in grasps]
    lps = [ref.margin_lp(g) for g in mats]
    with tempfile.TemporaryDirectory(prefix="fixel-pybench-") as tmp:
        batch = Path(tmp) / "batch.jsonl"
        batch.write_text("\n".join(ref.grasp_json(p, n, mu, gen.edges) for p, n in grasps) + "\n")
        have_cli = os.access(args.fixel, os.X_OK)
        model = fixel.coulomb(mu, gen.edges) if mu > 0 else "frictionless"
        modes = {
            "closure": lambda: fixel.closure(P, N, model=model, only="closure"),
            "closure, 1 thread": lambda: fixel.closure(P, N, model=model, only="closure", threads=1),
            "epsilon": lambda: fixel.closure(P, N, model=model, only="epsilon"),
            "epsilon, 1 thread": lambda: fixel.closure(P, N, model=model, only="epsilon", threads=1),
            "full report": lambda: fixel.closure(P, N, model=model),
        }
        if have_cli:
            out = Path(tmp) / "out.jsonl"
            modes["CLI --only closure"] = lambda: ref.run_fixel(args.fixel, batch, ["--only", "closure"], out)
            modes["CLI --only epsilon"] = lambda: ref.run_fixel(args.fixel, batch, ["--only", "epsilon"], out)
        times = {k: [] for k in modes}
        t_lp = t_q = 0.0
        lp_status: list = [None] * len(mats)
        q_eps: list = [None] * len(mats)
        for f in modes.values():
            f()  # warm up
        for part in np.array_split(np.arange(len(mats)), args.repeat):
            for k, f in modes.items():
                times[k].append(timed(f))
            t0 = time.perf_counter()
            for i in part:
                c, a_eq, b_eq = lps[i]
                lp_status[i] = linprog(c, A_eq=a_eq, b_eq=b_eq, bounds=(0, None), method="highs")
            t_lp += time.perf_counter() - t0
            t0 = time.perf_counter()
            for i in part:
                q_eps[i] = ref.qhull_epsilon(mats[i])
            t_q += time.perf_counter() - t0
    n = len(mats)
    per = {k: statistics.median(v) / n * 1e6 for k, v in times.items()}
    lp_us, q_us = t_lp / n * 1e6, t_q / n * 1e6
    # agreement, on the full report
    full = fixel.closure(P, N, model=model)
    bad = band = 0
    for i in range(n):
        r = lp_status[i]
        t = -r.fun if r.status == 0 else None
        closed_lp = t is not None and t > 0
        if t is not None and abs(t) <= args.band:
            band += 1
            continue
        m = full.margin[i]
        ok = bool(full.closed[i]) == closed_lp and (t is None) == np.isnan(m)
        ok = ok and (t is None or abs(m - t) <= 1e-6)
        e = q_eps[i]
        ok = ok and abs(full.epsilon[i] - e) <= 1e-6 * max(1.0, abs(e))
        bad += not ok
    kind = f"{args.contacts} contacts" + (f", mu {mu}, {gen.edges} edges" if mu > 0 else "")
    print(f"{n} grasps of {kind}, {args.repeat} alternated rounds, {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}")
    print(f"{'method':36s} {'us/grasp':>10s}")
    for k, v in per.items():
        print(f"fixel {k:30s} {v:10.3f}")
    print(f"{'scipy linprog (HiGHS), same LP':36s} {lp_us:10.1f}")
    print(f"{'scipy ConvexHull (qhull) epsilon':36s} {q_us:10.2f}")
    r_lp, r_q = lp_us / per["closure"], q_us / per["epsilon"]
    print(f"linprog / fixel closure (in process, like for like): {r_lp:8.0f}x")
    print(f"qhull / fixel epsilon (in process, like for like):   {r_q:8.1f}x")
    if have_cli:
        print(f"CLI batch path / in process: closure {per['CLI --only closure'] / per['closure']:.2f}x, "
              f"epsilon {per['CLI --only epsilon'] / per['epsilon']:.2f}x")
    print(f"agreement: {bad} disagreements, {band} within |t*| <= {args.band:g} of the boundary")
    fail = bad > 0
    if args.min_linprog_ratio is not None and r_lp < args.min_linprog_ratio:
        print(f"MISSED: linprog ratio {r_lp:.0f} < {args.min_linprog_ratio}")
        fail = True
    if args.min_qhull_ratio is not None and r_q < args.min_qhull_ratio:
        print(f"MISSED: qhull ratio {r_q:.1f} < {args.min_qhull_ratio}")
        fail = True
    return 1 if fail else 0


if __name__ == "__main__":
    sys.exit(main())
