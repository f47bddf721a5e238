"""The joint rotation of eq. (4), R = Rx(theta) Ry(phi) Rx(-theta), multiplied out: one statement
for numpy arrays (the validity check's fast chain) and CasADi symbols (the blocks)."""
from __future__ import annotations


def rotation_entries(cp, sp, ct, st) -> tuple:
    """The nine entries (row by row) of Rx(theta) Ry(phi) Rx(-theta) from cos/sin of phi and
    theta; any arithmetic type (numpy arrays, CasADi symbols)."""
    return (cp, -sp * st, sp * ct,
            sp * st, ct * ct + cp * st * st, ct * st * (1 - cp),
            -sp * ct, ct * st * (1 - cp), st * st + cp * ct * ct)
