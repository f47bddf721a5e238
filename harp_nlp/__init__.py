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

#: The planning layer (harp_nlp.planning), imported on first use: its blocks and planner build
#: CasADi programs, and ``import harp_nlp`` must not import casadi (PEP 562).
_PLANNING = ("Deployment", "Obstacle", "Plan", "PlanError", "ValidityChecker", "deployment",
             "hold_certificate", "hold_constraints", "plan_shape")


def __getattr__(name: str):
    if name in _PLANNING:
        from . import planning
        return getattr(planning, name)
    raise AttributeError(f"module 'harp_nlp' has no attribute {name!r}")

__all__ = [
    "BINDINGS", "FAILED", "FORCE_SLIP", "LIFT_OFF", "METHODS", "SLIPS_UNLOADED", "SOLVED",
    "STATUSES", "TORSION_SLIP", "UNBOUNDED",
    "ContactState", "HarpError", "JointWrench", "LinkResult", "Options", "Problem", "ProblemError",
    "Result", "Robot", "Sensitivity", "Shape", "SolverError", "TensionOptimum",
    "contact_state", "envelope", "joint_wrenches", "load_problem", "optimize_tensions",
    "payload_batch", "sensitivities", "shapes", "solve", "solver", "tension_sweep",
    *_PLANNING,
]
