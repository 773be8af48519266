"""Type stubs of the native extension grasp._grasp (see docs/python.md)."""

import os
from typing import Any, Dict, List, Literal, Mapping, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

_ArrayLike = npt.ArrayLike
_FloatArray = npt.NDArray[np.float64]
_IntArray = npt.NDArray[np.int64]
_Formulation = Literal["auto", "reduced", "full-space", "full_space", "structured"]
_WarmStart = Union[Literal["auto", "on", "off"], bool, None]
_Status = Literal["optimal", "infeasible", "rank_deficient", "not_converged", "unverified", "error"]

__all__ = [
    "SpecError",
    "GRASP_TOL",
    "BOUNDS_TOL",
    "Grasp",
    "Solution",
    "Solver",
    "Bounds",
    "solve",
    "bounds",
]

GRASP_TOL: float
BOUNDS_TOL: float

class SpecError(ValueError):
    """Bad grasp input; the message is the CLI's (file, TOML line and column)."""

    path: Optional[str]
    line: Optional[int]
    column: Optional[int]

@final
class Grasp:
    """A grasp spec (docs/interface.md §1), validated as the grasp CLI validates it."""

    def __new__(
        cls,
        model: str,
        positions: Optional[_ArrayLike] = None,
        normals: Optional[_ArrayLike] = None,
        friction: Union[float, _ArrayLike, None] = None,
        wrench: Optional[_ArrayLike] = None,
        *,
        tangents: Optional[_ArrayLike] = None,
        torsion: Union[float, _ArrayLike, None] = None,
        weights: Union[float, _ArrayLike, None] = None,
        names: Optional[Sequence[str]] = None,
        models: Optional[Sequence[Optional[str]]] = None,
        max_normal: Union[float, _ArrayLike, None] = None,
        min_normal: Union[float, _ArrayLike, None] = None,
        margin: float = 0.0,
        name: Optional[str] = None,
        torsion_axis: Optional[Literal["inward", "outward"]] = None,
        friction_law: Optional[Literal["thesis", "coulomb"]] = None,
        uncertain: Optional[Sequence[Mapping[str, Any]]] = None,
        defaults: Optional[Mapping[str, Any]] = None,
        contacts: Optional[Sequence[Mapping[str, Any]]] = None,
    ) -> "Grasp": ...
    @staticmethod
    def from_toml(source: Union[str, os.PathLike[str]]) -> "Grasp": ...
    def to_toml(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def model(self) -> str: ...
    @property
    def models(self) -> List[str]: ...
    @property
    def friction_law(self) -> Literal["thesis", "coulomb"]: ...
    @property
    def max_normal(self) -> Optional[_FloatArray]: ...
    @property
    def min_normal(self) -> Optional[_FloatArray]: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def num_contacts(self) -> int: ...
    def __len__(self) -> int: ...
    @property
    def components_per_contact(self) -> int: ...
    @property
    def component_names(self) -> Tuple[str, ...]: ...
    @property
    def contact_names(self) -> List[str]: ...
    @property
    def wrench(self) -> _FloatArray: ...
    @property
    def positions(self) -> _FloatArray: ...
    @property
    def normals(self) -> _FloatArray: ...
    @property
    def tangents(self) -> _FloatArray: ...
    @property
    def friction(self) -> _FloatArray: ...
    @property
    def torsion(self) -> Optional[_FloatArray]: ...
    @property
    def weights(self) -> _FloatArray: ...
    @property
    def margin(self) -> float: ...
    @property
    def torsion_axis(self) -> str: ...
    @property
    def uncertain(self) -> List[Dict[str, Any]]: ...

@final
class Solution:
    """The answer of one solve."""

    @property
    def status(self) -> _Status: ...
    @property
    def ok(self) -> bool: ...
    @property
    def objective(self) -> Optional[float]: ...
    @property
    def forces(self) -> Optional[_FloatArray]: ...
    @property
    def forces_xyz(self) -> Optional[_FloatArray]: ...
    @property
    def torsion_moments(self) -> Optional[_FloatArray]: ...
    @property
    def models(self) -> Optional[List[str]]: ...
    @property
    def zero_threshold(self) -> Optional[float]: ...
    @property
    def unresisted(self) -> Optional[Dict[str, Any]]: ...
    @property
    def binding_limits(self) -> Optional[List[Tuple[int, Literal["min_normal", "max_normal"]]]]: ...
    @property
    def load_outside(self) -> Optional[_FloatArray]: ...
    @property
    def residuals(self) -> Optional[Dict[str, float]]: ...
    @property
    def iterations(self) -> Optional[int]: ...
    @property
    def formulation(self) -> Optional[str]: ...
    @property
    def solver_status(self) -> Optional[str]: ...
    @property
    def wrench_direction(self) -> Optional[_FloatArray]: ...
    @property
    def unresisted_directions(self) -> Optional[_FloatArray]: ...
    @property
    def rank(self) -> Optional[int]: ...
    @property
    def certificate_residual(self) -> Optional[float]: ...
    @property
    def reason(self) -> Optional[str]: ...
    @property
    def start(self) -> Optional[Literal["cold", "warm", "warm_discarded"]]: ...
    @property
    def model(self) -> str: ...
    @property
    def contact_names(self) -> List[str]: ...
    @property
    def component_names(self) -> List[str]: ...
    def to_dict(self) -> Dict[str, Any]: ...

@final
class Solver:
    """One grasp set up once and solved again with new data."""

    def __new__(
        cls,
        grasp: Grasp,
        tol: float = ...,
        formulation: _Formulation = "auto",
        max_iter: Optional[int] = None,
        warm_start: _WarmStart = "auto",
    ) -> "Solver": ...
    def solve(
        self,
        wrench: Optional[_ArrayLike] = None,
        positions: Optional[_ArrayLike] = None,
        normals: Optional[_ArrayLike] = None,
        tangents: Optional[_ArrayLike] = None,
    ) -> Solution: ...
    def reset(self) -> None: ...
    @property
    def wrench(self) -> _FloatArray: ...
    @property
    def num_contacts(self) -> int: ...
    @property
    def warm_start(self) -> bool: ...
    def _time_rust(self, repeats: int, wrench: Optional[_ArrayLike] = None) -> List[float]: ...

@final
class Bounds:
    """The bounds of every force component over the vertices of the parameter box."""

    status: Literal["optimal", "infeasible", "not_converged"]
    name: str
    model: str
    num_parameters: int
    vertices: int
    feasible_vertices: int
    infeasible_vertices: int
    unconverged_vertices: int
    bounds_over: str
    parameters: List[Dict[str, Any]]
    nominal: Dict[str, Any]
    lower: Optional[_FloatArray]
    upper: Optional[_FloatArray]
    lower_vertex: Optional[_IntArray]
    upper_vertex: Optional[_IntArray]
    lower_signs: Optional[List[List[str]]]
    upper_signs: Optional[List[List[str]]]
    objective: Optional[Dict[str, Any]]
    infeasible: List[Dict[str, Any]]
    unconverged: List[Dict[str, Any]]
    face_lower: Optional[_FloatArray]
    face_upper: Optional[_FloatArray]
    samples: Optional[Dict[str, Any]]
    work: Dict[str, Any]
    @property
    def objective_bounds(self) -> Optional[Tuple[float, float]]: ...
    def to_dict(self) -> Dict[str, Any]: ...

def solve(
    grasp: Grasp,
    tol: float = ...,
    formulation: _Formulation = "auto",
    max_iter: Optional[int] = None,
) -> Solution: ...
def bounds(
    grasp: Grasp,
    uncertain: Optional[Sequence[Mapping[str, Any]]] = None,
    samples: int = 0,
    seed: int = 0,
    face: bool = False,
    threads: Optional[int] = None,
    tol: float = ...,
    formulation: _Formulation = "auto",
    warm_start: _WarmStart = "auto",
    chunk: int = 64,
    max_vertices: int = 16777216,
    max_iter: Optional[int] = None,
) -> Bounds: ...
