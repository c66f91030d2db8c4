#!/usr/bin/env python3
"""Benchmark `fixel closure --batch` against scipy on the same random batch.

For one seeded batch of random grasps this script

1. writes the grasps as JSON lines (`{"contacts": [{"p": [...], "n": [...]}, ...]}`,
   normals point INTO the part, fixel's convention);
2. runs `fixel closure --batch FILE --json` (the full report; again with
   `--threads 1`, `--no-epsilon`, and like for like with `--only closure`
   and `--only epsilon`, each also with `--threads 1`), timing the whole
   process (start-up, JSON parsing, analysis, output);
3. builds for each grasp the wrench matrix G exactly as fixel does
   (w = [n; p x n], torques about the origin, torque scale 1; Coulomb cone
   edges n + mu (cos a t1 + sin a t2) with fixel's tangent basis) and times
   (a) scipy.optimize.linprog(method="highs") on the LP fixel solves,
       max t  s.t.  G lambda = 0, sum lambda = 1, lambda >= t,
       written in fixel's standard form lambda = mu + t 1, mu >= 0, t >= 0
       (infeasible exactly when fixel reports margin null);
   (b) the qhull epsilon as Dex-Net / GraspIt compute it: scipy.spatial.ConvexHull
       of the wrenches, origin inside iff every facet offset is < 0, and
       epsilon = min over facets of -offset (the distance from the origin
       to the nearest facet plane), 0 when the origin is not inside or
       qhull rejects the (degenerate) input;
4. checks that fixel and scipy agree grasp by grasp (verdict, margin t*,
   epsilon) and exits 1 on any disagreement outside a band around the
   closure boundary (|t*| <= --band), which is counted separately;
5. prints per-check times and the ratios scipy/fixel.

Steps 2 and 3 are interleaved: in each of --repeat rounds every fixel mode
runs once on the whole batch, then linprog and qhull are timed on the next
1/--repeat of it, so that the minute-to-minute drift of a shared machine
(tens of percent here) falls on both sides of each ratio alike.

Only the scipy call itself is timed on the Python side (G and the LP
matrices are built beforehand), while fixel's time includes everything it
does, so the ratios are conservative. Python is used for benchmarks only.

Usage:  python3 bench/closure_vs_scipy.py [--fixel PATH] [-n N] [--seed S]
        python3 bench/closure_vs_scipy.py --smoke
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

try:
    import numpy as np
    import scipy
    from scipy.optimize import linprog
    from scipy.spatial import ConvexHull
    from scipy.spatial import QhullError
except ImportError as exc:  # pragma: no cover - depends on the machine
    sys.stderr.write(
        f"closure_vs_scipy.py needs numpy and scipy ({exc}).\n"
        "Install them for the benchmark only:  pip install -r bench/requirements.txt\n"
        "(or: pip install numpy scipy). fixel itself does not depend on Python.\n"
    )
    sys.exit(2)

# fixel's tolerance on the margin (fixel-core real.rs: Tol::margin = 10 eps^(2/3)).
FIXEL_MARGIN_TOL = 10 * 3.666852862501036e-11

# cos, sin of 2 pi / k as fixel-core contact.rs ROOTS writes them out.
_ROOTS = {
    3: (-0.5, 0.8660254037844386),
    4: (0.0, 1.0),
    5: (0.30901699437494745, 0.9510565162951535),
    6: (0.5, 0.8660254037844386),
    7: (0.6234898018587336, 0.7818314824680298),
    8: (math.sqrt(0.5), math.sqrt(0.5)),
    9: (0.766044443118978, 0.6427876096865393),
    10: (0.8090169943749475, 0.5877852522924731),
    11: (0.8412535328311812, 0.5406408174555976),
    12: (0.8660254037844386, 0.5),
    13: (0.8854560256532099, 0.4647231720437685),
    14: (0.9009688679024191, 0.4338837391175581),
    15: (0.9135454576426009, 0.40673664307580015),
    16: (0.9238795325112867, 0.3826834323650898),
}


# --------------------------------------------------------------------------
# Random grasps
# --------------------------------------------------------------------------


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _perturb(n: np.ndarray, s: float, rng: np.random.Generator) -> np.ndarray:
    """Tilts unit normals n (..., d) by a random tangential vector of size ~s."""
    g = rng.normal(size=n.shape)
    g -= (g * n).sum(-1, keepdims=True) * n
    return _unit(n + s * g)


def sample_contacts(
    kind: str, shape: str, count: int, m: int, s: float, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """`count` grasps of `m` contacts: points p and inward unit normals n."""
    d = 2 if kind == "planar" else 3
    u = _unit(rng.normal(size=(count, m, d)))  # uniform on the unit sphere / circle
    if shape == "sphere":
        p = u
        n = -u
    elif shape == "ellipsoid":
        axes = rng.uniform(0.5, 1.5, size=(count, 1, d))
        p = u * axes
        n = -_unit(p / axes**2)  # inward normal of sum (x_k / a_k)^2 = 1
    elif shape == "box":
        half = rng.uniform(0.5, 1.5, size=(count, 1, d))
        face = rng.integers(0, d, size=(count, m))
        sign = rng.choice([-1.0, 1.0], size=(count, m))
        q = rng.uniform(-1.0, 1.0, size=(count, m, d))
        idx = np.arange(d)[None, None, :] == face[..., None]
        q = np.where(idx, sign[..., None], q)
        p = q * half
        n = np.where(idx, -sign[..., None], 0.0)
    else:
        raise ValueError(shape)
    return p, _perturb(n, s, rng)


def tangent_basis(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """fixel-core contact.rs tangent_basis: t1 = unit(a x n), a the axis of n's smallest |component|."""
    ax, ay, az = abs(n[0]), abs(n[1]), abs(n[2])
    if ax <= ay and ax <= az:
        a = np.array([1.0, 0.0, 0.0])
    elif ay <= az:
        a = np.array([0.0, 1.0, 0.0])
    else:
        a = np.array([0.0, 0.0, 1.0])
    t1 = np.cross(a, n)
    t1 = t1 / math.sqrt(float(t1 @ t1))
    return t1, np.cross(n, t1)


def tangent_angles(k: int) -> list[tuple[float, float]]:
    """fixel-core contact.rs tangent_angle: (cos 2 pi j/k, sin 2 pi j/k) by repeated rotation."""
    c, s = _ROOTS[k]
    out = []
    x, y = 1.0, 0.0
    for _ in range(k):
        out.append((x, y))
        x, y = x * c - y * s, x * s + y * c
    return out


def wrench_matrix(p: np.ndarray, n: np.ndarray, mu: float, edges: int, torsion: float = 0.0) -> np.ndarray:
    """G (dim x m) as fixel-core wrench.rs builds it (reference origin, L = 1);
    with `torsion` > 0 (soft fingers) each contact adds [n; p x n +- torsion n]."""
    cols = []
    if p.shape[1] == 2:
        for (px, py), (nx, ny) in zip(p, n):
            fs = [(nx, ny)]
            if mu > 0:
                tx, ty = -ny, nx
                fs = [(nx + mu * tx, ny + mu * ty), (nx - mu * tx, ny - mu * ty)]
            for fx, fy in fs:
                cols.append([fx, fy, px * fy - py * fx])
    else:
        angles = tangent_angles(edges) if mu > 0 else []
        for pi, ni in zip(p, n):
            if mu > 0:
                t1, t2 = tangent_basis(ni)
                fs = [ni + mu * (ca * t1 + sa * t2) for ca, sa in angles]
            else:
                fs = [ni]
            for f in fs:
                cols.append(np.concatenate([f, np.cross(pi, f)]))
            if torsion > 0:
                for s in (1.0, -1.0):
                    cols.append(np.concatenate([ni, np.cross(pi, ni) + s * torsion * ni]))
    return np.array(cols, dtype=float).T


def barycentric_margin(g: np.ndarray) -> float | None:
    """For m = dim + 1 wrenches: the unique lambda with G lambda = 0, sum = 1; t* = min lambda."""
    d, m = g.shape
    if m != d + 1:
        return None
    a = np.vstack([g, np.ones((1, m))])
    b = np.zeros(m)
    b[-1] = 1.0
    try:
        lam = np.linalg.solve(a, b)
    except np.linalg.LinAlgError:
        return None
    return float(lam.min())


def make_batch(args: argparse.Namespace, rng: np.random.Generator):
    """Grasps (p, n) plus their wrench matrices, with about `closed_fraction` form closed.

    When m = dim + 1 (7 frictionless contacts in 3-D, 4 in the plane) a
    random grasp is form closed with probability 1/64 (3-D, Wendel), so
    candidates are drawn in bulk and split by the closed-form barycentric
    test into closed / not closed, filling both quotas. Otherwise grasps
    are taken as drawn.
    """
    d = 2 if args.kind == "planar" else 3
    dim = 3 if d == 2 else 6
    mu = args.mu if args.kind == "friction" else 0.0
    simplex = mu == 0 and args.contacts == dim + 1
    if not simplex or args.closed_fraction is None:
        p, n = sample_contacts(args.kind, args.shape, args.n, args.contacts, args.perturb, rng)
        return [(p[i], n[i]) for i in range(args.n)], mu
    want_closed = int(round(args.closed_fraction * args.n))
    closed, other = [], []
    rounds = 0
    while len(closed) < want_closed or len(other) < args.n - want_closed:
        rounds += 1
        if rounds > 10000:
            raise RuntimeError("could not draw enough closed grasps; lower --closed-fraction")
        p, n = sample_contacts(args.kind, args.shape, 8192, args.contacts, args.perturb, rng)
        if d == 2:
            tq = (p[..., 0] * n[..., 1] - p[..., 1] * n[..., 0])[..., None]
        else:
            tq = np.cross(p, n)
        w = np.concatenate([n, tq], axis=2)
        a = np.concatenate([w.transpose(0, 2, 1), np.ones((len(w), 1, args.contacts))], axis=1)
        b = np.zeros((len(w), args.contacts))
        b[:, -1] = 1.0
        lam = np.linalg.solve(a, b[..., None])[..., 0]
        tmin = lam.min(axis=1)
        for i in range(len(w)):
            if tmin[i] > 0 and len(closed) < want_closed:
                closed.append((p[i], n[i]))
            elif tmin[i] <= 0 and len(other) < args.n - want_closed:
                other.append((p[i], n[i]))
    grasps = closed + other
    order = rng.permutation(len(grasps))
    return [grasps[i] for i in order], mu


def grasp_json(p: np.ndarray, n: np.ndarray, mu: float, edges: int, torsion: float = 0.0) -> str:
    obj = {"contacts": [{"p": [float(x) for x in pi], "n": [float(x) for x in ni]} for pi, ni in zip(p, n)]}
    if mu > 0 and torsion > 0:
        obj["model"] = {"soft_finger": {"mu": mu, "edges": edges, "torsion": torsion}}
    elif mu > 0:
        obj["model"] = {"coulomb": {"mu": mu, "edges": edges}}
    return json.dumps(obj, separators=(",", ":"))


# --------------------------------------------------------------------------
# The scipy side
# --------------------------------------------------------------------------


def margin_lp(g: np.ndarray):
    """fixel's margin LP in standard form: variables mu_1..mu_m >= 0, t >= 0."""
    d, m = g.shape
    a_eq = np.zeros((d + 1, m + 1))
    a_eq[:d, :m] = g
    a_eq[:d, m] = g.sum(axis=1)
    a_eq[d, :m] = 1.0
    a_eq[d, m] = m
    b_eq = np.zeros(d + 1)
    b_eq[d] = 1.0
    c = np.zeros(m + 1)
    c[m] = -1.0
    return c, a_eq, b_eq


def signed_margin(g: np.ndarray) -> float:
    """max t s.t. G lambda = 0, sum lambda = 1, lambda >= t with t and lambda free (untimed).

    Negative when 0 is outside conv G: used only to place a disagreement
    relative to the closure boundary."""
    d, m = g.shape
    c = np.zeros(m + 1)
    c[m] = -1.0
    a_eq = np.zeros((d + 1, m + 1))
    a_eq[:d, :m] = g
    a_eq[d, :m] = 1.0
    b_eq = np.zeros(d + 1)
    b_eq[d] = 1.0
    a_ub = np.hstack([-np.eye(m), np.ones((m, 1))])
    r = linprog(c, A_ub=a_ub, b_ub=np.zeros(m), A_eq=a_eq, b_eq=b_eq,
                bounds=[(None, None)] * (m + 1), method="highs")
    return float(-r.fun) if r.status == 0 else float("-inf")


def qhull_epsilon(g: np.ndarray) -> float:
    """The Dex-Net / GraspIt qhull epsilon (L1 GWS = conv of the wrenches)."""
    try:
        hull = ConvexHull(g.T)
    except (QhullError, ValueError):
        return 0.0  # degenerate (lower-dimensional) wrench set: no form closure
    off = hull.equations[:, -1]  # unit normals; facet: normal . x + offset = 0
    if np.all(off < 0.0):
        return float(-off.max())
    return 0.0


# --------------------------------------------------------------------------
# Running fixel
# --------------------------------------------------------------------------


def _child_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def run_fixel(fixel: str, batch: Path, extra: list[str], out: Path) -> tuple[float, float]:
    """Runs fixel once: (wall seconds of the whole process, its user + system CPU seconds)."""
    cmd = [fixel, "closure", "--batch", str(batch), "--json", *extra]
    with open(out, "wb") as f:
        c0 = _child_cpu()
        t0 = time.perf_counter()
        r = subprocess.run(cmd, stdout=f, stderr=subprocess.PIPE)
        dt = time.perf_counter() - t0
        dc = _child_cpu() - c0
    if r.returncode != 0:
        sys.stderr.write(f"fixel failed (exit {r.returncode}): {' '.join(cmd)}\n{r.stderr.decode()}\n")
        sys.exit(1)
    return dt, dc


def median_run(fixel: str, batch: Path, extra: list[str], out: Path, repeat: int) -> tuple[float, float]:
    runs = [run_fixel(fixel, batch, extra, out) for _ in range(repeat)]
    return statistics.median(r[0] for r in runs), statistics.median(r[1] for r in runs)


def read_fixel(out: Path, n: int) -> list[dict]:
    rows = [json.loads(line) for line in out.read_text().splitlines() if line.strip()]
    if len(rows) != n:
        sys.stderr.write(f"fixel wrote {len(rows)} results for {n} grasps\n")
        sys.exit(1)
    for k, r in enumerate(rows):
        if "error" in r:
            sys.stderr.write(f"fixel could not analyse grasp {k + 1}: {r['error']}\n")
            sys.exit(1)
    return rows


def machine_info() -> dict:
    model = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    env = {k: os.environ[k] for k in
           ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
           if k in os.environ}
    return {
        "nproc": os.cpu_count(),
        "cpu": model,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "env": env,
        "load": os.getloadavg() if hasattr(os, "getloadavg") else None,
    }


# --------------------------------------------------------------------------
# Main
# --------------------------------------------------------------------------


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fixel", default="target/release/fixel", help="fixel binary (default target/release/fixel)")
    ap.add_argument("-n", "--n", type=int, default=2000, help="number of grasps (default 2000)")
    ap.add_argument("--seed", type=int, default=1, help="random seed (default 1)")
    ap.add_argument("--smoke", action="store_true", help="quick check: N=50, one fixel repeat")
    ap.add_argument("--kind", choices=["frictionless", "planar", "friction"], default="frictionless",
                    help="3-D frictionless (default), planar frictionless, or 3-D Coulomb")
    ap.add_argument("--shape", choices=["sphere", "ellipsoid", "box"], default="sphere",
                    help="where contact points lie (default the unit sphere)")
    ap.add_argument("--contacts", type=int, default=None,
                    help="contacts per grasp (default 7; 4 for --kind friction)")
    ap.add_argument("--perturb", type=float, default=0.5,
                    help="tilt of the normals away from the surface normal (default 0.5)")
    ap.add_argument("--closed-fraction", type=float, default=0.75,
                    help="target fraction of form-closed grasps when m = dim+1 (default 0.75)")
    ap.add_argument("--mu", type=float, default=0.5, help="friction coefficient for --kind friction")
    ap.add_argument("--edges", type=int, default=4, help="cone edges for --kind friction (default 4)")
    ap.add_argument("--torsion", type=float, default=0.0,
                    help="with --kind friction: soft fingers with this torsional friction length (default 0: Coulomb)")
    ap.add_argument("--repeat", type=int, default=5,
                    help="rounds: fixel runs per mode (the median is reported), scipy timed on 1/repeat of the batch in each (default 5)")
    ap.add_argument("--band", type=float, default=1e-7,
                    help="|t*| at most this is the closure boundary band (default 1e-7)")
    ap.add_argument("--keep", metavar="DIR", help="keep the batch, fixel outputs and disagreements in DIR")
    ap.add_argument("--min-linprog-ratio", type=float, default=None,
                    help="exit 1 unless linprog/fixel per check is at least this")
    ap.add_argument("--min-qhull-ratio", type=float, default=None,
                    help="exit 1 unless qhull/fixel per check is at least this")
    ap.add_argument("--ratio-basis", choices=["wall", "cpu"], default="wall",
                    help="which times --min-*-ratio compare (default wall)")
    args = ap.parse_args(argv)
    if args.smoke:
        args.n = 50
        args.repeat = 1
    if args.contacts is None:
        args.contacts = 4 if args.kind == "friction" else 7
    if args.kind == "friction" and args.edges not in _ROOTS:
        ap.error("--edges must lie in 3..=16")
    if args.closed_fraction is not None and not 0.0 <= args.closed_fraction <= 1.0:
        ap.error("--closed-fraction must lie in [0, 1]")
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    fixel = args.fixel
    if not os.access(fixel, os.X_OK):
        sys.stderr.write(
            f"fixel binary not found at {fixel}: build it with `cargo build --release -p fixel-host` "
            "and pass --fixel PATH\n")
        return 2
    rng = np.random.default_rng(args.seed)
    grasps, mu = make_batch(args, rng)
    mats = [wrench_matrix(p, n, mu, args.edges, args.torsion) for p, n in grasps]

    tmp_ctx = tempfile.TemporaryDirectory(prefix="fixel-bench-")
    work = Path(args.keep) if args.keep else Path(tmp_ctx.name)
    work.mkdir(parents=True, exist_ok=True)
    batch = work / "batch.jsonl"
    lines = [grasp_json(p, n, mu, args.edges, args.torsion) for p, n in grasps]
    batch.write_text("\n".join(lines) + "\n")
    one = work / "one.jsonl"
    one.write_text(lines[0] + "\n")

    # ---- timing, interleaved. A shared machine drifts by tens of percent
    # from minute to minute, so fixel and scipy are timed in alternation:
    # each of --repeat rounds runs every fixel mode once (the whole process,
    # on the whole batch) and then times linprog and qhull on the next
    # 1/--repeat of the batch. fixel's figure is the median of its rounds,
    # scipy's the sum over all grasps; both span the same minutes.
    out_full, out_noeps, out_one = work / "fixel.jsonl", work / "fixel-no-epsilon.jsonl", work / "one.out"
    out_thr1 = work / "fixel-one-thread.jsonl"
    # like for like: fixel computing only what each scipy call computes
    out_cl, out_ep = work / "fixel-only-closure.jsonl", work / "fixel-only-epsilon.jsonl"
    modes = {
        "full": ([], out_full),
        "noeps": (["--no-epsilon"], out_noeps),
        "thr1": (["--threads", "1"], out_thr1),
        "cl": (["--only", "closure"], out_cl),
        "cl1": (["--only", "closure", "--threads", "1"], out_cl),
        "ep": (["--only", "epsilon"], out_ep),
        "ep1": (["--only", "epsilon", "--threads", "1"], out_ep),
    }
    runs: dict[str, list[tuple[float, float]]] = {k: [] for k in modes}
    lps = [margin_lp(g) for g in mats]
    lp_res: list = [None] * len(mats)
    q_eps: list = [None] * len(mats)
    t_lp = c_lp = t_q = c_q = 0.0
    run_fixel(fixel, batch, [], out_full)  # warm the page cache
    for part in np.array_split(np.arange(len(mats)), args.repeat):
        for k, (extra, out) in modes.items():
            runs[k].append(run_fixel(fixel, batch, extra, out))
        for i in part:
            c, a_eq, b_eq = lps[i]
            c0, t0 = time.process_time(), time.perf_counter()
            r = linprog(c, A_eq=a_eq, b_eq=b_eq, bounds=(0, None), method="highs")
            t_lp += time.perf_counter() - t0
            c_lp += time.process_time() - c0
            lp_res[i] = r
        for i in part:
            c0, t0 = time.process_time(), time.perf_counter()
            e = qhull_epsilon(mats[i])
            t_q += time.perf_counter() - t0
            c_q += time.process_time() - c0
            q_eps[i] = e

    def median_of(k: str) -> tuple[float, float]:
        return statistics.median(r[0] for r in runs[k]), statistics.median(r[1] for r in runs[k])

    t_full, c_full = median_of("full")
    t_noeps, c_noeps = median_of("noeps")
    t_thr1, c_thr1 = median_of("thr1")
    t_cl, c_cl = median_of("cl")
    t_cl1, c_cl1 = median_of("cl1")
    t_ep, c_ep = median_of("ep")
    t_ep1, c_ep1 = median_of("ep1")
    t_start, c_start = median_run(fixel, one, [], out_one, max(args.repeat, 3))
    # The outputs of the last round (every round writes the same bytes).
    fx = read_fixel(out_full, len(grasps))
    fx_noeps = read_fixel(out_noeps, len(grasps))
    fx_cl = read_fixel(out_cl, len(grasps))
    fx_ep = read_fixel(out_ep, len(grasps))

    # ---- agreement
    n_grasps = len(grasps)
    bad, boundary = [], []
    n_form = n_lp_closed = n_bary_bad = 0
    worst_margin = worst_eps = 0.0
    for k in range(n_grasps):
        f, f2, r, g = fx[k], fx_noeps[k], lp_res[k], mats[k]
        rank = int(np.linalg.matrix_rank(g))
        dim = g.shape[0]
        if r.status == 0:
            t_lp_k = float(r.x[-1])
        elif r.status == 2:
            t_lp_k = None  # infeasible: 0 not in conv G
        else:
            bad.append((k, f"linprog status {r.status}: {r.message}"))
            continue
        lp_form = t_lp_k is not None and t_lp_k > 1e-9 and rank == dim
        n_lp_closed += lp_form
        n_form += f["closure"] == "form"
        problems = []
        if (f["closure"] == "form") != lp_form:
            problems.append(f"verdict: fixel {f['closure']}, linprog t*={t_lp_k}")
        fm = f["margin"]
        if (fm is None) != (t_lp_k is None):
            problems.append(f"margin: fixel {fm}, linprog {'infeasible' if t_lp_k is None else t_lp_k}")
        elif fm is not None:
            worst_margin = max(worst_margin, abs(fm - t_lp_k))
            if abs(fm - t_lp_k) > 1e-6:
                problems.append(f"margin: fixel {fm!r}, linprog {t_lp_k!r}")
        if f2["closure"] != f["closure"] or f2["margin"] != f["margin"]:
            problems.append("--no-epsilon changed the verdict or margin")
        if fx_cl[k]["closure"] != f["closure"] or fx_cl[k]["margin"] != f["margin"]:
            problems.append("--only closure changed the verdict or margin")
        if fx_ep[k]["epsilon"] != f["epsilon"]:
            problems.append("--only epsilon changed epsilon")
        fe, qe = f["epsilon"], q_eps[k]
        if fe is None:
            problems.append(f"epsilon: fixel null ({f['warnings']}), qhull {qe!r}")
        else:
            err = abs(fe - qe) / max(abs(qe), 1e-300) if qe != 0 else abs(fe)
            if qe != 0 or fe != 0:
                worst_eps = max(worst_eps, err)
            if (qe == 0) != (fe == 0) or (qe != 0 and err > 1e-6):
                problems.append(f"epsilon: fixel {fe!r}, qhull {qe!r}")
        tb = barycentric_margin(g)
        if tb is not None and t_lp_k is not None and tb > 0 and abs(tb - t_lp_k) > 1e-6:
            n_bary_bad += 1  # linprog vs closed form: a scipy problem, reported only
        if problems:
            ts = tb if tb is not None else signed_margin(g)
            (boundary if abs(ts) <= args.band else bad).append((k, "; ".join(problems) + f" (signed t*={ts:.3e})"))

    # ---- report
    info = machine_info()
    us = lambda t: t / n_grasps * 1e6  # noqa: E731
    per_full, per_noeps, per_lp, per_q = us(t_full), us(t_noeps), us(t_lp), us(t_q)
    cpu_full, cpu_noeps, cpu_lp, cpu_q = us(c_full), us(c_noeps), us(c_lp), us(c_q)
    print(f"fixel closure --batch vs scipy  (kind {args.kind}, shape {args.shape}, "
          f"{args.contacts} contacts, {mats[0].shape[1]} wrenches in {mats[0].shape[0]}-D"
          + (f", mu {mu}, {args.edges} edges" if mu > 0 else "") + ")")
    print(f"N = {n_grasps}, seed = {args.seed}, form closed: fixel {n_form}, linprog {n_lp_closed}")
    load = info["load"]
    print(f"machine: {info['nproc']} cpus, {info['cpu']}, load average "
          + (" ".join(f"{x:.2f}" for x in load) if load else "unknown"))
    if load and info["nproc"] and load[0] > info["nproc"]:
        print("  note: the load exceeds the cpu count; wall times are inflated, CPU times much less so")
    print(f"python {info['python']}, numpy {info['numpy']}, scipy {info['scipy']}; "
          f"env: {info['env'] if info['env'] else 'no OPENBLAS_*/OMP_*/MKL_* variables set'}")
    print(f"fixel: {fixel} (median of {args.repeat} runs; whole process: start-up + JSON in/out + analysis)")
    print(f"timing interleaved: {args.repeat} rounds, each running every fixel mode once on the whole batch, "
          f"then linprog and qhull on 1/{args.repeat} of it")
    print(f"fixel start-up + one grasp: {t_start * 1e3:.2f} ms wall, {c_start * 1e3:.2f} ms CPU "
          "(included in the fixel figures)")
    print("scipy: only the library call is timed (G and the LP arrays are built beforehand)")
    print()
    print(f"{'method':<40}{'wall ms':>10}{'wall us/chk':>13}{'CPU us/chk':>12}{'ratio wall':>12}{'ratio CPU':>11}")
    per = lambda t: t / n_grasps * 1e6  # noqa: E731
    rows = [
        ("fixel closure --batch (full report)", t_full, per_full, cpu_full),
        ("fixel (full report) --threads 1", t_thr1, per(t_thr1), per(c_thr1)),
        ("fixel --no-epsilon", t_noeps, per_noeps, cpu_noeps),
        ("fixel --only closure", t_cl, per(t_cl), per(c_cl)),
        ("fixel --only closure --threads 1", t_cl1, per(t_cl1), per(c_cl1)),
        ("fixel --only epsilon", t_ep, per(t_ep), per(c_ep)),
        ("fixel --only epsilon --threads 1", t_ep1, per(t_ep1), per(c_ep1)),
        ("scipy linprog(method='highs'), same LP", t_lp, per_lp, cpu_lp),
        ("scipy ConvexHull (qhull) epsilon", t_q, per_q, cpu_q),
    ]
    for name, tot, pw, pc in rows:
        print(f"{name:<40}{tot * 1e3:>10.1f}{pw:>13.2f}{pc:>12.2f}{pw / per_full:>12.1f}{pc / cpu_full:>11.1f}")
    print("ratio = time per check / fixel (full report, default threads) time per check")
    print()
    print("targets: scipy time per check / fixel time per check (same batch, same run)")
    print(f"{'comparison':<52}{'wall':>8}{'CPU':>8}{'need':>7}  met?")
    targets = [
        ("linprog / fixel full report", per_lp, cpu_lp, per_full, cpu_full, 1000),
        ("linprog / fixel full report --threads 1", per_lp, cpu_lp, per(t_thr1), per(c_thr1), 1000),
        ("linprog / fixel --only closure (like for like)", per_lp, cpu_lp, per(t_cl), per(c_cl), 1000),
        ("linprog / fixel --only closure --threads 1", per_lp, cpu_lp, per(t_cl1), per(c_cl1), 1000),
        ("qhull / fixel full report", per_q, cpu_q, per_full, cpu_full, 20),
        ("qhull / fixel full report --threads 1", per_q, cpu_q, per(t_thr1), per(c_thr1), 20),
        ("qhull / fixel --only epsilon (like for like)", per_q, cpu_q, per(t_ep), per(c_ep), 20),
        ("qhull / fixel --only epsilon --threads 1", per_q, cpu_q, per(t_ep1), per(c_ep1), 20),
    ]
    for name, sw, sc, fw, fc, need in targets:
        rw, rc = sw / fw, sc / fc
        met = {(True, True): "wall and CPU", (True, False): "wall only",
               (False, True): "CPU only", (False, False): "no"}[(rw >= need, rc >= need)]
        print(f"{name:<52}{rw:>8.1f}{rc:>8.1f}{need:>7}  {met}")
    print()
    print(f"agreement: worst |margin - linprog t*| = {worst_margin:.2e}, worst epsilon rel. error = {worst_eps:.2e}")
    if n_bary_bad:
        print(f"note: linprog t* differs from the closed-form barycentric t* on {n_bary_bad} grasps")
    print(f"disagreements: {len(bad)} outside the boundary band, {len(boundary)} within |t*| <= {args.band:g}")
    for title, rows in (("outside band", bad), ("within band", boundary)):
        for k, why in rows[:5]:
            print(f"  [{title}] grasp {k + 1} (line {k + 1} of the batch): {why}")
            print(f"    {lines[k]}")
    if args.keep and (bad or boundary):
        with open(work / "disagreements.jsonl", "w") as f:
            for k, why in bad + boundary:
                f.write(json.dumps({"line": k + 1, "why": why, "grasp": json.loads(lines[k])}) + "\n")
    status = 0
    if bad:
        print("FAIL: fixel and scipy disagree outside the boundary band")
        status = 1
    if args.ratio_basis == "cpu":
        lp_ratio, q_ratio = cpu_lp / cpu_full, cpu_q / cpu_full
    else:
        lp_ratio, q_ratio = per_lp / per_full, per_q / per_full
    if args.min_linprog_ratio is not None:
        ok = lp_ratio >= args.min_linprog_ratio
        print(f"{'PASS' if ok else 'FAIL'}: linprog/fixel ({args.ratio_basis}) {lp_ratio:.1f}x (need >= {args.min_linprog_ratio:g}x)")
        status = status or (0 if ok else 1)
    if args.min_qhull_ratio is not None:
        ok = q_ratio >= args.min_qhull_ratio
        print(f"{'PASS' if ok else 'FAIL'}: qhull/fixel ({args.ratio_basis}) {q_ratio:.1f}x (need >= {args.min_qhull_ratio:g}x)")
        status = status or (0 if ok else 1)
    tmp_ctx.cleanup()
    return status


if __name__ == "__main__":
    sys.exit(main())
