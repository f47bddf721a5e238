"""harp_nlp: payload capacity of a tendon-stiffened HARP snake, one CasADi/IPOPT NLP per joint.

    >>> import harp_nlp
    >>> result = harp_nlp.solve(harp_nlp.load_problem("problems/straight.yaml"))
    >>> result.payload, result.weakest_link, result.binding

The model is MODEL.md (Cai, Orekhov, Choset, statics of HARP with link-to-link friction).
"""
from .model import shapes
from .solvers.closed_form import payload_batch
from .model.contact import BINDINGS, FORCE_SLIP, LIFT_OFF, TORSION_SLIP, ContactState, contact_state
from .errors import HarpError, ProblemError, SolverError
from .studies.optimize import TensionOptimum, optimize_tensions
from .options import Options
from .model.problem import Problem, load_problem
from .solvers.result import FAILED, SLIPS_UNLOADED, SOLVED, STATUSES, UNBOUNDED, LinkResult, Result
from .model.robot import Robot
from .studies.sensitivity import Sensitivity, sensitivities
from .model.shapes import Shape
from .solvers.solve import METHODS, solve, solver
from .studies.envelope import envelope
from .studies.tension_sweep import tension_sweep
from .model.wrench import JointWrench, joint_wrenches

__version__ = "0.1.0"

#: Names imported on first access (PEP 562), so that ``import harp_nlp`` loads no scipy, dask or
#: pyarrow: name -> module (relative to this package).
_LAZY = {
    "payload_distribution": ".studies.uncertainty", "guaranteed_payload": ".studies.uncertainty",
    "run_study": ".studies.study",
}

__all__ = [
    "BINDINGS", "FAILED", "FORCE_SLIP", "LIFT_OFF", "METHODS", "SLIPS_UNLOADED", "SOLVED",
    "STATUSES", "TORSION_SLIP", "UNBOUNDED",
    "ContactState", "HarpError", "JointWrench", "LinkResult", "Options", "Problem", "ProblemError",
    "Result", "Robot", "Sensitivity", "Shape", "SolverError", "TensionOptimum",
    "contact_state", "envelope", "joint_wrenches", "load_problem", "optimize_tensions",
    "payload_batch", "sensitivities", "shapes", "solve", "solver", "tension_sweep",
    "guaranteed_payload", "payload_distribution", "run_study",
]


def __getattr__(name: str):
    if name in _LAZY:
        from importlib import import_module

        value = getattr(import_module(_LAZY[name], __name__), name)
        globals()[name] = value                     # later accesses skip this hook
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
