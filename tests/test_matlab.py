"""The MATLAB/Octave toolbox (harp_nlp/matlab, docs/guide/matlab.md), driven in octave-cli.

The MEX gateway is built once per run with the toolbox's own ``build_harp(OUTDIR)`` (as a user
builds it, reading the installed package in place) into pytest's temporary folder. Every
Octave session is a subprocess with a timeout. The reference is the numpy closed form (the
statement of record: the compiled kernel switched off), through :func:`harp_nlp.solve`. Where
octave-cli or mkoctfile is missing the tests skip and say so (``.ci/run`` installs ``octave``
and ``liboctave-dev`` where they are missing).
"""
from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import harp_nlp
from harp_nlp import Options, Problem, ProblemError, Robot, Shape, solve
from harp_nlp.solvers import kernel

from conftest import PROBLEM_FILES, ROOT

OCTAVE = shutil.which("octave-cli")
MISSING = [name for name, found in (("octave-cli", OCTAVE), ("mkoctfile", shutil.which("mkoctfile"))) if not found]
pytestmark = pytest.mark.skipif(bool(MISSING), reason=f"no {' or '.join(MISSING)}: "
                                "apt-get install octave liboctave-dev (.ci/run does)")
TOOLBOX = harp_nlp.matlab_toolbox()


def octave(script: str, outdir: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    """``script`` run by octave-cli with the toolbox and ``outdir`` on the path; its output."""
    file = outdir / "session.m"                         # a file: long scripts pass no argv limit
    file.write_text(f"addpath('{TOOLBOX}'); addpath('{outdir}');\n{script}\n")
    return subprocess.run([OCTAVE, "--no-gui", "--norc", "--no-history", str(file)],
                          capture_output=True, text=True, timeout=timeout, cwd=outdir, stdin=subprocess.DEVNULL)


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> Path:
    """The folder that build_harp compiled harp.payload into (the MEX in its +harp)."""
    out = tmp_path_factory.mktemp("matlab")
    run = octave(f"f = build_harp('{out}'); printf('%s\\n', f);", out)
    assert run.returncode == 0, run.stderr[-3000:]
    return out


def _literal(x) -> str:
    """An Octave literal of a number, a vector, a text or a dict (struct), exactly (repr)."""
    if isinstance(x, str):
        return "'" + x.replace("'", "''") + "'"
    if isinstance(x, dict):
        if not x:
            return "struct()"
        return "struct(" + ", ".join(f"'{k}', {{{_literal(v)}}}" for k, v in x.items()) + ")"
    a = np.atleast_1d(np.asarray(x, dtype=float))
    f = lambda v: repr(float(v)) if math.isfinite(v) else ("Inf" if v > 0 else "-Inf") if math.isinf(v) else "NaN"  # noqa: E731
    return "[" + " ".join(f(v) for v in a) + "]" if a.size != 1 else f(a[0])


PRINT = ("printf('%.17g %d %s|', r.payload, r.weakest_link, r.binding); printf('%.17g ', r.per_link);"
         " printf('|'); printf('%.17g ', r.tendon_tensions'); printf('\\n');")


def _parse(line: str) -> dict:
    head, per, seg = line.split("|")
    payload, weakest, binding = head.split(" ", 2)
    return {"payload": float(payload), "weakest_link": int(weakest), "binding": binding,
            "per_link": np.array(per.split(), dtype=float), "tendon_tensions": np.array(seg.split(), dtype=float)}


# -- random cases -----------------------------------------------------------------------------
def _random_case(rng: np.random.Generator) -> dict:
    """A random shape, robot and load, with each robot and load field given or left to its
    default at random (the MEX must then take the C library's default)."""
    n, K = int(rng.integers(1, 26)), int(rng.choice([3, 3, 4, 5]))
    robot: dict = {}
    draws = {"link_length": lambda: rng.uniform(6e-3, 12e-3), "tendon_radius": lambda: rng.uniform(3e-3, 6e-3),
             "contact_radius": lambda: rng.uniform(4e-3, 8e-3), "ring_radius": lambda: rng.uniform(3e-3, 6e-3),
             "friction": lambda: rng.uniform(0.3, 0.9), "link_mass": lambda: rng.uniform(0, 3e-3),
             "com": lambda: rng.uniform(-5e-3, 1e-3, 3),
             "tendon_angles_deg": lambda: np.sort(rng.uniform(-180, 180, K)),
             "tendon_friction": lambda: rng.choice([0.0, rng.uniform(0, 0.2)])}
    for name, draw in draws.items():
        if rng.random() < 0.5:
            robot[name] = draw()
    L = robot.get("link_length", 8.5e-3)
    if rng.random() < 0.5:
        robot["channel_length"] = rng.uniform(0.3, 0.9) * L
    elif L <= 6e-3:
        robot["channel_length"] = 0.5 * L
    bend = rng.uniform(0, 8)
    phi, theta = np.deg2rad(rng.uniform(-bend, bend, n)), rng.uniform(-np.pi, np.pi, n)
    if rng.random() < 0.3:
        robot["max_bend_deg"] = float(np.degrees(np.abs(phi)).max()) * 1.01 + 0.1
    if rng.random() < 0.3:
        robot["links"] = n
    load: dict = {}
    if rng.random() < 0.6:
        load["direction"] = rng.normal(size=3)
    if rng.random() < 0.4:
        load["point"] = rng.uniform(-5e-3, 5e-3, 3)
    if rng.random() < 0.4:
        load["gravity"] = 9.81 * rng.normal(size=3)
    if robot.get("tendon_friction", 0) > 0 or rng.random() < 0.2:
        load["tendon_state"] = str(rng.choice(["pulled", "released", "worst"]))
    return {"phi": phi, "theta": theta, "tensions": rng.uniform(5, 40, K), "robot": robot, "load": load}


def _reference(case: dict, monkeypatch) -> dict:
    """The numpy closed form of a case (harp_nlp.solve, the compiled kernel switched off), with
    the C library's defaults for what the case leaves out."""
    robot, load, K = dict(case["robot"]), case["load"], len(case["tensions"])
    robot.pop("links", None)
    robot.setdefault("tendon_angles_deg", [-90.0 + k * 360.0 / K for k in range(K)])   # harp_robot_default
    robot = Robot(links=len(case["phi"]), **robot)
    problem = Problem(robot=robot, shape=Shape.from_radians(case["phi"], case["theta"]),
                      tensions=tuple(case["tensions"]), load_direction=tuple(load.get("direction", (0, 0, -1.0))),
                      load_point=tuple(load.get("point", (0, 0, 0.0))), gravity=tuple(load.get("gravity", (0, 0, -9.81))),
                      tendon_state=load.get("tendon_state", "pulled"))
    with monkeypatch.context() as m:
        m.setattr(kernel, "_lib", None)
        result = solve(problem, "closed-form", Options())
    per_link = np.array(result.per_link, dtype=float)
    segments = np.array([link.tendon_tensions if link.tendon_tensions is not None else problem.tensions
                         for link in result.links], dtype=float)
    weakest = result.weakest
    binding = "unbounded" if weakest is None else weakest.binding      # at payload 0: what fails unloaded
    return {"payload": math.inf if weakest is None else weakest.payload,
            "weakest_link": 0 if weakest is None else weakest.link, "binding": binding,
            "per_link": per_link, "tendon_tensions": segments.ravel()}


def _close(a, b, rel: float = 1e-12, scale: float = 0.0) -> bool:
    """``a`` equals ``b`` to ``rel`` relative (the same infinities), relative to ``scale`` N
    where ``b`` is smaller: the closed form computes in units of the tendon force each joint
    carries (JointWrench.scale), so a joint's payload far below it (3e-4 N where the tensions
    are 20 N) is rounded relative to that force, in numpy and C alike."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    same_inf = (np.isinf(a) & (a == b)) | (~np.isinf(a) & ~np.isinf(b))
    finite = np.isfinite(a) & np.isfinite(b)
    if a.shape != b.shape or not same_inf.all():
        return False
    size = np.maximum(np.abs(b[finite]), max(scale, 1e-300))
    return bool((np.abs(a[finite] - b[finite]) <= rel * size).all())


def test_build_harp_compiles_the_mex_into_outdir_and_leaves_the_package_untouched(built):
    """build_harp writes OUTDIR/+harp/payload.mex and nothing into the installed toolbox; the
    straight snake at 35 N gives the closed form's 1.8700 N."""
    assert (built / "+harp" / "payload.mex").is_file()
    assert sorted(p.name for p in Path(TOOLBOX).rglob("*")) == sorted(
        ["+harp", "build_harp.m", "harp_payload_mex.c", "load_default.m", "problem.m", "robot_default.m"])
    run = octave("r = harp.payload(zeros(1, 20), zeros(1, 20), [35 35 35]);" + PRINT, built)
    assert run.returncode == 0, run.stderr
    got = _parse(run.stdout.strip().splitlines()[-1])
    want = harp_nlp.solve(harp_nlp.load_problem(ROOT / "problems" / "straight.yaml"), "closed-form")
    assert got["weakest_link"] == want.weakest_link == 1 and got["binding"] == want.binding == "force slip"
    assert _close(got["payload"], want.payload) and f"{got['payload']:.4f}" == "1.8700"


def test_200_random_shapes_and_robots_equal_the_numpy_closed_form(built, monkeypatch):
    """Payload, weakest link, binding, every joint's payload and every segment tension of 200
    random snakes (1-25 links, 3-5 tendons, fields given or defaulted at random, tendon friction
    in all three states) equal the numpy closed form to 1e-12 relative."""
    rng = np.random.default_rng(26)
    cases = [_random_case(rng) for _ in range(200)]
    lines = []
    for c in cases:
        lines.append(f"r = harp.payload({_literal(c['phi'])}, {_literal(c['theta'])}, {_literal(c['tensions'])}, "
                     f"{_literal(c['robot'])}, {_literal(c['load'])}); {PRINT}")
    run = octave("\n".join(lines), built)
    assert run.returncode == 0, run.stderr[-3000:]
    got = [_parse(line) for line in run.stdout.strip().splitlines()]
    assert len(got) == 200
    states = set()
    for i, (c, g) in enumerate(zip(cases, got)):
        want = _reference(c, monkeypatch)
        states.add(c["load"].get("tendon_state", "pulled") if c["robot"].get("tendon_friction", 0) else "none")
        for key in ("payload", "per_link", "tendon_tensions"):
            assert _close(g[key], want[key], scale=float(np.mean(c["tensions"]))), (i, key, g[key], want[key])
        assert (g["weakest_link"], g["binding"]) == (want["weakest_link"], want["binding"]), (i, g, want)
    assert states == {"none", "pulled", "released", "worst"}        # every path was exercised


def test_the_defaults_are_the_python_robot_and_load(built):
    """harp.robot_default and harp.load_default hold the Python defaults (Robot(), Problem()),
    and passing them changes nothing against passing no structs (the MEX's own defaults)."""
    run = octave("disp(jsonencode(harp.robot_default())); disp(jsonencode(harp.load_default()));"
                 "a = harp.payload(0.01 * (1:20), 0.1 * (1:20), [30 35 20]);"
                 "b = harp.payload(0.01 * (1:20), 0.1 * (1:20), [30 35 20], harp.robot_default(), harp.load_default());"
                 "printf('%d\\n', isequal(a, b));", built)
    assert run.returncode == 0, run.stderr
    robot_text, load_text, same = run.stdout.strip().splitlines()[-3:]
    robot = json.loads(robot_text.replace("Infinity", "null"))
    python = Robot()
    for key, value in python.to_dict().items():
        assert np.allclose(robot[key], value, rtol=0, atol=0), key
    assert np.array_equal(robot["com"], python.center_of_mass) and robot["max_bend_deg"] is None
    assert robot["tendon_friction"] == python.tendon_friction
    load, problem = json.loads(load_text), Problem()
    assert load["direction"] == list(problem.load_direction) and load["point"] == list(problem.load_point)
    assert load["gravity"] == list(problem.gravity) and load["tendon_state"] == problem.tendon_state
    assert load["load_cap"] == Options().load_cap
    assert same == "1"


# -- bad input ----------------------------------------------------------------------------------
GOOD = "zeros(1, 4), zeros(1, 4), [20 20 20]"
#: (call, identifier, what the message must contain): refused by the gateway itself
GATEWAY = [
    ("harp.payload(zeros(1, 4), zeros(1, 4))", "harp:nargin", "expected (phi, theta, tensions"),
    ("[a, b] = harp.payload(" + GOOD + ")", "harp:nargout", "one output"),
    ("harp.payload(int32([0 0 0 0]), zeros(1, 4), [20 20 20])", "harp:phi", "phi: must be real double"),
    ("harp.payload(zeros(1, 4), 'abcd', [20 20 20])", "harp:theta", "theta: must be real double"),
    ("harp.payload(zeros(1, 4) + 1i, zeros(1, 4), [20 20 20])", "harp:phi", "complex"),
    ("harp.payload(sparse(zeros(1, 4)), zeros(1, 4), [20 20 20])", "harp:phi", "sparse"),
    ("harp.payload({0, 0}, zeros(1, 4), [20 20 20])", "harp:phi", "cell"),
    ("harp.payload(zeros(2, 4), zeros(2, 4), [20 20 20])", "harp:phi", "non-empty vector"),
    ("harp.payload([], [], [20 20 20])", "harp:phi", "non-empty vector"),
    ("harp.payload(zeros(1, 4), zeros(1, 5), [20 20 20])", "harp:theta", "theta: has 5 elements, phi has 4"),
    ("harp.payload(zeros(1, 4), zeros(1, 4), true(1, 3))", "harp:tensions", "tensions: must be real double"),
    ("harp.payload(" + GOOD + ", 3)", "harp:robot", "robot: must be a 1x1 struct"),
    ("harp.payload(" + GOOD + ", struct('friction', {0.5, 0.6}))", "harp:robot", "struct array"),
    ("harp.payload(" + GOOD + ", struct(), 'down')", "harp:load", "load: must be a 1x1 struct"),
    ("harp.payload(" + GOOD + ", struct('frictoin', 0.5))", "harp:unknown_field", "robot.frictoin: unknown field"),
    ("harp.payload(" + GOOD + ", struct(), struct('gravity', [0 0 -9.81], 'dir', [1 0 0]))", "harp:unknown_field",
     "load.dir: unknown field"),
    ("harp.payload(" + GOOD + ", struct('friction', [0.5 0.6]))", "harp:friction", "robot.friction: must have 1 elements, got 2"),
    ("harp.payload(" + GOOD + ", struct('friction', '0.5'))", "harp:friction", "robot.friction: must be real double"),
    ("harp.payload(" + GOOD + ", struct('com', [0 0]))", "harp:com", "robot.com: must have 3 elements, got 2"),
    ("harp.payload(" + GOOD + ", struct('links', 5))", "harp:links", "robot.links: is 5, but phi has 4 joints"),
    ("harp.payload(" + GOOD + ", struct('tendon_angles_deg', [0 90 180 270]))", "harp:tensions", "expected 4"),
    ("harp.payload(" + GOOD + ", struct(), struct('direction', [0 0 -1 0]))", "harp:direction",
     "load.direction: must have 3 elements, got 4"),
    ("harp.payload(" + GOOD + ", struct(), struct('tendon_state', 'slack'))", "harp:tendon_state", "'pulled'"),
    ("harp.payload(" + GOOD + ", struct(), struct('tendon_state', 2))", "harp:tendon_state", "'worst'"),
    ("harp.payload(" + GOOD + ", struct(), struct('load_cap', {}))", "harp:load", "struct array"),
]


def _python_key(robot: dict, load: dict, phi=(0.0,) * 4, theta=(0.0,) * 4, tensions=(20.0,) * 3) -> str:
    """The key that harp_nlp's own checks name for these inputs (the independent side)."""
    with pytest.raises(ProblemError) as e:
        r = dict(robot)
        bend = r.pop("max_bend_deg", None)
        Problem(robot=Robot(links=len(phi), max_bend_deg=bend, **r),
                shape=Shape.from_radians(np.asarray(phi, dtype=float), np.asarray(theta, dtype=float)),
                tensions=tensions, load_direction=load.get("direction", (0, 0, -1)), load_point=load.get("point", (0, 0, 0)),
                gravity=load.get("gravity", (0, 0, -9.81)))
    return e.value.key


#: (robot, load, phi, theta, tensions) that the C library refuses; the identifier must be the
#: last part of the key harp_nlp's Python checks name
REFUSED = [
    ({"friction": 0.0}, {}), ({"friction": math.nan}, {}), ({"link_length": -1.0}, {}),
    ({"tendon_radius": math.inf}, {}), ({"contact_radius": 1e-12}, {}), ({"ring_radius": 0.0}, {}),
    ({"channel_length": 9e-3}, {}), ({"link_mass": -1e-3}, {}), ({"tendon_friction": -0.1}, {}),
    ({"com": [0.0, math.nan, 0.0]}, {}), ({"tendon_angles_deg": [0.0, 120.0, 360.0]}, {}),
    ({"tendon_angles_deg": [0.0, math.nan, 240.0]}, {}), ({}, {"direction": [0.0, 0.0, 0.0]}),
    ({}, {"direction": [0.0, math.inf, 0.0]}), ({}, {"point": [math.nan, 0.0, 0.0]}),
    ({}, {"gravity": [0.0, 0.0, math.inf]}), ({"max_bend_deg": -1.0}, {}),
]
#: refusals of the shape and tensions, with the identifier: Python names these differently
#: (``shape``, ``robot.links``: the count is the robot's there, the vector's length here)
REFUSED_ARRAYS = [
    ("[0 NaN 0 0], zeros(1, 4), [20 20 20]", "harp:phi", "phi: must be finite"),
    ("zeros(1, 4), [0 0 Inf 0], [20 20 20]", "harp:theta", "theta: must be finite"),
    ("[0 0 0 2e6], zeros(1, 4), [20 20 20]", "harp:phi", "phi: must be finite, each within 1e6 rad"),
    ("zeros(1, 4), zeros(1, 4), [20 -1 20]", "harp:tensions", "tensions: must be finite, >= 0"),
    ("zeros(1, 4), zeros(1, 4), [20 NaN 20]", "harp:tensions", "tensions: must be finite"),
    ("zeros(1, 4), zeros(1, 4), [20 20]", "harp:tendons", "robot.tendons: must be a whole number in [3, 64]"),
    ("zeros(1, 4), zeros(1, 4), 20 * ones(1, 65)", "harp:tendons", "[3, 64]"),
    ("zeros(1, 1001), zeros(1, 1001), [20 20 20]", "harp:links", "robot.links: must be a whole number in [1, 1000]"),
    ("[0 0.1 0 0], zeros(1, 4), [20 20 20], struct('max_bend_deg', 5)", "harp:phi", "beyond robot.max_bend"),
    # the load's cap (Options.load_cap in Python, not a problem key): > 0 and <= 1e6 (limits.MAX_LOAD_CAP)
    (GOOD + ", struct(), struct('load_cap', 0)", "harp:load_cap", "load.load_cap: must be > 0 and <= 1e6"),
    (GOOD + ", struct(), struct('load_cap', 2e6)", "harp:load_cap", "load.load_cap: must be > 0 and <= 1e6"),
    (GOOD + ", struct(), struct('load_cap', NaN)", "harp:load_cap", "load.load_cap: must be > 0 and <= 1e6"),
    # two tendons at the same angle across 0/360 deg
    (GOOD + ", struct('tendon_angles_deg', [0.5 120 360.5])", "harp:tendon_angles_deg", "two tendons at the same angle"),
    (GOOD + ", struct('tendon_angles_deg', [0 120 359.99999999995])", "harp:tendon_angles_deg",
     "two tendons at the same angle"),
]


def _errors(calls: list[str], built: Path) -> list[tuple[str, str]]:
    """(identifier, message) of each call, all in one Octave session, which must print
    "alive" after them: none of them ends or crashes it."""
    body = "\n".join(f"try\n {c};\n printf('no error\\n');\ncatch e\n printf('%s|%s\\n', e.identifier, "
                     f"strrep(e.message, char(10), ' '));\nend" for c in calls)
    run = octave(body + "\nr = harp.payload(" + GOOD + "); printf('alive %.4f\\n', r.payload);", built)
    assert run.returncode == 0, run.stderr[-3000:]
    lines = run.stdout.strip().splitlines()
    assert lines[-1].startswith("alive ") and float(lines[-1].split()[1]) > 0, lines[-1]
    assert len(lines) == len(calls) + 1, lines
    return [tuple(line.split("|", 1)) for line in lines[:-1]]


def test_every_bad_input_is_an_error_with_its_identifier_and_octave_keeps_running(built):
    """Wrong types, wrong sizes, unknown fields, NaN and every refusal of the C library: an
    error with an identifier harp:FIELD and a message naming the field (the C library's own
    for its refusals, identified by the key harp_nlp's Python checks name), never a crash."""
    calls = [c for c, _, _ in GATEWAY]
    calls += [f"harp.payload({GOOD}, {_literal(r)}, {_literal(l)})" for r, l in REFUSED]
    calls += [f"harp.payload({a})" for a, _, _ in REFUSED_ARRAYS]
    got = _errors(calls, built)
    expected = [(ident, text) for _, ident, text in GATEWAY]
    for robot, load in REFUSED:
        key = _python_key(robot, load).split("[")[0]           # robot.com[1]: the field
        field = key.split(".")[-1]
        c_name = "load.gravity" if key == "gravity" else key.removesuffix("_deg")   # the C struct's names
        expected.append((f"harp:{field}", f"{c_name}:"))
    expected += [(ident, text) for _, ident, text in REFUSED_ARRAYS]
    for call, (ident, message), (want, text) in zip(calls, got, expected):
        assert ident == want and text in message, (call, ident, message, want, text)


def test_an_error_leaves_nothing_behind_over_many_calls(built):
    """Ten thousand refused calls and ten thousand good ones in one session: every refusal is
    caught and the good call still gives its number (no state, no leak that ends Octave)."""
    run = octave("bad = 0; for i = 1:10000, try, harp.payload([0 NaN], [0 0], [1 1 1], struct('friction', 0.5));"
                 " catch e, bad = bad + strcmp(e.identifier, 'harp:phi'); end;"
                 " r = harp.payload([0 0], [0 0], [20 20 20]); end; printf('%d %.17g\\n', bad, r.payload);", built)
    assert run.returncode == 0, run.stderr[-3000:]
    bad, payload = run.stdout.split()
    want = harp_nlp.solve_batch(Robot(links=2), np.zeros((1, 2)), np.zeros((1, 2)), [20.0] * 3, [0, 0, -1.0])
    assert int(bad) == 10000 and _close(float(payload), want["payload"][0])


# -- harp.problem -------------------------------------------------------------------------------
@pytest.mark.parametrize("path", PROBLEM_FILES, ids=[p.stem for p in PROBLEM_FILES])
def test_harp_problem_round_trips_the_solve_json(path, built):
    """harp.problem reads the problem object of `harp-nlp solve FILE --json`: its robot, load,
    tensions and shape give harp.payload the JSON's payload, weakest link, binding and
    per-joint payloads (1e-12); its robot fields are the JSON's."""
    from harp_nlp.cli.main import main
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["solve", str(path), "--json", "--method", "closed-form"]) == 0
    out = built / f"{path.stem}.json"
    out.write_text(buf.getvalue())
    data = json.loads(buf.getvalue())
    run = octave(f"p = harp.problem('{out}'); r = harp.payload(p.phi, p.theta, p.tensions, p.robot, p.load);"
                 + PRINT + "disp(jsonencode(p.robot)); disp(jsonencode(p.load)); printf('%s\\n', p.name);", built)
    assert run.returncode == 0, run.stderr[-3000:]
    line, robot, load, name = run.stdout.strip().splitlines()[-4:]
    got = _parse(line)
    assert _close(got["payload"], data["payload"]) and got["weakest_link"] == data["weakest_link"]
    assert got["binding"] == data["binding"]
    assert _close(got["per_link"], [link["payload"] for link in data["links"]])
    assert json.loads(robot) == data["problem"]["robot"] and name == data["name"]
    assert json.loads(load) == {**data["problem"]["load"], "gravity": data["problem"]["gravity"]}
    problem = harp_nlp.load_problem(path)             # the angles too: harp.problem's own shape forms
    run = octave(f"p = harp.problem(fileread('{out}')); printf('%.17g ', p.phi, p.theta);", built)
    angles = np.array(run.stdout.split(), dtype=float)
    assert np.array_equal(angles, np.r_[problem.shape.phi, problem.shape.theta])


def test_harp_problem_refuses_json_without_a_problem(built):
    run = octave("try, harp.problem('{\"payload\": 1}'); catch e, printf('%s|%s\\n', e.identifier, e.message); end", built)
    assert run.stdout.strip() == "harp:problem|harp.problem: no problem object (with shape and tensions) in the JSON"


# -- the guide page --------------------------------------------------------------------------
GUIDE = ROOT / "docs" / "guide" / "matlab.md"


def test_the_guides_matlab_blocks_print_what_the_page_shows(built, tmp_path):
    """Every ``matlab`` block of docs/guide/matlab.md runs in Octave (in order, in one session,
    in a scratch folder: the first builds harp.payload there) and prints the lines of the
    ``text`` block after it, numbers to the digits shown (tests/test_docs.py's matcher)."""
    import sys

    from test_docs import blocks, sample_mismatch

    found = blocks(GUIDE)
    pairs = [(body, found[i + 1][1]) for i, (lang, body, _) in enumerate(found)
             if lang == "matlab" and i + 1 < len(found) and found[i + 1][0] == "text"]
    assert len(pairs) == 2
    marker = "disp('--- next block ---');"
    script = tmp_path / "guide.m"
    script.write_text("\n".join(body + "\n" + marker for body, _ in pairs) + "\n")
    env = dict(os.environ, PATH=os.path.dirname(sys.executable) + os.pathsep + os.environ.get("PATH", ""))
    run = subprocess.run([OCTAVE, "--no-gui", "--norc", "--no-history", str(script)], capture_output=True,
                         text=True, timeout=300, cwd=tmp_path, env=env, stdin=subprocess.DEVNULL)
    assert run.returncode == 0, run.stderr[-3000:]
    outputs = run.stdout.split("--- next block ---\n")[:-1]
    assert (tmp_path / "+harp" / "payload.mex").is_file()      # build_harp(): the current folder
    for (body, shown), actual in zip(pairs, outputs):
        problem = sample_mismatch(shown.splitlines(), [line for line in actual.splitlines() if line.strip()])
        assert problem is None, f"{body}\n{problem}\nthe output:\n{actual}"


def test_the_guides_field_tables_are_the_defaults(built):
    """The default column of the robot and load tables is harp.robot_default() and
    harp.load_default(), field by field and in that order (the struct's)."""
    rows = [line.split("|")[1:3] for line in GUIDE.read_text().splitlines() if line.startswith("| `")]
    table = {name.strip().strip("`"): value.strip().strip("`") for name, value in rows}
    run = octave("r = harp.robot_default(); l = harp.load_default(); s = {r, l};"
                 " for j = 1:2, f = fieldnames(s{j}); for i = 1:numel(f), v = s{j}.(f{i});"
                 " if ischar(v), t = ['''' v '''']; else t = sprintf('%.17g ', v); end;"
                 " printf('%s=%s\\n', f{i}, strtrim(t)); end; end", built)
    assert run.returncode == 0, run.stderr
    fields = [line.split("=", 1) for line in run.stdout.strip().splitlines()]
    documented = [name for name in table if name in dict(fields)]
    assert documented == [name for name, _ in fields]
    numbers = lambda text: [float(x) for x in text.strip("[]").split()]  # noqa: E731
    for name, value in fields:
        shown = table[name]
        same = shown == value if value.startswith("'") else numbers(shown) == numbers(value)
        assert same, (name, shown, value)


def test_random_hostile_inputs_never_crash_octave_and_every_error_is_harps(built):
    """3000 calls with fields and arguments drawn from a pool of wrong and edge values (empty,
    NaN, Inf, huge, text, integers, cells, structs, complex, sparse, logical, matrices, 1001
    joints, 65 tendons): each returns a result or raises an error with a harp: identifier, and
    Octave is still running at the end."""
    run = octave("""
rand('seed', 26);
pool = {[], NaN, Inf, -Inf, -1, 0, 1e-12, 1e300, 'text', int8(3), {1}, struct(), [0.1 0.2 0.3], ones(2, 2), 1i, ...
        true, sparse(1), 0.01, 35, [0 0 -1], [1 2 3 4], 'worst', single(0.5)};
names = {'links', 'link_length', 'tendon_radius', 'channel_length', 'contact_radius', 'ring_radius', ...
         'friction', 'link_mass', 'com', 'tendon_angles_deg', 'max_bend_deg', 'tendon_friction', 'direction', ...
         'point', 'gravity', 'tendon_state', 'load_cap', 'bogus'};
ok = 0; bad = 0; other = {};
for i = 1:3000
  n = [1 2 5 20 0 1001](randi(6)); K = [3 3 4 2 65](randi(5));
  phi = 0.05 * randn(1, n); theta = randn(1, n); T = 20 * rand(1, K);
  if rand < 0.2, phi = pool{randi(numel(pool))}; end
  if rand < 0.1, T = pool{randi(numel(pool))}; end
  robot = struct(); load = struct();
  for j = 1:randi(4)
    v = pool{randi(numel(pool))}; f = names{randi(numel(names))};
    if rand < 0.5, robot.(f) = v; else, load.(f) = v; end
  end
  try
    if rand < 0.5, r = harp.payload(phi, theta, T, robot, load); else, r = harp.payload(phi, theta, T, robot); end
    ok = ok + isstruct(r);
  catch e
    if strncmp(e.identifier, 'harp:', 5), bad = bad + 1; else, other{end + 1} = [e.identifier ' ' e.message]; end
  end
end
printf('%d %d %d\\n', ok, bad, numel(other));
for k = 1:min(5, numel(other)), printf('%s\\n', other{k}); end
r = harp.payload(zeros(1, 20), zeros(1, 20), [35 35 35]); printf('alive %.4f\\n', r.payload);
""", built)
    assert run.returncode == 0, run.stderr[-3000:]
    lines = run.stdout.strip().splitlines()
    ok, bad, other = (int(x) for x in lines[0].split())
    assert other == 0, lines[1:]
    assert ok + bad == 3000 and ok > 50 and bad > 1000
    assert lines[-1] == "alive 1.8700"
