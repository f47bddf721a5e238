"""Every input gets an answer or one line, in bounded time and memory (README "Limits").

One test (or parametrised family) per class of failure found by trying the package as a new
user would; the hypothesis properties in test_hostile.py cover the classes at random.
"""
import io
import json
import math
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml

import harp_nlp
from conftest import ROOT, run
from harp_nlp import Problem, ProblemError, Robot, Shape, solve_batch, shapes, solve
from harp_nlp.cli.main import main
from harp_nlp.limits import MAX_FILE_BYTES, MAX_LINKS, MAX_YAML_NODES
from harp_nlp.solvers.sweep import Sweep

STRAIGHT = ROOT / "problems" / "straight.yaml"



def refused(code, out, err, *words):
    """Exit 2, nothing on stdout, one line on stderr naming ``words``, no traceback."""
    assert code == 2 and out == "", (code, out, err)
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in err, (w, err)


def bounded(args, seconds=30.0, memory_mb=1024, stdin=None):
    """``harp-nlp ARGS`` in a subprocess whose address space is capped at ``memory_mb``; it must
    end (exit status, stdout, stderr) well within ``seconds``."""
    code = ("import resource, sys; m = %d << 20; resource.setrlimit(resource.RLIMIT_AS, (m, m)); "
            "from harp_nlp.cli.main import main; sys.exit(main(sys.argv[1:]))" % memory_mb)
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", code, *map(str, args)], capture_output=True,
                          text=True, timeout=seconds, input=stdin)
    return proc.returncode, proc.stdout, proc.stderr, time.perf_counter() - start


def write(tmp_path, text, name="p.yaml"):
    f = tmp_path / name
    f.write_text(text)
    return f


# -- 1. results serialise whatever the case ---------------------------------------------------
DEGENERATE = {
    "axial push (unbounded)": dict(load_direction=(-1.0, 0.0, 0.0)),
    "axial pull (lift-off)": dict(load_direction=(1.0, 0.0, 0.0)),
    "zero tension, no gravity": dict(tensions=(0.0, 0.0, 0.0), gravity=(0.0, 0.0, 0.0)),
    "zero tension, gravity (slips unloaded)": dict(tensions=(0.0, 0.0, 0.0)),
    "sideways": dict(load_direction=(0.0, 1.0, 0.0), shape=shapes.arc(6, 3.0, 45.0)),
}
PLAIN = (type(None), bool, int, float, str)


def _plain_types(x, path="result"):
    if isinstance(x, dict):
        for k, v in x.items():
            assert type(k) is str, path
            _plain_types(v, f"{path}.{k}")
    elif isinstance(x, list):
        for i, v in enumerate(x):
            _plain_types(v, f"{path}[{i}]")
    else:
        assert type(x) in PLAIN, f"{path} is {type(x).__name__}"


@pytest.mark.parametrize("method", ["nlp", "closed-form", "bisection"])
@pytest.mark.parametrize("case", list(DEGENERATE))
def test_every_result_is_plain_json(case, method):
    p = Problem(robot=Robot(links=6), **{"tensions": (35.0,) * 3, **DEGENERATE[case]})
    d = solve(p, method).to_dict()
    _plain_types(d)                                          # Python types, not numpy scalars
    assert json.loads(json.dumps(d, allow_nan=False)) == d


def test_the_reported_example_serialises(capsys, tmp_path):
    f = write(tmp_path, "shape: {straight: true}\ntensions: [35, 35, 35]\nload: {direction: [-1, 0, 0]}\n")
    for method in ("closed-form", "bisection", "nlp"):
        code, out, _ = run(capsys, "solve", f, "--method", method, "--json")
        d = json.loads(out)
        assert code == 0 and d["payload"] is None and d["bounded"] is False
        assert all(link["status"] == "unbounded" for link in d["links"])


def test_unbounded_is_none_in_a_result_and_inf_in_a_batch():
    """The one stated difference: a Result says None (JSON null) with bounded == False; the
    arrays of payload_batch say inf, weakest link 0 and binding "". per_link agrees."""
    p = Problem(tensions=(35.0,) * 3, load_direction=(-1.0, 0.0, 0.0))
    r = solve(p, "closed-form")
    b = solve_batch(p.robot, p.shape.phi[None], p.shape.theta[None], np.array([p.tensions]),
                      np.array([p.load_direction]), p.gravity, p.load_point)
    assert r.payload is None and r.weakest_link is None and not r.bounded
    assert math.isinf(b["payload"][0]) and b["weakest_link"][0] == 0 and b["binding"][0] == ""
    np.testing.assert_array_equal(r.per_link, b["per_link"][0])
    assert all(math.isinf(x) for x in r.per_link)


# -- 3. hostile YAML ----------------------------------------------------------------------
def _alias_bomb(levels, width=9, key="name"):
    lines = [f"a0: &a0 [{', '.join(['x'] * width)}]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * width)}]" for i in range(1, levels)]
    lines.append(f"{key}: *a{levels - 1}")
    return "\n".join(lines) + "\nshape: {straight: true}\ntensions: [20, 20, 20]\n"


HOSTILE = {
    "alias bomb, 8 levels": _alias_bomb(8),
    "alias bomb, 9 levels": _alias_bomb(9),
    "alias bomb, 30 levels": _alias_bomb(30, width=2),
    "alias bomb under shape": _alias_bomb(9, key="shape"),
    "2000 levels of flow nesting": "name: " + "[" * 2000 + "]" * 2000 + "\n",
    "2000 levels of block nesting": "name:\n" + "- " * 2000 + "x\n",
    "unhashable key": "? [a, b]\n: 1\nshape: {straight: true}\ntensions: [20, 20, 20]\n",
    "mapping key": "{? {k: v} : 1}\n",
    "python tag": "name: !!python/object/apply:os.system ['true']\nshape: {straight: true}\ntensions: [1, 1, 1]\n",
    "set tag": "shape: {straight: true}\ntensions: !!set {1, 2, 3}\n",
    "two documents": "shape: {straight: true}\ntensions: [1, 1, 1]\n---\nname: x\n",
    "undefined alias": "shape: {straight: true}\ntensions: *nowhere\n",
    "5000-digit integer": "shape: {straight: true}\ntensions: [" + "9" * 5000 + ", 1, 1]\n",
    "4000-digit hex name": "name: 0x" + "f" * 4000 + "\nshape: {straight: true}\ntensions: [1, 1, 1]\n",
    "!!map on a list": "shape: !!map [1]\ntensions: [1, 1, 1]\n",
    "!!seq on a word": "shape: {straight: true}\ntensions: !!seq x\n",
    "!!bool maybe": "shape: {straight: true}\ntensions: [!!bool maybe, 1, 1]\n",
    "!!bool on (YAML 1.1)": "shape: {straight: !!bool on}\ntensions: [1, 1, 1]\n",
    "robot: false": "robot: false\nshape: {straight: true}\ntensions: [1, 1, 1]\n",
}


@pytest.mark.parametrize("case", list(HOSTILE))
def test_hostile_yaml_is_refused_fast_in_bounded_memory(case, tmp_path):
    f = write(tmp_path, HOSTILE[case])
    code, out, err, seconds = bounded(["solve", f, "--method", "closed-form"], memory_mb=1024)
    refused(code, out, err, str(f))
    assert seconds < 20                  # measured ~0.3 s, import included


def test_yaml_limits_are_what_the_messages_say(tmp_path):
    with pytest.raises(ProblemError, match=f"more than {MAX_YAML_NODES} YAML nodes"):
        harp_nlp.load_problem(write(tmp_path, _alias_bomb(6, width=9)))      # 9^6 = 531,441
    ok = "shape: {straight: true}\ntensions: [20, 20, 20]\nload: {direction: &d [0, 1, 0]}\ngravity: *d\n"
    assert harp_nlp.load_problem(write(tmp_path, ok)).gravity == (0.0, 1.0, 0.0)   # aliases are fine
    with pytest.raises(ProblemError, match="nested deeper than 32"):
        harp_nlp.load_problem(write(tmp_path, "name: " + "[" * 33 + "]" * 33 + "\n"))


@pytest.mark.parametrize("source", ["/dev/zero", "big"])
def test_files_beyond_the_size_limit_are_refused_unread(source, tmp_path):
    if source == "big":              # a 7 MB joints_deg list (took 148 s and 2.5 GB before)
        pairs = ",".join("[1.5, 2.5]" for _ in range(700_000))
        source = write(tmp_path, f"robot: {{links: 700000}}\nshape: {{joints_deg: [{pairs}]}}\ntensions: [1, 1, 1]\n")
    code, out, err, seconds = bounded(["solve", source], memory_mb=1024)
    refused(code, out, err, f"larger than {MAX_FILE_BYTES} bytes")
    assert seconds < 20


# -- 4. numbers mean what they look like (YAML 1.2) -------------------------------------------
@pytest.mark.parametrize("text, value", [
    ("035", 35.0), ("020", 20.0), ("0o17", 15.0), ("0x10", 16.0), ("1e-3", 1e-3), ("+5", 5.0),
    (".5", 0.5), ("5.", 5.0), ("1.5E+1", 15.0),
    ("1:10", None), ("0b11", None), ("1_000", None), ("yes", None), ("0x", None), ("2001-12-14", None),
])
def test_numbers_are_read_as_yaml_1_2_reads_them(text, value, tmp_path):
    f = write(tmp_path, f"shape: {{straight: true}}\ntensions: [{text}, 20, 20]\n")
    if value is None:
        with pytest.raises(ProblemError, match=r"tensions\[0\]: expected a number"):
            harp_nlp.load_problem(f)
    else:
        assert harp_nlp.load_problem(f).tensions[0] == value


def test_a_saved_problem_reads_back_under_yaml_1_2(tmp_path):
    p = Problem(robot=Robot(links=4, friction=0.5, link_mass=0.0), shape=shapes.helix(4, 2.5, 30.0),
                tensions=(1e-3, 35.0, 0.0), name="yes")
    q = harp_nlp.load_problem(p.save(tmp_path / "p.yaml"))
    assert q.to_dict() == p.to_dict()


# -- 5. size limits ---------------------------------------------------------------------------
@pytest.mark.parametrize("links", [10**9, MAX_LINKS + 1])
def test_too_many_links_are_refused_before_allocating(links, tmp_path):
    f = write(tmp_path, f"robot: {{links: {links}}}\nshape: {{straight: true}}\ntensions: [1, 1, 1]\n")
    code, out, err, seconds = bounded(["solve", f], memory_mb=1024)
    refused(code, out, err, "robot.links", f"<= {MAX_LINKS}")
    with pytest.raises(ProblemError, match="robot.links"):
        shapes.straight(links)


def test_the_largest_allowed_problem_solves_in_seconds_within_400_mb(tmp_path):
    """README "Limits": 1000 links, every method but the sweep, in one process: measured
    0.01 s (closed form), 0.9 s (NLP), 0.95 s (bisection), 222 MiB peak resident."""
    p = Problem(robot=Robot(links=MAX_LINKS), shape=shapes.helix(MAX_LINKS, 0.3, 18.0),
                tensions=(35.0,) * 3, gravity=(0.0, 0.0, 0.0))
    f = p.save(tmp_path / "largest.yaml")
    # the peak is the child's own VmHWM (ru_maxrss would count the forking pytest process's)
    script = ("import sys, harp_nlp; p = harp_nlp.load_problem(sys.argv[1]); "
              "r = [harp_nlp.solve(p, method=m) for m in ('closed-form', 'nlp', 'bisection')]; "
              "hwm = [l for l in open('/proc/self/status') if l.startswith('VmHWM')][0].split()[1]; "
              "print([x.payload for x in r], hwm)")
    proc = subprocess.run([sys.executable, "-c", script, str(f)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    payloads, rss_kb = proc.stdout.rsplit(" ", 1)
    payloads = json.loads(payloads)
    assert payloads[0] > 0 and max(payloads) - min(payloads) < 1e-9 * payloads[0]
    assert int(rss_kb) < 400 * 1024, f"{int(rss_kb) >> 10} MB"


def test_the_report_is_linear_in_the_joints(monkeypatch):
    """The text report finds the weakest link once (it was once per row: quadratic)."""
    from harp_nlp.cli.solve import report
    p = Problem(robot=Robot(links=200), tensions=(35.0,) * 3)
    result = solve(p, "closed-form")
    calls = []
    weakest = type(result).weakest
    monkeypatch.setattr(type(result), "weakest", property(lambda self: calls.append(1) or weakest.fget(self)))
    text = report(result, p)
    assert len(text.splitlines()) == 200 + 7 and len(calls) <= 3


@pytest.mark.parametrize("argv, words", [
    (["envelope", STRAIGHT, "--sphere", "1000000000"], "--sphere"),
    (["envelope", STRAIGHT, "--plane", "x-z", "--points", "1000000000"], "--points"),
    (["bench", STRAIGHT, "--batch", "100000000"], "--batch"),
    (["bench", STRAIGHT, "--memory", "100000000"], "--memory"),
    (["tension-sweep", STRAIGHT, "--levels", *["1"] * 10_001], "--levels"),
])
def test_counts_beyond_the_limits_are_refused_first(capsys, argv, words):
    start = time.perf_counter()
    refused(*run(capsys, *argv), words)
    assert time.perf_counter() - start < 5


# -- 6. output paths are checked before any work ---------------------------------------------
@pytest.mark.parametrize("make_argv, words", [
    (lambda d: ["tension-sweep", STRAIGHT, "--method", "sweep", "--csv", d], "is a directory"),
    (lambda d: ["tension-sweep", STRAIGHT, "--method", "sweep", "--csv", d / "t.txt"], ".csv"),
    (lambda d: ["tension-sweep", STRAIGHT, "--method", "sweep", "--plot", d / "x.txt"], ".png"),
    (lambda d: ["optimize", STRAIGHT, "--tension-max", "35", "--plot", d / "x.txt"], ".png"),
    (lambda d: ["envelope", STRAIGHT, "--plane", "x-z", "--plot", d], "is a directory"),
    (lambda d: ["plot", STRAIGHT, "--method", "sweep", "--out", d], "is a directory"),
    (lambda d: ["plot", STRAIGHT, "--method", "sweep", "--out", d / "x.txt"], ".png"),
    (lambda d: ["plot", STRAIGHT, "--out", d / "missing" / "x.png"], "no directory"),
    (lambda d: ["validate", ROOT / "examples" / "measurements.csv", "--plot", d / "x.jpg"], ".png"),
    (lambda d: ["plan", STRAIGHT, "--target", "0.15,0,-0.05", "--plot", d / "x.txt"], ".png"),
    (lambda d: ["plan", STRAIGHT, "--target", "0.15,0,-0.05", "--plot", d], "is a directory"),
    (lambda d: ["plan", STRAIGHT, "--target", "0.15,0,-0.05", "--out", d / "plan.txt"], ".yaml"),
    (lambda d: ["deploy", STRAIGHT, "--plot", d / "x.txt"], ".png"),
])
def test_output_paths_are_refused_before_computing(capsys, tmp_path, make_argv, words):
    start = time.perf_counter()
    refused(*run(capsys, *make_argv(tmp_path)), words)
    assert time.perf_counter() - start < 2          # the sweep alone would take seconds
    assert list(tmp_path.iterdir()) == []            # nothing written


# -- 7. the API validates as the loader does -------------------------------------------------
@pytest.mark.parametrize("make, key", [
    (lambda: Problem(shape=shapes.arc(20, float("nan"))), "shape.arc.bend_deg"),
    (lambda: Problem(shape=Shape(np.zeros(20), np.full(20, np.nan))), "shape"),
    (lambda: Problem(shape=Shape.from_degrees(np.zeros(7), np.zeros(7))), "shape"),
    (lambda: Shape(np.zeros((2, 3)), np.zeros((2, 3))), "shape"),
    (lambda: Shape(["a"] * 3, [0] * 3), "shape"),
    (lambda: Problem(load_direction=(0.0, 0.0, 0.0)), "load.direction"),
    (lambda: Problem(tensions=(1.0, float("inf"), 1.0)), "tensions[1]"),
    (lambda: Robot(links=np.int64(10**9)), "robot.links"),
    (lambda: shapes.helix(20, "3", 18), "shape.helix.bend_deg"),
    (lambda: solve(Problem(), method="magic"), "method"),
    (lambda: harp_nlp.differentiate_payload(Problem(), method="bisection"), "method"),
    (lambda: harp_nlp.optimize_tensions(Problem(), tension_max=-1.0), "tension_max"),
    (lambda: harp_nlp.optimize_tensions(Problem(), tension_max=35.0, directions=[[0, 0, 0]]), "direction"),
])
def test_the_api_refuses_what_a_file_would(make, key):
    with pytest.raises(ProblemError) as e:
        make()
    assert e.value.key == key and "\n" not in str(e.value)


def test_a_shape_from_arrays_round_trips(tmp_path):
    phi, theta = np.array([3.0, -2.0, 0.5]), np.array([0.0, 90.0, -45.0])
    s = Shape.from_degrees(phi, theta)
    np.testing.assert_allclose(s.phi, np.deg2rad(phi))
    np.testing.assert_allclose(Shape.from_radians(s.phi, s.theta).theta, s.theta)
    for shape in (s, Shape(s.phi, s.theta, {})):        # no spec: saved as joints_deg
        p = Problem(robot=Robot(links=3), shape=shape, tensions=(20.0,) * 3)
        q = harp_nlp.load_problem(p.save(tmp_path / "s.yaml"))
        np.testing.assert_allclose(q.shape.phi, p.shape.phi, rtol=1e-15)
        np.testing.assert_allclose(q.shape.theta, p.shape.theta, rtol=1e-15)


def test_sensitivity_names_are_the_json_names():
    s = harp_nlp.differentiate_payload(harp_nlp.load_problem(STRAIGHT), "closed-form")
    d = s.to_dict()
    for name in ("d_tensions", "d_friction", "d_phi", "d_theta"):
        np.testing.assert_array_equal(getattr(s, name), d[name])
    _plain_types(d)


# -- 8. measurement CSVs as spreadsheets write them ------------------------------------------
def _csv(tmp_path, text, bom=False):
    f = tmp_path / "m.csv"
    f.write_bytes((b"\xef\xbb\xbf" if bom else b"") + text.encode())
    return f


def test_an_excel_csv_with_a_byte_order_mark_reads(capsys, tmp_path):
    f = _csv(tmp_path, f"problem,measured_payload\n{STRAIGHT},1.8\n", bom=True)
    code, out, err = run(capsys, "validate", f, "--method", "closed-form", "--json")
    assert code == 0, err
    assert json.loads(out)["overall"]["experiments"] == 1


@pytest.mark.parametrize("text, words", [
    (f"problem,measured_payload,measured_payload\n{STRAIGHT},1.8,1.9\n", "'measured_payload' appears 2 times"),
    (f"problem,problem,measured_payload\n{STRAIGHT},{STRAIGHT},1.8\n", "'problem' appears 2 times"),
    (f"problem,measured_payload\n{STRAIGHT},1e300\n", "magnitude beyond"),
    (f"problem,T1,T2,T3,measured_payload\n{STRAIGHT},1e300,1,1,1\n", "magnitude beyond"),
    (f"problem,measured_payload\n{STRAIGHT},nan\n", "finite"),
    (f"problem,T\u00b2,measured_payload\n{STRAIGHT},1,1\n", "unknown column"),
    ("problem,measured_payload\n" + "x.yaml,1\n" * 10_001, "more than 10000 experiments"),
])
def test_bad_csvs_get_one_line(capsys, tmp_path, text, words):
    refused(*run(capsys, "validate", _csv(tmp_path, text), "--method", "closed-form"), words)


# -- 9. the sweep is bounded ------------------------------------------------------------------
def test_the_sweep_reports_unbounded_at_the_common_load_cap():
    """An axially pressed joint never slips: the sweep stops at the load cap of every method,
    and says unbounded as they do. (fine_up_to=1 N keeps the test short; the default, 100 N,
    costs ~2,700 LM solves, 2.6 s, per such joint.)"""
    p = Problem(robot=Robot(links=2), tensions=(35.0,) * 3, load_direction=(-1.0, 0.0, 0.0))
    links = Sweep(fine_up_to=1.0).solve(p.wrenches(), p.robot)
    assert [l.status for l in links] == [harp_nlp.UNBOUNDED] * 2
    assert [l.status for l in solve(p, "closed-form").links] == [harp_nlp.UNBOUNDED] * 2
    cap = harp_nlp.Options().load_cap * p.wrenches().scale(p.robot.contact_radius)
    assert all(l.iterations <= 20 + 100 * math.log(c) + 50 for l, c in zip(links, cap))


# -- 10. one-line errors everywhere, options included ----------------------------------------
@pytest.mark.parametrize("argv, words", [
    ([], "COMMAND: required"),
    (["frobnicate"], "invalid choice"),
    (["solve"], "file: required"),
    (["solve", STRAIGHT, "--method", "magic"], "invalid choice: 'magic'"),
    (["solve", STRAIGHT, "--tensions"], "--tensions"),
    (["solve", STRAIGHT, "--bogus"], "--bogus: unrecognized argument"),
    (["envelope", STRAIGHT, "--sphere", "x"], "--sphere"),
    (["optimize", STRAIGHT, "--require-payload", "1", "--direction", "1,2"], "--direction"),
    (["optimize", STRAIGHT, "--require-payload", "1", "--direction", "0,0,0"], "zero vector"),
    (["optimize", STRAIGHT, "--tension-max", "-1"], "--tension-max"),
    (["optimize", STRAIGHT, "--tension-max", "nan"], "--tension-max"),
    (["optimize", STRAIGHT], "--tension-max"),
    (["solve", ""], "'': empty file name"),
    (["solve", STRAIGHT, "--tensions", "1e300"], "--tensions"),
])
def test_bad_options_get_one_line(capsys, argv, words):
    refused(*run(capsys, *argv), words)


def test_help_and_version_still_work(capsys):
    for argv in (["--help"], ["solve", "--help"], ["--version"]):
        with pytest.raises(SystemExit) as e:
            main(argv)
        assert e.value.code == 0
    out = capsys.readouterr().out
    assert "usage: harp-nlp" in out and f"harp-nlp {harp_nlp.__version__}" in out


def test_a_negative_vector_is_a_value_not_an_option(capsys):
    code, out, err = run(capsys, "optimize", STRAIGHT, "--require-payload", "0.5",
                         "--direction", "-1,0,-1", "--json")
    d = json.loads(out)
    assert code == 0 and d["success"]
    np.testing.assert_allclose(d["directions"][0], np.array([-1, 0, -1]) / np.sqrt(2))


def test_closed_standard_input_is_one_line(capsys, monkeypatch):
    monkeypatch.setattr(sys, "stdin", None)
    refused(*run(capsys, "solve", "-"), "-: no standard input")


def test_solver_options_are_checked():
    for kw in (dict(load_cap=-1.0), dict(load_cap=float("nan")), dict(tol=0.0), dict(max_iter=0),
               dict(print_level=13), dict(bisection_tol=float("inf"))):
        with pytest.raises(ProblemError) as e:
            harp_nlp.Options(**kw)
        assert e.value.key == f"options.{next(iter(kw))}"


def test_a_sweep_whose_cap_is_below_one_step_tests_the_cap():
    """Tiny tensions put the load cap below the 0.05 N step: the sweep tests the cap itself
    and agrees with the closed form (it once said unbounded without testing any load)."""
    p = Problem(robot=Robot(links=3), tensions=(1e-5,) * 3, gravity=(0.0, 0.0, 0.0))
    sweep, exact = Sweep().solve(p.wrenches(), p.robot), solve(p, "closed-form").links
    assert [l.status for l in sweep] == [l.status for l in exact]
    assert all(abs(a.limit - b.limit) <= 0.05 for a, b in zip(sweep, exact))


def test_solve_many_keeps_each_snakes_scale():
    """Two snakes of one robot stacked: each keeps its own scale floor and load cap."""
    u = (-0.99982, 0.0, -0.018745)
    small = Problem(tensions=(1e-3,) * 3, gravity=(0.0, 0.0, 0.0), load_direction=u)
    huge = Problem(tensions=(1e12,) * 3, gravity=(0.0, 0.0, 0.0), load_direction=u)
    for method in ("closed-form", "nlp"):
        assert harp_nlp.solve_many([small, huge], method=method)[0].payload == solve(small, method).payload


def test_no_sensitivity_for_a_joint_that_holds_nothing(capsys, tmp_path):
    f = write(tmp_path, "shape: {straight: true}\ntensions: [0, 0, 0]\ngravity: [0, 0, 0]\n")
    with pytest.raises(harp_nlp.SolverError, match="holds no load"):
        harp_nlp.differentiate_payload(harp_nlp.load_problem(f), "nlp")
    code, out, _ = run(capsys, "solve", f, "--sensitivities")
    assert code == 0 and "sensitivities: none" in out


def test_standard_input_is_a_file(capsys, monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(STRAIGHT.read_bytes())))
    code, out, _ = run(capsys, "solve", "-", "--method", "closed-form", "--json")
    assert code == 0 and json.loads(out)["payload"] == pytest.approx(1.870, abs=5e-4)


def test_control_characters_in_a_name_stay_escaped(capsys, tmp_path):
    f = write(tmp_path, yaml.safe_dump({"name": "evil\r\x1b[2Jname\nline", "shape": {"straight": True},
                                        "tensions": [20, 20, 20]}))
    code, out, _ = run(capsys, "solve", f, "--method", "closed-form")
    first = out.splitlines()[0]
    assert code == 0 and "\x1b" not in out and "\r" not in out
    assert first.startswith("evil\\r\\x1b[2Jname\\nline")


def test_sensitivities_say_which_method_made_them(capsys):
    code, out, _ = run(capsys, "solve", STRAIGHT, "--method", "bisection", "--sensitivities")
    assert code == 0 and "(from the nlp; the payload above is from bisection)" in out
    code, out, _ = run(capsys, "solve", STRAIGHT, "--method", "bisection", "--sensitivities", "--json")
    assert json.loads(out)["sensitivities"]["method"] == "nlp" and json.loads(out)["method"] == "bisection"


def test_no_tension_in_the_range_says_so(capsys):
    code, out, err = run(capsys, "optimize", STRAIGHT, "--tension-max", "0")
    assert code == 1 and "no tensions within the bounds hold the shape" in out


# -- 12. the repository stands alone ----------------------------------------------------------
def _texts():
    files = [ROOT / "README.md", *ROOT.glob("docs/**/*.md"), *ROOT.glob("examples/*.py"),
             *ROOT.glob("harp_nlp/**/*.py"), *ROOT.glob("problems/*.yaml")]
    return {f: f.read_text() for f in files}


def test_nothing_points_outside_the_repository():
    for f, text in _texts().items():
        assert "MODEL.md" not in text and "../shared" not in text and "shared folder" not in text, f


def test_every_document_the_text_names_exists():
    import re
    named = set()
    for f, text in _texts().items():
        named |= set(re.findall(r"\b((?:docs|examples|problems|tests)/[\w./-]+\.(?:md|py|yaml|csv|png))", text))
    assert named, "the README names files"
    missing = sorted(n for n in named if not (ROOT / n).exists())
    assert not missing, missing


# -- found in review: planners, samples and studies are bounded too --------------------------
def test_plans_beyond_their_size_limit_are_refused_first(capsys, tmp_path):
    from harp_nlp.limits import MAX_DEPLOYABLE_LINKS, MAX_PLAN_LINKS
    f = write(tmp_path, f"robot: {{links: {MAX_PLAN_LINKS + 1}}}\nshape: {{straight: true}}\ntensions: [35, 35, 35]\n")
    start = time.perf_counter()
    refused(*run(capsys, "plan", f, "--target", "0.15,0,-0.05"), "robot.links", f"at most {MAX_PLAN_LINKS} links")
    g = write(tmp_path, f"robot: {{links: {MAX_DEPLOYABLE_LINKS + 1}}}\nshape: {{straight: true}}\ntensions: [35, 35, 35]\n", "g.yaml")
    refused(*run(capsys, "plan", g, "--target", "0.15,0,-0.05", "--deployable"), "(deployable)")
    assert time.perf_counter() - start < 5


def test_monte_carlo_values_are_bounded_before_drawing():
    from harp_nlp.limits import MAX_SAMPLE_VALUES
    from harp_nlp.model.uncertainty import Uncertainty
    p = harp_nlp.load_problem(STRAIGHT)
    unc = Uncertainty.from_dict({"joint_angles_deg": {"normal": [0, 0.3]}})
    with pytest.raises(ProblemError, match=f"more than {MAX_SAMPLE_VALUES} sampled values"):
        harp_nlp.sample_payload(p, samples=1_000_000, uncertainty=unc)


def test_deploy_tension_bounds_need_a_required_payload(capsys):
    refused(*run(capsys, "deploy", STRAIGHT, "--tension-max", "10"), "--tension-max", "--require-payload")


def test_a_study_does_not_replace_another_studys_results(capsys, tmp_path):
    for name, levels in (("a.yaml", "[10, 20]"), ("b.yaml", "[30, 40, 50]")):
        write(tmp_path, f"problem: {STRAIGHT}\nvary:\n  tensions: {levels}\n", name)
    out = tmp_path / "ab.csv"
    assert run(capsys, "study", tmp_path / "a.yaml", "--out", out)[0] == 0
    refused(*run(capsys, "study", tmp_path / "b.yaml", "--out", out), "another study", "--fresh")
    assert run(capsys, "study", tmp_path / "b.yaml", "--out", out, "--fresh")[0] == 0


def test_a_listed_study_shape_is_held_to_the_joint_limit(capsys, tmp_path):
    base = write(tmp_path, "robot: {max_bend_deg: 5}\nshape: {arc: {bend_deg: 3}}\ntensions: [35, 35, 35]\n", "base.yaml")
    f = write(tmp_path, f"problem: {base}\nvary:\n  shape: [{{arc: {{bend_deg: 3}}}}, {{arc: {{bend_deg: 10}}}}]\n", "s.yaml")
    refused(*run(capsys, "study", f, "--out", tmp_path / "s.csv"), "vary.shape[1]", "max_bend_deg")


def test_planner_caches_are_bounded():
    from harp_nlp.planning._cache import CACHED, keep_room
    cache: dict = {}
    for i in range(3 * CACHED):
        keep_room(cache)
        cache[i] = i
    assert len(cache) == CACHED and min(cache) == 2 * CACHED      # the oldest went first
