"""Parts from CAD files: a DXF drawing made with ezdxf (an outline with a
bulge arc, a hole, and a dimension layer that must be left out) and a Gmsh
mesh, read in process and by the CLI, with the same results."""

from __future__ import annotations

import json

import ezdxf
import numpy as np

import fixel
from conftest import cli_json


def test_a_dxf_drawing_is_the_cli_part(tmp_path) -> None:
    doc = ezdxf.new("R2010")
    msp = doc.modelspace()
    # a 60 x 30 plate with a V-notch on top, a rounded corner and a bore
    outline = [(0, 0, 0), (60, 0, 0), (60, 30, 0), (35, 30, 0), (30, 22, 0), (25, 30, 0), (5, 30, 0.41421356), (0, 25, 0)]
    msp.add_lwpolyline(outline, format="xyb", close=True, dxfattribs={"layer": "OUTLINE"})
    msp.add_circle((45, 12), 4, dxfattribs={"layer": "OUTLINE"})
    msp.add_line((0, -5), (60, -5), dxfattribs={"layer": "DIMENSIONS"})
    path = tmp_path / "plate.dxf"
    doc.saveas(path)
    r = fixel.vgrip(path, layer="OUTLINE", jaw_radius=0.5)
    assert r.to_dict() == cli_json("vgrip", path, "--layer", "OUTLINE", "--jaw-radius", "0.5")
    outer, holes, _ = fixel.read_polygon(path, layer="OUTLINE")
    assert len(holes) == 1 and outer.shape[1] == 2
    # the arc is flattened: more vertices than the drawing's corners
    assert len(outer) > len(outline)
    xs = outer[:, 0]
    assert np.isclose(xs.min(), 0) and np.isclose(xs.max(), 60)


MSH = (
    "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n{n}\n{nodes}$EndNodes\n"
    "$Elements\n{t}\n{tris}$EndElements\n"
)


def grid_msh(nx: int, ny: int, w: float, h: float) -> str:
    nodes, tris = [], []
    for j in range(ny + 1):
        for i in range(nx + 1):
            nodes.append(f"{len(nodes) + 1} {w * i / nx} {h * j / ny} 0\n")
    for j in range(ny):
        for i in range(nx):
            a = j * (nx + 1) + i + 1
            b, c, d = a + 1, a + nx + 2, a + nx + 1
            for tri in ((a, b, c), (a, c, d)):
                tris.append(f"{len(tris) + 1} 2 2 0 1 {tri[0]} {tri[1]} {tri[2]}\n")
    return MSH.format(n=len(nodes), nodes="".join(nodes), t=len(tris), tris="".join(tris))


def test_a_gmsh_mesh_is_the_cli_part(tmp_path) -> None:
    (tmp_path / "block.msh").write_text(grid_msh(20, 10, 14.0, 7.0))
    part = {
        "outer": [[0, 0], [14, 0], [14, 7], [0, 7]],
        "material": {"youngs_modulus": 1.0, "poisson_ratio": 0.3, "thickness": 1.0, "elastic_limit_strain": 0.05},
        "mesh": {"file": "block.msh"},
    }
    path = tmp_path / "block.json"
    path.write_text(json.dumps(part))
    nodes, tris = fixel.read_mesh(tmp_path / "block.msh")
    assert nodes.shape == (21 * 11, 2) and tris.shape == (400, 3)
    r = fixel.deform(path, pair=[0, 3.5, 14, 3.5])
    want = cli_json("deform", path, "--pair", "0,3.5,14,3.5")
    drop = lambda d: {k: v for k, v in d.items() if k != "times"}  # noqa: E731
    assert drop(r.to_dict()) == drop(want)
    # a given mesh cannot be refined: the verdict says so
    assert r.verdict in ("unrefined", "escapes")
    assert r.mesh["nodes"] == 231
