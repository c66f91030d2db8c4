"""Nothing leaks across many calls: the resident set stays flat after a
warm-up, for single grasps, batches, failures and reports."""

from __future__ import annotations

import numpy as np
import pytest

import fixel
from conftest import EXAMPLES


def rss_mb() -> float:
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    import os

    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def calls(k: int) -> None:
    rng = np.random.default_rng(k)
    p = rng.normal(size=(2000, 7, 3))
    n = rng.normal(size=(2000, 7, 3))
    n /= np.linalg.norm(n, axis=2, keepdims=True)
    fixel.closure(p, n)
    for i in range(200):
        fixel.closure(p[i], n[i])
    try:
        fixel.closure(p[:3], np.zeros((3, 7, 3)))
    except fixel.InputError:
        pass
    fixel.vgrip(EXAMPLES / "parts" / "vgrip_star.toml")


def test_many_calls_do_not_grow_the_process() -> None:
    for k in range(3):
        calls(k)
    before = rss_mb()
    for k in range(30):
        calls(k)
    grown = rss_mb() - before
    # 30 rounds of 2,200 analyses: a leak of even 100 bytes a call would be 6.6 MB.
    assert grown < 4.0, f"resident set grew {grown:.1f} MB"
