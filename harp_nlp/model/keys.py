"""The problem file's keys, in one table: what the reader accepts, and what the manual lists.

Every key a problem file may hold is one :class:`Key` of :data:`KEYS`: its dotted path, its
type, its default, its unit, its limit and what it means. :meth:`Robot.from_dict
<harp_nlp.model.robot.Robot.from_dict>` and :meth:`Problem.from_dict
<harp_nlp.model.problem.Problem.from_dict>` take their allowed keys from it (:func:`children`),
and the manual's problem-file reference is generated from it, so the two cannot drift
(``tests/test_docs.py`` checks the table against the dataclasses and the reader).

Examples
--------
>>> from harp_nlp.model.keys import children, key
>>> children("load")
('direction', 'point', 'link')
>>> key("robot.friction").default
0.58
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..limits import MAX_CONTACTS, MAX_LINKS, MAX_TENDONS

#: The default of a key that has none: the file must give it.
REQUIRED = "required"


@dataclass(frozen=True)
class Key:
    """One key of a problem file.

    Parameters
    ----------
    path : str
        Dotted path from the top level, e.g. ``"robot.friction"``; ``"shape.arc.bend_deg"`` is
        an argument of a shape form.
    type : str
        What the value is, in words (``"number"``, ``"list of 3 numbers"``, ``"mapping"``).
    default : Any
        The value taken when the key is absent; :data:`REQUIRED` if the file must give it,
        ``None`` if absent means "none" (e.g. no joint limit).
    unit : str
        SI unit of the value (``""`` for none); keys ending in ``_deg`` are in degrees.
    limit : str
        The range a value must lie in, in words (``""``: any finite value below 1e12).
    description : str
        What the key means, with the paper's symbol and equation where it has one.
    """

    path: str
    type: str
    default: Any
    unit: str
    limit: str
    description: str

    @property
    def name(self) -> str:
        """The key as the file spells it: :attr:`path` after its :attr:`parent`."""
        return self.path[len(self.parent) + 1:] if self.parent else self.path

    @property
    def parent(self) -> str:
        """The path of the mapping that holds this key (``""`` for the top level): the longest
        prefix of :attr:`path` that is itself a key, so a name may hold a dot (the uncertainty
        block's flat ``inner.friction``)."""
        head = self.path
        while "." in head:
            head = head.rsplit(".", 1)[0]
            if head in _BY_PATH:
                return head
        return ""


_SPEC = ("mapping: exactly one of normal: [mean, std], uniform: [lo, hi], interval: [lo, hi]")

#: Every key of a problem file, in the order the manual lists them.
KEYS: tuple[Key, ...] = (
    Key("name", "text", "", "", "", "a label for reports; default: the file's stem"),
    Key("robot", "mapping", {}, "", "", "the robot's geometry; every key optional (docs/model.md §7)"),
    Key("robot.links", "integer", 20, "", f"1 .. {MAX_LINKS}", "n, the number of links (and joints)"),
    Key("robot.link_length", "number", 8.5e-3, "m", "> 0, >= 1 nm",
        "L, pitch between rotation centres (paper: 170 mm / 20)"),
    Key("robot.tendon_radius", "number", 4.95e-3, "m", "> 0, >= 1 nm; or 0 (one central tendon)", "r, tendon radius, eq. (1)"),
    Key("robot.channel_length", "number", 6.0e-3, "m", "> 0, >= 1 nm, < link_length",
        "d, length of a link's tendon channel, eq. (2) (assumed: not in the paper)"),
    Key("robot.contact_radius", "number", 6.35e-3, "m", "> 0, >= 1 nm",
        "r_o, radius of the contact sphere, eq. (15)"),
    Key("robot.ring_radius", "number", 5.0e-3, "m", "> 0, >= 1 nm",
        "r_c, radius of the contact ring; mu_m = friction * ring_radius, eq. (16) (assumed)"),
    Key("robot.friction", "number", 0.58, "", "> 0", "mu_f, link-to-link Coulomb friction (calibrated)"),
    Key("robot.link_mass", "number", 1.0e-3, "kg", ">= 0", "m, mass of one link (assumed)"),
    Key("robot.com", "list of 3 numbers", None, "m", "",
        "each link's centre of mass in its own frame; none: [-L/2, 0, 0]"),
    Key("robot.tendon_angles_deg", "list of numbers", [-90.0, 30.0, 150.0], "deg",
        f"3 .. {MAX_TENDONS} tendons, no two at one angle; or 1 at tendon_radius 0", "a_k, the tendons' angles about the axis, eq. (1)"),
    Key("robot.max_bend_deg", "number", None, "deg", "> 0",
        "the joint limit |phi_i|; shapes beyond it are refused; none: no limit"),
    Key("robot.tendon_friction", "number", 0.0, "", ">= 0",
        "mu_t, friction of the tendons in their channels (docs/model.md §8); 0: none"),
    Key("robot.inner", "mapping", None, "", "",
        "the inner snake (docs/model.md §9); every key optional; none: the outer snake alone"),
    Key("robot.inner.contact_radius", "number", 3.0e-3, "m", "> 0", "r_o', its contact sphere (assumed)"),
    Key("robot.inner.ring_radius", "number", 2.4e-3, "m", "> 0", "r_c', its contact ring (assumed)"),
    Key("robot.inner.friction", "number", 0.58, "", "> 0", "mu_f', its link-to-link friction (assumed)"),
    Key("robot.inner.link_mass", "number", 0.25e-3, "kg", ">= 0", "m', mass of one inner link (assumed)"),
    Key("robot.inner.com", "list of 3 numbers", None, "m", "",
        "each inner link's centre of mass in its frame; none: [-L/2, 0, 0]"),
    Key("robot.inner.channel_length", "number", 6.0e-3, "m", "> 0, < link_length",
        "d', the central cable's channel in a link (assumed)"),
    Key("robot.inner.tendon_friction", "number", 0.0, "", ">= 0", "mu_t' of the central cable"),
    Key("robot.inner.load_share", "number", None, "", "0 .. 1",
        "the inner contact's fixed share of the rest of the wrench in locked: both; none: free"),
    Key("shape", "mapping", REQUIRED, "", "exactly one form", "the joint angles, in one of the forms below"),
    Key("shape.straight", "true", None, "", "", "every joint straight"),
    Key("shape.arc", "mapping", None, "", "", "the same (phi, theta) at every joint"),
    Key("shape.arc.bend_deg", "number", REQUIRED, "deg", "", "phi at every joint"),
    Key("shape.arc.direction_deg", "number", 0.0, "deg", "", "theta at every joint (0: the x-z plane)"),
    Key("shape.s_curve", "mapping", None, "", "", "+bend up to joint split, -bend after, in one plane"),
    Key("shape.s_curve.bend_deg", "number", REQUIRED, "deg", "", "|phi| at every joint"),
    Key("shape.s_curve.direction_deg", "number", 0.0, "deg", "", "theta at every joint"),
    Key("shape.s_curve.split", "integer", "links // 2", "", "0 .. links", "the last joint bent by +bend"),
    Key("shape.helix", "mapping", None, "", "", "constant bend, bending direction advancing per joint"),
    Key("shape.helix.bend_deg", "number", REQUIRED, "deg", "", "phi at every joint"),
    Key("shape.helix.twist_deg", "number", REQUIRED, "deg", "", "theta_i = direction + (i - 1) twist"),
    Key("shape.helix.direction_deg", "number", 0.0, "deg", "", "theta_1"),
    Key("shape.joints_deg", "list of [phi, theta] pairs", None, "deg", "one pair per joint",
        "explicit joint angles, [[phi_1, theta_1], ..., [phi_n, theta_n]]"),
    Key("tensions", "list of numbers", REQUIRED, "N", ">= 0, one per tendon", "T_k, the tendon tensions"),
    Key("load", "mapping", {}, "", "", "the payload's direction and point of application"),
    Key("load.direction", "list of 3 numbers", [0.0, 0.0, -1.0], "", "not zero",
        "u, the load's direction in the world frame (normalised)"),
    Key("load.point", "list of 3 numbers", [0.0, 0.0, 0.0], "m", "",
        "where the load acts, in the frame of link load.link"),
    Key("load.link", "integer", "links", "", "1 .. links",
        "the link the payload acts on (docs/model.md §3.1); default the distal link n"),
    Key("loads", "list of mappings", None, "", "at most 64 entries",
        "known point loads on any link (docs/model.md §3.1); none: no known load"),
    Key("loads.link", "integer", REQUIRED, "", "1 .. links", "k, the link the load acts on"),
    Key("loads.point", "list of 3 numbers", [0.0, 0.0, 0.0], "m", "",
        "p, where it acts, in link k's frame (as load.point)"),
    Key("loads.force", "list of 3 numbers", REQUIRED, "N", "", "f, the force, world frame"),
    Key("loads.moment", "list of 3 numbers", [0.0, 0.0, 0.0], "N m", "", "m, a pure moment, world frame"),
    Key("gravity", "list of 3 numbers", [0.0, 0.0, -9.81], "m/s^2", "", "g, in the world frame"),
    Key("uncertainty", "mapping", None, "", "",
        "uncertain parameters, for harp-nlp uncertainty (docs/guide/uncertainty.md)"),
    Key("uncertainty.friction", _SPEC, None, "", "> 0", "mu_f, one value per sample"),
    Key("uncertainty.contact_radius", _SPEC, None, "m", ">= 1 nm", "r_o, one value per sample"),
    Key("uncertainty.ring_radius", _SPEC, None, "m", ">= 1 nm", "r_c, one value per sample"),
    Key("uncertainty.tendon_radius", _SPEC, None, "m", ">= 1 nm", "r, one value per sample"),
    Key("uncertainty.link_mass", _SPEC, None, "kg", ">= 0", "m, one value per sample"),
    Key("uncertainty.tendon_friction", _SPEC, None, "", ">= 0", "mu_t, one value per sample"),
    Key("uncertainty.inner.contact_radius", _SPEC, None, "m", ">= 1 nm; needs robot.inner", "r_o' (docs/model.md §9.5)"),
    Key("uncertainty.inner.ring_radius", _SPEC, None, "m", ">= 1 nm; needs robot.inner", "r_c'"),
    Key("uncertainty.inner.friction", _SPEC, None, "", "> 0; needs robot.inner", "mu_f'"),
    Key("uncertainty.inner.link_mass", _SPEC, None, "kg", ">= 0; needs robot.inner", "m'"),
    Key("uncertainty.inner.channel_length", _SPEC, None, "m", "< link_length; needs robot.inner", "d'"),
    Key("uncertainty.inner.tendon_friction", _SPEC, None, "", ">= 0; needs robot.inner", "mu_t'"),
    Key("uncertainty.inner.load_share", _SPEC, None, "", "bounded, in [0, 1]; needs robot.inner",
        "the inner's fixed share 1 - s_i in both"),
    Key("uncertainty.inner_tension", _SPEC, None, "N", ">= 0; needs robot.inner", "T', the value itself"),
    Key("uncertainty.tensions", _SPEC + " (+ relative: true), or a list of K of them (null: exact)",
        None, "N", "tensions stay >= 0", "an error added to each tension (relative: a fraction of it)"),
    Key("uncertainty.joint_angles_deg", _SPEC, None, "deg", "|error| <= 90",
        "a per-joint error about the joint's y and z axes (the mold's tolerance)"),
    Key("uncertainty.loads", _SPEC + " (+ relative: true), or a list of one per load (null: exact)",
        None, "N", "", "an error added to each component of a known load's force (relative: one "
        "factor per load, f (1 + e)); needs loads"),
    Key("inner_tension", "number", 30.0, "N", ">= 0; needs robot.inner",
        "T', the inner snake's central cable (docs/model.md §9.1; medsnake: 30 N, then 60 N)"),
    Key("locked", "text", "outer", "", "outer | inner | both",
        "which snake is locked (docs/model.md §9.2); inner and both need robot.inner"),
    Key("tendon_state", "text", "pulled", "", "pulled | released | worst",
        "the tendons' friction state: pulled (last tightened), released (last slackened), or "
        "worst (the least payload over every tension the sticking tendons can hold; docs/model.md §8)"),
    Key("contacts", "list of mappings", None, "", f"at most {MAX_CONTACTS} entries",
        "supports from the environment along the body (docs/model.md §3.2); none: no contact"),
    Key("contacts.link", "integer", REQUIRED, "", "1 .. links", "k, the link the support touches"),
    Key("contacts.point", "list of 3 numbers", [0.0, 0.0, 0.0], "m", "",
        "where it touches, in link k's frame (as load.point)"),
    Key("contacts.normal", "list of 3 numbers", REQUIRED, "", "not zero",
        "n, world frame, from the environment into the robot (normalised)"),
    Key("contacts.friction", "number", 0.0, "", ">= 0", "mu_e, the support's Coulomb friction"),
    Key("contacts.max_force", "number", REQUIRED, "N", ">= 0",
        "the most normal force the support can push with (required: docs/model.md §3.2)"),
)

_BY_PATH = {k.path: k for k in KEYS}


def key(path: str) -> Key:
    """The :class:`Key` at a dotted path.

    Parameters
    ----------
    path : str
        E.g. ``"robot.friction"``.

    Returns
    -------
    Key
        Its row of :data:`KEYS`.

    Raises
    ------
    KeyError
        If no key has that path.

    Examples
    --------
    >>> key("tensions").unit
    'N'
    """
    return _BY_PATH[path]


def children(parent: str) -> tuple[str, ...]:
    """The names of the keys directly under ``parent``, in table order.

    Parameters
    ----------
    parent : str
        A dotted path (``"robot"``, ``"shape.arc"``), or ``""`` for the top level.

    Returns
    -------
    tuple of str
        The allowed key names of that mapping; empty if ``parent`` holds no keys.

    Examples
    --------
    >>> children("shape")
    ('straight', 'arc', 's_curve', 'helix', 'joints_deg')
    """
    return tuple(k.name for k in KEYS if k.parent == parent)
