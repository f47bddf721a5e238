"""Planning with payload: the package as the statics layer under a planner.

- :mod:`.blocks`: CasADi building blocks (forward kinematics, joint wrenches,
  ``add_hold_constraints``) for a planner's own ``casadi.Opti`` or ``nlpsol`` program;
- :mod:`.plan`: :func:`plan_shape`, the payload-maximising shape that reaches a target;
- :mod:`.deploy`: :func:`plan_deployment`, the payload along a follow-the-leader deployment;
- :mod:`.validity`: :class:`ValidityChecker`, a fast single-snake check for sampling planners.

Importing this package imports casadi (the blocks and the planner build CasADi programs);
``import harp_nlp`` does not: it reaches these names lazily.
"""
from .blocks import (Program, SymbolicWrench, add_hold_constraints, certify_hold, hold_certificate,
                     hold_constraints, joint_wrenches, link_frames, smooth_angle, state_wrenches,
                     symbolic_wrenches, tip_pose)
from .deploy import Deployment, Depth, deployment, plan_deployment
from .plan import Obstacle, Plan, PlanError, plan_shape
from .validity import ValidityChecker

__all__ = ["Deployment", "Depth", "Obstacle", "Plan", "PlanError", "Program", "SymbolicWrench",
           "ValidityChecker", "add_hold_constraints", "certify_hold", "link_frames", "plan_deployment",
           "plan_shape", "smooth_angle", "state_wrenches", "symbolic_wrenches", "tip_pose"]
