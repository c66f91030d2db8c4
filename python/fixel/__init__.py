"""fixel: will these contacts hold the part, how well, and where should they go?

The library of the ``fixel`` command line, in process: every function calls
the same Rust library function as its subcommand (with the GIL released),
and every report carries the subcommand's ``--json`` fields
(``report.to_dict()`` is that JSON object).

Conventions (as in the CLI): contact normals point *into* the part (pass
``outward_normals=True`` for Dex-Net's and most meshes' outward normals);
planar wrenches are (fx, fy, tz), spatial ones (f, tau); moments are divided
by the torque scale L (``torque_scale``; Dex-Net's ``torque_scaling`` s is
1/L). Units are the input's: fixel never converts them.

Inputs that the CLI reads from a file (grasps, design problems, parts,
sheets) are a path (``str`` or ``os.PathLike``) or a dict of the file's
fields; numpy arrays inside a dict are accepted, and relative paths inside
a dict (a part's ``mesh.file``) start at the working directory. Bad input raises
:class:`InputError` (a ``ValueError``) with the CLI's message; a failure of
fixel itself raises :class:`InternalError` (a ``RuntimeError``).
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _fixel
from ._fixel import InputError, InternalError
from ._reports import (
    ClosureBatch,
    ClosureReport,
    DeformReport,
    DesignReport,
    ElasticReport,
    GraspReport,
    MeshDesignReport,
    RegionsReport,
    Report,
    UnilateralReport,
    VGripReport,
)

__version__ = _fixel.VERSION

__all__ = [
    "InputError",
    "InternalError",
    "Report",
    "ClosureReport",
    "ClosureBatch",
    "ElasticReport",
    "DesignReport",
    "DeformReport",
    "RegionsReport",
    "VGripReport",
    "UnilateralReport",
    "GraspReport",
    "MeshDesignReport",
    "grasp",
    "design_mesh",
    "closure",
    "analyse",
    "wrench_matrix",
    "elastic",
    "design",
    "deform",
    "regions",
    "vgrip",
    "unilateral",
    "frictionless",
    "coulomb",
    "soft_finger",
    "soft_patch",
    "part",
    "material",
    "read_polygon",
    "read_mesh",
    "plan_catalog",
    "catalog_parts",
]

Source = Union[str, "os.PathLike[str]", Mapping[str, Any]]
"""A file path, or a dict of the file's fields."""

Model = Union[str, Mapping[str, Any]]
"""A contact model: ``"frictionless"`` or one of :func:`coulomb`,
:func:`soft_finger`, :func:`soft_patch`."""


# --- contact models ---------------------------------------------------------


def frictionless() -> str:
    """Frictionless point contacts: one wrench per contact."""
    return "frictionless"


def _cone(kind: str, mu: float, edges: int, axis: Optional[Sequence[float]], **extra: float) -> Dict[str, Any]:
    m: Dict[str, Any] = {"mu": float(mu), "edges": int(edges), **{k: float(v) for k, v in extra.items()}}
    if axis is not None:
        m["axis"] = [float(x) for x in axis]
    return {kind: m}


def coulomb(mu: float, edges: int = 8, axis: Optional[Sequence[float]] = None) -> Dict[str, Any]:
    """Coulomb point contacts, the 3-D cone linearised by ``edges`` (3..=16).

    ``axis``: the first cone edge leans along the projection of this
    direction on each tangent plane (Dex-Net's phase is ``[1, 0, 0]``);
    without it, fixel's own tangent basis.
    """
    return _cone("coulomb", mu, edges, axis)


def soft_finger(mu: float, torsion: float, edges: int = 8, axis: Optional[Sequence[float]] = None) -> Dict[str, Any]:
    """Soft fingers (3-D): the cone plus torsion up to ``torsion`` (a length) times the normal force."""
    return _cone("soft_finger", mu, edges, axis, torsion=torsion)


def soft_patch(mu: float, radius: float, edges: int = 8, axis: Optional[Sequence[float]] = None) -> Dict[str, Any]:
    """Dex-Net's soft fingers (3-D): the cone plus the pure moments +-pi r^2 mu n, r = ``radius``."""
    return _cone("soft_patch", mu, edges, axis, radius=radius)


# --- rigid grasps -----------------------------------------------------------


def _plain(x: Any) -> Any:
    """``x`` with numpy arrays and scalars as lists and numbers, paths as strings."""
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, Mapping):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, os.PathLike):
        return os.fspath(x)
    return x


def _source(src: Source) -> Any:
    if isinstance(src, (str, os.PathLike)):
        return src
    if isinstance(src, Mapping):
        return _plain(src)
    raise InputError(f"bad input: expected a file path or a dict of the file's fields, got {type(src).__name__}")


def _array(a: Any, name: str) -> np.ndarray:
    try:
        return np.ascontiguousarray(a, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise InputError(f"bad input: {name}: not an array of numbers ({e})") from None


def closure(
    points: Any = None,
    normals: Any = None,
    *,
    wrenches: Any = None,
    model: Model = "frictionless",
    torque_scale: Optional[float] = None,
    reference_point: Optional[Sequence[float]] = None,
    normalize: bool = False,
    outward_normals: bool = False,
    only: Optional[str] = None,
    epsilon: bool = True,
    epsilon_budget: Optional[int] = None,
    threads: Optional[int] = None,
) -> Union[ClosureReport, ClosureBatch]:
    """Closure and quality of one grasp or a batch (``fixel closure``).

    ``points`` and ``normals`` of shape (m, d) are one grasp of m contacts
    (d = 2 planar, 3 spatial) and give its full :class:`ClosureReport`; of
    shape (N, m, d) they are N grasps and give a :class:`ClosureBatch`,
    computed on ``threads`` threads (default: all cores). ``wrenches`` of
    shape (m, n) or (N, m, n) are raw wrenches instead of contacts.

    ``only="closure"`` computes the closure LP alone (verdict, rank,
    margin), ``only="epsilon"`` the Ferrari-Canny epsilon alone (batches
    only; like for like with a linprog or qhull benchmark).
    """
    if wrenches is not None:
        if points is not None or normals is not None:
            raise InputError("bad input: give `points` and `normals`, or `wrenches`, not both")
        w = _array(wrenches, "wrenches")
        if w.ndim == 2:
            return _single({"wrenches": w.tolist()}, normalize, epsilon, epsilon_budget, only, False)
        if w.ndim != 3:
            raise InputError(f"bad input: wrenches: expected shape (m, n) or (N, m, n), got {w.shape}")
        return _batch(_fixel.closure_batch(wrenches=w, only=only, epsilon=epsilon, threads=threads, **_given(epsilon_budget=epsilon_budget)))
    if points is None or normals is None:
        raise InputError("bad input: give `points` and `normals`, or `wrenches`")
    p, n = _array(points, "points"), _array(normals, "normals")
    if p.shape != n.shape:
        raise InputError(f"bad input: points {p.shape} and normals {n.shape} must have the same shape")
    if p.ndim == 2:
        g: Dict[str, Any] = {
            "contacts": [{"p": pi, "n": ni} for pi, ni in zip(p.tolist(), n.tolist())],
            "model": _plain(model),
        }
        if torque_scale is not None:
            g["torque_scale"] = torque_scale
        if reference_point is not None:
            g["reference_point"] = _plain(reference_point)
        return _single(g, normalize, epsilon, epsilon_budget, only, outward_normals)
    if p.ndim != 3:
        raise InputError(f"bad input: points: expected shape (m, d) or (N, m, d), got {p.shape}")
    return _batch(
        _fixel.closure_batch(
            points=p,
            normals=n,
            model=_plain(model),
            torque_scale=torque_scale,
            reference_point=None if reference_point is None else [float(x) for x in reference_point],
            normalize=normalize,
            outward_normals=outward_normals,
            only=only,
            epsilon=epsilon,
            threads=threads,
            **_given(epsilon_budget=epsilon_budget),
        )
    )


def _single(g: Dict[str, Any], normalize: bool, epsilon: bool, budget: Optional[int], only: Optional[str], outward: bool) -> ClosureReport:
    if only is not None:
        raise InputError("bad input: only= is for batches; a single grasp gets the full report")
    return ClosureReport.from_json(
        _fixel.analyse_grasp(g, normalize=normalize, epsilon=epsilon, outward_normals=outward, **_given(epsilon_budget=budget))
    )


def _batch(d: Dict[str, Any]) -> ClosureBatch:
    return ClosureBatch(
        verdict_code=d["verdict"],
        rank=d["rank"],
        margin=d["margin"],
        epsilon=d["epsilon"],
        sigma_min=d["sigma_min"],
        direction=d["direction"],
    )


def _given(**kw: Any) -> Dict[str, Any]:
    """The keyword arguments that were given (None: the library's default)."""
    return {k: v for k, v in kw.items() if v is not None}


def analyse(
    grasp: Source,
    *,
    normalize: bool = False,
    epsilon: bool = True,
    epsilon_budget: Optional[int] = None,
    outward_normals: bool = False,
) -> ClosureReport:
    """``fixel closure FILE --json``: the full report of a grasp file or dict
    (``contacts`` with ``model``, ``torque_scale``, ``reference_point``, or raw ``wrenches``)."""
    return ClosureReport.from_json(
        _fixel.analyse_grasp(
            _source(grasp), normalize=normalize, epsilon=epsilon, outward_normals=outward_normals, **_given(epsilon_budget=epsilon_budget)
        )
    )


def wrench_matrix(grasp: Source, *, normalize: bool = False, outward_normals: bool = False) -> np.ndarray:
    """``fixel closure --wrenches``: the (m, n) wrench matrix fixel analyses
    (one row per wrench, torques divided by the torque scale)."""
    return np.array(_fixel.wrench_matrix(_source(grasp), normalize=normalize, outward_normals=outward_normals), dtype=np.float64)


# --- elastic grasps and fixtures ---------------------------------------------


def elastic(grasp: Source, *, normalize: bool = False) -> ElasticReport:
    """``fixel elastic``: stiffness, effective forces, preload, tolerable
    motions and allowable loads of an elastic grasp (a grasp plus
    ``stiffness``, ``preload``, ...; see the CLI's input format)."""
    return ElasticReport.from_json(_fixel.elastic(_source(grasp), normalize=normalize))


def design(problem: Source, *, normalize: bool = False) -> DesignReport:
    """``fixel design``: locators, clamp and supports from candidate sites."""
    return DesignReport.from_json(_fixel.design(_source(problem), normalize=normalize))


# --- 3-D parts on meshes --------------------------------------------------------


def grasp(
    mesh: Union[str, os.PathLike],
    *,
    units: str = "mm",
    fingers: Optional[int] = None,
    samples: Optional[int] = None,
    attempts: Optional[int] = None,
    contact: Optional[str] = None,
    mu: Optional[float] = None,
    edges: Optional[int] = None,
    radius: Optional[float] = None,
    torsion: Optional[float] = None,
    axis: Optional[Sequence[float]] = None,
    max_width: Optional[float] = None,
    torque_scale: Optional[float] = None,
    trials: Optional[int] = None,
    position_sigma: Optional[float] = None,
    rotation_sigma: Optional[float] = None,
    mu_sigma: Optional[float] = None,
    robust_epsilon: bool = False,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    top: Optional[int] = None,
) -> GraspReport:
    """``fixel grasp``: grasps sampled on a closed STL or OBJ mesh (2 fingers:
    antipodal jaws; 3 or 4: contact sets), ranked by Monte Carlo robustness,
    then epsilon. Every option left None takes the CLI's default."""
    return GraspReport.from_json(
        _fixel.grasp_mesh(
            os.fspath(mesh),
            units=units,
            robust_epsilon=robust_epsilon,
            axis=None if axis is None else tuple(float(x) for x in axis),
            **_given(
                fingers=fingers, samples=samples, attempts=attempts, contact=contact, mu=mu,
                edges=edges, radius=radius, torsion=torsion, max_width=max_width,
                torque_scale=torque_scale, trials=trials, position_sigma=position_sigma,
                rotation_sigma=rotation_sigma, mu_sigma=mu_sigma, seed=seed, threads=threads, top=top,
            ),
        )
    )


def design_mesh(
    mesh: Union[str, os.PathLike],
    *,
    units: str = "mm",
    sites: str = "321",
    site_count: int = 40,
    seed: int = 0,
    loads: Optional[Sequence[Sequence[float]]] = None,
    clamp_force: Optional[float] = None,
    supports: Optional[int] = None,
    regions: Optional[Sequence[Mapping[str, Any]]] = None,
) -> MeshDesignReport:
    """``fixel design MESH``: a fixture on a closed mesh, from 3-2-1 datum
    sites on its flat faces (``sites="321"``) or ``site_count`` sites
    sampled over its surface (``sites="sample"``), or on ``regions`` (dicts of
    ``point``, ``radius``, ``role``, ``sites``, as ``--regions`` reads)."""
    return MeshDesignReport.from_json(
        _fixel.design_mesh(
            os.fspath(mesh),
            units=units,
            sites=sites,
            site_count=site_count,
            seed=seed,
            loads=None if loads is None else [[float(x) for x in w] for w in loads],
            **_given(
                clamp_force=clamp_force,
                supports=supports,
                regions=None if regions is None else json.dumps(_plain(list(regions))),
            ),
        )
    )


# --- parts --------------------------------------------------------------------


def material(youngs_modulus: float, poisson_ratio: float, thickness: float, elastic_limit_strain: float) -> Dict[str, float]:
    """A part's material (plane stress): E, nu, thickness, the elastic-limit strain."""
    return {
        "youngs_modulus": float(youngs_modulus),
        "poisson_ratio": float(poisson_ratio),
        "thickness": float(thickness),
        "elastic_limit_strain": float(elastic_limit_strain),
    }


def part(
    outer: Any = None,
    holes: Iterable[Any] = (),
    *,
    curve: Optional[Mapping[str, Any]] = None,
    material: Optional[Mapping[str, float]] = None,
    mesh: Optional[Mapping[str, Any]] = None,
    jaw_radius: Optional[float] = None,
) -> Dict[str, Any]:
    """A part from numpy arrays: the dict of a part file.

    ``outer``: (k, 2) vertices, or (k, 3) with a bulge per vertex (the
    piece to the next vertex is then a circular arc); ``holes``: loops like
    ``outer`` or ``{"circle": [cx, cy, r]}``; ``curve``: a smooth boundary
    instead of ``outer``; ``mesh``: e.g. ``{"size": 1.0}``.
    """
    d: Dict[str, Any] = {"holes": [_plain(h) for h in holes]}
    if outer is not None:
        d["outer"] = _plain(np.asarray(outer, dtype=np.float64))
    for k, v in (("curve", curve), ("material", material), ("mesh", mesh), ("jaw_radius", jaw_radius)):
        if v is not None:
            d[k] = _plain(v)
    return d


def read_polygon(path: Union[str, "os.PathLike[str]"], *, layer: Optional[str] = None) -> Tuple[np.ndarray, List[np.ndarray], Optional[float]]:
    """A part's polygon from a part file or a DXF drawing (the entities of
    ``layer``; arcs flattened): ``(outer (k, 2), holes, jaw_radius)``."""
    outer, holes, r = _fixel.read_polygon(path, layer=layer)
    return np.array(outer, dtype=np.float64), [np.array(h, dtype=np.float64) for h in holes], r


def read_mesh(path: Union[str, "os.PathLike[str]"]) -> Tuple[np.ndarray, np.ndarray]:
    """A triangle mesh from a Gmsh ``.msh`` file: ``(nodes (k, 2), triangles (t, 3))``."""
    nodes, tris = _fixel.read_mesh(path)
    return np.array(nodes, dtype=np.float64).reshape(-1, 2), np.array(tris, dtype=np.int64).reshape(-1, 3)


# --- deformable parts, regions, v-grips, sheets ---------------------------------


def deform(
    part: Source,
    *,
    pair: Optional[Sequence[float]] = None,
    at: Optional[Sequence[float]] = None,
    curve: Optional[int] = None,
    samples: Optional[int] = None,
    max_exact: Optional[int] = None,
    expanding: bool = False,
    graph: str = "eight",
    pad: Optional[float] = None,
    strain_radius: Optional[float] = None,
    size: Optional[float] = None,
    refine: bool = True,
    max_memory: Optional[float] = None,
    per_pair: bool = False,
    converge: Optional[int] = None,
) -> DeformReport:
    """``fixel deform``: the optimal jaw separation sigma* of a two-jaw grasp
    of a planar elastic part (``pair`` = x0, y0, x1, y1; default: the best
    pair). ``refine`` checks the barrier on a mesh of half the element size;
    ``max_memory`` (GB) refuses a mesh whose model would not fit."""
    return DeformReport.from_json(
        _fixel.deform(
            _source(part),
            pair=None if pair is None else [float(x) for x in pair],
            at=None if at is None else [float(x) for x in at],
            expanding=expanding,
            graph=graph,
            pad=pad,
            strain_radius=strain_radius,
            size=size,
            refine=refine,
            max_memory=max_memory,
            per_pair=per_pair,
            converge=converge,
            **_given(curve=curve, samples=samples, max_exact=max_exact),
        )
    )


def regions(
    part: Source,
    *,
    start: Optional[Tuple[float, float]] = None,
    half_width: Optional[float] = None,
    maximize: bool = False,
    budget: Optional[int] = None,
    edges: Optional[Sequence[int]] = None,
) -> RegionsReport:
    """``fixel regions``: independent regions of four frictionless fingers on
    a curved part (``start``, ``half_width``, ``maximize``) or a polygon (``edges``)."""
    return RegionsReport.from_json(
        _fixel.regions(
            _source(part),
            start=None if start is None else (float(start[0]), float(start[1])),
            half_width=half_width,
            maximize=maximize,
            edges=None if edges is None else [int(e) for e in edges],
            **_given(budget=budget),
        )
    )


def vgrip(part: Source, *, jaw_radius: Optional[float] = None, method: str = "auto", layer: Optional[str] = None) -> VGripReport:
    """``fixel vgrip``: every v-grip of a polygonal part (a part file or dict,
    or a DXF drawing's ``layer``), ranked by orientation sensitivity."""
    return VGripReport.from_json(_fixel.vgrip(_source(part), jaw_radius=jaw_radius, method=method, layer=layer))


def unilateral(
    sheet: Source,
    *,
    max_supports: Optional[int] = None,
    branching: Optional[int] = None,
    max_nodes: Optional[int] = None,
    max_memory: Optional[float] = None,
) -> UnilateralReport:
    """``fixel unilateral``: primary grooved jaws and pushing supports for a sheet part."""
    return UnilateralReport.from_json(
        _fixel.unilateral(_source(sheet), max_supports=max_supports, branching=branching, max_nodes=max_nodes, max_memory=max_memory)
    )


# --- catalogs ---------------------------------------------------------------------


def catalog_parts(catalog: Union[str, "os.PathLike[str]"]) -> List[Tuple[int, str, str]]:
    """The parts of a catalog, in order: ``(id, name, planner)``."""
    return [tuple(x) for x in _fixel.Catalog(catalog).parts()]  # type: ignore[misc]


def plan_catalog(catalog: Union[str, "os.PathLike[str]"], *, threads: Optional[int] = None) -> List[Dict[str, Any]]:
    """``fixel plan CATALOG``: every part planned on this machine's cores;
    one row per part (``id``, ``name``, ``planner``, ``plan``, ``error``).
    For a cluster, see :func:`fixel.distributed.plan_catalog`."""
    import json

    return [json.loads(r) for r in _fixel.Catalog(catalog).plan_all(threads=threads)]
