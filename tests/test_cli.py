import json
import shutil
import subprocess
import sys

import pytest

import harp_nlp
from harp_nlp.cli.main import main
from conftest import ROOT, run

STRAIGHT = str(ROOT / "problems" / "straight.yaml")
GOOD = """name: good
robot:
  links: 3
  link_length: 8.5e-3
  channel_length: 6.0e-3
  friction: 0.58
shape:
  straight: true
tensions: [20, 20, 20]
load:
  direction: [0, 0, -1]
gravity: [0, 0, -9.81]
"""



def test_solve_reports_payload_weakest_link_and_binding(capsys):
    code, out, err = run(capsys, "solve", STRAIGHT)
    expected = harp_nlp.solve(harp_nlp.load_problem(STRAIGHT))
    assert code == 0 and err == ""
    assert f"payload       {expected.payload:.4f} N" in out
    assert "weakest link  1 (force slip)" in out
    assert len([line for line in out.splitlines() if "solved (Solve_Succeeded)" in line]) == 20


def test_json_output(capsys):
    code, out, _ = run(capsys, "solve", STRAIGHT, "--json")
    d = json.loads(out)
    expected = harp_nlp.solve(harp_nlp.load_problem(STRAIGHT))
    assert code == 0 and d["bounded"] is True and d["method"] == "nlp"
    assert d["payload"] == pytest.approx(expected.payload, rel=1e-12)
    assert d["weakest_link"] == 1 and d["binding"] == "force slip" and d["time_s"] > 0
    assert len(d["links"]) == 20
    keys = {"link", "payload", "binding", "status", "F_N", "F_f", "M_t", "alpha_deg", "beta_deg", "gamma_deg"}
    assert all(keys <= set(link) for link in d["links"])
    assert [link["link"] for link in d["links"]] == list(range(1, 21))


def test_tension_override_and_bisection_method_agree(capsys):
    _, out1, _ = run(capsys, "solve", STRAIGHT, "--json", "--tensions", "10")
    _, out2, _ = run(capsys, "solve", STRAIGHT, "--json", "--tensions", "10", "10", "10", "--method", "bisection")
    a, b = json.loads(out1), json.loads(out2)
    assert a["problem"]["tensions"] == [10.0, 10.0, 10.0]
    assert a["payload"] == pytest.approx(b["payload"], abs=1e-6)
    assert b["method"] == "bisection"


def test_every_method_and_sensitivities_through_the_cli(capsys):
    _, out, _ = run(capsys, "solve", STRAIGHT, "--json", "--method", "closed-form", "--sensitivities")
    d = json.loads(out)
    nlp = harp_nlp.solve(harp_nlp.load_problem(STRAIGHT))
    assert d["method"] == "closed-form" and d["payload"] == pytest.approx(nlp.payload, abs=1e-9)
    s = d["sensitivities"]
    assert s["link"] == 1 and len(s["d_tensions"]) == 3 and len(s["d_phi"]) == 20
    assert s["d_tensions"][0] < 0 < s["d_tensions"][1]
    code, out, _ = run(capsys, "solve", STRAIGHT, "--sensitivities")
    assert code == 0 and "d/dmu_f" in out


def test_unbounded_payload_is_null_not_a_big_number(capsys, tmp_path):
    f = tmp_path / "push.yaml"
    f.write_text(GOOD.replace("direction: [0, 0, -1]", "direction: [-1, 0, 0]")
                 .replace("gravity: [0, 0, -9.81]", "gravity: [0, 0, 0]"))
    code, out, _ = run(capsys, "solve", str(f), "--json")
    d = json.loads(out)
    assert code == 0 and d["bounded"] is False and d["payload"] is None and d["weakest_link"] is None
    assert all(link["status"] == "unbounded" and link["payload"] is None for link in d["links"])
    code, out, _ = run(capsys, "solve", str(f))
    assert "unbounded" in out


BAD = [
    # (what, replace this, with this, key named, words in the message)
    ("unknown top key", "tensions:", "tension:", "tension", "did you mean 'tensions'"),
    ("unknown robot key", "  friction: 0.58", "  frction: 0.58", "robot.frction", "did you mean 'friction'"),
    ("wrong type", "  links: 3", "  links: three", "robot.links", "expected a number"),
    ("fractional links", "  links: 3", "  links: 3.5", "robot.links", "whole number"),
    ("boolean as number", "  friction: 0.58", "  friction: true", "robot.friction", "expected a number"),
    ("non-finite", "  friction: 0.58", "  friction: .nan", "robot.friction", "finite"),
    ("infinite tension", "[20, 20, 20]", "[.inf, 20, 20]", "tensions[0]", "finite"),
    ("negative tension", "[20, 20, 20]", "[20, -1, 20]", "tensions[1]", ">= 0"),
    ("tension count", "[20, 20, 20]", "[20, 20]", "tensions", "expected 3 tensions"),
    ("tensions not a list", "[20, 20, 20]", "twenty", "tensions", "list of numbers"),
    ("zero friction", "  friction: 0.58", "  friction: 0", "robot.friction", "> 0"),
    ("negative friction", "  friction: 0.58", "  friction: -0.2", "robot.friction", "> 0"),
    ("zero radius", "  friction: 0.58", "  friction: 0.58\n  tendon_radius: 0", "robot.tendon_radius", "> 0"),
    ("negative radius", "  friction: 0.58", "  friction: 0.58\n  contact_radius: -1e-3", "robot.contact_radius", "> 0"),
    ("zero ring radius", "  friction: 0.58", "  friction: 0.58\n  ring_radius: 0", "robot.ring_radius", "> 0"),
    ("channel too long", "  channel_length: 6.0e-3", "  channel_length: 8.5e-3", "robot.channel_length", "< link_length"),
    ("zero load direction", "direction: [0, 0, -1]", "direction: [0, 0, 0]", "load.direction", "zero vector"),
    ("direction length", "direction: [0, 0, -1]", "direction: [0, -1]", "load.direction", "expected 3 numbers"),
    ("joints_deg length", "  straight: true", "  joints_deg: [[1, 0], [2, 0]]", "shape.joints_deg", "expected 3 pairs"),
    ("joints_deg pair", "  straight: true", "  joints_deg: [[1, 0], [2], [3, 0]]", "shape.joints_deg[1]", "expected 2 numbers"),
    ("two shape forms", "  straight: true", "  straight: true\n  arc: {bend_deg: 3}", "shape", "exactly one"),
    ("no shape form", "  straight: true", "  {}", "shape", "exactly one"),
    ("unknown shape form", "  straight: true", "  spiral: true", "shape.spiral", "unknown key"),
    ("missing arc key", "  straight: true", "  arc: {direction_deg: 3}", "shape.arc.bend_deg", "missing"),
    ("split out of range", "  straight: true", "  s_curve: {bend_deg: 3, split: 9}", "shape.s_curve.split", "between 0"),
    ("missing tensions", "tensions: [20, 20, 20]\n", "", "tensions", "missing"),
    ("gravity length", "gravity: [0, 0, -9.81]", "gravity: [0, -9.81]", "gravity", "expected 3 numbers"),
    ("duplicate key", "tensions: [20, 20, 20]", "tensions: [20, 20, 20]\ntensions: [1, 1, 1]", None, "duplicate key"),
    ("same tendon angle", "  friction: 0.58", "  friction: 0.58\n  tendon_angles_deg: [0, 120, 360]", "robot.tendon_angles_deg", "same angle"),
    ("huge tension", "[20, 20, 20]", "[1e308, 20, 20]", "tensions[0]", "magnitude beyond 1e+12"),
    ("huge gravity", "gravity: [0, 0, -9.81]", "gravity: [0, 0, -1e20]", "gravity[2]", "magnitude beyond"),
    ("tiny length", "  link_length: 8.5e-3", "  link_length: 1e-300", "robot.link_length", "at least 1e-09 m"),
    ("control character in a key", "  friction: 0.58", '  "fric\\rtion": 0.58', "robot.fric\\rtion", "unknown key"),
    ("too few tendons", "  friction: 0.58", "  friction: 0.58\n  tendon_angles_deg: [0, 180]", "robot.tendon_angles_deg", "at least 3"),
]


@pytest.mark.parametrize("what, old, new, key, words", BAD, ids=[b[0] for b in BAD])
def test_bad_problem_file_gives_one_line_error_and_exit_2(capsys, tmp_path, what, old, new, key, words):
    assert old in GOOD
    f = tmp_path / "bad.yaml"
    f.write_text(GOOD.replace(old, new, 1))
    code, out, err = run(capsys, "solve", str(f))
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1, err
    assert err.startswith(f"harp-nlp: error: {f}: ")
    if key is not None:
        assert f": {key}: " in err
    assert words in err


@pytest.mark.parametrize("what, content, words", [
    ("not yaml", "name: [unclosed\nshape: {", "not valid YAML: line"),
    ("not a mapping", "- 1\n- 2\n", "expected a mapping"),
    ("empty file", "", "empty"),
    ("not utf-8", b"\xff\xfe\x00garbage", "not UTF-8 text"),
])
def test_unparseable_file(capsys, tmp_path, what, content, words):
    f = tmp_path / "bad.yaml"
    f.write_bytes(content if isinstance(content, bytes) else content.encode())
    code, out, err = run(capsys, "solve", str(f))
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert err.startswith(f"harp-nlp: error: {f}: ") and words in err


def test_missing_and_unreadable_file(capsys, tmp_path):
    for path in (tmp_path / "nope.yaml", tmp_path):
        code, out, err = run(capsys, "solve", str(path))
        assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
        assert err.startswith(f"harp-nlp: error: {path}: cannot read the file")


def test_console_script_never_prints_a_traceback(tmp_path):
    exe = shutil.which("harp-nlp")
    cmd = [exe] if exe else [sys.executable, "-m", "harp_nlp"]
    bad = tmp_path / "bad.yaml"
    bad.write_text(GOOD.replace("friction: 0.58", "friction: -1"))
    p = subprocess.run(cmd + ["solve", str(bad)], capture_output=True, text=True)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert p.stderr.strip() == f"harp-nlp: error: {bad}: robot.friction: must be > 0, got -1"
    ok = subprocess.run(cmd + ["solve", STRAIGHT, "--json"], capture_output=True, text=True)
    assert ok.returncode == 0 and json.loads(ok.stdout)["weakest_link"] == 1


def test_output_into_a_closed_pipe_is_not_an_error():
    exe = shutil.which("harp-nlp")
    cmd = ([exe] if exe else [sys.executable, "-m", "harp_nlp"]) + ["solve", STRAIGHT]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.close()                               # like `| head -0`, before anything is written
    err = p.stderr.read().decode()
    assert p.wait() == 0 and "Traceback" not in err and err == ""



@pytest.mark.parametrize("argv, words", [
    (["envelope", STRAIGHT, "--sphere", "0"], "--sphere: expected a whole number >= 2"),
    (["envelope", STRAIGHT, "--plane", "x-z", "--points", "1"], "--points: expected a whole number >= 3"),
    (["bench", STRAIGHT, "--repeat", "0"], "--repeat: expected a whole number >= 1"),
    (["bench", STRAIGHT, "--batch", "-1"], "--batch: expected a whole number >= 0"),
    (["plot", STRAIGHT, "--out", "{missing}/dir/x.png"], "no directory '{missing}/dir'"),
    (["tension-sweep", STRAIGHT, "--csv", "{missing}/x.csv"], "no directory '{missing}'"),
    (["plot", STRAIGHT, "--plot", "{missing}/dir/x.png"], "no directory '{missing}/dir'"),
    (["tension-sweep", STRAIGHT, "--levels", "-5"], "harp-nlp tension-sweep: error: --levels/--offsets: tensions[0]: must be >= 0"),
    (["tension-sweep", STRAIGHT, "--levels", "nan"], "harp-nlp tension-sweep: error: --levels: expected finite numbers"),
    (["envelope", STRAIGHT, "--compare-tensions", "1", "2"], "harp-nlp envelope: error: --compare-tensions: tensions: expected 3"),
    (["solve", STRAIGHT, "--tensions", "1", "-2", "3"], "harp-nlp solve: error: --tensions: tensions[1]: must be >= 0"),
    (["solve", STRAIGHT, "--tensions", "1,-2,3"], "harp-nlp solve: error: --tensions: tensions[1]: must be >= 0"),
])
def test_bad_command_options_exit_2_without_traceback(capsys, tmp_path, argv, words):
    missing = str(tmp_path / "missing")                 # a folder that is not there, on any machine
    argv, words = [a.replace("{missing}", missing) for a in argv], words.replace("{missing}", missing)
    try:
        code = main(argv)
    except SystemExit as e:                      # argparse's own errors
        code = e.code
    out, err = capsys.readouterr()
    assert code == 2 and "Traceback" not in err and words in err
