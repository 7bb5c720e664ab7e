"""Type stubs of mrr's Python bindings (the native module re-exported by
`mrr`). Arrays are numpy float64 arrays; any numeric array-like is
accepted where an array is taken."""

from __future__ import annotations

from dataclasses import dataclass
from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
F64Array = npt.NDArray[np.float64]

class ProblemDict(TypedDict):
    file: Optional[str]
    line: Optional[int]
    column: Optional[int]
    field: Optional[str]
    message: str

class Error(ValueError):
    """Every error of mrr, with the located message and `.problems`."""
    problems: List[ProblemDict]

class CatalogError(Error):
    """A catalog that cannot be loaded; each problem names its file, line, column and field."""

class AssemblyError(Error):
    """An assembly id, layout or index the catalog does not have, or that does not parse."""

class ModelError(Error):
    """An assembly whose kinematic model cannot be built."""

class InputError(Error):
    """An argument out of range: an array shape, a non-finite value, a joint value outside its range."""

class BoundsError(Error):
    """A bounds request out of range, or bounds that cannot be proven."""

class ScreenError(Error):
    """A screening setting out of range, or an assembly that cannot be screened."""

class ObstacleDict(TypedDict):
    shape: Dict[str, Tuple[float, ...]]
    pose: F64Array

class TaskDict(TypedDict):
    description: str
    payload_kg: Optional[float]
    points: Dict[str, Tuple[float, float, float]]
    axes: Dict[str, Optional[Tuple[float, float, float]]]
    tolerances: Dict[str, Tuple[float, float]]
    bases: Dict[str, F64Array]
    obstacles: Dict[str, ObstacleDict]

class Catalog:
    """A module catalog: joint modules, link tubes and flanges, layouts, named assemblies and tasks."""
    @staticmethod
    def embedded() -> Catalog:
        """The catalog shipped inside mrr."""
    @staticmethod
    def load(path: Union[str, PathLike[str]]) -> Catalog:
        """A catalog from a YAML file or a folder of them; raises CatalogError with every problem."""
    @property
    def modules(self) -> List[str]:
        """Names of the modules (joints, tubes, flanges), sorted."""
    @property
    def layouts(self) -> List[str]:
        """Names of the layouts, sorted."""
    @property
    def assemblies(self) -> List[str]:
        """Names of the named assemblies, sorted."""
    @property
    def tasks(self) -> Dict[str, TaskDict]:
        """The tasks: name -> description and named points (m, root frame)."""
    def enumerate(self, layout: str) -> List[str]:
        """The ids of every port assembly of `layout`, in index order."""

class DhRow(TypedDict):
    a: float
    alpha: float
    d: float
    theta_offset: float

class DhDict(TypedDict):
    convention: str
    rows: List[DhRow]
    base: F64Array
    tool: F64Array

class IkSolutionDict(TypedDict):
    q: F64Array
    position_error_m: float
    orientation_error_rad: float

class Model:
    """The kinematic model of one assembly: a serial chain of revolute joints, SI units."""
    def __init__(self, catalog: Catalog, id: str) -> None:
        """The model of a named assembly, an id (`thesis:AA-RR-RR`) or `LAYOUT#INDEX`."""
    @property
    def id(self) -> str: ...
    @property
    def name(self) -> Optional[str]:
        """The named assembly's name, or None for an id."""
    @property
    def dof(self) -> int: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def limits(self) -> F64Array:
        """n x 2 array of [lower, upper] joint ranges, rad."""
    def fk(self, q: ArrayLike, *, ignore_limits: bool = False) -> F64Array:
        """The tool pose (4 x 4, m) at joint values q (rad)."""
    def jacobian(self, q: ArrayLike, *, ignore_limits: bool = False) -> F64Array:
        """The 6 x n geometric Jacobian at the tool, root frame, rows vx vy vz wx wy wz."""
    def fk_many(self, Q: ArrayLike, *, ignore_limits: bool = False) -> F64Array:
        """Tool poses at every row of the N x n array Q: N x 4 x 4."""
    def jacobian_many(self, Q: ArrayLike, *, ignore_limits: bool = False) -> F64Array:
        """Jacobians at every row of the N x n array Q: N x 6 x n."""
    def dh(self, modified: bool = False) -> DhDict:
        """The standard (or modified) DH table with base and tool transforms."""
    def urdf(self, name: Optional[str] = None) -> str:
        """The URDF text, robot named `name` or the id made a ROS name."""
    def ik(
        self,
        poses: Optional[ArrayLike] = None,
        *,
        pose: Optional[ArrayLike] = None,
        position: Optional[ArrayLike] = None,
        starts: int = 64,
        seed: int = 0,
        tolerance: float = 1e-9,
        collision: bool = True,
    ) -> Any:
        """Every IK solution, sorted by q (by the assembly's decomposition into
        subproblems where it has one, else a seeded multi-start search); with
        `poses`, an (n, 4, 4) array, one such list per pose."""

class Dynamics:
    """Rigid-body dynamics of a model with a point-mass payload at the tool (kg)."""
    def __init__(self, model: Model, payload: float = 0.0) -> None: ...
    @property
    def payload(self) -> float: ...
    def rnea(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, *, ignore_limits: bool = False) -> F64Array:
        """Joint torques (N m) for accelerations qdd at q, qd."""
    def mass_matrix(self, q: ArrayLike, *, ignore_limits: bool = False) -> F64Array:
        """The n x n joint-space mass matrix, kg m^2."""
    def gravity(self, q: ArrayLike, *, ignore_limits: bool = False) -> F64Array:
        """Gravity and payload torques, N m."""
    def coriolis(self, q: ArrayLike, qd: ArrayLike, *, ignore_limits: bool = False) -> F64Array:
        """Coriolis and centrifugal torques, N m."""
    def forward(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, *, ignore_limits: bool = False) -> F64Array:
        """Joint accelerations (rad/s^2) that torques tau give at q, qd."""

def bounds(
    model: Model,
    catalog: Catalog,
    trajectory: str = "sine:90,10",
    payload: float = 13.6,
    *,
    law: str = "pid",
    rate: float = 500.0,
    link_gain: float = 1.0,
    tolerance: float = 0.02,
    work: int = 40_000_000,
    params: str = "bounds",
    delta_f: str = "printed",
) -> Dict[str, Any]:
    """The proven joint bounds and controller: the fields of `mrr bounds --format json`."""

@dataclass
class Screening:
    """The screening of a whole layout: `mrr screen --format json`."""
    layout: str
    samples: int
    settings: Dict[str, Any]
    assemblies: List[Dict[str, Any]]
    classes: List[Dict[str, Any]]
    ranking: Optional[Dict[str, Any]]
    def to_dict(self) -> Dict[str, Any]: ...
    def accepted(self) -> List[str]: ...
    def to_pandas(self) -> Any:
        """A pandas DataFrame, one row per assembly (needs pandas)."""

def screen(
    catalog: Catalog,
    layout: str,
    samples: int = 2048,
    *,
    task: Optional[str] = None,
    task_points: str = "back-seat",
    collision: bool = True,
    voxel: float = 0.05,
    near_singular: float = 0.01,
    payload: Optional[float] = None,
    coarse: int = 16,
    rank: bool = False,
    weights: Optional[str] = None,
    twist_search: bool = False,
) -> Screening:
    """Screen every port assembly of `layout`: the records of `mrr screen --format json`."""
