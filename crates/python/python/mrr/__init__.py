"""mrr: modular and reconfigurable robots, from Python.

The catalog of joint modules and link tubes, every port assembly of a
layout, each assembly's kinematic and dynamic model, its DH table and URDF,
the controller bounds proven over its joint ranges, and the screening of a
whole layout for a task. The computations are mrr's Rust library; arrays
are numpy float64 arrays; long calls release the GIL.

    >>> import mrr
    >>> cat = mrr.Catalog.embedded()
    >>> m = mrr.Model(cat, "puma")
    >>> m.fk([0.0, 0.0, 0.0]).shape
    (4, 4)

Every error is an `mrr.Error` (a `ValueError`) with the library's located
message and `.problems`, a list of dicts with `file`, `line`, `column`,
`field` and `message`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

from ._native import (
    AssemblyError,
    BoundsError,
    Catalog,
    CatalogError,
    Dynamics,
    Error,
    InputError,
    Model,
    ModelError,
    ScreenError,
    __version__,
    bounds,
    screen_json as _screen_json,
)

__all__ = [
    "AssemblyError",
    "BoundsError",
    "Catalog",
    "CatalogError",
    "Dynamics",
    "Error",
    "InputError",
    "Model",
    "ModelError",
    "ScreenError",
    "Screening",
    "__version__",
    "bounds",
    "screen",
]


@dataclass
class Screening:
    """The screening of a whole layout: the document of
    `mrr screen --format json`.

    `assemblies` holds one record (a dict) per port assembly, in index
    order, with its verdict, reasons, warnings and every figure; `classes`
    the kinematic equivalence classes (assemblies with equal DH tables);
    `ranking`, with `rank=True`, the accepted assemblies best first, each
    with its cost and its five terms (`mrr screen --rank`).
    """

    layout: str
    samples: int
    settings: Dict[str, Any]
    assemblies: List[Dict[str, Any]] = field(default_factory=list)
    classes: List[Dict[str, Any]] = field(default_factory=list)
    ranking: Optional[Dict[str, Any]] = None

    def to_dict(self) -> Dict[str, Any]:
        """The document as `mrr screen --format json` prints it."""
        doc = {
            "layout": self.layout,
            "samples": self.samples,
            "settings": self.settings,
            "assemblies": self.assemblies,
            "classes": self.classes,
        }
        if self.ranking is not None:
            doc["ranking"] = self.ranking
        return doc

    def accepted(self) -> List[str]:
        """The ids of the accepted assemblies, in index order."""
        return [r["id"] for r in self.assemblies if r["verdict"] == "accept"]

    def to_pandas(self):
        """One row per assembly, nested figures flattened to dotted
        columns (`manipulability.manipulability.median`, ...), indexed by
        `index`. Needs pandas (`pip install pandas`); mrr does not."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the host
            raise ImportError(
                "Screening.to_pandas needs pandas: pip install pandas"
            ) from e
        return pd.json_normalize(self.assemblies).set_index("index")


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
    """Screen every port assembly of `layout` over `samples` joint-space
    samples each: the same records as `mrr screen --format json` with the
    same settings.

    `task` is `"position"` or `"pose"` (default: position for up to 3
    joints, pose otherwise); `task_points` names a catalog task or is
    `"none"`; `collision=False` skips the self-collision checks;
    `payload` (kg) is the point mass of the torque check (by default the
    task's `payload_kg`, else none); `coarse` is the coarse stage's random
    samples (0: every assembly gets the full treatment; a structurally
    singular one is otherwise stopped there, its record `stage: coarse`);
    `rank=True`
    ranks the accepted assemblies by the weighted cost of docs/cli.md
    ("Ranking"), `weights` as `"mass=1,torque=2"` (unnamed terms weigh 1);
    `twist_search=True` judges a port choice its layout's key twists reject
    over every other quarter turn at one mate (docs/cli.md, "Key twists").
    Raises
    `ScreenError` for a setting out of range and `AssemblyError` for an
    unknown layout. Releases the GIL while it screens.
    """
    text = _screen_json(
        catalog,
        layout,
        samples,
        task,
        task_points,
        collision,
        voxel,
        near_singular,
        payload,
        coarse,
        rank,
        weights,
        twist_search,
    )
    doc = json.loads(text)
    return Screening(
        layout=doc["layout"],
        samples=doc["samples"],
        settings=doc["settings"],
        assemblies=doc["assemblies"],
        classes=doc["classes"],
        ranking=doc.get("ranking"),
    )
