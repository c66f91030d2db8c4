"""Batches against single grasps and against the CLI's batch path: the same
numbers, bit for bit, for frictionless, Coulomb and soft contacts, planar and
spatial, raw wrenches, and both normal conventions."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import fixel
from conftest import cli_lines


def unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


# Form-closed grasps of a cube and a square (examples/grasps), to perturb.
CUBE_P = [[-1, 0.5, -0.4], [1, 0.4, 0.2], [-0.1, -1, 0], [0.2, 1, -0.6], [-0.4, 1, -0.7], [0.2, 0.7, -1], [0.7, -0.5, 1]]
CUBE_N = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]
SQUARE_P = [[-1, 0.5], [1, -0.5], [0.5, -1], [-0.5, 1]]
SQUARE_N = [[1, 0], [-1, 0], [0, 1], [0, -1]]


def grasps(n: int, m: int, d: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Closed grasps (the cube's, the square's, or m contacts spread on a
    sphere or circle with inward normals) with normals tilted by random
    amounts up to 0.8: a mix of closed and open grasps."""
    rng = np.random.default_rng(seed)
    if (m, d) == (7, 3) or (m, d) == (4, 2):
        base_p, base_n = (CUBE_P, CUBE_N) if d == 3 else (SQUARE_P, SQUARE_N)
        p = np.tile(np.array(base_p, dtype=float), (n, 1, 1))
        normals = np.tile(np.array(base_n, dtype=float), (n, 1, 1))
    else:
        p = unit(rng.normal(size=(n, m, d)))
        normals = -p
    tilt = rng.uniform(0, 0.8, size=(n, 1, 1))
    return p, unit(normals + tilt * rng.normal(size=(n, m, d)))


MODELS = [
    ("frictionless", 7, 3),
    ("frictionless", 4, 2),
    (fixel.coulomb(0.5, edges=6), 4, 3),
    (fixel.coulomb(0.3), 3, 2),
    (fixel.soft_finger(0.5, 0.02, edges=4), 3, 3),
    (fixel.soft_patch(0.4, 0.01, edges=4, axis=[1, 0, 0]), 3, 3),
]


def same(a: float | None, b: float | None) -> bool:
    return (a is None and b is None) or (a is not None and b is not None and a == b)


def as_dicts(b: fixel.ClosureBatch) -> list[dict]:
    return b.to_dicts()


@pytest.mark.parametrize("model,m,d", MODELS, ids=lambda x: json.dumps(x) if isinstance(x, (dict, str)) else str(x))
def test_batch_rows_are_the_single_reports(model, m, d) -> None:
    p, n = grasps(60, m, d, seed=m * 10 + d)
    batch = fixel.closure(p, n, model=model)
    assert len(batch) == 60 and batch.direction.shape == (60, 3 if d == 2 else 6)
    closed = 0
    for i, row in enumerate(batch.to_dicts()):
        r = fixel.closure(p[i], n[i], model=model)
        for k in ("closure", "rank", "margin", "epsilon", "epsilon_direction", "sigma_min"):
            assert row[k] == getattr(r, k), (i, k, row[k], getattr(r, k))
        closed += r.closure == "form"
    assert 0 < closed < 60, "the family must hold both closed and open grasps"


@pytest.mark.parametrize("model,m,d", MODELS[:4], ids=lambda x: json.dumps(x) if isinstance(x, (dict, str)) else str(x))
def test_batch_is_the_cli_batch(tmp_path, model, m, d) -> None:
    p, n = grasps(200, m, d, seed=7 + m)
    lines = [json.dumps({"contacts": [{"p": a, "n": b} for a, b in zip(pi.tolist(), ni.tolist())], "model": model}) for pi, ni in zip(p, n)]
    f = tmp_path / "batch.jsonl"
    f.write_text("\n".join(lines) + "\n")
    for only, flags in ((None, []), ("closure", ["--only", "closure"]), ("epsilon", ["--only", "epsilon"])):
        want = cli_lines("closure", "--batch", f, "--json", *flags)
        got = fixel.closure(p, n, model=model, only=only).to_dicts()
        for i, (g, w) in enumerate(zip(got, want)):
            for k, v in g.items():
                assert same(v, w[k]) if not isinstance(v, list) else v == w[k], (only, i, k, v, w[k])


def test_wrench_batches_are_the_single_reports() -> None:
    rng = np.random.default_rng(3)
    w = rng.normal(size=(40, 8, 6))
    b = fixel.closure(wrenches=w)
    for i, row in enumerate(b.to_dicts()):
        r = fixel.closure(wrenches=w[i])
        assert (row["closure"], row["margin"], row["epsilon"]) == (r.closure, r.margin, r.epsilon)


def test_outward_normals_and_threads_change_nothing_but_the_sign() -> None:
    p, n = grasps(300, 7, 3, seed=5)
    a = fixel.closure(p, n, threads=1)
    b = fixel.closure(p, -n, outward_normals=True, threads=2)
    c = fixel.closure(p, n, threads=7)
    for x in (b, c):
        np.testing.assert_array_equal(a.verdict_code, x.verdict_code)
        np.testing.assert_array_equal(a.margin, x.margin)
        np.testing.assert_array_equal(a.epsilon, x.epsilon)
        np.testing.assert_array_equal(a.direction, x.direction)


def test_only_computes_a_part_of_the_report() -> None:
    p, n = grasps(50, 7, 3, seed=9)
    full = fixel.closure(p, n)
    c = fixel.closure(p, n, only="closure")
    e = fixel.closure(p, n, only="epsilon")
    np.testing.assert_array_equal(c.verdict_code, full.verdict_code)
    np.testing.assert_array_equal(c.margin, full.margin)
    assert np.isnan(c.epsilon).all() and np.isnan(c.sigma_min).all()
    np.testing.assert_array_equal(e.epsilon, full.epsilon)
    assert (e.verdict_code == -1).all() and list(e.verdict[:2]) == ["", ""]


def test_a_known_grasp_has_its_hand_computed_numbers() -> None:
    """Four frictionless contacts on the square [-1, 1]^2, two on each
    opposite pair of faces, offset by 1/2: form closed, margin 1/4 (equal
    forces, by symmetry), rank 3."""
    p = np.array([[-1, 0.5], [1, -0.5], [0.5, -1], [-0.5, 1]], dtype=float)
    n = np.array([[1, 0], [-1, 0], [0, 1], [0, -1]], dtype=float)
    r = fixel.closure(p, n)
    assert r.closure == "form" and r.rank == 3
    assert math.isclose(r.margin, 0.25, rel_tol=1e-12)
    b = fixel.closure(p[None], n[None])
    assert b.verdict[0] == "form" and b.margin[0] == r.margin and b.epsilon[0] == r.epsilon
