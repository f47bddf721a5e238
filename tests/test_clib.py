"""The C library harp_nlp/c/harp_payload.{h,c} (docs/guide/c-library.md) against the numpy
closed form, built as a C user builds it; its refusals against Python's; the Python fast path;
the OMPL C++ example; the checkout after ``pip install .``.

The C programs are compiled here (tests/c/clib_cases.c, with -std=c99 -Wall -Wextra -Werror,
and again with -fsanitize=address,undefined); where there is no C compiler, or no sanitizer
runtime, or no cmake/OMPL for the C++ example, those tests skip and say why.
"""
from __future__ import annotations

import decimal
import math
import os
import re
import shutil
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import harp_nlp
from harp_nlp import Options, ProblemError, Robot, solve_batch
from harp_nlp.model.contact import BINDINGS, holds
from harp_nlp.model.wrench import joint_wrenches
from harp_nlp.solvers import kernel

from conftest import ROOT

HERE = Path(__file__).resolve().parent
CC = os.environ.get("CC", "cc")
WARN = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]
CODES = {name: i for i, name in enumerate(BINDINGS)} | {"": 4}   # "": unbounded


def _compile(out: Path, *flags: str) -> subprocess.CompletedProcess:
    inc = harp_nlp.c_include()
    return subprocess.run([CC, *WARN, *flags, f"-I{inc}", str(HERE / "c" / "clib_cases.c"),
                           os.path.join(inc, "harp_payload.c"), "-lm", "-o", str(out)],
                          capture_output=True, text=True, timeout=120)


@pytest.fixture(scope="module")
def programs(tmp_path_factory):
    """The test driver built plain (-O2) and with the sanitizers, or the reason each is not."""
    if shutil.which(CC.split()[0]) is None:
        pytest.skip(f"no C compiler ({CC}): the C library's tests need one")
    d = tmp_path_factory.mktemp("clib")
    plain = _compile(d / "cases", "-O2")
    assert plain.returncode == 0, plain.stderr           # warnings are errors: none allowed
    asan = _compile(d / "cases_asan", "-O1", "-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all",
                    "-fno-omit-frame-pointer")
    return {"plain": d / "cases",
            "asan": d / "cases_asan" if asan.returncode == 0 else None,
            "asan_why": asan.stderr.strip().splitlines()[-1] if asan.returncode else ""}


def _run(program: Path, text: str) -> list[list[float]]:
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:abort_on_error=0", UBSAN_OPTIONS="print_stacktrace=1")
    out = subprocess.run([str(program)], input=text, capture_output=True, text=True, timeout=120, env=env)
    assert out.returncode == 0, out.stderr[-3000:]
    lines = out.stdout.splitlines()
    assert lines[0] == "selftest ok", lines[0]
    return [[float(x) for x in line.split()] for line in lines[1:]]


# -- cases -----------------------------------------------------------------------------------
def _case(robot: Robot, phi, theta, T, u, g, point, state: int = 0, load_cap: float = 1e3,
          max_bend: float = np.inf, tendon_friction: float = 0.0, want_tensions: int = 0,
          load_link: int = 0, loads=()) -> str:
    """One case of tests/c/clib_cases.c's input (``loads``: PointLoads, harp_payload_loads)."""
    com = robot.center_of_mass
    packed = [x for q in loads for x in (q.link, *q.point, *q.force, *q.moment)]
    nums = [robot.links, robot.tendons, state, load_cap, max_bend, robot.link_length, robot.tendon_radius,
            robot.channel_length, robot.contact_radius, robot.ring_radius, robot.friction, robot.link_mass,
            tendon_friction, *com, len(robot.tendon_angles), *robot.tendon_angles, *u, *point, *g,
            len(phi), *phi, len(theta), *theta, len(T), *T, want_tensions, load_link, len(loads), *packed]
    return " ".join(repr(float(x)) for x in nums)


def _scenarios(rng, count: int) -> list[dict]:
    """Random robots (3-6 tendons, 1-25 links) and problems of five kinds: scenario-like; axial
    loads (unbounded, or pulled to lift-off); heavy links on slack tendons (slipping unloaded);
    bends up to 30 deg with far load points (the rim); scaled forces, lengths and levers."""
    out = []
    for c in range(count):
        kind, K, n = c % 5, 3 + c % 4, int(rng.integers(1, 26))
        L = rng.uniform(6e-3, 12e-3)
        length = 10.0 ** rng.integers(-3, 4) if kind == 4 else 1.0
        force = 10.0 ** rng.integers(-6, 7) if kind == 4 else 1.0
        angles = np.arange(K) * 360.0 / K - 90.0 + rng.uniform(-15, 15, K)
        robot = Robot(links=n, link_length=L * length, tendon_radius=rng.uniform(3e-3, 6e-3) * length,
                      channel_length=L * rng.uniform(0.3, 0.8) * length,
                      contact_radius=rng.uniform(4e-3, 8e-3) * length, ring_radius=rng.uniform(3e-3, 6e-3) * length,
                      friction=rng.uniform(0.2, 1.0), link_mass=rng.uniform(0, 3e-3) * force,
                      com=tuple(np.r_[-L * rng.uniform(0.2, 0.8), rng.uniform(-1e-3, 1e-3, 2)] * length),
                      tendon_angles_deg=tuple(angles))
        bend = {3: 30.0, 1: 1.0}.get(kind, 8.0)
        phi = np.deg2rad(rng.uniform(-1, 1, n) * bend)
        theta = rng.uniform(-np.pi, np.pi, n)
        T = rng.uniform(5, 40, K) * force
        u = rng.normal(size=3)
        g = 9.81 * rng.normal(size=3)
        point = rng.uniform(-5e-3, 5e-3, 3) * length
        if kind == 1:
            u, g = np.r_[rng.choice([-1.0, 1.0]), rng.normal(0, 1e-3, 2)], np.zeros(3)
        if kind == 2:
            T = rng.uniform(0.2, 2.0, K)
            robot = replace(robot, link_mass=rng.uniform(5e-3, 2e-2))
        if kind == 3:
            point = point * 10.0
        if kind == 4 and rng.random() < 0.5:
            point = point + np.array([1e3, 0, 0])
        out.append(dict(robot=robot, phi=phi, theta=theta, T=T, u=u, g=g, point=point))
    return out


def _numpy(monkeypatch, s: dict) -> dict:
    """solve_batch by the numpy closed form alone (the statement of record)."""
    with monkeypatch.context() as m:
        m.setattr(kernel, "_lib", None)
        return solve_batch(s["robot"], s["phi"][None], s["theta"][None], s["T"], s["u"], gravity=s["g"],
                             load_point=s["point"])


def _exact(s: dict, link: int, load: float) -> bool:
    """Whether ``load`` passes the exact test at joint ``link`` (0-based): the joint holds just
    below it and fails just above (docs/model.md §4, contact.holds)."""
    u = s["u"] / np.linalg.norm(s["u"])
    w = joint_wrenches(s["robot"], s["phi"][None], s["theta"][None], s["T"][None], u[None], s["g"][None],
                       s["point"][None])[0:1, link]
    x = np.array([load * (1 - 1e-9), load * (1 + 1e-9)])
    h = holds(w.expand(0), s["robot"], x[:, None])[:, 0]
    return bool(h[0] and not h[1])


def _agree(monkeypatch, scenarios, rows) -> dict:
    """Per link: the C library's payloads equal the numpy closed form's to 1e-10 (relative),
    with the same unbounded and zero joints, weakest link and binding. Where a joint differs,
    the C payload must pass the exact test and the numpy one fail it (numpy's rim octic in
    expanded form can lose the crossing: the C library bisects the exact test there)."""
    stats = {"links": 0, "inf": 0, "zero": 0, "finite": 0, "numpy_wrong": 0, "max_rel": 0.0, "zero_snakes": 0}
    for s, row in zip(scenarios, rows):
        ref = _numpy(monkeypatch, s)
        n = s["robot"].links
        assert row[0] == 0, row
        per, want = np.array(row[4:4 + n]), ref["per_link"][0]
        stats["links"] += n
        for i in range(n):
            a, b = per[i], want[i]
            if (np.isinf(a) and np.isinf(b)) or (a == 0 and b == 0):
                stats["inf" if np.isinf(a) else "zero"] += 1
                continue
            rel = abs(a - b) / abs(b) if np.isfinite(b) and b != 0 else np.inf
            if rel <= 1e-10:
                stats["finite"] += 1
                stats["max_rel"] = max(stats["max_rel"], rel)
                continue
            assert np.isfinite(a) and a > 0 and _exact(s, i, a), (s, i, a, b)
            assert not (np.isfinite(b) and b > 0 and _exact(s, i, b)), (s, i, a, b)
            stats["numpy_wrong"] += 1
        if stats["numpy_wrong"] == 0 or np.array_equal(per, want):
            assert row[1] == ref["payload"][0] or abs(row[1] - ref["payload"][0]) <= 1e-10 * ref["payload"][0]
            assert int(row[2]) == ref["weakest_link"][0]
            # one word (issue 22): at a payload of 0 the constraint that fails unloaded, as Python's
            assert int(row[3]) == CODES[ref["binding"][0]], (row[:4], ref["binding"][0])
            stats["zero_snakes"] += ref["payload"][0] == 0
    return stats


def test_c_library_agrees_with_the_numpy_closed_form_per_link(programs, monkeypatch):
    rng = np.random.default_rng(161)
    scenarios = _scenarios(rng, 400)
    text = f"{len(scenarios)}\n" + "\n".join(_case(s["robot"], s["phi"], s["theta"], s["T"], s["u"], s["g"],
                                                   s["point"]) for s in scenarios)
    rows = _run(programs["plain"], text)
    stats = _agree(monkeypatch, scenarios, rows)
    # every kind of joint is there, and numpy is rarely the one that is off
    assert stats["inf"] > 100 and stats["zero"] > 100 and stats["finite"] > 2000, stats
    assert stats["zero_snakes"] > 20, stats                 # their bindings compared too
    assert stats["numpy_wrong"] <= 2e-3 * stats["links"], stats
    print("agreement:", stats)
    # the kernel in this Python is the same C: the same numbers
    for s, row in list(zip(scenarios, rows))[:50]:
        got = solve_batch(s["robot"], s["phi"], s["theta"], s["T"], s["u"], gravity=s["g"], load_point=s["point"])
        np.testing.assert_allclose(got["per_link"][0], row[4:4 + s["robot"].links], rtol=1e-13)
    if programs["asan"] is None:
        pytest.skip(f"no sanitizer runtime: {programs['asan_why']}")
    again = _run(programs["asan"], text)                    # the same cases under ASan + UBSan
    for a, b in zip(rows, again):
        np.testing.assert_allclose(b, a, rtol=1e-12, atol=0)


def test_c_library_under_x87_arithmetic_agrees_with_the_numpy_closed_form(programs, monkeypatch, tmp_path):
    """Where intermediates are wider than doubles (x87, here GCC's -mfpmath=387 in GNU mode, as an
    i386 build), the library's own sin, cos and cube root would round wrongly: it takes libm's
    there, and still agrees with numpy per link (a review found sin(1) = 0.99999999 before)."""
    import platform

    if platform.machine() not in ("x86_64", "AMD64"):
        pytest.skip(f"-mfpmath=387 is an x86-64 compiler option (this machine: {platform.machine()})")
    inc = harp_nlp.c_include()
    exe = tmp_path / "cases_x87"
    built = subprocess.run([CC, "-std=gnu99", "-O2", "-mfpmath=387", f"-I{inc}", str(HERE / "c" / "clib_cases.c"),
                            os.path.join(inc, "harp_payload.c"), "-lm", "-o", str(exe)],
                           capture_output=True, text=True, timeout=120)
    if built.returncode:
        pytest.skip(f"{CC} does not build for x87 arithmetic: {built.stderr.strip().splitlines()[-1:]}")
    scenarios = _scenarios(np.random.default_rng(163), 120)
    text = f"{len(scenarios)}\n" + "\n".join(_case(s["robot"], s["phi"], s["theta"], s["T"], s["u"], s["g"],
                                                   s["point"]) for s in scenarios)
    stats = _agree(monkeypatch, scenarios, _run(exe, text))
    assert stats["finite"] > 500 and stats["numpy_wrong"] <= 2e-3 * stats["links"], stats


def test_c_library_finds_the_rim_crossing_that_numpy_loses(programs, monkeypatch):
    """Snake 4161 of tests/test_kernel.py's random batch (seed 3): at joint 14 a nearly axial pull
    reaches the socket's rim, and the octic in expanded form loses the crossing. The numpy code
    answers 56.91 N, where the joint holds on both sides; the C library bisects the exact test
    and finds the load at which it holds just below and fails just above (the previous kernel
    handed this joint to numpy)."""
    from test_kernel import _random_batch

    base, p, (phi, theta, T, u, g, point) = _random_batch(np.random.default_rng(3), 5000)
    b = 4161
    robot = Robot(links=20, **{k: float(p[k][b]) for k in ("link_length", "tendon_radius", "channel_length",
                                                          "contact_radius", "ring_radius", "friction", "link_mass")},
                  com=tuple(p["com"][b]), tendon_angles_deg=tuple(p["tendon_angles_deg"][b]))
    s = dict(robot=robot, phi=phi[b], theta=theta[b], T=T[b], u=u[b], g=g[b], point=point[b])
    row = _run(programs["plain"], "1\n" + _case(robot, phi[b], theta[b], T[b], u[b], g[b], point[b]))[0]
    c, ref = row[4 + 13], _numpy(monkeypatch, s)["per_link"][0][13]
    assert _exact(s, 13, c) and not _exact(s, 13, ref)
    assert c == pytest.approx(57.0483, rel=1e-5) and ref == pytest.approx(56.9125, rel=1e-5)


# -- tendon friction (docs/model.md §8): pinned to harp_nlp.model.tendons --------------------------
STATES = ("pulled", "released", "worst")


def test_c_library_tendon_friction_agrees_with_the_numpy_capstan_model(programs, monkeypatch):
    from harp_nlp.solvers.closed_form import JointContact, first_slip, resolve_worst

    rng = np.random.default_rng(163)
    scenarios = [s for s in _scenarios(rng, 150) if s["robot"].links <= 10][:60]
    for c, s in enumerate(scenarios):
        s["robot"] = replace(s["robot"], tendon_friction=float(rng.uniform(0.02, 0.3)))
        s["state"] = STATES[c % 3]
    text = f"{len(scenarios)}\n" + "\n".join(
        _case(s["robot"], s["phi"], s["theta"], s["T"], s["u"], s["g"], s["point"], state=STATES.index(s["state"]),
              tendon_friction=s["robot"].tendon_friction, want_tensions=1) for s in scenarios)
    rows = _run(programs["plain"], text)
    if programs["asan"] is not None:                           # and under the sanitizers
        for a, b in zip(rows, _run(programs["asan"], text)):
            np.testing.assert_allclose(b, a, rtol=1e-12, atol=0)
    same_T = differs = 0
    for s, row in zip(scenarios, rows):
        assert row[0] == 0
        r, n, K = s["robot"], s["robot"].links, s["robot"].tendons
        with monkeypatch.context() as m:
            m.setattr(kernel, "_lib", None)
            u = s["u"] / np.linalg.norm(s["u"])
            w = joint_wrenches(r, s["phi"][None], s["theta"][None], s["T"][None], u[None], s["g"][None],
                               s["point"][None], tendon_state=s["state"])
            contact = JointContact.of(r, w.F0.shape[:-1])
            w = resolve_worst(w.referenced(contact.contact_radius), contact)
            want = first_slip(w, contact)[0][0]            # the numpy code: kernel off
        per = np.array(row[4:4 + n])
        assert np.array_equal(np.isinf(per), np.isinf(want)) and np.array_equal(per == 0, want == 0), s["state"]
        ok = np.isfinite(want) & (want != 0)
        np.testing.assert_allclose(per[ok], want[ok], rtol=1e-10)
        tensions = np.array(row[4 + n:]).reshape(n, K)
        if np.allclose(tensions, w.tendons.tensions[0], rtol=1e-12, atol=0):
            same_T += 1
        else:                                   # a tie between box points: the same payload
            differs += 1
            assert s["state"] == "worst"
        weakest = int(np.argmin(want)) + 1 if np.isfinite(want.min()) else 0
        assert int(row[2]) == weakest or abs(want[int(row[2]) - 1] - want.min()) <= 1e-10 * want.min()
    assert same_T >= 0.95 * len(scenarios), (same_T, differs)
    # friction matters: the same scenarios without it give other payloads
    plain = [_numpy(monkeypatch, dict(s, robot=replace(s["robot"], tendon_friction=0.0))) for s in scenarios[:20]]
    assert any(not np.allclose(p["per_link"][0], row[4:4 + s["robot"].links], rtol=1e-6)
               for p, row, s in zip(plain, rows, scenarios) if np.isfinite(p["per_link"][0]).any())


# -- refusals: every input Python refuses, C refuses -----------------------------------------
def _base():
    robot = Robot(links=4)
    return dict(robot=robot, phi=np.full(4, 0.02), theta=np.zeros(4), T=np.full(3, 20.0), u=np.array([0, 0, -1.0]),
                g=np.array([0, 0, -9.81]), point=np.zeros(3))


def _with(field, value):
    """A case with one robot field replaced, bypassing Robot's own checks (C must do them)."""
    s = _base()
    r = s["robot"]
    fields = dict(links=r.links, K=r.tendons, link_length=r.link_length, tendon_radius=r.tendon_radius,
                  channel_length=r.channel_length, contact_radius=r.contact_radius, ring_radius=r.ring_radius,
                  friction=r.friction, link_mass=r.link_mass, com=list(r.center_of_mass),
                  angles=list(r.tendon_angles))
    fields[field] = value
    return s, fields


def _raw_case(s, f, state=0, load_cap=1e3, max_bend=np.inf, tendon_friction=0.0, want_tensions=0) -> str:
    n = f["links"] if 0 <= f["links"] <= 1001 else 0
    phi, theta = (list(s["phi"]) * 400)[:n], (list(s["theta"]) * 400)[:n]
    nums = [f["links"], f["K"], state, load_cap, max_bend, f["link_length"], f["tendon_radius"],
            f["channel_length"], f["contact_radius"], f["ring_radius"], f["friction"], f["link_mass"],
            tendon_friction, *f["com"], len(f["angles"]), *f["angles"], *s["u"], *s["point"], *s["g"],
            n, *phi, n, *theta, len(s["T"]), *s["T"], want_tensions, 0, 0]
    return " ".join(repr(float(x)) for x in nums)


NAN, INF, DBL_MAX = float("nan"), float("inf"), sys.float_info.max
ROBOT_FAULTS = [  # (C field, value, Python Robot keyword and value, expected code)
    ("links", 0, ("links", 0), -2), ("links", 1001, ("links", 1001), -2), ("links", -3, ("links", -3), -2),
    ("link_length", NAN, ("link_length", NAN), -4), ("link_length", 1e-10, ("link_length", 1e-10), -4),
    ("link_length", 2e12, ("link_length", 2e12), -4), ("tendon_radius", -1e-3, ("tendon_radius", -1e-3), -5),
    ("tendon_radius", INF, ("tendon_radius", INF), -5), ("channel_length", 0.0, ("channel_length", 0.0), -6),
    ("contact_radius", NAN, ("contact_radius", NAN), -7), ("ring_radius", 0.0, ("ring_radius", 0.0), -8),
    ("channel_length", 8.5e-3, ("channel_length", 8.5e-3), -9), ("channel_length", 9e-3, ("channel_length", 9e-3), -9),
    ("friction", 0.0, ("friction", 0.0), -10), ("friction", -0.5, ("friction", -0.5), -10),
    ("friction", NAN, ("friction", NAN), -10), ("link_mass", -1e-3, ("link_mass", -1e-3), -11),
    ("link_mass", INF, ("link_mass", INF), -11), ("com", [0, NAN, 0], ("com", (0, NAN, 0)), -13),
    ("com", [0, 0, 2e12], ("com", (0, 0, 2e12)), -13),
    ("angles", [0.0, NAN, 1.0], ("tendon_angles_deg", (0, NAN, 60)), -14),
    ("angles", [0.0, 1.0, 0.0], ("tendon_angles_deg", (0, 60, 0)), -15),
    ("angles", [0.0, 1.0, 2 * np.pi], ("tendon_angles_deg", (0, 60, 360)), -15),
    # across the wrap (issue 22): 0 and 360 - 6e-12 deg are 6e-12 deg apart, as Python compares
    ("angles", [0.0, 1.0, np.deg2rad(360 - 6e-12)], ("tendon_angles_deg", (0, 60, 360 - 6e-12)), -15),
    ("angles", [np.deg2rad(-3e-12), 1.0, np.deg2rad(3e-12)], ("tendon_angles_deg", (-3e-12, 60, 3e-12)), -15),
]


def test_c_refuses_every_robot_python_refuses(programs):
    cases, want = [], []
    for field, value, (key, pyvalue), code in ROBOT_FAULTS:
        with pytest.raises(ProblemError):
            Robot(**({"links": 4} | {key: pyvalue}))
        s, f = _with(field, value)
        cases.append(_raw_case(s, f))
        want.append(code)
    for K, code in ((2, -3), (65, -3)):                       # fewer than 3, more than 64 tendons
        with pytest.raises(ProblemError):
            Robot(links=4, tendon_angles_deg=tuple(np.arange(K) * 360.0 / K))
        s, f = _with("K", K)
        f["angles"] = list(np.arange(min(K, 64)) * 2 * np.pi / K)
        cases.append(_raw_case(s, f))
        want.append(code)
    for program in (programs["plain"], programs["asan"]):
        if program is None:
            continue
        got = [int(r[0]) for r in _run(program, f"{len(cases)}\n" + "\n".join(cases))]
        assert got == want


LOAD_FAULTS = [  # (what to change in the case, payload_batch keyword and value, expected code)
    ("u", [0, NAN, 1], "directions", -16), ("u", [0, 0, INF], "directions", -16),
    ("u", [0, 0, 0], "directions", -17), ("u", [1e-13, 0, 0], "directions", -17),
    ("point", [NAN, 0, 0], "load_point", -18), ("point", [0, 0, 2e12], "load_point", -18),
    ("g", [0, -INF, 0], "gravity", -19),
    ("phi", [0.1, NAN, 0, 0], "phi", -22), ("phi", [0.1, 0, 2e6, 0], "phi", -22),
    ("theta", [0, 0, 0, INF], "theta", -23), ("T", [20, -1, 20], "tensions", -25),
    ("T", [20, NAN, 20], "tensions", -25), ("T", [20, 2e12, 20], "tensions", -25),
]


def test_c_refuses_every_load_and_shape_python_refuses(programs):
    cases, want = [], []
    for what, value, key, code in LOAD_FAULTS:
        s = _base()
        s[what] = np.asarray(value, float)
        args = dict(phi=s["phi"][None], theta=s["theta"][None], tensions=s["T"], directions=s["u"],
                    gravity=s["g"], load_point=s["point"])
        with pytest.raises(ProblemError) as e:
            solve_batch(s["robot"], **args)
        assert e.value.key.startswith(key)
        _, f = _with("links", 4)
        cases.append(_raw_case(s, f))
        want.append(code)
    s, f = _with("links", 4)
    for kw, code in (({"state": 3}, -20), ({"state": -1}, -20), ({"load_cap": 0.0}, -21),
                     ({"load_cap": INF}, -21), ({"load_cap": NAN}, -21), ({"load_cap": DBL_MAX}, -21),
                     ({"load_cap": 1.0000001e6}, -21), ({"max_bend": 0.0}, -26),
                     ({"max_bend": 0.01}, -24), ({"tendon_friction": -0.1}, -12), ({"tendon_friction": NAN}, -12)):
        cases.append(_raw_case(s, f, **kw))
        want.append(code)
    for bad in (0.0, INF, NAN, DBL_MAX, 1.0000001e6):            # as Options refuses them
        with pytest.raises(ProblemError):
            Options(load_cap=bad)
    with pytest.raises(ProblemError):                             # and the joint limit
        Robot(links=4, max_bend_deg=0.0)
    with pytest.raises(ProblemError, match="beyond robot.max_bend_deg"):
        solve_batch(Robot(links=4, max_bend_deg=np.degrees(0.01)), s["phi"][None], s["theta"][None], s["T"], s["u"])
    for program in (programs["plain"], programs["asan"]):
        if program is None:
            continue
        got = [int(r[0]) for r in _run(program, f"{len(cases)}\n" + "\n".join(cases))]
        assert got == want


def test_out_and_its_arrays_are_left_as_they_were_on_every_nonzero_code(programs):
    """Issue 22: on HARP_ENUMERIC the library wrote NaN into per_link (and the tensions into
    tendon_tensions) before it knew. The driver fills out and both arrays with a mark and
    reports whether a refused call changed any of them: every robot, load and shape refusal,
    and the calls that end in HARP_ENUMERIC today (tendon friction far past the capstan's range,
    released and worst; a load cap of DBL_MAX, now refused in the check)."""
    cases = []
    for field, value, _, code in ROBOT_FAULTS:
        cases.append(_raw_case(*_with(field, value), want_tensions=1))
    for what, value, _, code in LOAD_FAULTS:
        s = _base()
        s[what] = np.asarray(value, float)
        cases.append(_raw_case(s, _with("links", 4)[1], want_tensions=1))
    s, f = _with("links", 4)
    numeric = [dict(tendon_friction=1e3, state=1), dict(tendon_friction=1e3, state=2), dict(load_cap=DBL_MAX),
               dict(load_cap=2e6, state=2, tendon_friction=0.1)]
    cases += [_raw_case(s, f, want_tensions=1, **kw) for kw in numeric]
    for program in (programs["plain"], programs["asan"]):
        if program is None:
            continue
        rows = _run(program, f"{len(cases)}\n" + "\n".join(cases))
        assert len(rows) == len(cases)
        assert [r for r in rows if r[0] < 0 and r[1] != 0] == [], "out written on a nonzero code"
        assert all(r[0] < 0 and len(r) == 2 for r in rows), rows
        assert {int(r[0]) for r in rows[-len(numeric):]} >= {-21}


def test_tensions_are_those_of_a_call_without_per_link_in_every_state(programs):
    """harp_payload writes tendon_tensions in a second pass (issue 22, out left alone until the
    payloads are whole): the same payloads with and without the tensions asked for, and the
    tensions of each state the capstan model's (pulled below, released above T e^0 = T at the
    first joint's segment, worst within the box)."""
    s, f = _with("links", 4)
    cases = [_raw_case(s, f, state=st, tendon_friction=mu, want_tensions=w)
             for st in (0, 1, 2) for mu in (0.0, 0.2) for w in (0, 1)]
    rows = _run(programs["plain"], f"{len(cases)}\n" + "\n".join(cases))
    n, K = 4, 3
    for plain, with_t in zip(rows[::2], rows[1::2]):
        assert plain == with_t[:4 + n]                       # payload, link, binding, per_link
    T = {(st, mu): np.array(rows[2 * (2 * st + (mu > 0)) + 1][4 + n:]).reshape(n, K)   # the w = 1 rows
         for st in (0, 1, 2) for mu in (0.0, 0.2)}
    for st in (0, 1, 2):
        np.testing.assert_array_equal(T[st, 0.0], np.full((n, K), 20.0))   # frictionless: T_k everywhere
    assert (T[0, 0.2] < 20.0).all() and (T[1, 0.2] > 20.0).all()           # W > 0 at every joint
    assert ((T[2, 0.2] >= T[0, 0.2] * (1 - 1e-12)) & (T[2, 0.2] <= T[1, 0.2] * (1 + 1e-12))).all()


def test_one_tendon_on_the_axis_is_three_at_a_nanometre(programs, monkeypatch):
    """A central tendon (tendon_radius 0, from 1 tendon: an inner snake's) is accepted, and its
    payload is the numpy closed form's for three tendons of a third of its tension each at
    1e-9 m from the axis (their moments differ by 1e-9 m x the tension); bent, in every state."""
    rng = np.random.default_rng(22)
    cases, refs = [], []
    for k in range(6):
        s = _base()
        s["phi"], s["theta"] = np.deg2rad(rng.uniform(-6, 6, 4)), rng.uniform(-np.pi, np.pi, 4)
        s["robot"] = Robot(links=4, tendon_radius=1e-9, tendon_friction=0.1)
        s["T"] = np.full(3, 20.0)
        with monkeypatch.context() as m:
            m.setattr(kernel, "_lib", None)
            refs.append(solve_batch(s["robot"], s["phi"][None], s["theta"][None], s["T"], s["u"],
                                      tendon_state=STATES[k % 3])["per_link"][0])
        for K in (1, 3):                                    # one at 3T; three at T, all on the axis
            s1, f = dict(s), _with("links", 4)[1]
            f.update(K=K, tendon_radius=0.0, angles=list(s["robot"].tendon_angles)[:K])
            s1["T"] = np.full(K, 60.0 / K)
            cases.append(_raw_case(s1, f, state=k % 3, tendon_friction=0.1))
    rows = _run(programs["plain"], f"{len(cases)}\n" + "\n".join(cases))
    for ref, one, three in zip(refs, rows[::2], rows[1::2]):
        assert one[0] == 0 and three[0] == 0
        np.testing.assert_allclose(one[4:], three[4:], rtol=1e-12)
        np.testing.assert_allclose(one[4:], ref, rtol=1e-6)
    s, f = _with("links", 4)
    f.update(K=1, angles=[0.0])                                  # off the axis: still 3 or more
    assert _run(programs["plain"], "1\n" + _raw_case(dict(s, T=np.array([60.0])), f))[0][0] == -3


def test_the_headers_limits_are_harp_nlps():
    """harp_payload.h's HARP_MAX_LINKS, _TENDONS and _LOAD_CAP are harp_nlp.limits' (the C
    library refuses what Python refuses: a load cap beyond 1e6 included, issue 22)."""
    from harp_nlp import limits

    header = (Path(harp_nlp.c_include()) / "harp_payload.h").read_text()
    got = {m[1]: float(m[2]) for m in re.finditer(r"#define HARP_MAX_(\w+) (\S+)", header)}
    assert got["LINKS"] == limits.MAX_LINKS and got["TENDONS"] == limits.MAX_TENDONS
    assert got["LOAD_CAP"] == limits.MAX_LOAD_CAP == Options(load_cap=limits.MAX_LOAD_CAP).load_cap


def test_strerror_of_int_min_is_defined_under_ubsan(programs):
    """Issue 22: harp_strerror negated its code, and -INT_MIN overflows (UBSan stopped there).
    The driver's self test asks for INT_MIN and INT_MAX; under -fsanitize=undefined with
    -fno-sanitize-recover any overflow ends the program before "selftest ok"."""
    if programs["asan"] is None:
        pytest.skip(f"no sanitizer runtime: {programs['asan_why']}")
    assert _run(programs["asan"], "0") == []


def test_every_code_has_a_message_naming_its_field():
    if not kernel.available():
        pytest.skip("the compiled kernel is not built")
    fields = {-2: "robot.links", -3: "robot.tendons", -9: "channel_length", -10: "robot.friction",
              -15: "tendon_angles", -17: "zero vector", -20: "tendon_state", -22: "phi", -24: "max_bend",
              -25: "tensions"}
    for code, word in fields.items():
        assert word in kernel._lib.strerror(code)
    assert all(kernel._lib.strerror(c) for c in range(-40, 3))


# -- the Python fast path ------------------------------------------------------------------------
def test_validity_checker_and_one_snake_payload_batch_equal_the_general_path(monkeypatch):
    if not kernel.available():
        pytest.skip("the compiled kernel is not built")
    p = harp_nlp.load_problem(ROOT / "problems" / "straight.yaml")
    rng = np.random.default_rng(162)
    phis, thetas = np.deg2rad(rng.uniform(-8, 8, (300, 20))), rng.uniform(-np.pi, np.pi, (300, 20))
    checker = harp_nlp.ValidityChecker(p, require_payload=1.0, max_bend_deg=7.0)
    valid, payload = checker.batch(phis, thetas)
    with monkeypatch.context() as m:                              # the numpy closed form alone
        m.setattr(kernel, "_lib", None)
        slow = harp_nlp.ValidityChecker(p, require_payload=1.0, max_bend_deg=7.0)
        ref_valid = [slow(a, b) for a, b in zip(phis, thetas)]
        ref = [slow.payload(a, b) for a, b in zip(phis, thetas)]
    beyond = np.abs(phis).max(axis=1) > np.deg2rad(7.0)
    assert beyond.any() and (~beyond).any() and 0 < np.mean(ref_valid) < 1
    assert list(valid) == ref_valid == [checker(a, b) for a, b in zip(phis, thetas)]
    np.testing.assert_allclose(payload[~beyond], np.array(ref)[~beyond], rtol=1e-10)
    assert np.isnan(payload[beyond]).all()
    np.testing.assert_allclose([checker.payload(a, b) for a, b in zip(phis, thetas)], ref, rtol=1e-10)
    assert checker.calls == 600
    # one snake through payload_batch: the same dict as the general path's
    for k in range(5):
        fast = solve_batch(p.robot, phis[k], thetas[k], p.tensions, p.load_direction)
        general = solve_batch(p.robot, phis[k:k + 2], thetas[k:k + 2], p.tensions, p.load_direction)
        np.testing.assert_allclose(fast["per_link"][0], general["per_link"][0], rtol=1e-14)
        assert fast["weakest_link"][0] == general["weakest_link"][0] and fast["binding"][0] == general["binding"][0]
    # bad shapes still get the general path's ProblemError, naming the key
    bad = phis[0].copy()
    bad[3] = np.nan
    with pytest.raises(ProblemError) as e:
        solve_batch(p.robot, bad, thetas[0], p.tensions, p.load_direction)
    assert e.value.key == "phi[0][3]"
    with pytest.raises(ProblemError) as e:
        harp_nlp.ValidityChecker(p, require_payload=1.0)(bad, thetas[0])
    assert e.value.key == "phi[0][3]"
    with pytest.raises(ProblemError) as e:
        solve_batch(p.robot, phis[0], thetas[0], p.tensions, (0, 0, 0))
    assert e.value.key == "directions[0]"
    assert harp_nlp.ValidityChecker(p, require_payload=1.0).vector(list(phis[0]), [0.0] * 20) in (True, False)   # lists work


@pytest.fixture(scope="module")
def functions(tmp_path_factory):
    """The library's elementary functions (tests/c/functions.c): lines in, numbers out."""
    if shutil.which(CC.split()[0]) is None:
        pytest.skip(f"no C compiler ({CC}): the C library's tests need one")
    exe = tmp_path_factory.mktemp("functions") / "functions"
    built = subprocess.run([CC, *WARN, "-O2", f"-I{harp_nlp.c_include()}", str(HERE / "c" / "functions.c"), "-lm",
                            "-o", str(exe)], capture_output=True, text=True, timeout=120)
    assert built.returncode == 0, built.stderr

    def run(lines: list[str]) -> np.ndarray:
        out = subprocess.run([str(exe)], input="\n".join(lines), capture_output=True, text=True, timeout=120)
        assert out.returncode == 0, out.stderr
        return np.array([float(v) for v in out.stdout.split()])
    return run


def _ulp(got: np.ndarray, want: np.ndarray) -> np.ndarray:
    return np.abs(got - want) / np.spacing(np.maximum(np.abs(want), np.finfo(float).tiny))


def test_turn_angle_atan2_is_within_two_ulp_of_numpys(functions):
    """The library's branch-free atan2 of the turn angles (atan2_pos, vectorised in tendon_block)
    against numpy's arctan2: at most 2 ulp, and NaN where an argument is, on angles over [0, pi],
    small angles near 0 and pi, tiny and zero arguments."""
    rng = np.random.default_rng(15)
    t = np.concatenate([rng.uniform(0, np.pi, 40000), 10 ** rng.uniform(-16, 0, 20000),
                        np.pi - 10 ** rng.uniform(-15, 0, 10000), np.deg2rad([0.0, 45, 90, 135, 180, 33.42])])
    size = 10 ** rng.uniform(-12, 3, t.size)
    y, x = size * np.sin(t), size * np.cos(t)
    y = np.concatenate([y, [0.0, 0.0, 0.0, 1.0, np.nan, 1.0, 1e-300]])
    x = np.concatenate([x, [1.0, -1.0, 0.0, 0.0, 1.0, np.nan, 1e-300]])
    got = functions([f"a {a:.17g} {b:.17g}" for a, b in zip(y, x)])
    want = np.arctan2(y, x)
    assert got.shape == want.shape
    assert np.array_equal(np.isnan(got), np.isnan(want)) and np.isnan(got).sum() == 2
    ok = ~np.isnan(want)
    assert _ulp(got[ok], want[ok]).max() <= 2.0, _ulp(got[ok], want[ok]).max()
    assert got[-7:-3].tolist() == [0.0, np.pi, 0.0, np.pi / 2] and got[-1] == np.pi / 4   # exact cases


def test_joint_angle_sincos_is_within_one_ulp_of_libms(functions):
    """The library's branch-free sin and cos of the joint angles (sincos_block, vectorised in the
    kinematics, called as the kinematics calls it) against libm's (math): at most 1 ulp on angles over the whole checked range (1e6 rad),
    bends of a few degrees, tiny angles, whole degrees and the doubles next to multiples of pi/2
    (where the reduction cancels most digits); exact at 0 and -0; NaN in, NaN out."""
    rng = np.random.default_rng(16)
    k = rng.integers(-600000, 600000, 5000) * (np.pi / 2)
    x = np.concatenate([rng.uniform(-1e6, 1e6, 20000), rng.uniform(-np.pi, np.pi, 20000),
                        np.deg2rad(rng.uniform(-30, 30, 10000)), 10 ** rng.uniform(-300, -1, 5000),
                        np.deg2rad(np.arange(-720, 721)), np.nextafter(k, np.inf), np.nextafter(k, -np.inf),
                        [np.pi / 2, np.pi, 3 * np.pi / 2, 1e6, -1e6, 0.0, -0.0, np.nan]])
    got = functions([f"s {v:.17g}" for v in x]).reshape(-1, 2)
    # the platform's libm through math (numpy's own SIMD sin and cos may be less exact)
    want = np.array([[math.sin(v), math.cos(v)] if np.isfinite(v) else [np.nan, np.nan] for v in x])
    ok = ~np.isnan(x)
    assert np.isnan(got[~ok]).all() and np.isfinite(got[ok]).all()
    ulp = _ulp(got[ok], want[ok])
    assert ulp.max() <= 1.0, (ulp.max(), x[ok][np.argmax(ulp.max(axis=1))])
    assert got[-3].tolist() == [0.0, 1.0] and got[-2].tolist() == [0.0, 1.0] and np.signbit(got[-2, 0])


def test_link_origins_from_c_are_the_python_kinematics(functions):
    """harp_link_origins (a planner's collision geometry) against kinematics.link_origins, eqs.
    (4)-(5): 1, 20, 45 (a block of 32 and one of 13) and 1000 links, to 1e-15 m per metre of
    snake; a non-finite angle is refused with its code."""
    from harp_nlp.model.kinematics import link_origins

    rng = np.random.default_rng(18)
    for n, L in ((1, 8.5e-3), (20, 8.5e-3), (45, 0.02), (1000, 1e-3)):
        phi, theta = np.deg2rad(rng.uniform(-30, 30, n)), rng.uniform(-np.pi, np.pi, n)
        line = f"o {n} {L:.17g} " + " ".join(f"{v:.17g}" for v in np.concatenate([phi, theta]))
        got = functions([line]).reshape(n + 1, 3)
        want = link_origins(phi, theta, L)
        assert np.abs(got - want).max() <= 1e-15 * n * L, (n, np.abs(got - want).max())
        assert np.abs(got[-1] - got[0]).max() > 0.1 * L * min(n, 3)                 # the snake is there
    bad = functions([f"o 2 0.01 0.1 {np.nan} 0 0"])
    assert bad.tolist() == [-22.0]                                                   # HARP_EPHI


def test_resolvent_cube_root_is_within_one_ulp_of_the_true_one(functions):
    """The library's branch-free cbrt (cbrt_harp, vectorised in quartic_block) against the cube
    root to 40 digits (decimal): at most 1 ulp over the whole double range, subnormals and
    exact cubes included (those exact); 0, -0, inf and NaN as they are."""
    rng = np.random.default_rng(17)
    sign = rng.choice([-1.0, 1.0], 24000)
    x = np.concatenate([sign[:8000] * 10 ** rng.uniform(-307, 308, 8000), rng.uniform(-1e3, 1e3, 8000),
                        sign[8000:16000] * 2.0 ** rng.uniform(-1074, -1000, 8000),
                        sign[16000:] * rng.integers(1, 2 ** 17, 8000).astype(float) ** 3,
                        [0.0, -0.0, np.inf, -np.inf, np.nan, 5e-324, np.finfo(float).max]])
    got = functions([f"c {v:.17g}" for v in x])
    ctx = decimal.Context(prec=40)
    finite = np.isfinite(x) & (x != 0)
    want = np.array([float(ctx.power(ctx.create_decimal(abs(v)), decimal.Decimal(1) / 3)) * np.sign(v)
                     if f else v for v, f in zip(x, finite)])
    assert _ulp(got[finite], want[finite]).max() <= 1.0, _ulp(got[finite], want[finite]).max()
    cubes = slice(24000, 32000)
    assert np.array_equal(got[cubes], np.cbrt(np.abs(x[cubes])).round() * sign[16000:])     # exact cubes
    tail = got[-7:]
    assert tail[0] == 0 and not np.signbit(tail[0]) and tail[1] == 0 and np.signbit(tail[1])
    assert tail[2] == np.inf and tail[3] == -np.inf and np.isnan(tail[4])


def test_the_readmes_c_example_compiles_as_shown_and_prints_the_python_payload(tmp_path, monkeypatch):
    """The README's "From C and C++" lines, run as they stand (the binary written to a temporary
    directory instead of the checkout): the line it shows is the one printed, and
    examples/c/payload.c agrees with the numpy closed form on bent, twisted and slack snakes."""
    if shutil.which(CC.split()[0]) is None or shutil.which("bash") is None:
        pytest.skip(f"no C compiler ({CC}) or no bash")
    readme = (ROOT / "README.md").read_text()
    section = readme[readme.index("## From C and C++"):readme.index("## The manual")]
    block = re.search(r"```sh\n(.*?)```", section, re.S).group(1)
    shown = re.search(r"prints `(.*?)`", section).group(1)
    exe = tmp_path / "payload"
    script = block.replace("-o payload", f"-o {exe}").replace("./payload", str(exe)).replace("cc ", f"{CC} ", 1)
    env = dict(os.environ, PATH=os.pathsep.join([str(Path(sys.executable).parent), os.environ["PATH"]]))
    out = subprocess.run(["bash", "-ec", script], cwd=ROOT, capture_output=True, text=True, timeout=120, env=env)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == shown
    assert not (ROOT / "payload").exists()
    robot = Robot()
    for bend, twist, tension in ((0, 0, 35), (5, 30, 20), (-8, 90, 10), (3, 200, 0.5)):
        got = subprocess.run([str(exe), str(bend), str(twist), str(tension)], capture_output=True, text=True,
                             timeout=60).stdout
        s = dict(robot=robot, phi=np.full(robot.links, np.deg2rad(bend)), theta=np.full(robot.links, np.deg2rad(twist)),
                 T=[tension] * 3, u=[0, 0, -1.0], g=[0, 0, -9.81], point=[0, 0, 0])
        ref = _numpy(monkeypatch, s)                                 # the statement of record
        if ref["payload"][0] == 0:
            assert got == f"payload 0 N: joint {ref['weakest_link'][0]} slips under the snake's own weight, " \
                          f"without a load ({ref['binding'][0]})\n", got
            continue
        m = re.match(r"payload ([\d.]+) N, joint (\d+) slips first \((.*)\)", got)
        assert m, got
        assert abs(float(m.group(1)) - ref["payload"][0]) <= 5e-5 and int(m.group(2)) == ref["weakest_link"][0]
        assert m.group(3) == ref["binding"][0]
    assert "slips under" in got                                  # the last case slips unloaded


@pytest.mark.skipif(not kernel.available(), reason=f"no compiled kernel: {kernel.WHY_NOT}")
@pytest.mark.parametrize("links, angles, mu_t, state", [
    (20, (-90, 30, 150), 0.0, "pulled"),              # one block of 20
    (45, (-90, 0, 90, 180), 0.0, "pulled"),           # a block of 32 and one of 13
    (33, (-80, 0, 60, 150, 230), 0.1, "released"),     # friction: wraps carried across blocks
    (40, (-90, 30, 150), 0.3, "pulled"),
    (9, (-90, 30, 150), 0.1, "worst")])                # worst: the box search joint by joint
def test_block_loops_give_the_joint_by_joint_numbers_bit_for_bit(links, angles, mu_t, state):
    """The C library's structure-of-arrays block loops (kinematics' tendon forces, with friction
    the turns, wraps and segment tensions, build_poly,
    the unloaded test, Ferrari's quartic, the quadratics, 32 joints at a time) against the same
    kernel doing every joint by itself: payloads, flags, bindings and wrenches identical, bit for
    bit, on snakes that slip unloaded, hold, reach the cap or pull along the axis."""
    from harp_nlp.solvers.closed_form import batch_inputs

    robot = Robot(links=links, tendon_angles_deg=angles, tendon_friction=mu_t)
    rng = np.random.default_rng(links)
    B, K = 60, len(angles)
    phi = np.deg2rad(rng.uniform(-25, 25, (B, links)))
    phi[:5] = 0.0                                      # straight snakes
    theta = rng.uniform(-np.pi, np.pi, (B, links))
    T = rng.uniform(0, 40, (B, K))
    T[5:10] = 0.0                                      # no tension: slips unloaded
    u = rng.normal(size=(B, 3))
    u[10:15] = (0.0, 0.0, -1.0)                        # along gravity
    arrays = batch_inputs(robot, phi, theta, T, u, (0.0, 0.0, -9.81), (0.0, 0.0, 0.0))
    rows = kernel.robot_rows(robot)
    blocks = kernel.snakes(rows, *arrays, 1e3, wrenches=True, state=state)
    single = kernel.snakes(rows, *arrays, 1e3, wrenches=True, state=state, one_by_one=True)
    for a, b in zip(blocks, single):
        if a is not None:
            np.testing.assert_array_equal(a, b)
    payload = blocks[0]
    assert (payload == 0).any() and np.isfinite(payload).any() and (payload > 0).any()


@pytest.mark.skipif(not kernel.available(), reason=f"no compiled kernel: {kernel.WHY_NOT}")
def test_worst_state_wrenches_are_the_numpy_wrenches_at_the_searched_tensions():
    """In the worst state the kernel's wrenches are those at each joint's T* (it read a NULL
    pointer there): the numpy wrench (docs/model.md §8.4) at the tensions the numpy search
    reports per link, to 1e-12 of the wrench's size."""
    from harp_nlp.model.problem import Problem
    from harp_nlp.model.shapes import Shape
    from harp_nlp.model.wrench import joint_wrenches
    from harp_nlp.solvers.closed_form import batch_inputs
    from harp_nlp.solvers.solve import solve

    rng = np.random.default_rng(7)
    robot = Robot(links=9, tendon_friction=0.1)
    phi, theta = np.deg2rad(rng.uniform(-8, 8, 9)), rng.uniform(-np.pi, np.pi, 9)
    p = Problem(robot=robot, shape=Shape.from_radians(phi, theta), tensions=(12.0, 30.0, 21.0),
                tendon_state="worst")
    star = np.array([link.tendon_tensions for link in solve(p, "closed-form").links])
    w = joint_wrenches(robot, phi, theta, p.tensions, p.load_direction, p.gravity, p.load_point,
                       segment_tensions=star)
    arrays = batch_inputs(robot, phi[None], theta[None], np.array(p.tensions)[None], np.array(p.load_direction)[None],
                          p.gravity, p.load_point)
    got = kernel.snakes(kernel.robot_rows(robot), *arrays, 1e3, wrenches=True, state="worst")[3][0]
    size = np.abs(w.F0).max()
    assert np.abs(got[:, 0:3] - w.F0).max() <= 1e-12 * size
    assert np.abs(got[:, 6:9] - w.M0).max() <= 1e-12 * np.abs(w.M0).max()
    assert not np.allclose(star, np.array(p.tensions)[None])      # the search moved off the base tensions


def test_the_library_is_thread_safe(monkeypatch):
    """Threads running the C library at once (the kernel releases the GIL) get what one thread
    gets: no shared state."""
    from concurrent.futures import ThreadPoolExecutor

    if not kernel.available():
        pytest.skip("the compiled kernel is not built")
    rng = np.random.default_rng(164)
    robot = replace(Robot(), tendon_friction=0.1)
    jobs = [(np.deg2rad(rng.uniform(-10, 10, (400, 20))), rng.uniform(-np.pi, np.pi, (400, 20)), state)
            for state in STATES * 2]
    run = lambda j: solve_batch(robot, j[0], j[1], (20, 25, 30), (0, 0.3, -1), tendon_state=j[2])["per_link"]  # noqa: E731
    alone = [run(j) for j in jobs]
    with ThreadPoolExecutor(4) as pool:
        together = list(pool.map(run, jobs))
    for a, b in zip(alone, together):
        assert np.array_equal(a, b)


# -- the repository after pip install ---------------------------------------------------------------
BINARY = (".whl", ".zip", ".tar", ".gz", ".tgz", ".bz2", ".xz", ".7z", ".so", ".o", ".a", ".dll", ".dylib",
          ".exe", ".pyc", ".pyd", ".egg")


def test_no_archives_or_binaries_are_tracked():
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    assert [f for f in files if f.endswith(BINARY)] == []


def test_pip_install_leaves_a_clone_clean(tmp_path):
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    pip = subprocess.run([sys.executable, "-m", "pip", "--version"], capture_output=True)
    if pip.returncode != 0:
        pytest.skip("no pip in this Python")
    src = tmp_path / "src"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(src)], check=True, timeout=60)
    env = dict(os.environ, HARP_NLP_BUILD_DIR=str(tmp_path / "build"))
    pip = [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-compile", "--target",
           str(tmp_path / "site"), str(src)]
    out = subprocess.run(pip[:5] + ["--no-build-isolation"] + pip[5:], capture_output=True, text=True,
                         timeout=300, env=env)
    if out.returncode != 0 and "bdist_wheel" in out.stderr:       # no `wheel` here: pip's own way
        out = subprocess.run(pip, capture_output=True, text=True, timeout=600, env=env)
    assert out.returncode == 0, out.stderr[-2000:]
    status = subprocess.run(["git", "status", "--porcelain", "--ignored"], cwd=src, capture_output=True,
                            text=True, check=True).stdout
    assert status == ""
    site = tmp_path / "site" / "harp_nlp"
    assert all((site / "c" / f).is_file() for f in ("harp_payload.h", "harp_payload.c", "CMakeLists.txt"))
    assert list((site / "solvers").glob("_kernel*.so")) or shutil.which(CC.split()[0]) is None


def test_the_tests_import_the_installed_package():
    from importlib import metadata
    import json
    where = Path(harp_nlp.__file__).resolve().parent
    try:
        url = json.loads(metadata.distribution("harp-nlp").read_text("direct_url.json") or "{}")
    except metadata.PackageNotFoundError:
        pytest.fail("harp-nlp is not installed: the tests run against the installed package")
    editable = url.get("dir_info", {}).get("editable", False)
    assert editable or where != ROOT / "harp_nlp", where             # (a venv may live in the checkout)
    assert Path(harp_nlp.c_include()).resolve() == where / "c"


# -- the CMake target -------------------------------------------------------------------------------
PACKAGE_FLAGS = ("-O3", "-fno-math-errno", "-fno-trapping-math")   # setup.py's, harp_payload.h's


CONSUMER = """cmake_minimum_required(VERSION 3.13)
project(consumer C)
if(USE_INSTALLED)
  find_package(harp_payload 0.1 CONFIG REQUIRED)
else()
  add_subdirectory(${HARP_C_INCLUDE} harp_payload)
endif()
add_executable(payload ${EXAMPLE})
target_link_libraries(payload PRIVATE harp_payload::harp_payload)
"""


def test_every_documented_compile_line_has_the_package_flags():
    """Issue 22: the README's line (-O2 alone) ran at a third of the package's speed. Each `cc`
    line shown to a user (README, the C guide, the header, examples/c/payload.c) carries
    setup.py's flags, and none -ffast-math; .ci/bench_readme_c_line.py times the README's."""
    setup = re.search(r"extra_compile_args=\[(.*?)\]", (ROOT / "setup.py").read_text()).group(1)
    assert all(f'"{f}"' in setup for f in PACKAGE_FLAGS), setup
    for path in ("README.md", "docs/guide/c-library.md", "harp_nlp/c/harp_payload.h", "examples/c/payload.c"):
        text = (ROOT / path).read_text().replace("\\\n", " ")
        lines = [line for line in text.splitlines() if re.search(r"\bcc -std=c99\b.*harp_payload\.c", line)]
        assert lines, path
        for line in lines:
            assert all(f in line.split() for f in PACKAGE_FLAGS) and "-ffast-math" not in line, (path, line)


def _cmake(*args: str) -> str:
    out = subprocess.run(["cmake", *args], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, (args, out.stdout[-2000:], out.stderr[-2000:])
    return out.stdout


def test_the_cmake_target_builds_the_c_example_by_add_subdirectory_and_after_install(tmp_path):
    """Issue 22: harp_nlp/c/CMakeLists.txt (shipped in harp_nlp.c_include()) gives the target
    harp_payload::harp_payload with the package's flags whatever the build type (they come after
    CMAKE_C_FLAGS_RELWITHDEBINFO's -O2), to a project that adds the folder and to one that finds it
    installed; both build examples/c/payload.c, which prints the README's payload."""
    missing = [t for t in ("cmake", CC.split()[0]) if shutil.which(t) is None]
    if missing:
        pytest.skip(f"the CMake target's test needs {' and '.join(missing)}")
    import json
    from importlib import metadata

    inc = Path(harp_nlp.c_include())
    before = sorted(os.listdir(inc))
    version = re.search(r"project\(harp_payload VERSION ([\d.]+)", (inc / "CMakeLists.txt").read_text()).group(1)
    assert version == metadata.version("harp-nlp")
    readme = (ROOT / "README.md").read_text()
    shown = re.search(r"prints `(.*?)`", readme[readme.index("## From C and C++"):]).group(1)
    (tmp_path / "consumer").mkdir()
    (tmp_path / "consumer" / "CMakeLists.txt").write_text(CONSUMER)
    common = [f"-DEXAMPLE={ROOT / 'examples' / 'c' / 'payload.c'}", "-DCMAKE_BUILD_TYPE=RelWithDebInfo",
              f"-DCMAKE_C_COMPILER={shutil.which(CC.split()[0])}"]
    # 1. add_subdirectory(c_include())
    sub = tmp_path / "sub"
    _cmake("-S", str(tmp_path / "consumer"), "-B", str(sub), f"-DHARP_C_INCLUDE={inc}",
           "-DCMAKE_EXPORT_COMPILE_COMMANDS=ON", *common)
    _cmake("--build", str(sub))
    line = next(c["command"] for c in json.loads((sub / "compile_commands.json").read_text())
                if c["file"].endswith("harp_payload.c")).split()
    assert all(f in line for f in PACKAGE_FLAGS) and "-ffast-math" not in line, line
    assert [f for f in line if f.startswith("-O")][-2:] == ["-O2", "-O3"], line   # RelWithDebInfo's, then ours
    # 2. cmake --install, then find_package
    lib, prefix = tmp_path / "lib", tmp_path / "prefix"
    _cmake("-S", str(inc), "-B", str(lib), *common[1:])
    _cmake("--build", str(lib))
    _cmake("--install", str(lib), "--prefix", str(prefix))
    assert (prefix / "include" / "harp_payload.h").is_file()
    found = tmp_path / "found"
    _cmake("-S", str(tmp_path / "consumer"), "-B", str(found), "-DUSE_INSTALLED=ON", f"-DCMAKE_PREFIX_PATH={prefix}",
           *common)
    _cmake("--build", str(found))
    for build in (sub, found):
        out = subprocess.run([str(build / "payload")], capture_output=True, text=True, timeout=60)
        assert out.returncode == 0 and out.stdout.strip() == shown, out
    assert sorted(os.listdir(inc)) == before                   # nothing written beside the sources


# -- the OMPL C++ example ---------------------------------------------------------------------------
def _ompl_cpp_build(cache_dir: Path) -> Path:
    """examples/ompl_cpp built with cmake in ``cache_dir`` (the test's own directory: the suite
    needs no pytest cache plugin, so it runs under ``-p no:cacheprovider``), or a skip naming
    what is missing."""
    missing = [t for t in ("cmake", "c++") if shutil.which(t) is None]
    if missing:
        pytest.skip(f"the OMPL C++ example needs {' and '.join(missing)} (.ci/run installs them)")
    if not any(Path(p).is_file() for p in ("/usr/share/ompl/cmake/omplConfig.cmake",
                                           "/usr/lib/x86_64-linux-gnu/cmake/ompl/omplConfig.cmake",
                                           "/usr/local/share/ompl/cmake/omplConfig.cmake")):
        pytest.skip("the OMPL C++ example needs OMPL's headers and CMake files (Debian: libompl-dev)")
    configure = subprocess.run(["cmake", "-S", str(ROOT / "examples" / "ompl_cpp"), "-B", str(cache_dir),
                                f"-DHARP_C_INCLUDE={harp_nlp.c_include()}", "-DCMAKE_BUILD_TYPE=Release"],
                               capture_output=True, text=True, timeout=300)
    assert configure.returncode == 0, configure.stdout[-2000:] + configure.stderr[-2000:]
    build = subprocess.run(["cmake", "--build", str(cache_dir), "-j2"], capture_output=True, text=True, timeout=600)
    assert build.returncode == 0, build.stdout[-3000:] + build.stderr[-3000:]
    return cache_dir / "harp_ompl"


def test_ompl_cpp_example_plans_a_path_every_state_of_which_python_confirms(tmp_path, monkeypatch):
    from harp_nlp.planning import blocks
    from harp_nlp.planning.validity import chain_origins, segment_clearance

    program = _ompl_cpp_build(tmp_path / "build")
    spec = __import__("importlib.util").util.spec_from_file_location(
        "write_problem", ROOT / "examples" / "ompl_cpp" / "write_problem.py")
    writer = __import__("importlib.util").util.module_from_spec(spec)
    spec.loader.exec_module(writer)
    ex = writer.python_example()
    problem, plan, obstacles = ex.scenario()
    limit = 15.0
    text = writer.problem_text(problem, plan.problem.shape.phi, plan.problem.shape.theta, obstacles, ex.LOAD,
                               ex.MARGIN, ex.CLEARANCE, limit, time=10.0, range_=ex.RANGE, resolution=ex.RESOLUTION)
    (tmp_path / "problem.txt").write_text(text)
    out = subprocess.run([str(program), str(tmp_path / "problem.txt")], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    lines = out.stdout.splitlines()
    assert lines[0].startswith("# RRT-Connect: Exact solution") and lines[1].startswith("path ")
    rows = np.array([[float(x) for x in line.split()] for line in lines[2:]])
    n = problem.robot.links
    assert rows.shape == (int(lines[1].split()[1]), 1 + 2 * n) and len(rows) >= 2
    path = rows[:, 1:]
    goal = np.r_[blocks.to_vector(plan.problem.shape.phi, plan.problem.shape.theta)]
    np.testing.assert_allclose(path[0], 0.0, atol=0)
    np.testing.assert_allclose(path[-1], goal, rtol=0, atol=1e-12)
    need = (1 + ex.MARGIN) * ex.LOAD
    monkeypatch.setattr(kernel, "_lib", None)                     # the numpy closed form re-checks
    for row in rows:
        a, b = row[1:1 + n], row[1 + n:]
        phi, theta = np.hypot(a, b), np.arctan2(b, a)
        assert phi.max() <= np.deg2rad(limit) * (1 + 1e-12)
        ref = solve_batch(problem.robot, phi, theta, problem.tensions, problem.load_direction,
                            gravity=problem.gravity, load_point=problem.load_point)["payload"][0]
        assert ref == pytest.approx(row[0], rel=1e-10) and ref >= need
        O = chain_origins(phi, theta, problem.robot.link_length)
        assert segment_clearance(O, np.asarray(obstacles), problem.robot.contact_radius).min() >= ex.CLEARANCE


def test_bench_reports_the_c_library_python_checks_and_their_ratios():
    from harp_nlp.studies import bench

    if not kernel.available():
        pytest.skip("the compiled kernel is not built")
    from harp_nlp.planning.bench import time_checker

    b = bench.bench_batch(snakes=30, repeat=2)
    c = time_checker(b["c_library"])
    assert 0 < c["c_per_snake_s"] and 0 < c["checker_per_call_s"] and 0 < c["payload_batch_one_s"]
    assert c["checker_vs_c"] == pytest.approx(c["checker_per_call_s"] / c["c_per_snake_s"])
    assert c["payload_batch_vs_c"] == pytest.approx(c["payload_batch_one_s"] / c["c_per_snake_s"])
    assert c["batch_share_s"] == pytest.approx(20 / b["joint_payloads_per_s"])
    assert c["c_vs_batch_share"] == pytest.approx(c["c_per_snake_s"] / c["batch_share_s"])
    if b["avx2_bound_joints_per_s"] is not None:                # 4 doubles per AVX2 instruction
        assert b["avx2_bound_joints_per_s"] == pytest.approx(4 * b["scalar_bound"]["joints_per_s"])
        assert b["fraction_of_avx2_bound"] == pytest.approx(b["fraction_of_bound"] / 4)
    text = bench.table({"machine": bench.machine(), "problems": [], "batch": b})
    assert "the C library (harp_payload, from C)" in text and "x C (targets <= 3)" in text


def test_c_library_loads_and_payload_link_agree_with_the_derivation(programs):
    """harp_payload_loads (known point loads, the payload on a middle link) against the
    loop-by-loop derivation of docs/model.md §3.1 (tests/test_loads.py), to 1e-9 relative per
    link; and a tip load through the array is the payload less that load."""
    from test_loads import PROBLEMS, REL, reference_payload

    cases, wants = [], []
    for p in PROBLEMS:
        cases.append(_case(p.robot, p.shape.phi, p.shape.theta, p.tensions, p.load_direction, p.gravity,
                           p.load_point, load_link=p.load_link, loads=p.loads))
        wants.append(reference_payload(p))
    s = harp_nlp.load_problem(ROOT / "problems" / "straight.yaml")
    bare = harp_nlp.solve(s, method="closed-form").payload
    tip = harp_nlp.model.loads.PointLoad(link=s.robot.links, point=s.load_point,
                                         force=tuple(0.3 * bare * np.asarray(s.load_direction)))
    cases.append(_case(s.robot, s.shape.phi, s.shape.theta, s.tensions, s.load_direction, s.gravity,
                       s.load_point, loads=[tip]))
    rows = _run(programs["asan"] or programs["plain"], f"{len(cases)}\n" + "\n".join(cases))
    for row, (want, per), p in zip(rows, wants, PROBLEMS):
        assert row[0] == 0 and abs(row[1] - want) <= REL * want, (row[:2], want)
        got = np.array(row[4:4 + p.robot.links])
        finite = np.isfinite(per)
        assert np.array_equal(np.isfinite(got), finite)
        assert np.allclose(got[finite], per[finite], rtol=REL, atol=0)
        assert row[2] <= p.payload_link                     # the weakest is a joint the payload reaches
    assert rows[-1][0] == 0 and abs(rows[-1][1] - 0.7 * bare) <= REL * bare
