"""Issue 22 E, "the contract where it still splits": the Python API's own exceptions for bad
arguments, one error-line format for every option error, one flag per meaning, one word per
thing in the JSON (the old keys kept for one release), and the headers that name the tendon
state and mu_t. Each test fails on the code before the fix."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

import harp_nlp
from harp_nlp import ProblemError
from harp_nlp.cli import common
from conftest import run

ROOT = Path(__file__).resolve().parents[1]
STRAIGHT = str(ROOT / "problems" / "straight.yaml")
VERTICAL_S = str(ROOT / "problems" / "vertical_s.yaml")


@pytest.fixture(scope="module")
def straight():
    return harp_nlp.load_problem(STRAIGHT)



@pytest.fixture(autouse=True)
def fresh_warnings():
    common._WARNED.clear()
    yield


# -- the Python API raises the package's exceptions ---------------------------------------------
@pytest.mark.parametrize("call, key", [
    (lambda P: harp_nlp.solve(None), "problem"),
    (lambda P: harp_nlp.solve(STRAIGHT), "problem"),                  # a path: refused, with the hint
    (lambda P: harp_nlp.differentiate_payload(None), "problem"),
    (lambda P: harp_nlp.solve_many(P), "problems"),                   # one problem, not a sequence
    (lambda P: harp_nlp.solve_many([P, None]), "problems[1]"),
    (lambda P: harp_nlp.sweep_tensions(P, levels="abc"), "levels"),
    (lambda P: harp_nlp.sweep_tensions(P, levels=[5], offsets=[0, 1]), "offsets"),
    (lambda P: harp_nlp.ValidityChecker(P, require_payload=1)("abc", "abc"), "phi"),
    (lambda P: harp_nlp.ValidityChecker(P, require_payload=1).batch("abc", "abc"), "phis"),
    (lambda P: harp_nlp.ValidityChecker(P, require_payload=math.nan), "require_payload"),
    (lambda P: harp_nlp.ValidityChecker(P, require_payload=-5), "require_payload"),
    (lambda P: harp_nlp.ValidityChecker(P, require_payload=1, obstacles=[(0.1, 0, 0, -1)]), "obstacles[0].radius"),
    (lambda P: harp_nlp.ValidityChecker(P, require_payload=1, obstacles=[(0.1, 0, 0, math.nan)]), "obstacles[0][3]"),
    (lambda P: harp_nlp.ValidityChecker(P, require_payload=1, obstacles=[(0, 0, 0, 0.01)]), "obstacles[0]"),
    (lambda P: harp_nlp.ValidityChecker(None, require_payload=1), "problem"),
    (lambda P: harp_nlp.run_study(5), "study"),
])
def test_bad_arguments_raise_the_package_s_problem_error(straight, call, key):
    with pytest.raises(ProblemError) as e:
        call(straight)
    assert e.value.key == key and "\n" not in str(e.value)


def test_solve_refuses_a_path_and_says_how_to_read_it():
    with pytest.raises(ProblemError, match=r"load_problem\(path\)"):
        harp_nlp.solve("problems/straight.yaml")


def test_validity_checker_and_plan_shape_refuse_the_same_obstacles_alike(straight):
    """One check (planning.validity.check_obstacles) for both: the same key and message."""
    for bad in ([0.1, 0, 0, -1], [0.1, 0, 0, math.nan], [0, 0, 0, 0.01], [0.1, 0]):
        with pytest.raises(ProblemError) as a:
            harp_nlp.ValidityChecker(straight, require_payload=1, obstacles=[bad])
        with pytest.raises(ProblemError) as b:
            harp_nlp.plan_shape(straight, [0.15, 0, -0.05], obstacles=[bad])
        assert (a.value.key, a.value.message) == (b.value.key, b.value.message)
    ok = harp_nlp.ValidityChecker(straight, require_payload=1, obstacles=[(0.1, 0, -0.05, 0.005)])
    assert ok(np.zeros(20), np.zeros(20))          # the straight snake clears it and holds 1.87 N >= 1


@pytest.mark.parametrize("where", ["missing", "folder", "none"])
def test_problem_save_to_a_missing_folder_or_a_folder_is_refused(straight, tmp_path, where):
    path = {"missing": tmp_path / "no" / "p.yaml", "folder": tmp_path, "none": None}[where]
    with pytest.raises(ProblemError) as e:
        straight.save(path)
    assert e.value.key == "path" and sorted(tmp_path.iterdir()) == []
    saved = straight.save(tmp_path / "p.yaml")       # and a good path still round-trips
    assert harp_nlp.load_problem(saved).to_dict() == straight.to_dict()


def test_run_study_takes_a_study_file_s_data_as_a_mapping(monkeypatch):
    """A dict is the study file's data: the same scenarios and payloads as the file."""
    monkeypatch.chdir(ROOT)
    data = yaml.safe_load((ROOT / "examples" / "study_straight.yaml").read_text())
    data["problem"] = str(ROOT / "examples" / data["problem"])
    from_dict, from_file = harp_nlp.run_study(data), harp_nlp.run_study("examples/study_straight.yaml")
    assert from_dict.scenarios == from_file.scenarios == 196
    assert np.array_equal(from_dict.columns["payload"], from_file.columns["payload"])
    with pytest.raises(ProblemError) as e:
        harp_nlp.run_study({"a": 1})
    assert e.value.key == "a" and "unknown key" in e.value.message


# -- one error-line format: argparse's own errors read as every other option error -------------
@pytest.mark.parametrize("argv, line", [
    (["solve", STRAIGHT, "--bogus"], "harp-nlp solve: error: --bogus: unrecognized argument"),
    (["deploy", STRAIGHT, "--bogus", "x"], "harp-nlp deploy: error: --bogus: unrecognized argument (and x)"),
    (["solve", STRAIGHT, "--method", "magic"], "harp-nlp solve: error: --method: invalid choice: 'magic' "
                                               "(choose from 'nlp', 'closed-form', 'bisection', 'sweep')"),
    (["plan", STRAIGHT, "--target"], "harp-nlp plan: error: --target: expected one argument"),
    (["optimize", STRAIGHT, "--tension-max", "nan"], "harp-nlp optimize: error: --tension-max: expected a "
                                                     "finite number >= 0, got 'nan'"),
    (["envelope", STRAIGHT, "--plane", "x-z", "--sphere", "3"], "harp-nlp envelope: error: --sphere: not "
                                                               "allowed with --plane"),
    (["solve"], "harp-nlp solve: error: file: required"),
    (["frobnicate"], "harp-nlp: error: COMMAND: invalid choice: 'frobnicate' (choose from "),
])
def test_argparse_errors_read_cmd_error_option_message(capsys, argv, line):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == "" and len(err.splitlines()) == 1
    assert err.rstrip("\n").startswith(line) and "argument --" not in err and "(see " not in err, err


def test_every_option_error_has_one_format(capsys, tmp_path):
    """An argparse check (a type) and a check of the command's own (OptionError) print alike:
    ``harp-nlp CMD: error: --OPTION: message``."""
    lines = [run(capsys, *a)[2].strip() for a in (["deploy", STRAIGHT, "--tension-max", "3"],
                                                  ["solve", STRAIGHT, "--tensions", "nan"])]
    for l in lines:
        head, option, message = l.replace(": error: ", ": ", 1).split(": ", 2)
        assert ": error: --" in l and head in ("harp-nlp deploy", "harp-nlp solve") and option.startswith("--") and message, l


# -- solve's top-level status is the snake's, in the words of a link's --------------------------
@pytest.mark.parametrize("tensions, gravity, direction, status", [
    ((35, 35, 35), (0, 0, -9.81), (0, 0, -1), "solved"),
    ((0, 0, 0), (0, 0, -9.81), (0, 0, -1), "slips unloaded"),     # slips under its own weight
    ((0, 0, 0), (0, 0, 0), (-1, 0, 0), "unbounded"),              # a push along the axis holds
])
def test_the_snake_status_is_its_weakest_link_s(capsys, tmp_path, tensions, gravity, direction, status):
    p = harp_nlp.Problem(tensions=tensions, gravity=gravity, load_direction=direction)
    for method in ("closed-form", "bisection"):
        r = harp_nlp.solve(p, method)
        assert r.status == status and r.bounded == (status != "unbounded")
        if r.bounded:
            assert r.status == r.weakest.status and (r.payload == 0) == (status == "slips unloaded")
    path = p.save(tmp_path / "p.yaml")
    code, out, _ = run(capsys, "solve", path, "--method", "closed-form", "--json")
    doc = json.loads(out)
    assert code == 0 and doc["status"] == status and doc["bounded"] == (status != "unbounded")


# -- one flag, one syntax ---------------------------------------------------------------------
def test_calibrate_fits_mu_t_with_fit_tendon_friction_and_the_old_switch_warns(capsys, tmp_path):
    data = tmp_path / "bent.csv"
    lines = (ROOT / "examples" / "measurements_tendon_friction.csv").read_text().splitlines()
    data.write_text("\n".join([lines[0]] + [l.replace("../", f"{ROOT}/", 1) for l in lines[1:]
                                            if "/vertical_s.yaml" in l or "/straight.yaml" in l]) + "\n")
    code, out, err = run(capsys, "calibrate", data, "--fit-tendon-friction", "--json")
    new = json.loads(out)
    assert code == 0 and err == "" and 0 < new["tendon_friction"] < 1 and new["tendon_friction_std"] > 0
    code, out, err = run(capsys, "calibrate", data, "--tendon-friction", "--json")
    assert code == 0 and json.loads(out)["tendon_friction"] == new["tendon_friction"]
    assert "'calibrate --tendon-friction' is deprecated, use 'calibrate --fit-tendon-friction'" in err
    code, out, err = run(capsys, "bench", STRAIGHT, "--tendon-friction", "--json")    # a value there
    assert code == 2 and err.startswith("harp-nlp bench: error: --tendon-friction: expected one argument")


def test_csv_takes_a_file_in_deploy_as_in_tension_sweep(capsys, tmp_path):
    """Both show and parse ``--csv FILE`` ('-': stdout); deploy's old bare switch still prints to
    stdout, and warns."""
    from harp_nlp.cli.main import _parser
    sub = next(a for a in _parser()._actions if a.dest == "command").choices
    for cmd in ("deploy", "tension-sweep"):
        csv_opt = next(a for a in sub[cmd]._actions if "--csv" in a.option_strings)
        assert csv_opt.nargs is None and csv_opt.metavar == "FILE" and "[--csv FILE]" in sub[cmd].format_usage()
    code, out, err = run(capsys, "deploy", STRAIGHT, "--csv", "-")
    assert code == 0 and err == "" and out.splitlines()[0] == "depth,payload,weakest_link,binding"
    code, bare, err = run(capsys, "deploy", STRAIGHT, "--csv")
    assert code == 0 and bare == out and "'deploy --csv' without a file is deprecated" in err
    code, out2, err = run(capsys, "deploy", STRAIGHT, "--csv", "--tendon-state", "pulled")   # bare, then an option
    assert code == 0 and out2 == out
    code, _, err = run(capsys, "tension-sweep", STRAIGHT, "--csv")
    assert code == 2 and err.startswith("harp-nlp tension-sweep: error: --csv: expected one argument")


@pytest.mark.parametrize("argv", [["optimize", STRAIGHT], ["plan", STRAIGHT, "--target", "0.1,0,-0.05"]])
def test_tension_min_alone_is_refused_alike_in_optimize_and_plan(capsys, argv):
    code, out, err = run(capsys, *argv, "--tension-min", "5")
    assert code == 2 and out == ""
    command = argv[0]
    assert err.startswith(f"harp-nlp {command}: error: --tension-max: maximising the payload")
    assert err.rstrip().endswith("(or give --require-payload)") and "tension_max" not in err
    code, out, err = run(capsys, *argv, "--tension-min", "5", "--tension-max", "2")
    assert code == 2 and err == f"harp-nlp {command}: error: --tension-max: must be >= --tension-min (5 N), got 2\n"


# -- every report on a problem names its tendon state and mu_t ---------------------------------
@pytest.mark.parametrize("argv", [
    ["solve", "{p}"], ["optimize", "{p}", "--tension-max", "35"], ["tension-sweep", "{p}", "--levels", "10,20"],
    ["envelope", "{p}", "--sphere", "6"], ["uncertainty", "{p}", "--friction-interval", "0.5,0.6", "--samples", "200"],
    ["plan", "{p}", "--target", "0.0335,0,-0.002"], ["deploy", "{p}"], ["validate", "{m}"], ["calibrate", "{m}"],
    ["study", "{s}", "--out", "{tmp}/s.csv"],
    ["bench", "{p}", "--repeat", "1", "--sweep-repeat", "1", "--methods", "closed-form", "--batch", "0",
     "--many", "0", "--startup", "0", "--memory", "0"],
], ids=lambda a: a[0])
def test_every_report_names_the_tendon_state_and_mu_t(capsys, tmp_path, argv):
    """The tendon-friction guide: "the text report names the state and mu_t in its header"
    (before, only solve did); bench under its problem's row, study after its counts; the JSON of
    bench (per problem) and study (the base problem's, null where varied) carries both keys."""
    p = tmp_path / "p.yaml"
    p.write_text("name: short\nrobot: {links: 4, tendon_friction: 0.1}\ntendon_state: released\n"
                 "shape:\n  s_curve: {bend_deg: 3, direction_deg: 0, split: 2}\ntensions: [35, 35, 35]\n")
    m = tmp_path / "m.csv"
    m.write_text(f"problem,T1,T2,T3,measured_payload\n{p},35,35,35,13.0\n{p},20,20,20,7.5\n")
    s = tmp_path / "s.yaml"
    s.write_text(f"name: st\nproblem: {p}\nvary:\n  tensions: [10, 20]\n")
    argv = [a.format(p=p, m=m, s=s, tmp=tmp_path) for a in argv]
    code, out, err = run(capsys, *argv)
    head = out.splitlines()[:2] if argv[0] != "bench" else out.splitlines()
    assert code == 0 and any("tendons released, mu_t = 0.1" in l for l in head), out
    if argv[0] in ("bench", "study"):
        code, out, _ = run(capsys, *argv, "--json", *(["--fresh"] if argv[0] == "study" else []))
        doc = json.loads(out)
        where = doc["problems"][0] if argv[0] == "bench" else doc
        assert code == 0 and (where["tendon_state"], where["tendon_friction"]) == ("released", 0.1)


def test_a_study_that_varies_the_tendons_says_so(capsys, tmp_path):
    p = tmp_path / "p.yaml"
    p.write_text("robot: {links: 3, tendon_friction: 0.1}\ntensions: [5, 5, 5]\n"
                 "shape:\n  s_curve: {bend_deg: 3, direction_deg: 0, split: 1}\n")
    s = tmp_path / "s.yaml"
    s.write_text(f"problem: {p}\nvary:\n  tendon_state: [pulled, worst]\n  robot.tendon_friction: [0, 0.2]\n")
    code, out, _ = run(capsys, "study", s, "--out", tmp_path / "s.csv", "--json")
    doc = json.loads(out)
    assert code == 0 and doc["tendon_state"] is None and doc["tendon_friction"] is None
    code, out, _ = run(capsys, "study", s, "--out", tmp_path / "s.csv", "--fresh")
    assert code == 0 and "; tendons several, mu_t = several" in out.splitlines()[0]


def test_the_deprecated_attributes_warn_and_return_the_new_ones():
    """deprecations.ATTRIBUTES of issue 22: Deployment.feasible is .success, Plan.program_load is
    .nlp_payload (one warning each, the new value)."""
    dep = harp_nlp.plan_deployment(harp_nlp.Problem(robot=harp_nlp.Robot(links=3), tensions=(10, 10, 10)))
    with pytest.deprecated_call(match="Deployment.feasible is deprecated, use Deployment.success"):
        assert dep.feasible is dep.success is True
    plan = harp_nlp.plan_shape(harp_nlp.Problem(robot=harp_nlp.Robot(links=4)), (0.0335, 0, -0.002))
    with pytest.deprecated_call(match="Plan.program_load is deprecated, use Plan.nlp_payload"):
        assert plan.program_load == plan.nlp_payload > 0
