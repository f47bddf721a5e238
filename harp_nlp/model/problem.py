"""A payload problem: robot, shape, tensions, load and gravity; its YAML schema and checks.

One scenario per file (docs/guide/problem-files.md). Every ``robot`` key is optional and defaults
to docs/model.md §7; ``shape`` and ``tensions`` are required; ``load`` defaults to a hanging load
at the distal link's origin, ``gravity`` to [0, 0, -9.81]. SI units unless a key says
``_deg``. A problem round-trips: ``load_problem(p.save(path))`` equals ``p``.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from . import _checks as check
from . import shapes
from ..errors import ProblemError
from .keys import children
from .reader import load_yaml, read_text
from .robot import Robot
from .shapes import Shape
from .body_contacts import BodyContact, check_contacts, contact_maps
from .inner import DEFAULT_INNER_TENSION, BOTH, OUTER, check_locked
from .loads import BodyLoads, PointLoad, check_loads
from .tendons import PULLED, WORST, check_state
from .uncertainty import Uncertainty
from .wrench import JointWrench, joint_wrenches

#: The keys a problem file may hold, from the one key table (:mod:`.keys`).
TOP_KEYS = children("")
LOAD_KEYS = children("load")
DEFAULT_GRAVITY = (0.0, 0.0, -9.81)
DEFAULT_DIRECTION = (0.0, 0.0, -1.0)


@dataclass(frozen=True, eq=False)
class Problem:
    """One scenario: a robot in a shape, its tendon tensions, the load and gravity.

    A frozen dataclass: change it with :func:`dataclasses.replace` or :meth:`with_tensions`.
    It round-trips through a problem file (:meth:`save`, :func:`load_problem`).

    Parameters
    ----------
    robot : Robot
        The robot (default: the paper's prototype, docs/model.md §7).
    shape : Shape, optional
        The joint angles; default straight.
    tensions : sequence of float, optional
        T_k, N, one per tendon; default 20 N each.
    load_direction : sequence of 3 float
        The load's direction in the world frame (normalised); default [0, 0, -1].
    load_point : sequence of 3 float
        Where the load acts, m, in the frame of link ``load_link``; default its origin.
    load_link : int, optional
        The link the payload acts on, 1..n (docs/model.md §3.1); None: the distal link n.
    loads : sequence of PointLoad (or of mappings as in a file), optional
        Known point loads on any link (docs/model.md §3.1).
    gravity : sequence of 3 float
        m/s^2, default [0, 0, -9.81].
    name : str
        A label for reports.
    uncertainty : harp_nlp.model.uncertainty.Uncertainty, optional
        Which parameters are uncertain, for :func:`harp_nlp.sample_payload` and
        :func:`harp_nlp.guarantee_payload`.
    contacts : sequence of BodyContact or of mappings, optional
        Supports along the body (docs/model.md §3.2), each with a required ``max_force``;
        solved by the whole-snake program (:func:`harp_nlp.solve`). Not with ``robot.inner``
        nor with ``tendon_state="worst"``.

    Raises
    ------
    ProblemError
        If a value is malformed (it names the key): a shape of another joint count, a bend beyond
        ``robot.max_bend_deg``, negative tensions or the wrong count, a zero load direction.

    Examples
    --------
    >>> import harp_nlp
    >>> robot = harp_nlp.Robot(links=3)
    >>> p = harp_nlp.Problem(robot=robot, shape=harp_nlp.shapes.arc(3, bend_deg=2), tensions=(10, 10, 10))
    >>> p.with_tensions(12).tensions
    (12.0, 12.0, 12.0)
    """

    robot: Robot = field(default_factory=Robot)
    shape: Shape | None = None
    tensions: tuple[float, ...] | None = None
    load_direction: tuple[float, float, float] = DEFAULT_DIRECTION
    load_point: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gravity: tuple[float, float, float] = DEFAULT_GRAVITY
    name: str = ""
    uncertainty: Uncertainty | None = None
    #: ``pulled`` (default), ``released`` or ``worst``: the tendons' friction state (docs/model.md §8)
    tendon_state: str = PULLED
    #: T' (N), the inner snake's central cable (docs/model.md §9.1); None: 30 N with robot.inner
    inner_tension: float | None = None
    #: ``outer`` (default), ``inner`` or ``both``: which snake is locked (docs/model.md §9.2)
    locked: str = OUTER
    #: the link the payload acts on (1..n); None: the distal link (docs/model.md §3.1)
    load_link: int | None = None
    #: known point loads on any link (docs/model.md §3.1)
    loads: tuple[PointLoad, ...] = ()
    #: supports along the body (docs/model.md §3.2), :class:`~.body_contacts.BodyContact`; none: ()
    contacts: tuple[BodyContact, ...] = ()

    def __post_init__(self) -> None:
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        if not isinstance(self.robot, Robot):
            raise ProblemError("expected a Robot", key="robot")
        n, K = self.robot.links, self.robot.tendons
        if self.shape is None:
            set_("shape", shapes.straight(n))
        elif not isinstance(self.shape, Shape):
            raise ProblemError("expected a Shape", key="shape")
        elif self.shape.joints != n:
            raise ProblemError(f"has {self.shape.joints} joints, robot.links is {n}", key="shape")
        limit = self.robot.max_bend_deg
        if limit is not None:
            bend = np.degrees(np.abs(self.shape.phi))
            worst = int(np.argmax(bend))
            if bend[worst] > limit * (1 + 1e-12):
                raise ProblemError(f"joint {worst + 1} bends {bend[worst]:.6g} deg, beyond "
                                   f"robot.max_bend_deg = {limit:g}", key="shape")
        tensions = (20.0,) * K if self.tensions is None else self.tensions
        set_("tensions", check.numbers(tensions, "tensions", nonnegative=True))
        if len(self.tensions) != K:
            raise ProblemError(f"expected {K} tensions (one per tendon in "
                               f"robot.tendon_angles_deg), got {len(self.tensions)}", key="tensions")
        u = np.array(check.numbers(self.load_direction, "load.direction", length=3))
        norm = float(np.linalg.norm(u))
        if not norm > 1e-12:
            raise ProblemError("must not be the zero vector", key="load.direction")
        set_("load_direction", tuple(float(x) for x in u / norm))
        set_("load_point", check.numbers(self.load_point, "load.point", length=3))
        set_("gravity", check.numbers(self.gravity, "gravity", length=3))
        if self.load_link is not None:
            set_("load_link", check.integer(self.load_link, "load.link", minimum=1, maximum=n, bound="robot.links"))
        set_("loads", check_loads(self.loads, n))
        set_("name", check.text(self.name, "name"))
        check_state(self.tendon_state)
        inner = self.robot.inner
        check_locked(self.locked, inner)
        if self.inner_tension is not None:
            if inner is None:
                raise ProblemError("needs a robot.inner block (the inner snake)", key="inner_tension")
            set_("inner_tension", check.number(self.inner_tension, "inner_tension", nonnegative=True))
        elif inner is not None:
            set_("inner_tension", DEFAULT_INNER_TENSION)
        if inner is not None:
            inner.robot(self.robot)                       # its channel against the pitch
        if self.locked == BOTH and self.tendon_state == WORST:
            raise ProblemError("worst is not modelled with both snakes locked (choose pulled or "
                               "released)", key="tendon_state")
        set_("contacts", check_contacts(self.contacts, n))
        if self.contacts and inner is not None:
            raise ProblemError("are modelled on the outer snake alone (no robot.inner)", key="contacts")
        if self.contacts and self.tendon_state == WORST:
            raise ProblemError("worst is not modelled with contacts (choose pulled or released)",
                               key="tendon_state")
        if self.uncertainty is not None:
            if not isinstance(self.uncertainty, Uncertainty):
                raise ProblemError("expected an Uncertainty", key="uncertainty")
            self.uncertainty.check(self.tensions, len(self.loads))

    @property
    def payload_link(self) -> int:
        """The link the payload acts on: :attr:`load_link`, or the distal link n."""
        return self.robot.links if self.load_link is None else self.load_link

    @property
    def body_loads(self) -> BodyLoads | None:
        """The known loads as solver arrays (None: no known load)."""
        return BodyLoads.of(self.loads)

    def wrenches(self, locked: str | None = None, outer_links: int | None = None,
                 inner_links: int | None = None) -> JointWrench:
        """F0, F1, M0, M1 of every joint (docs/model.md §3); with ``robot.inner``, of the locked
        single-snake state (§9.2; ``locked``, default the problem's), whose contact is
        :attr:`carrier`'s, with the snakes at ``outer_links`` and ``inner_links`` links of the
        shape (default all: the gait's partly advanced snakes, §9.4)."""
        if self.robot.inner is None:
            return joint_wrenches(self.robot, self.shape.phi, self.shape.theta, self.tensions,
                                  self.load_direction, self.gravity, self.load_point, self.tendon_state,
                                  load_link=self.load_link, loads=self.body_loads)
        locked = self.locked if locked is None else locked
        if locked == BOTH:
            raise ProblemError("both snakes locked have two contacts per joint: see Problem.shared_parts",
                               key="locked")
        from .states import locked_wrenches
        return locked_wrenches(self.robot, locked, self.shape.phi, self.shape.theta, self.tensions,
                               self.inner_tension, self.load_direction, self.gravity, self.load_point,
                               self.tendon_state, outer_links, inner_links, load_link=self.load_link,
                               loads=self.body_loads)

    def contact_maps(self) -> np.ndarray:
        """(C, n, 6, 3): each contact's map from its world force to every joint's wrench
        (:func:`~.body_contacts.contact_maps`, docs/model.md §3.2)."""
        return contact_maps(self.contacts, self.shape.phi, self.shape.theta, self.robot.link_length)

    def shared_parts(self, outer_links: int | None = None, inner_links: int | None = None):
        """The ``both`` state's three wrench parts (:class:`~.states.SharedParts`, §9.2), with the
        snakes at ``outer_links`` and ``inner_links`` links of the shape (default all, §9.4)."""
        from .states import shared_parts
        return shared_parts(self.robot, self.shape.phi, self.shape.theta, self.tensions, self.inner_tension,
                            self.load_direction, self.gravity, self.load_point, self.tendon_state,
                            outer_links, inner_links, load_link=self.load_link, loads=self.body_loads)

    @property
    def carrier(self) -> Robot:
        """The robot whose contact carries the load in a single-snake state: the outer robot, or
        in ``inner`` the inner snake as a :class:`Robot` (one central tendon)."""
        from .inner import INNER
        return self.robot.inner.robot(self.robot) if self.locked == INNER else self.robot

    @property
    def carrier_tensions(self) -> tuple[float, ...]:
        """The carrier's tendon tensions (N): :attr:`tensions`, or ``(inner_tension,)``."""
        from .inner import INNER
        return (self.inner_tension,) if self.locked == INNER else self.tensions

    def single_snake(self) -> "Problem":
        """The single-snake state of a whole HARP as a problem of one snake (docs/model.md §9.2):
        :func:`~.states.state_robot` with the carrier's tensions; the problem itself where the robot
        has no ``robot.inner``. For the one-snake solvers (the batch closed form, the C library,
        the validity check, the envelope)."""
        if self.robot.inner is None:
            return self
        if self.locked == BOTH:
            raise ProblemError("both snakes locked have two contacts per joint, which this one-snake "
                               "solver does not model (use solve or gait)", key="locked")
        from .states import state_robot
        return replace(self, robot=state_robot(self.robot, self.locked), tensions=self.carrier_tensions,
                       inner_tension=None, locked=OUTER, uncertainty=None)
    def without_contacts(self) -> "Problem":
        """The same problem without its contacts: the unsupported problem (docs/model.md §3.2)."""
        return replace(self, contacts=())

    def with_locked(self, locked: str) -> "Problem":
        """The same problem in another locked state (docs/model.md §9.2)."""
        return replace(self, locked=locked)

    def with_tensions(self, tensions: Any) -> "Problem":
        """The same problem with other tendon tensions (one number sets all of them)."""
        if np.ndim(tensions) == 0:
            tensions = (tensions,) * self.robot.tendons
        return replace(self, tensions=tuple(tensions))

    # -- files ----------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        out = {
            "name": self.name,
            "robot": self.robot.to_dict(),
            "shape": self.shape.to_dict(),
            "tensions": list(self.tensions),
            "load": {"direction": list(self.load_direction), "point": list(self.load_point)},
            "gravity": list(self.gravity),
        }
        if self.load_link is not None:
            out["load"]["link"] = self.load_link
        if self.loads:
            out["loads"] = [p.to_dict() for p in self.loads]
        if self.uncertainty is not None:
            out["uncertainty"] = self.uncertainty.to_dict()
        if self.tendon_state != PULLED:                    # the default: files stay as they were
            out["tendon_state"] = self.tendon_state
        if self.robot.inner is not None:
            out["inner_tension"] = self.inner_tension
        if self.locked != OUTER:
            out["locked"] = self.locked
        if self.contacts:
            out["contacts"] = [c.to_dict() for c in self.contacts]
        return out

    @classmethod
    def from_dict(cls, data: Any) -> "Problem":
        data = check.mapping(data, "", TOP_KEYS)
        for key in ("shape", "tensions"):
            if key not in data:
                raise ProblemError("missing (required)", key=key)
        robot = Robot.from_dict({} if data.get("robot") is None else data["robot"])   # `robot:` alone: defaults
        load = check.mapping({} if data.get("load") is None else data["load"], "load", LOAD_KEYS)
        return cls(robot=robot,
                   shape=shapes.from_dict(data["shape"], robot.links),
                   tensions=data["tensions"],
                   load_direction=load.get("direction", DEFAULT_DIRECTION),
                   load_point=load.get("point", (0.0, 0.0, 0.0)), load_link=load.get("link"),
                   loads=data.get("loads"),
                   gravity=data.get("gravity", DEFAULT_GRAVITY),
                   name=data.get("name", ""),
                   tendon_state=data.get("tendon_state", PULLED),
                   inner_tension=data.get("inner_tension"), locked=data.get("locked", OUTER),
                   contacts=data.get("contacts"),
                   uncertainty=Uncertainty.from_dict(data["uncertainty"]) if "uncertainty" in data else None)

    def save(self, path: str | os.PathLike) -> Path:
        """Write the problem as a problem file (YAML); ``load_problem`` reads it back equal.

        Raises
        ------
        ProblemError
            ``path`` is not a file name, is a directory, or is in a directory that does not
            exist (key ``path``); nothing is written.
        """
        if not isinstance(path, (str, os.PathLike)) or not str(path):
            raise ProblemError(f"expected a file name, got {check._show(path)}", key="path")
        path = Path(path)
        if path.is_dir():
            raise ProblemError(f"cannot write {str(path)!r}: it is a directory, give a file name", key="path")
        if not path.parent.is_dir():
            raise ProblemError(f"cannot write {str(path)!r}: no directory {str(path.parent)!r}", key="path")
        path.write_text(yaml.safe_dump(self.to_dict(), sort_keys=False, default_flow_style=None))
        return path


def expect_problem(value: Any, key: str = "problem") -> Problem:
    """``value`` if it is a :class:`Problem`; else a :class:`ProblemError` naming ``key``.

    The functions that take a problem take a :class:`Problem` object only, never a path (one
    reader, :func:`load_problem`, whose errors name the file): a path is refused with that hint.
    """
    if isinstance(value, Problem):
        return value
    hint = (": read the file with harp_nlp.load_problem(path)" if isinstance(value, (str, os.PathLike))
            else "")
    raise ProblemError(f"expected a Problem, got {type(value).__name__}{hint}", key=key)


def load_problem(path: str | os.PathLike) -> Problem:
    """Read one problem file through the bounded YAML 1.2 reader (``harp_nlp.model.reader``).

    Parameters
    ----------
    path : str or os.PathLike
        The file; ``-`` reads standard input.

    Returns
    -------
    Problem
        The problem; its name defaults to the file's stem.

    Raises
    ------
    ProblemError
        On any defect, naming the file and the key: a missing or unreadable file, text that is not
        YAML, an unknown key (with its near miss), a value out of range, a file beyond the limits.

    Examples
    --------
    >>> import harp_nlp
    >>> p = harp_nlp.load_problem("problems/straight.yaml")
    >>> p.name, p.robot.links, p.tensions
    ('straight snake, equal tensions', 20, (35.0, 35.0, 35.0))
    """
    file = str(path)
    data = load_yaml(read_text(path), file)
    if data is None:
        raise ProblemError("the file is empty", file=file)
    try:
        problem = Problem.from_dict(data)
    except ProblemError as e:
        raise e.with_file(file) from None
    named = isinstance(data, dict) and "name" in data       # an explicit "" stays ""
    return problem if named or file == "-" else replace(problem, name=Path(path).stem)
