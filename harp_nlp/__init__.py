"""harp_nlp: payload capacity of a tendon-stiffened HARP snake, one CasADi/IPOPT NLP per joint.

    >>> import harp_nlp
    >>> result = harp_nlp.solve(harp_nlp.load_problem("problems/straight.yaml"))
    >>> result.payload, result.weakest_link, result.binding

The model is docs/model.md (Cai, Orekhov, Choset, statics of HARP with link-to-link friction).

The studies are imported on first use of their names (PEP 562), and casadi only where an NLP
is built, so that ``import harp_nlp`` and a closed-form solve stay light.
"""
from importlib import import_module
from typing import Any

from .model import shapes
from .solvers.closed_form import payload_batch
from .model.contact import BINDINGS, FORCE_SLIP, LIFT_OFF, TORSION_SLIP, ContactState, contact_state
from .errors import HarpError, MissingDependencyError, ProblemError, SolverError
from .options import Options
from .model.problem import Problem, load_problem
from .solvers.nlp import WarmStart
from .solvers.result import FAILED, SLIPS_UNLOADED, SOLVED, STATUSES, UNBOUNDED, LinkResult, Result
from .model.robot import Robot
from .model.shapes import Shape
from .solvers.solve import METHODS, solve, solve_many, solver
from .model.wrench import JointWrench, joint_wrenches
from .model.tendons import PULLED, RELEASED, TENDON_STATES, WORST

__version__ = "0.1.0"

#: Names imported on first access: name -> module (relative to this package). The studies and
#: the planning layer build CasADi programs, and ``import harp_nlp`` must not import casadi.
_LAZY = {
    "TensionOptimum": ".studies.optimize", "optimize_tensions": ".studies.optimize",
    "Sensitivity": ".studies.sensitivity", "sensitivities": ".studies.sensitivity",
    "envelope": ".studies.envelope", "tension_sweep": ".studies.tension_sweep",
    **{name: ".planning" for name in ("Deployment", "Obstacle", "Plan", "PlanError", "ValidityChecker",
                                      "deployment", "hold_certificate", "hold_constraints", "plan_shape")},
    "payload_distribution": ".studies.uncertainty", "guaranteed_payload": ".studies.uncertainty",
    "run_study": ".studies.study",
    "view": ".view",
}

__all__ = [
    "BINDINGS", "FAILED", "FORCE_SLIP", "LIFT_OFF", "METHODS", "SLIPS_UNLOADED", "SOLVED",
    "STATUSES", "TORSION_SLIP", "UNBOUNDED", "PULLED", "RELEASED", "WORST", "TENDON_STATES",
    "ContactState", "HarpError", "JointWrench", "LinkResult", "MissingDependencyError", "Options",
    "Problem", "ProblemError", "Result", "Robot", "Sensitivity", "Shape", "SolverError",
    "TensionOptimum", "WarmStart",
    "contact_state", "envelope", "joint_wrenches", "load_problem", "optimize_tensions",
    "payload_batch", "sensitivities", "shapes", "solve", "solve_many", "solver", "tension_sweep",
    "Deployment", "Obstacle", "Plan", "PlanError", "ValidityChecker", "deployment", "hold_certificate",
    "hold_constraints", "plan_shape",
    "guaranteed_payload", "payload_distribution", "run_study", "view",
    "c_include",
]


def c_include() -> str:
    """The installed folder of the C library ``harp_payload.h`` / ``harp_payload.c`` (the closed
    form in C99 with libm only, docs/guide/c-library.md), for ``cc -I``.

    Returns
    -------
    str
        An absolute path; both files are in it.

    Examples
    --------
    >>> import os, harp_nlp
    >>> sorted(f for f in os.listdir(harp_nlp.c_include()) if f.startswith("harp_payload"))
    ['harp_payload.c', 'harp_payload.h']
    """
    import os
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), "c")


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(import_module(_LAZY[name], __name__), name)
        globals()[name] = value                     # later accesses skip this hook
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
