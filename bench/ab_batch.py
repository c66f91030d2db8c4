#!/usr/bin/env python3
"""Compare fixel binaries on one batch, runs alternated, in one session.

On a shared machine absolute times drift by 15 % from minute to minute, so a
before/after comparison is only meaningful when both binaries run in turn
on the same input. This script runs `BIN closure --batch FILE --json ARGS`
for every binary and every mode, round after round (so drift hits all
alike), sends the output to a file (as `closure_vs_scipy.py` does), and
prints the minimum and median wall and CPU (user + system of the child,
all threads) per configuration, with the median ratio to the first binary.
It also checks that every binary writes the same bytes for each mode.

Usage:
    python3 bench/ab_batch.py --batch FILE [--runs 21] OLD NEW [...]
    python3 bench/ab_batch.py --batch FILE --mode "--only closure" \
        --mode "--only closure --threads 1" target-old/fixel target/release/fixel

A batch file comes from `closure_vs_scipy.py --keep DIR` (DIR/batch.jsonl).
"""

from __future__ import annotations

import argparse
import hashlib
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DEFAULT_MODES = ["", "--threads 1", "--only closure", "--only closure --threads 1",
                 "--only epsilon", "--only epsilon --threads 1"]


def run_once(binary: str, batch: str, mode: str, out: Path) -> tuple[float, float, str]:
    """One run: wall ms, CPU ms and the SHA-256 of what it wrote."""
    cmd = [binary, "closure", "--batch", batch, "--json", *mode.split()]
    with open(out, "wb") as f:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t = time.perf_counter()
        r = subprocess.run(cmd, stdout=f, stderr=subprocess.DEVNULL)
        wall = time.perf_counter() - t
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode not in (0, 2):
        sys.exit(f"{' '.join(cmd)} exited with {r.returncode}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    digest = hashlib.sha256(out.read_bytes()).hexdigest()
    return wall * 1e3, cpu * 1e3, digest


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("binaries", nargs="+", help="fixel binaries; the first is the baseline")
    ap.add_argument("--batch", required=True, help="JSON-lines batch of grasps")
    ap.add_argument("--runs", type=int, default=21, help="rounds (default 21)")
    ap.add_argument("--mode", action="append",
                    help="extra arguments of one configuration (repeatable; "
                         "default: full, --only closure, --only epsilon, each also --threads 1)")
    a = ap.parse_args()
    modes = a.mode or DEFAULT_MODES
    for b in a.binaries:
        if not Path(b).is_file():
            sys.exit(f"no such binary: {b}")
    times: dict[tuple[int, str], tuple[list[float], list[float]]] = {
        (i, m): ([], []) for i in range(len(a.binaries)) for m in modes}
    digests: dict[str, set[str]] = {m: set() for m in modes}
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "out.jsonl"
        for _ in range(a.runs):
            for m in modes:
                for i, b in enumerate(a.binaries):
                    w, c, h = run_once(b, a.batch, m, out)
                    times[(i, m)][0].append(w)
                    times[(i, m)][1].append(c)
                    digests[m].add(h)
    print(f"{a.runs} rounds on {a.batch}; ms per run (min / median), ratio = median / first binary's")
    print(f"{'mode':30s} {'binary':32s} {'wall min':>9s} {'wall med':>9s} {'ratio':>6s}"
          f" {'CPU min':>9s} {'CPU med':>9s} {'ratio':>6s}")
    for m in modes:
        base_w = statistics.median(times[(0, m)][0])
        base_c = statistics.median(times[(0, m)][1])
        for i, b in enumerate(a.binaries):
            ws, cs = times[(i, m)]
            mw, mc = statistics.median(ws), statistics.median(cs)
            print(f"{(m or 'full report'):30s} {b[-32:]:32s} {min(ws):9.1f} {mw:9.1f}"
                  f" {mw / base_w:6.2f} {min(cs):9.1f} {mc:9.1f} {mc / base_c:6.2f}")
    differ = [m or "full report" for m in modes if len(digests[m]) > 1]
    if differ:
        print(f"OUTPUT DIFFERS between the binaries for: {', '.join(differ)}")
        return 1
    print("output: the same bytes from every binary, in every mode")
    return 0


if __name__ == "__main__":
    sys.exit(main())
