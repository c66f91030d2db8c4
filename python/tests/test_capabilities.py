"""Every capability in process against the CLI's ``--json`` on the same input:
the report's ``to_dict()`` is the CLI's JSON object (times aside), a dict
input gives the report of its file, and a part from numpy arrays the report
of the part file it equals."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

import fixel
from conftest import EXAMPLES, cli, cli_json

# Wall-clock fields: the only ones that differ between two runs.
TIMES = {"times", "seconds"}


def untimed(d: dict) -> dict:
    return {k: v for k, v in d.items() if k not in TIMES}


def fields_of(path: Path) -> dict:
    text = path.read_text()
    return tomllib.loads(text) if path.suffix == ".toml" else json.loads(text)


GRASPS = sorted((EXAMPLES / "grasps").iterdir())


@pytest.mark.parametrize("path", GRASPS, ids=lambda p: p.name)
def test_analyse_is_the_cli_report(path: Path) -> None:
    r = fixel.analyse(path)
    assert isinstance(r, fixel.ClosureReport)
    assert r.to_dict() == cli_json("closure", path)
    assert fixel.analyse(fields_of(path)).to_dict() == r.to_dict()
    assert r.closure == r.to_dict()["closure"] and r.margin == r.to_dict()["margin"]


@pytest.mark.parametrize("path", GRASPS, ids=lambda p: p.name)
def test_wrench_matrix_is_the_cli_matrix(path: Path) -> None:
    rows = json.loads(cli("closure", path, "--wrenches").stdout)["wrenches"]
    np.testing.assert_array_equal(fixel.wrench_matrix(path), np.array(rows))


@pytest.mark.parametrize("path", sorted((EXAMPLES / "elastic").iterdir()), ids=lambda p: p.name)
def test_elastic_is_the_cli_report(path: Path) -> None:
    r = fixel.elastic(path)
    assert r.to_dict() == cli_json("elastic", path)
    assert fixel.elastic(fields_of(path)).to_dict() == r.to_dict()


@pytest.mark.parametrize("path", sorted((EXAMPLES / "design").iterdir()), ids=lambda p: p.name)
def test_design_is_the_cli_report(path: Path) -> None:
    r = fixel.design(path)
    assert r.to_dict() == cli_json("design", path)
    assert fixel.design(fields_of(path)).to_dict() == r.to_dict()


REGION_PARTS = ["ellipse.json", "trefoil.json", "superellipse.toml", "hexagon.json", "spline.json"]


@pytest.mark.parametrize("name", REGION_PARTS)
def test_regions_is_the_cli_report(name: str) -> None:
    path = EXAMPLES / "parts" / name
    r = fixel.regions(path)
    assert r.to_dict() == cli_json("regions", path)
    assert fixel.regions(fields_of(path)).to_dict() == r.to_dict()


def test_regions_options_are_the_cli_options() -> None:
    path = EXAMPLES / "parts" / "ellipse.json"
    r = fixel.regions(path, maximize=True, budget=5000)
    assert r.to_dict() == cli_json("regions", path, "--maximize", "--budget", "5000")
    hexagon = EXAMPLES / "parts" / "hexagon.json"
    r = fixel.regions(hexagon, edges=[0, 1, 3, 4])
    assert r.to_dict() == cli_json("regions", hexagon, "--edges", "0,1,3,4")


VGRIP_PARTS = ["vgrip_star.toml", "vgrip_bracket.json", "vgrip_two_holes.json", "c_shape.json"]


@pytest.mark.parametrize("name", VGRIP_PARTS)
def test_vgrip_is_the_cli_report(name: str) -> None:
    path = EXAMPLES / "parts" / name
    r = fixel.vgrip(path)
    assert r.to_dict() == cli_json("vgrip", path)
    assert fixel.vgrip(fields_of(path)).to_dict() == r.to_dict()
    assert fixel.vgrip(path, jaw_radius=0.01, method="brute").to_dict() == cli_json(
        "vgrip", path, "--jaw-radius", "0.01", "--method", "brute"
    )


def test_deform_is_the_cli_report() -> None:
    path = EXAMPLES / "parts" / "foam_block.json"
    r = fixel.deform(path, pair=[2, 5, 12, 5], at=[9.5, 9.8], curve=10)
    want = cli_json("deform", path, "--pair", "2,5,12,5", "--at", "9.5,9.8", "--curve", "10")
    assert untimed(r.to_dict()) == untimed(want)
    assert r.verdict == "closure" and r.sigma_opt == want["sigma_opt"]
    again = fixel.deform(fields_of(path), pair=[2, 5, 12, 5], at=[9.5, 9.8], curve=10)
    assert untimed(again.to_dict()) == untimed(want)


def test_deform_all_pairs_is_the_cli_report() -> None:
    path = EXAMPLES / "parts" / "foam_block.json"
    r = fixel.deform(path, samples=64, max_exact=8, size=1.0)
    want = cli_json("deform", path, "--samples", "64", "--max-exact", "8", "--size", "1.0")
    assert untimed(r.to_dict()) == untimed(want)


def test_unilateral_is_the_cli_report() -> None:
    path = EXAMPLES / "parts" / "sheet_small_bracket.json"
    r = fixel.unilateral(path)
    want = cli_json("unilateral", path, "--quiet")
    assert untimed(r.to_dict()) == untimed(want)
    assert untimed(fixel.unilateral(fields_of(path)).to_dict()) == untimed(want)


def test_a_part_from_arrays_is_its_part_file() -> None:
    path = EXAMPLES / "parts" / "plate_with_hole.json"
    f = json.loads(path.read_text())
    p = fixel.part(np.array(f["outer"]), [np.array(h) for h in f["holes"]], material=f["material"], mesh=f["mesh"])
    want = cli_json("vgrip", path)
    assert fixel.vgrip(p).to_dict() == want
    outer, holes, r = fixel.read_polygon(path)
    np.testing.assert_array_equal(outer, np.array(f["outer"], dtype=float))
    assert len(holes) == 1 and r is None
    assert fixel.vgrip(fixel.part(outer, holes)).to_dict() == want


def test_report_fields_are_the_cli_fields() -> None:
    """A field the CLI gains must be a field of the dataclass too."""
    cases = [
        (fixel.ClosureReport, cli_json("closure", EXAMPLES / "grasps" / "cube_seven_frictionless.json")),
        (fixel.ElasticReport, cli_json("elastic", EXAMPLES / "elastic" / "planar4.json")),
        (fixel.DesignReport, cli_json("design", EXAMPLES / "design" / "box.json")),
        (fixel.RegionsReport, cli_json("regions", EXAMPLES / "parts" / "ellipse.json")),
        (fixel.VGripReport, cli_json("vgrip", EXAMPLES / "parts" / "vgrip_star.toml")),
        (fixel.UnilateralReport, cli_json("unilateral", EXAMPLES / "parts" / "sheet_small_bracket.json", "--quiet")),
        (fixel.DeformReport, cli_json("deform", EXAMPLES / "parts" / "foam_block.json", "--pair", "2,5,12,5")),
    ]
    for cls, d in cases:
        assert cls.field_names() == list(d.keys()), cls.__name__
