"""Typed reports: one frozen dataclass per capability, holding the fields of
the CLI's ``--json`` output under the same names (nested values stay plain
dicts and lists). ``to_dict()`` gives the CLI's JSON object back, exactly.
"""

from __future__ import annotations

import copy
import json
from dataclasses import dataclass, field, fields
from typing import Any, Dict, List, Optional, TypeVar

import numpy as np

R = TypeVar("R", bound="Report")


@dataclass(frozen=True)
class Report:
    """Base of the reports: construction from the CLI's JSON, and back."""

    _raw: Dict[str, Any] = field(repr=False, compare=False)

    @classmethod
    def field_names(cls) -> List[str]:
        """The report's JSON fields, in the CLI's order."""
        return [f.name for f in fields(cls) if f.name != "_raw"]

    @classmethod
    def from_json(cls: type[R], text: str) -> R:
        """The report of the JSON text ``fixel <subcommand> --json`` prints."""
        d = json.loads(text)
        return cls(_raw=d, **{k: d.get(k) for k in cls.field_names()})

    def to_dict(self) -> Dict[str, Any]:
        """The CLI's JSON object for this report (a deep copy)."""
        return copy.deepcopy(self._raw)


@dataclass(frozen=True)
class ClosureReport(Report):
    """``fixel closure --json``: closure and quality of one rigid grasp.

    ``closure`` is ``"form"``, ``"relative"`` or ``"none"``; ``margin`` is t*
    of the closure LP (None when 0 is not in the convex hull of the
    wrenches); ``epsilon`` is the Ferrari-Canny epsilon (0 unless form
    closed, None when skipped); torques are divided by ``torque_scale``.
    """

    closure: str = ""
    dim: int = 0
    rank: int = 0
    c_determinate: bool = False
    margin: Optional[float] = None
    forces: Optional[List[float]] = None
    simplex: Optional[bool] = None
    inner_forces: Optional[List[float]] = None
    mmi: Optional[Dict[str, float]] = None
    volume: Optional[float] = None
    epsilon: Optional[float] = None
    epsilon_direction: Optional[List[float]] = None
    sigma_min: Optional[float] = None
    sigma_max: Optional[float] = None
    isotropy: Optional[float] = None
    escape_twist: Optional[List[float]] = None
    wrenches: int = 0
    torque_scale: float = 1.0
    warnings: List[str] = field(default_factory=list)


@dataclass(frozen=True)
class ElasticReport(Report):
    """``fixel elastic --json``: stiffness, forces, tolerable motions, allowable loads."""

    dim: int = 0
    rank: int = 0
    wrenches: int = 0
    axes: Any = None
    stiffness_matrix: Any = None
    compliance: Any = None
    preload: Any = None
    initial_deformation: Any = None
    force_limits: Any = None
    response_rows: Any = None
    effective_forces: Any = None
    total_forces: Any = None
    motion: Any = None
    energy: Any = None
    tested_twist: Any = None
    in_tolerable_motion: Any = None
    tolerable_motion: Any = None
    in_allowable_load: Any = None
    allowable_load: Any = None
    load_capacity: Any = None
    inscribed_radius: Any = None
    d0: Any = None
    d: Any = None
    alp: Any = None
    alp_slice: Any = None
    warnings: List[str] = field(default_factory=list)


@dataclass(frozen=True)
class DesignReport(Report):
    """``fixel design --json``: locators, clamp and supports chosen from candidate sites."""

    found: bool = False
    reason: Optional[str] = None
    dim: int = 0
    locators: Any = None
    locating_score: Any = None
    criterion: Any = None
    locator_sets_scored: Any = None
    locator_sets_skipped: Any = None
    exhaustive: Any = None
    clamp: Any = None
    feasible_clamps: Any = None
    inner_forces: Any = None
    preload: Any = None
    supports: Any = None
    rejected_supports: Any = None
    fixture: Any = None
    closure: Any = None
    c_determinate: Any = None
    stiffness_matrix: Any = None
    loads: Any = None


@dataclass(frozen=True)
class DeformReport(Report):
    """``fixel deform --json``: the optimal jaw separation of a two-jaw grasp.

    ``verdict`` is ``"closure"`` (a barrier that persists on a mesh of half
    the element size), ``"escapes"``, ``"mesh_dependent"`` or
    ``"unrefined"``; ``sigma_opt`` is sigma*, ``quality`` Q(sigma*).
    """

    kind: str = ""
    verdict: str = ""
    graph: str = ""
    refinement: Any = None
    rejected: Any = None
    sigma0: float = 0.0
    stiffness: float = 0.0
    sigma_opt: float = 0.0
    quality: float = 0.0
    u_a: float = 0.0
    u_l: float = 0.0
    sigma_l: float = 0.0
    s_max: float = 0.0
    pair: Any = None
    at: Any = None
    curve: Any = None
    sampled: Any = None
    exact_pieces: int = 0
    all_pairs: Any = None
    mesh: Any = None
    pad: Optional[float] = None
    strain_radius: Optional[float] = None
    per_pair: Any = None
    convergence: Any = None
    times: Any = None
    warnings: List[str] = field(default_factory=list)


@dataclass(frozen=True)
class RegionsReport(Report):
    """``fixel regions --json``: independent regions of four frictionless fingers."""

    kind: str = ""
    shape: str = ""
    convex: bool = False
    antipodal: Any = None
    fc_cells: Any = None
    start: Any = None
    start_form_closed: Any = None
    start_margin: Any = None
    limits: Any = None
    critical: Any = None
    p_hk: Any = None
    method: Any = None
    half_width: Any = None
    regions: Any = None
    arc_lengths: Any = None
    certified: Any = None
    certificate: Any = None
    paper_check: Any = None
    swapped: Any = None
    edges: Any = None
    points: Any = None


@dataclass(frozen=True)
class VGripReport(Report):
    """``fixel vgrip --json``: the v-grips of a polygonal part, best first."""

    concave_vertices: Any = None
    jaw_centres: Any = None
    jaw_clear: Any = None
    grips: Any = None
    jaw_radius: float = 0.0
    method: str = ""
    message: Optional[str] = None


@dataclass(frozen=True)
class UnilateralReport(Report):
    """``fixel unilateral --json``: primary jaws and supports for a sheet part."""

    primary: Any = None
    primaries: Any = None
    supports: Any = None
    reactions: Any = None
    max_deflection: float = 0.0
    max_ratio: float = 0.0
    tolerance_at_max: Any = None
    tolerance_met: bool = False
    minimal: Any = None
    tree: Any = None
    message: Optional[str] = None
    mesh: Any = None
    sites: Any = None
    seconds: float = 0.0
    loads: Any = None
    refinement: Any = None
    converged: Any = None


@dataclass(frozen=True)
class GraspReport(Report):
    """``fixel grasp MESH --json``: grasps sampled on a mesh, best first.

    Each entry of ``grasps`` holds ``rank``, ``attempt``, ``contacts``
    (``p``, inward ``n``), ``jaw`` (``axis``, ``width``; 2 fingers),
    ``closure``, ``margin``, ``epsilon``, ``robustness`` (the fraction of
    Monte Carlo trials that close) and ``robust_epsilon``.
    """

    mesh: Any = None
    fingers: int = 0
    model: Any = None
    torque_scale: float = 0.0
    max_width: Optional[float] = None
    uncertainty: Any = None
    seed: int = 0
    samples: int = 0
    attempts: int = 0
    found: int = 0
    grasps: Any = None


@dataclass(frozen=True)
class MeshDesignReport(DesignReport):
    """``fixel design MESH --json``: a fixture on a mesh: the fields of
    :class:`DesignReport` (indices into ``candidates``), then the mesh, the
    layout (``"3-2-1"`` or ``"sampled"``), the datum faces and the sites."""

    mesh: Any = None
    layout: str = ""
    datums: Any = None
    candidates: Any = None


VERDICTS = np.array(["none", "relative", "form"])


@dataclass(frozen=True)
class ClosureBatch:
    """Closure and quality of N grasps, one array entry per grasp.

    A number that was not computed (``only=``) or has no value is NaN;
    ``verdict_code`` is -1 (not computed), 0 (none), 1 (relative), 2 (form).
    ``direction`` is the unit normal of the nearest wrench-space facet
    (zeros unless epsilon > 0), shape (N, n).
    """

    verdict_code: np.ndarray
    rank: np.ndarray
    margin: np.ndarray
    epsilon: np.ndarray
    sigma_min: np.ndarray
    direction: np.ndarray

    @property
    def verdict(self) -> np.ndarray:
        """``"form"``, ``"relative"``, ``"none"`` (``""`` where not computed)."""
        out = np.full(len(self.verdict_code), "", dtype=VERDICTS.dtype)
        ok = self.verdict_code >= 0
        out[ok] = VERDICTS[self.verdict_code[ok]]
        return out

    @property
    def closed(self) -> np.ndarray:
        """Form closure, per grasp."""
        return self.verdict_code == 2

    def __len__(self) -> int:
        return len(self.verdict_code)

    def to_dicts(self) -> List[Dict[str, Any]]:
        """Per grasp, the fields of ``fixel closure --json`` this batch holds
        (``closure``, ``rank``, ``margin``, ``epsilon``, ``epsilon_direction``,
        ``sigma_min``), None where not computed or null."""
        out = []
        for i in range(len(self)):
            code = int(self.verdict_code[i])
            eps = _num(self.epsilon[i])
            out.append(
                {
                    "closure": None if code < 0 else str(VERDICTS[code]),
                    "rank": None if code < 0 else int(self.rank[i]),
                    "margin": _num(self.margin[i]),
                    "epsilon": eps,
                    "epsilon_direction": self.direction[i].tolist()
                    if eps is not None and eps > 0
                    else None,
                    "sigma_min": _num(self.sigma_min[i]),
                }
            )
        return out


def _num(x: float) -> Optional[float]:
    return None if np.isnan(x) else float(x)
