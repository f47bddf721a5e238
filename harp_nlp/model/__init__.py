"""The physics, no solver and no command line: robot geometry, shapes, kinematics (eqs. 1-5),
the joint wrench (§3), the contact model (§4) and the problem file (docs/model.md)."""
