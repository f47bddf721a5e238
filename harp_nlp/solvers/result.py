"""Results of a payload solve: per-link records and the snake's summary (docs/model.md §5)."""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

# Link statuses: a small set of named constants.
SOLVED = "solved"                  #: payload found
UNBOUNDED = "unbounded"            #: no slip up to the load cap: no payload limit from this joint
SLIPS_UNLOADED = "slips unloaded"  #: slips at F = 0 (own weight, tendons): payload 0
FAILED = "failed"                  #: the solver did not converge: no payload is reported
STATUSES = (SOLVED, UNBOUNDED, SLIPS_UNLOADED, FAILED)


@dataclass
class LinkResult:
    """One joint's answer: the payload of joint ``link`` (it joins links ``link - 1`` and ``link``).

    Attributes
    ----------
    link : int
        1-based joint index.
    status : str
        ``SOLVED``, ``UNBOUNDED``, ``SLIPS_UNLOADED`` or ``FAILED``.
    payload : float or None
        N; None when unbounded or failed.
    binding : str or None
        The constraint that fails first: ``force slip``, ``torsion slip`` or ``lift-off``.
    F_N, F_f, M_t : float or None
        The contact state at the slip load: N, N and N m (None where there is none).
    alpha_deg, beta_deg, gamma_deg : float or None
        The paper's contact angles (eqs. 12-13), degrees; None where their chart is undefined.
    residual : float or None
        The largest equilibrium residual, N or N m.
    solver_status : str or None
        IPOPT's return status (``Solve_Succeeded``), or the method's own.
    iterations : int
        IPOPT iterations of the call that answered this joint.

    Examples
    --------
    >>> import harp_nlp
    >>> link = harp_nlp.solve(harp_nlp.load_problem("problems/straight.yaml"), "closed-form").links[0]
    >>> link.link, link.status, link.binding, round(link.F_N, 3)
    (1, 'solved', 'force slip', 90.846)
    """

    link: int
    status: str
    payload: float | None = None
    binding: str | None = None
    F_N: float | None = None
    F_f: float | None = None
    M_t: float | None = None
    alpha_deg: float | None = None
    beta_deg: float | None = None
    gamma_deg: float | None = None
    residual: float | None = None          #: max equilibrium residual at the solution, N / N m
    solver_status: str | None = None       #: the solver's own word (IPOPT's return status)
    iterations: int = 0
    extra: dict[str, Any] = field(default_factory=dict)
    #: the tension of each tendon's segment crossing this joint (N; in ``worst``, the tensions
    #: that attain the minimum) and each tendon's wrap W_{k,i} (deg), docs/model.md §8
    tendon_tensions: list[float] | None = None
    wrap_deg: list[float] | None = None

    def __post_init__(self) -> None:
        # Python types whatever a solver computed with (numpy scalars are not JSON): the record
        # serialises as it is, in every case (issue: unbounded joints gave numpy.int64)
        self.link, self.iterations, self.status = int(self.link), int(self.iterations), str(self.status)
        for name in _NUMBERS:
            value = getattr(self, name)
            if value is not None:
                value = float(value)
                setattr(self, name, None if math.isnan(value) else value)
        for name in ("binding", "solver_status"):
            value = getattr(self, name)
            if value is not None:
                setattr(self, name, str(value))
        self.extra = {str(k): plain(v) for k, v in self.extra.items()}
        for name in ("tendon_tensions", "wrap_deg"):
            value = getattr(self, name)
            if value is not None:
                setattr(self, name, [float(x) for x in value])

    @property
    def limit(self) -> float:
        """Payload as a number for comparisons: inf when unbounded, nan when failed."""
        if self.status == UNBOUNDED:
            return math.inf
        return math.nan if self.payload is None else self.payload


@dataclass
class Result:
    """The snake's payload: the minimum over its joints; the argmin is the weakest link (§5).

    Attributes
    ----------
    links : list of LinkResult
        One per joint, base first.
    method : str
        The method that solved it (``nlp``, ``closed-form``, ``bisection``, ``sweep``).
    time_s : float
        Seconds for the wrenches and the solve.
    name : str
        The problem's name.

    Examples
    --------
    >>> import harp_nlp
    >>> r = harp_nlp.solve(harp_nlp.load_problem("problems/straight.yaml"), "closed-form")
    >>> round(r.payload, 4), r.weakest_link, r.binding, r.status, r.bounded
    (1.87, 1, 'force slip', 'solved', True)
    >>> sorted(r.to_dict())[:4]                  # JSON-ready, Python types only
    ['binding', 'bounded', 'links', 'method']
    """

    links: list[LinkResult]
    method: str
    time_s: float
    name: str = ""
    tendon_state: str = "pulled"           #: docs/model.md §8
    tendon_friction: float = 0.0           #: mu_t
    #: the locked state (docs/model.md §9.2) where the robot has an inner snake; None: none
    locked: str | None = None
    #: in ``both``: the larger of the s = 1 and s = 0 payloads (N; None: unbounded or failed)
    payload_single: float | None = None
    #: with contacts (docs/model.md §3.2): the same problem's payload without them (N; None:
    #: unbounded or failed), the contacts, their certified forces (None: no certified answer),
    #: the ``require_payload`` answer (:class:`~.supported.RequiredSupport`) and a note on failure
    payload_unsupported: float | None = None
    contacts: tuple = ()
    contact_forces: list | None = None
    required: Any = None
    support_note: str = ""

    def __post_init__(self) -> None:
        self.time_s = float(self.time_s)

    @property
    def status(self) -> str:
        """The snake's status, in the words of a link's: FAILED if any joint failed (then there
        is no snake payload), UNBOUNDED if no joint slips up to the load cap, else the weakest
        link's (SOLVED, or SLIPS_UNLOADED: it slips under its own weight, payload 0). Before
        this release it was SOLVED for any snake that did not fail (docs/reference/deprecated.md)."""
        if any(l.status == FAILED for l in self.links):
            return FAILED
        w = self.weakest
        return UNBOUNDED if w is None else w.status

    @property
    def bounded(self) -> bool:
        return (not any(l.status == FAILED for l in self.links)
                and any(l.status != UNBOUNDED for l in self.links))

    @property
    def weakest(self) -> LinkResult | None:
        if not self.bounded:
            return None
        return min(self.links, key=lambda l: (l.limit, l.link))

    @property
    def payload(self) -> float | None:
        """Snake payload in N; None when unbounded or when a joint failed."""
        w = self.weakest
        return None if w is None else w.payload

    @property
    def weakest_link(self) -> int | None:
        w = self.weakest
        return None if w is None else w.link

    @property
    def binding(self) -> str | None:
        w = self.weakest
        return None if w is None else w.binding

    @property
    def per_link(self) -> list[float]:
        return [l.limit for l in self.links]

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready summary (no NaN or inf: absent numbers are None)."""
        links = []
        for l in self.links:
            d = asdict(l)
            d.pop("extra")
            for k in ("tendon_tensions", "wrap_deg"):
                if d[k] is None:
                    d.pop(k)
            d.update(l.extra)
            links.append(d)
        out = {
            "name": self.name,
            "method": self.method,
            "status": self.status,
            "bounded": self.bounded,
            "payload": self.payload,
            "weakest_link": self.weakest_link,
            "binding": self.binding,
            "time_s": self.time_s,
            "tendon_state": self.tendon_state,
            "tendon_friction": self.tendon_friction,
            "links": links,
        }
        if self.locked is not None:                  # a robot with an inner snake (§9)
            out["locked"] = self.locked
            if self.locked == "both":
                out["payload_single"] = self.payload_single
        if self.contacts:                             # contacts along the body (§3.2)
            out["payload_unsupported"] = self.payload_unsupported
            out["contact_forces"] = (None if self.contact_forces is None
                                     else [f.to_dict() for f in self.contact_forces])
            if self.support_note:
                out["support_note"] = self.support_note
            if self.required is not None:
                out.update(self.required.to_dict())
        return out


def link_results(links: Any, payloads: Any, state: Any, robot: Any, wrench: Any,
                 statuses: Any, **fields: Any) -> list[LinkResult]:
    """:class:`LinkResult` records for several joints from their contact ``state`` at the slip
    load, all arrays over those joints (``wrench`` their :class:`JointWrench`, arrays (m, 3)).

    The binding constraint, the paper's angles and the equilibrium residual are computed here,
    vectorised and the same way for every solver. ``fields`` are per-joint sequences.
    """
    import numpy as np

    from ..model.contact import binding_constraint, contact_angles, equilibrium_residual

    payloads = np.asarray(payloads, dtype=float)
    F, M = wrench.at(payloads)
    angles = [np.degrees(a) for a in contact_angles(state, wrench.frame)]
    binding = binding_constraint(state, robot, wrench.axis, wrench.scale(robot.contact_radius))
    residual = equilibrium_residual(F, M, state, robot.contact_radius)
    out = []
    for j, link in enumerate(links):
        a, b, g = (_opt(x[j]) for x in angles)
        out.append(LinkResult(
            link=int(link), status=str(statuses[j]), payload=float(payloads[j]), binding=str(binding[j]),
            F_N=float(state.normal_force[j]), F_f=float(state.friction_force[j]),
            M_t=float(state.torsion[j]), alpha_deg=a, beta_deg=b, gamma_deg=g,
            residual=float(residual[j]), **{k: v[j] for k, v in fields.items()}))
    return out


_NUMBERS = ("payload", "F_N", "F_f", "M_t", "alpha_deg", "beta_deg", "gamma_deg", "residual")


def plain(value: Any) -> Any:
    """``value`` in Python's own types (numpy scalars and arrays converted, in dicts, lists and
    tuples too), for JSON and YAML: the one such conversion of the package."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    return value


def _opt(x: Any) -> float | None:
    x = float(x)
    return None if math.isnan(x) else x
