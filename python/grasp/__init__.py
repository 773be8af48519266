"""Optimal contact forces for multi-fingered robot hands (Python bindings of ``grasp``).

The native extension ``grasp._grasp`` does the work; this module re-exports it.

* :class:`Grasp` - a grasp spec (``Grasp.from_toml`` or from arrays), validated as the
  ``grasp`` command line validates it;
* :func:`solve` - the optimal contact forces (a :class:`Solution`);
* :func:`bounds` - the uncertainty bounds over the vertices of the parameter box
  (a :class:`Bounds`);
* :class:`Solver` - one grasp solved again and again with new data, warm-started;
* :class:`SpecError` - bad input (a ``ValueError``).
"""

from ._grasp import (
    BOUNDS_TOL,
    GRASP_TOL,
    Bounds,
    Grasp,
    Solution,
    Solver,
    SpecError,
    bounds,
    solve,
)

__all__ = [
    "BOUNDS_TOL",
    "GRASP_TOL",
    "Bounds",
    "Grasp",
    "Solution",
    "Solver",
    "SpecError",
    "bounds",
    "solve",
]
