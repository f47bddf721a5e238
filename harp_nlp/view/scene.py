"""The 3D scene of one snake at real dimensions (m), from the package's kinematics (eqs. 1-5):
link frames, joint centres, tendon polylines through the channels, the load point; and the
colours of the figures (viridis over friction utilisation 0..1).

Only arrays here; :mod:`.app` sends them to the browser.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.kinematics import link_frames, tendon_points, to_world
from ..model.loads import load_points
from ..model.problem import Problem


@dataclass
class SnakeGeometry:
    """World-frame geometry of one problem's snake, m."""

    rotations: np.ndarray      #: (n+1, 3, 3), link 0 the base
    origins: np.ndarray        #: (n+1, 3), O_0 .. O_n; joint i turns about O_{i-1}
    tendons: np.ndarray        #: (K, P, 3), each tendon's polyline: channel exits and entries
    tip: np.ndarray            #: (3,), the load point
    link_length: float
    contact_radius: float

    @property
    def length(self) -> float:
        return self.link_length * (len(self.origins) - 1)


def geometry(problem: Problem) -> SnakeGeometry:
    """The snake of ``problem`` in world coordinates (eq. 5 frames, eqs. 1-2 channel points)."""
    r = problem.robot
    R, O = link_frames(problem.shape.phi, problem.shape.theta, r.link_length)
    entry, exit_ = tendon_points(r)
    a, b = to_world(R, O, entry), to_world(R, O, exit_)              # (n+1, K, 3)
    # a tendon runs through link i's channel (entry a_i to exit b_i), then free to a_{i+1}
    path = np.stack([a, b], axis=1).reshape(-1, r.tendons, 3)         # a0, b0, a1, b1, ...
    tip = O[-1] + R[-1] @ np.asarray(problem.load_point)
    return SnakeGeometry(R, O, np.swapaxes(path, 0, 1), tip, r.link_length, r.contact_radius)


def point_on_link(g: SnakeGeometry, entry) -> np.ndarray:
    """World point (m) of a contact or a known load: ``entry.point`` in link ``entry.link``'s frame."""
    return load_points(g.rotations, g.origins, entry.link, entry.point)


def segments(polylines: np.ndarray) -> np.ndarray:
    """Polylines (K, P, 3) as line segments (K (P-1), 2, 3)."""
    return np.stack([polylines[:, :-1], polylines[:, 1:]], axis=2).reshape(-1, 2, 3)


_LUT: list[np.ndarray] = []
#: The colour of a joint whose utilisation exceeds 1 (it slips, or lifts off): outside viridis.
SLIP = (230, 0, 180)
#: Utilisation above 1 + this is slipping (at the payload the weakest joint is at 1 to rounding).
SLIP_TOLERANCE = 1e-6


def viridis(values: np.ndarray) -> np.ndarray:
    """RGB 0..255 (m, 3) of ``values`` clipped to [0, 1] (inf, a lifted-off joint: 1): the
    figures' colour map, sampled once at 256 levels."""
    if not _LUT:
        from matplotlib import colormaps
        _LUT.append((np.asarray(colormaps["viridis"](np.linspace(0, 1, 256)))[:, :3] * 255).astype(np.uint8))
    v = np.clip(np.nan_to_num(np.asarray(values, dtype=float), nan=1.0, posinf=1.0), 0.0, 1.0)
    return _LUT[0][np.rint(v * 255).astype(int)]


def colours(utilisation: np.ndarray) -> np.ndarray:
    """RGB 0..255 of each link: viridis over 0..1, :data:`SLIP` above 1 (a slipping or
    lifted-off joint, NaN included)."""
    u = np.asarray(utilisation, dtype=float)
    rgb = viridis(u).copy()
    rgb[~(u <= 1.0 + SLIP_TOLERANCE)] = SLIP
    return rgb


def scale_bar(length: float) -> float:
    """A round length (1, 2 or 5 times a power of ten, m) of about a quarter of ``length``."""
    k = 10.0 ** np.floor(np.log10(length / 4))
    return float(max(m * k for m in (1, 2, 5) if m * k <= length / 4 * 1.0000001))


def quaternion_z_to(direction: np.ndarray) -> np.ndarray:
    """wxyz of the shortest rotation taking +z to ``direction`` (a cylinder's axis)."""
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    z = np.array([0.0, 0.0, 1.0])
    c = float(z @ d)
    if c < -1 + 1e-12:
        return np.array([0.0, 1.0, 0.0, 0.0])
    q = np.r_[1.0 + c, np.cross(z, d)]
    return q / np.linalg.norm(q)
