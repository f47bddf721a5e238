"""harp_nlp: payload capacity of a tendon-stiffened HARP snake, one CasADi/IPOPT NLP per joint.

    >>> import harp_nlp
    >>> result = harp_nlp.solve(harp_nlp.load_problem("problems/straight.yaml"))
    >>> result.payload, result.weakest_link, result.binding

The model is docs/model.md (Cai, Orekhov, Choset, statics of HARP with link-to-link friction).

Names: public functions are verb phrases (``solve``, ``plan_shape``, ``sample_payload``),
classes and results nouns, constants UPPER_CASE. The names this release renamed
(:mod:`harp_nlp.deprecations`) still work and warn once (DeprecationWarning).

The studies are imported on first use of their names (PEP 562), and casadi only where an NLP
is built, so that ``import harp_nlp`` and a closed-form solve stay light.
"""
from importlib import import_module
from typing import Any

from .model import shapes
from .solvers.closed_form import payload_batch as solve_batch
from .model.contact import BINDINGS, FORCE_SLIP, LIFT_OFF, TORSION_SLIP, ContactState
from .model.contact import contact_state as solve_contact
from .errors import HarpError, MissingDependencyError, ProblemError, SolverError, deprecated as _deprecated
from .options import Options
from .model.problem import Problem, load_problem
from .model.uncertainty import KINDS, PARAMETERS, Spec, Uncertainty
from .solvers.nlp import WarmStart
from .solvers.result import FAILED, SLIPS_UNLOADED, SOLVED, STATUSES, UNBOUNDED, LinkResult, Result
from .model.robot import Robot
from .model.shapes import Shape
from .solvers.solve import METHODS, get_solver, solve, solve_many
from .model.wrench import JointWrench
from .model.wrench import joint_wrenches as compute_joint_wrenches
from .model.tendons import PULLED, RELEASED, TENDON_STATES, WORST
from .model.inner import LOCKED_STATES, InnerSnake
from .model.loads import BodyLoads, PointLoad
from .deprecations import FUNCTIONS as _RENAMED

__version__ = "0.1.0"

#: Names imported on first access: name -> (module relative to this package, its name there).
#: The studies and the planning layer build CasADi programs, and ``import harp_nlp`` must not
#: import casadi.
_LAZY = {
    "TensionOptimum": (".studies.optimize", "TensionOptimum"),
    "optimize_tensions": (".studies.optimize", "optimize_tensions"),
    "Sensitivity": (".studies.sensitivity", "Sensitivity"),
    "differentiate_payload": (".studies.sensitivity", "differentiate_payload"),
    "Envelope": (".studies.envelope", "Envelope"),
    "sweep_directions": (".studies.envelope", "sweep_directions"),
    "sweep_tensions": (".studies.tension_sweep", "sweep_tensions"),
    **{name: (".planning", name) for name in ("Deployment", "Obstacle", "Plan", "PlanError",
                                              "ValidityChecker", "plan_shape")},
    "plan_deployment": (".planning", "plan_deployment"),
    "Gait": (".planning.gait", "Gait"),
    "walk_gait": (".planning.gait", "walk_gait"),
    "certify_hold": (".planning", "certify_hold"),
    "add_hold_constraints": (".planning", "add_hold_constraints"),
    "PayloadDistribution": (".studies.uncertainty", "PayloadDistribution"),
    "GuaranteedPayload": (".studies.uncertainty", "GuaranteedPayload"),
    "sample_payload": (".studies.uncertainty", "sample_payload"),
    "guarantee_payload": (".studies.uncertainty", "guarantee_payload"),
    "StudyRun": (".studies.study", "StudyRun"),
    "run_study": (".studies.study", "run_study"),
    "view": (".view", "view"),
}

__all__ = [
    "BINDINGS", "FAILED", "FORCE_SLIP", "KINDS", "LIFT_OFF", "METHODS", "PARAMETERS", "SLIPS_UNLOADED",
    "SOLVED", "STATUSES", "TORSION_SLIP", "UNBOUNDED", "PULLED", "RELEASED", "WORST", "TENDON_STATES",
    "ContactState", "Deployment", "Envelope", "GuaranteedPayload", "HarpError", "JointWrench", "LinkResult",
    "MissingDependencyError", "Obstacle", "Options", "PayloadDistribution", "Plan", "PlanError", "Problem",
    "ProblemError", "Result", "Robot", "Sensitivity", "Shape", "SolverError", "Spec", "StudyRun",
    "TensionOptimum", "Uncertainty", "ValidityChecker", "WarmStart",
    "Gait", "InnerSnake", "LOCKED_STATES", "walk_gait", "BodyLoads", "PointLoad",
    "add_hold_constraints", "c_include", "certify_hold", "compute_joint_wrenches", "differentiate_payload",
    "get_solver", "guarantee_payload", "load_problem", "matlab_toolbox", "optimize_tensions", "plan_deployment",
    "plan_shape", "run_study", "sample_payload", "shapes", "solve", "solve_batch", "solve_contact",
    "solve_many", "sweep_directions", "sweep_tensions", "view",
]


def c_include() -> str:
    """The installed folder of the C library ``harp_payload.h`` / ``harp_payload.c`` (the closed
    form in C99 with libm only, docs/guide/c-library.md), for ``cc -I`` (with ``-O3
    -fno-math-errno -fno-trapping-math``, the package's own flags). It also holds the library's
    ``CMakeLists.txt``: ``add_subdirectory`` of this folder, or ``cmake --install`` and
    ``find_package(harp_payload)``, give the target ``harp_payload::harp_payload``.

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


def matlab_toolbox() -> str:
    """The installed folder of the MATLAB/Octave toolbox on the C library (``build_harp.m``,
    the MEX gateway ``harp_payload_mex.c`` and the package folder ``+harp``,
    docs/guide/matlab.md), for MATLAB's and Octave's ``addpath``.

    Returns
    -------
    str
        An absolute path; ``build_harp(OUTDIR)`` compiles ``harp.payload`` from it (and from
        :func:`c_include`'s files) into ``OUTDIR`` and leaves it untouched.

    Examples
    --------
    >>> import os, harp_nlp
    >>> sorted(os.listdir(os.path.join(harp_nlp.matlab_toolbox(), "+harp")))
    ['load_default.m', 'problem.m', 'robot_default.m']
    """
    import os
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), "matlab")


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        module, attr = _LAZY[name]
        value = getattr(import_module(module, __name__), attr)
        globals()[name] = value                     # later accesses skip this hook
        return value
    if name in _RENAMED:                            # an old name: warns once, never cached
        _deprecated(f"harp_nlp.{name}", f"harp_nlp.{_RENAMED[name]}")
        return globals().get(_RENAMED[name]) or __getattr__(_RENAMED[name])
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
