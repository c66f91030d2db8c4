"""Type stubs of the native module ``fixel._fixel`` (pyo3). Reports are the
JSON text of the CLI's ``--json``; ``fixel`` parses them into dataclasses."""

from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

VERSION: str

class InputError(ValueError):
    """Bad input (the CLI's exit code 2); the message is the CLI's."""

class InternalError(RuntimeError):
    """fixel failed on a valid input (the CLI's exit code 1)."""

_Path = Union[str, PathLike[str]]
_Source = Union[_Path, Mapping[str, Any]]

def closure_batch(
    *,
    points: Optional[np.ndarray] = ...,
    normals: Optional[np.ndarray] = ...,
    wrenches: Optional[np.ndarray] = ...,
    model: Optional[Union[str, Mapping[str, Any]]] = ...,
    torque_scale: Optional[float] = ...,
    reference_point: Optional[Sequence[float]] = ...,
    normalize: bool = ...,
    outward_normals: bool = ...,
    only: Optional[str] = ...,
    epsilon: bool = ...,
    epsilon_budget: int = ...,
    threads: Optional[int] = ...,
) -> Dict[str, np.ndarray]:
    """N grasps (arrays (N, m, d), float64, C-contiguous) -> arrays ``verdict``
    (int8: -1 not computed, 0 none, 1 relative, 2 form), ``rank``, ``margin``,
    ``epsilon``, ``sigma_min`` (NaN: not computed or null), ``direction`` (N, n)."""

def wrench_matrix(grasp: _Source, *, normalize: bool = ..., outward_normals: bool = ...) -> List[List[float]]: ...
def analyse_grasp(
    grasp: _Source, *, normalize: bool = ..., epsilon: bool = ..., epsilon_budget: int = ..., outward_normals: bool = ...
) -> str: ...
def elastic(grasp: _Source, *, normalize: bool = ...) -> str: ...
def design(problem: _Source, *, normalize: bool = ...) -> str: ...
def deform(
    part: _Source,
    *,
    pair: Optional[Sequence[float]] = ...,
    at: Optional[Sequence[float]] = ...,
    curve: int = ...,
    samples: int = ...,
    max_exact: int = ...,
    expanding: bool = ...,
    graph: str = ...,
    pad: Optional[float] = ...,
    strain_radius: Optional[float] = ...,
    size: Optional[float] = ...,
    refine: bool = ...,
    max_memory: Optional[float] = ...,
    per_pair: bool = ...,
    converge: Optional[int] = ...,
) -> str: ...
def regions(
    part: _Source,
    *,
    start: Optional[Tuple[float, float]] = ...,
    half_width: Optional[float] = ...,
    maximize: bool = ...,
    budget: int = ...,
    edges: Optional[Sequence[int]] = ...,
) -> str: ...
def vgrip(part: _Source, *, jaw_radius: Optional[float] = ..., method: str = ..., layer: Optional[str] = ...) -> str: ...
def unilateral(
    sheet: _Source,
    *,
    max_supports: Optional[int] = ...,
    branching: Optional[int] = ...,
    max_nodes: Optional[int] = ...,
    max_memory: Optional[float] = ...,
) -> str: ...
def read_polygon(path: _Path, *, layer: Optional[str] = ...) -> Tuple[List[List[float]], List[List[List[float]]], Optional[float]]: ...
def read_mesh(path: _Path) -> Tuple[List[List[float]], List[List[int]]]: ...
class Catalog:
    """A catalog read and checked once (every part file read)."""

    def __init__(self, path: _Path) -> None: ...
    def __len__(self) -> int: ...
    def parts(self) -> List[Tuple[int, str, str]]:
        """``(id, name, planner)`` in catalog order."""
    def plan(self, index: int) -> str:
        """The JSON row of ``fixel plan`` for the part at ``index``."""
    def plan_all(self, *, threads: Optional[int] = ...) -> List[str]:
        """Every part's JSON row, on ``threads`` threads (default: all cores)."""
def grasp_mesh(
    mesh: str,
    *,
    units: str = ...,
    fingers: Optional[int] = ...,
    samples: Optional[int] = ...,
    attempts: Optional[int] = ...,
    contact: Optional[str] = ...,
    mu: Optional[float] = ...,
    edges: Optional[int] = ...,
    radius: Optional[float] = ...,
    torsion: Optional[float] = ...,
    axis: Optional[Tuple[float, float, float]] = ...,
    max_width: Optional[float] = ...,
    torque_scale: Optional[float] = ...,
    trials: Optional[int] = ...,
    position_sigma: Optional[float] = ...,
    rotation_sigma: Optional[float] = ...,
    mu_sigma: Optional[float] = ...,
    robust_epsilon: bool = ...,
    seed: Optional[int] = ...,
    threads: Optional[int] = ...,
    top: Optional[int] = ...,
) -> str: ...
def design_mesh(
    mesh: str,
    *,
    units: str = ...,
    sites: str = ...,
    site_count: int = ...,
    seed: int = ...,
    loads: Optional[List[List[float]]] = ...,
    clamp_force: Optional[float] = ...,
    supports: Optional[int] = ...,
    regions: Optional[str] = ...,
) -> str: ...
