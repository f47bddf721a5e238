"""The compiled closed-form kernel (``_kernel.c``), when it was built, and its calls.

The kernel is a thin CPython wrapper over the C library harp_nlp/c/harp_payload.c (one C
implementation of the closed form, docs/guide/c-library.md): it does the joints of
:func:`closed_form.first_slip` and whole snakes for :func:`closed_form.payload_batch`
(kinematics, wrenches with the segment tensions of tendon friction, the worst state's box
search) and one snake straight from :class:`~harp_nlp.planning.ValidityChecker`. The library
decides every joint itself; a joint with an intermediate that is not finite (which checked
input does not reach) is flagged for the numpy code, which stays the fallback and the
statement of record. ``pip install`` builds it where a C compiler is present; without one, or
with ``HARP_NLP_KERNEL=0`` in the environment, :data:`PATH` is ``"numpy"`` and every answer
comes from the numpy code.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import Any

import numpy as np

#: The C sources the module is built from (setup.py hashes the same files in this order).
SOURCES = (Path(__file__).with_name("_kernel.c"), Path(__file__).parents[1] / "c" / "harp_payload.c",
           Path(__file__).parents[1] / "c" / "harp_payload.h")


def _load() -> tuple[Any, str]:
    """The compiled module and why it is not used ("" when it is)."""
    if os.environ.get("HARP_NLP_KERNEL", "1") == "0":
        return None, "disabled by HARP_NLP_KERNEL=0"
    try:
        from . import _kernel
    except ImportError:                     # no compiler at install time: numpy only
        return None, "not built (no C compiler at install time?)"
    if SOURCES[0].exists():                     # a checkout (or an editable install): the same sources?
        digest = hashlib.sha256()
        for path in SOURCES:
            digest.update(path.read_bytes() if path.exists() else b"")
        if getattr(_kernel, "SOURCE_SHA256", None) != digest.hexdigest():
            return None, "built from other sources than _kernel.c and harp_nlp/c: reinstall"
    return _kernel, ""


_lib, WHY_NOT = _load()
#: Which closed form runs: "compiled" (the C kernel) or "numpy" (:data:`WHY_NOT` says why).
PATH = "numpy" if _lib is None else "compiled"
FLAG_NUMPY, FLAG_HOLDS = 1, 2
NWRENCH = 22
ROBOT_FIXED = 11
#: tendon_state codes of the C library (HARP_PULLED, HARP_RELEASED, HARP_WORST)
STATE_CODES = {"pulled": 0, "released": 1, "worst": 2}


def available() -> bool:
    return _lib is not None


def _c(a: Any, dtype: Any = float) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=dtype)


def joints(w: Any, contact: Any, load_cap: float) -> tuple[np.ndarray, np.ndarray]:
    """Payloads (N) and flags of the joints of the :class:`JointWrench` ``w`` (arrays
    (..., 3)) with per-joint :class:`JointContact` ``contact``; flagged payloads are NaN."""
    shape = w.F0.shape[:-1]
    m = int(np.prod(shape))
    vec = lambda a: _c(np.broadcast_to(a, shape + (3,)))  # noqa: E731
    ref = w.reference if w.reference is not None else w.unloaded(contact.contact_radius).max(
        axis=-1, keepdims=True)
    payload, flags = np.empty(shape), np.empty(shape, dtype=np.uint8)
    _lib.joints(m, float(load_cap), vec(w.F0), vec(w.F1), vec(w.M0), vec(w.M1), vec(w.axis),
                _c(np.broadcast_to(ref, shape)), _c(contact.friction), _c(contact.contact_radius),
                _c(contact.ring_radius), payload, flags)
    return payload, flags


def polynomials(w: Any, contact: Any, load_cap: float) -> np.ndarray:
    """The kernel's scale, load, cap and margin polynomials of joints (m, 33), for the tests."""
    shape = w.F0.shape[:-1]
    m = int(np.prod(shape))
    vec = lambda a: _c(np.broadcast_to(a, shape + (3,)))  # noqa: E731
    out = np.empty((m, 33))
    _lib.polynomials(m, float(load_cap), vec(w.F0), vec(w.F1), vec(w.M0), vec(w.M1), vec(w.axis),
                     _c(np.broadcast_to(w.reference, shape)), _c(contact.friction),
                     _c(contact.contact_radius), _c(contact.ring_radius), out)
    return out


def robot_rows(robot: Any) -> np.ndarray:
    """The kernel's robot rows, (1 or B, 11 + 2K): L, r, d, r_o, r_c, mu_f, mass, com, mu_t,
    cos a_k, sin a_k, from a :class:`Robot` or a :class:`RobotBatch`."""
    a = np.atleast_2d(robot.tendon_angles)
    cols = [np.atleast_1d(np.asarray(getattr(robot, k), dtype=float)) for k in
            ("link_length", "tendon_radius", "channel_length", "contact_radius", "ring_radius",
             "friction", "link_mass")]
    mut = np.atleast_1d(np.asarray(getattr(robot, "tendon_friction", 0.0), dtype=float))
    com = np.atleast_2d(robot.center_of_mass)
    rows = max(len(cols[0]), len(a), len(com), len(mut))
    return _c(np.concatenate([np.broadcast_to(c[:, None], (rows, 1)) for c in cols]
                             + [np.broadcast_to(com, (rows, 3)), np.broadcast_to(mut[:, None], (rows, 1)),
                                np.broadcast_to(np.cos(a), (rows, a.shape[1])),
                                np.broadcast_to(np.sin(a), (rows, a.shape[1]))], axis=1))


def packed_loads(loads: Any) -> np.ndarray:
    """Known loads (:class:`~harp_nlp.model.loads.BodyLoads`, checked) packed for the C library:
    (..., L, 10) doubles, each link, point, force, moment (harp_point_load's order)."""
    force = np.asarray(loads.force, dtype=float)
    lead = force.shape[:-2]
    b = lambda a: np.broadcast_to(np.asarray(a, dtype=float), lead + a.shape[-2:])  # noqa: E731
    link = np.broadcast_to(np.asarray(loads.link, dtype=float)[:, None], lead + (len(loads.link), 1))
    return _c(np.concatenate([link, b(np.asarray(loads.point)), b(force), b(np.asarray(loads.moment))], axis=-1))


def context(robot: Any, tensions: Any, direction: Any, gravity: Any, load_point: Any, load_cap: float,
            state: str = "pulled", max_bend: float = np.inf, load_link: int | None = None,
            loads: Any = None) -> bytes:
    """One snake's fixed inputs packed for :func:`one` (already checked: a :class:`Robot`,
    tensions (K,) >= 0, a unit direction, gravity and load point (3,), the joint limit in rad,
    the payload's link (None: the distal one) and the known loads, a ``BodyLoads`` or None)."""
    row = robot_rows(robot)[0]
    K = robot.tendons
    packed = np.zeros((0, 10)) if loads is None else packed_loads(loads).reshape(-1, 10)
    head = [robot.links, K, STATE_CODES[state], load_cap, max_bend, *direction, *gravity, *load_point,
            0 if load_link is None else load_link, len(packed)]
    return np.concatenate([np.asarray(head, float), np.asarray(tensions, float).reshape(K), row,
                           packed.reshape(-1)]).tobytes()


def snakes(rows: np.ndarray, phi: np.ndarray, theta: np.ndarray, tensions: np.ndarray, u: np.ndarray,
           gravity: np.ndarray, load_point: np.ndarray, load_cap: float, wrenches: bool = False,
           state: str = "pulled", one_by_one: bool = False, load_link: int | None = None,
           loads: np.ndarray | None = None
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    """Kinematics, wrenches and payloads of B snakes (arrays as :func:`payload_batch` checked
    them; ``rows`` from :func:`robot_rows`): per-link payloads (B, n) (NaN where flagged),
    flags (B, n), the binding code of each snake's weakest link (B,) (-1: none, or a flagged
    link) and, with ``wrenches``, the wrenches (B, n, 22): F0, F1, M0, M1, frame (row-major),
    reference (without, the kernel keeps them in its cache: memory traffic is most of a large
    batch's time). ``one_by_one``: without the library's structure-of-arrays block loops, every
    joint by itself (the same numbers, bit for bit; the benchmark's reference). ``load_link``: the
    payload's link (None: the distal one); ``loads``: :func:`packed_loads`, (1 or B, L, 10)."""
    B, n = phi.shape
    K = tensions.shape[1]
    payload, flags = np.empty((B, n)), np.empty((B, n), dtype=np.uint8)
    binding = np.empty(B, dtype=np.int8)
    wrench = np.empty((B, n, NWRENCH)) if wrenches else None
    L = 0 if loads is None else loads.shape[-2]
    _lib.snakes(B, n, K, rows.shape[0], float(load_cap), STATE_CODES[state], _c(phi), _c(theta), _c(tensions),
                _c(u), _c(gravity), _c(load_point), rows, payload, flags, binding, wrench, None, one_by_one,
                0 if load_link is None else int(load_link), L, 1 if loads is None else loads.shape[0], loads)
    return payload, flags, binding, wrench


#: the robot rows of recently used robots, by identity (a hash of a Robot costs more than the
#: one-snake call it serves): id -> (robot, row)
_ROWS: dict[int, tuple[Any, np.ndarray]] = {}


def shared_row(robot: Any) -> np.ndarray:
    """:func:`robot_rows` of one :class:`Robot` (1, 11 + 2K), cached by identity (robots are frozen)."""
    hit = _ROWS.get(id(robot))
    if hit is not None and hit[0] is robot:
        return hit[1]
    row = robot_rows(robot)
    if len(_ROWS) >= 16:
        _ROWS.pop(next(iter(_ROWS)))
    _ROWS[id(robot)] = (robot, row)
    return row


_BINDING_NAMES = ("", "force slip", "torsion slip", "lift-off")


def one_snake(robot: Any, phi: Any, theta: Any, tensions: Any, direction: Any, gravity: Any,
              load_point: Any, load_cap: float, state: str = "pulled", max_bend: float = np.inf,
              load_link: int | None = None, loads: np.ndarray | None = None
              ) -> tuple[float, int, str, np.ndarray] | None:
    """One snake of a :class:`Robot` straight through the C library, every array checked in C:
    (payload, weakest_link, binding name, per_link (n,)), or None where an input is not n / K /
    3 float64s or fails a check (then :func:`payload_batch`'s own checks say why)."""
    n, K = robot.links, robot.tendons
    per = np.empty(n)
    out = _lib.payload1(shared_row(robot), n, K, STATE_CODES[state], load_cap, max_bend, phi, theta,
                        tensions, direction, gravity, load_point, per, 0 if load_link is None else int(load_link),
                        0 if loads is None else loads.shape[-2], loads)
    if out.__class__ is int:
        return None
    return out[0], out[1], _BINDING_NAMES[out[2] + 1], per
