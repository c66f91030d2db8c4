"""Bad input raises InputError (a ValueError) with the CLI's message; fixel's
own failures would be InternalError. Nothing is silently accepted."""

from __future__ import annotations

import json

import numpy as np
import pytest

import fixel
from conftest import EXAMPLES, cli_error


def test_a_file_error_is_the_cli_message(tmp_path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"contacts": [{"p": [0, 0], "n": [2, 0]}, {"p": [1, 0], "n": [-1, 0]}]}))
    want = cli_error("closure", bad)
    with pytest.raises(fixel.InputError) as e:
        fixel.analyse(bad)
    assert str(e.value) == want
    typo = tmp_path / "typo.json"
    typo.write_text(json.dumps({"contacts": [{"p": [0, 0], "n": [1, 0]}], "modle": "frictionless"}))
    with pytest.raises(fixel.InputError) as e:
        fixel.analyse(typo)
    assert str(e.value) == cli_error("closure", typo)
    with pytest.raises(fixel.InputError) as e:
        fixel.vgrip(tmp_path / "missing.json")
    assert str(e.value) == cli_error("vgrip", tmp_path / "missing.json")


def test_a_dict_error_names_the_field() -> None:
    with pytest.raises(fixel.InputError, match=r"contacts\[1\]\.n.*not a unit vector"):
        fixel.analyse({"contacts": [{"p": [0, 0], "n": [1, 0]}, {"p": [1, 0], "n": [-3, 0]}]})
    with pytest.raises(fixel.InputError, match="unknown field"):
        fixel.analyse({"contacts": [{"p": [0, 0], "n": [1, 0]}], "torque_scal": 2})
    with pytest.raises(fixel.InputError, match="field `material`"):
        fixel.deform({"outer": [[0, 0], [1, 0], [1, 1], [0, 1]], "material": {"youngs_modulus": -1}})
    with pytest.raises(ValueError):  # InputError is a ValueError
        fixel.regions({"curve": {"ellipse": {"a": 1.0, "b": 0.6}}}, edges=[0, 1, 2, 3])


def test_array_errors_name_the_grasp() -> None:
    p = np.zeros((3, 2, 3))
    n = np.tile(np.array([1.0, 0, 0]), (3, 2, 1))
    n[2, 1] = [0, 0, 0]
    with pytest.raises(fixel.InputError, match=r"grasp 2: field `contacts\[1\]\.n`: the normal has zero length"):
        fixel.closure(p, n)
    n[2, 1] = [np.nan, 0, 0]
    with pytest.raises(fixel.InputError, match="grasp 2"):
        fixel.closure(p, n)
    with pytest.raises(fixel.InputError, match="same shape"):
        fixel.closure(p, n[:, :1])
    with pytest.raises(fixel.InputError, match="2 or 3 numbers"):
        fixel.closure(np.zeros((2, 3, 4)), np.ones((2, 3, 4)))
    with pytest.raises(fixel.InputError, match="not one of closure, epsilon"):
        fixel.closure(p[:2], n[:2], only="margin")
    with pytest.raises(fixel.InputError, match="field `model`"):
        fixel.closure(p[:2], n[:2], model={"coulomb": {"mu": 0.5, "edgez": 4}})
    with pytest.raises(fixel.InputError, match="not an array of numbers"):
        fixel.closure([["a"]], [["b"]])
    with pytest.raises(fixel.InputError, match="2 or 3 numbers"):
        fixel.closure(np.zeros((2, 3, 0)), np.zeros((2, 3, 0)))
    with pytest.raises(fixel.InputError, match="1 to 6"):
        fixel.closure(wrenches=np.zeros((2, 3, 7)))
    for t in (0, 257):
        with pytest.raises(fixel.InputError, match=r"threads: must be 1\.\.=256"):
            fixel.closure(p[:2], n[:2], threads=t)


def test_an_empty_batch_is_empty() -> None:
    b = fixel.closure(np.zeros((0, 4, 2)), np.zeros((0, 4, 2)))
    assert len(b) == 0 and b.direction.shape == (0, 3)


def test_a_grasp_with_no_contact_is_refused() -> None:
    with pytest.raises(fixel.InputError, match="at least one contact"):
        fixel.closure(np.zeros((2, 0, 3)), np.zeros((2, 0, 3)))


def test_options_are_checked() -> None:
    part = EXAMPLES / "parts" / "foam_block.json"
    with pytest.raises(fixel.InputError, match="max_memory"):
        fixel.deform(part, max_memory=-1)
    with pytest.raises(fixel.InputError, match="graph"):
        fixel.deform(part, graph="six")
    with pytest.raises(fixel.InputError, match="method"):
        fixel.vgrip(EXAMPLES / "parts" / "vgrip_star.toml", method="fast")
    with pytest.raises(fixel.InputError, match="expected a file path or a dict"):
        fixel.analyse(42)  # type: ignore[arg-type]
    with pytest.raises(fixel.InputError, match="too large|needs about"):
        fixel.deform(part, size=0.01, max_memory=0.01)
