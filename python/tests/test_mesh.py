"""3-D parts on meshes: ``fixel.grasp`` and ``fixel.design_mesh`` give the
CLI's reports, and the CLI's messages for bad input."""

from __future__ import annotations

import pytest

import fixel

from conftest import EXAMPLES, cli_error, cli_json

MESHES = EXAMPLES / "meshes"


@pytest.mark.parametrize(
    "mesh, args, kw",
    [
        ("box.stl", [], {}),
        ("torus.stl", ["--samples", "30", "--trials", "5", "--seed", "4"], dict(samples=30, trials=5, seed=4)),
        ("cylinder.stl", ["--fingers", "3", "--samples", "10", "--mu", "0.6"], dict(fingers=3, samples=10, mu=0.6)),
        ("sphere.obj", ["--contact", "soft-finger", "--samples", "15", "--robust-epsilon", "--axis", "1,0,0"],
         dict(contact="soft-finger", samples=15, robust_epsilon=True, axis=(1, 0, 0))),
    ],
)
def test_grasp_is_the_cli_report(mesh: str, args: list, kw: dict) -> None:
    path = MESHES / mesh
    got = fixel.grasp(path, **kw)
    want = cli_json("grasp", str(path), "--quiet", *args)
    assert got.to_dict() == want
    assert fixel.GraspReport.field_names() == list(want.keys())
    assert got.found == len(got.grasps) > 0


def test_design_mesh_is_the_cli_report() -> None:
    for mesh, args, kw in [
        ("chamfered_box.stl", [], {}),
        ("box.stl", [], {}),
        ("chamfered_box.stl", ["--sites", "sample", "--site-count", "30", "--seed", "2", "--load", "0,0,-1,0,0,0"],
         dict(sites="sample", site_count=30, seed=2, loads=[[0, 0, -1, 0, 0, 0]])),
    ]:
        path = MESHES / mesh
        want = cli_json("design", str(path), *args)
        got = fixel.design_mesh(path, **kw)
        assert got.to_dict() == want
        names = fixel.MeshDesignReport.field_names()
        # a design not found has none of the design's own fields
        keys = list(want.keys())
        assert names == keys if want["found"] else [n for n in names if n in want] == keys
    assert fixel.design_mesh(MESHES / "chamfered_box.stl").found


def test_bad_meshes_and_options_give_the_cli_messages(tmp_path) -> None:
    bad = tmp_path / "open.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\n")
    with pytest.raises(fixel.InputError) as e:
        fixel.grasp(bad)
    assert str(e.value) == cli_error("grasp", str(bad))
    with pytest.raises(fixel.InputError) as e:
        fixel.grasp(MESHES / "box.stl", fingers=5)
    assert str(e.value) == cli_error("grasp", str(MESHES / "box.stl"), "--fingers", "5")
    with pytest.raises(fixel.InputError, match="units"):
        fixel.grasp(MESHES / "box.stl", units="ft")
    with pytest.raises(fixel.InputError, match="contact"):
        fixel.grasp(MESHES / "box.stl", contact="glue")
    with pytest.raises(fixel.InputError, match="6 numbers"):
        fixel.design_mesh(MESHES / "box.stl", loads=[[1, 2]])


def test_design_on_regions_is_the_cli_report(tmp_path) -> None:
    import json

    regions = [
        {"point": [0, 0, -15], "radius": 30, "role": "locator", "sites": 4},
        {"point": [0, -25, 0], "radius": 25, "role": "locator", "sites": 3},
        {"point": [-40, 0, 0], "radius": 15, "role": "locator", "sites": 2},
        {"point": [36, 21, 11], "radius": 4, "role": "clamp", "sites": 2},
    ]
    f = tmp_path / "regions.json"
    f.write_text(json.dumps(regions))
    path = MESHES / "chamfered_box.stl"
    want = cli_json("design", str(path), "--regions", str(f))
    got = fixel.design_mesh(path, regions=regions)
    assert got.to_dict() == want
    assert got.found and got.layout == "regions"
