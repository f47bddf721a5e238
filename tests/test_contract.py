"""Issue 14 B "one meaning per name" (and A.5, A.10, the command-line part of A.11): option
errors against file errors, one syntax per kind of flag, deprecated names that still work and
warn once, conflicting uncertainty options, outputs checked before the work."""
from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import pytest

import harp_nlp
from harp_nlp import errors
from harp_nlp.cli import common
from harp_nlp.cli.main import main
from conftest import run

ROOT = Path(__file__).resolve().parents[1]
STRAIGHT = str(ROOT / "problems" / "straight.yaml")
VERTICAL_S = str(ROOT / "problems" / "vertical_s.yaml")
STUDY = str(ROOT / "examples" / "study_straight.yaml")



@pytest.fixture(autouse=True)
def fresh_warnings():
    """Each test sees the first use of a deprecated name (they warn once per process)."""
    for module in (common, errors):
        getattr(module, "_WARNED", set()).clear()
    yield


def one_line(err: str) -> str:
    lines = [l for l in err.splitlines() if not l.startswith("harp-nlp: warning: ")]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


# -- B: errors --------------------------------------------------------------------------------
@pytest.mark.parametrize("argv, head", [
    (["plan", STRAIGHT, "--target", "0.1,0"], "harp-nlp plan: error: --target: expected three numbers"),
    (["plan", STRAIGHT, "--target", "0.1,0,0", "--tolerance", "0"], "harp-nlp plan: error: --tolerance: "),
    (["deploy", STRAIGHT, "--require-payload", "-1"], "harp-nlp deploy: error: --require-payload: "),
    (["deploy", STRAIGHT, "--tension-max", "3"], "harp-nlp deploy: error: --tension-max: tension bounds apply"),
    (["optimize", STRAIGHT, "--tension-max", "nan"], "harp-nlp optimize: error: --tension-max: "),
    (["optimize", STRAIGHT], "harp-nlp optimize: error: --"),
    (["uncertainty", STRAIGHT, "--tension-std", "-1"], "harp-nlp uncertainty: error: --tension-std: "),
    (["envelope", STRAIGHT, "--sphere", "10", "--plot", "/tmp/x.png"], "harp-nlp envelope: error: --plot: "),
    (["tension-sweep", STRAIGHT, "--offsets", "1,2"], "harp-nlp tension-sweep: error: --offsets: expected 3 offsets"),
    (["solve", STRAIGHT, "--tensions", "1,2"], "harp-nlp solve: error: --tensions: "),
    (["study", STUDY, "--out", "/tmp/r.csv", "--map", "tensions,robot.friction"], "harp-nlp study: error: --map: "),
    (["schema", "nope"], "harp-nlp schema: error: "),
])
def test_option_errors_blame_the_option_and_the_command(capsys, argv, head):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert one_line(err).startswith(head), err


def test_a_missing_positional_is_the_command_s_error_too(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)                                   # no ./problems here
    code, out, err = run(capsys, "bench")
    assert code == 2 and one_line(err) == "harp-nlp bench: error: FILES: no problem files given and ./problems has none"
    long = tmp_path / "long.yaml"
    long.write_text(Path(STRAIGHT).read_text().replace("robot: {}", "robot: {links: 100}"))
    code, out, err = run(capsys, "uncertainty", long, "--tension-std", "1", "--samples", "1000000")
    assert code == 2 and one_line(err).startswith("harp-nlp uncertainty: error: --samples: 1000000 samples x 100 links")
    code, out, err = run(capsys, "optimize", STRAIGHT, "--tension-min", "5")
    assert one_line(err) == ("harp-nlp optimize: error: --tension-max: maximising the payload needs --tension-max "
                             "or --budget (or give --require-payload)")


@pytest.mark.parametrize("command", [["solve"], ["plan", "--target", "0.1,0,0"], ["deploy"], ["optimize", "--tension-max", "35"],
                                     ["uncertainty", "--tension-std", "1"], ["envelope"], ["tension-sweep"]])
def test_file_errors_name_the_file_and_key_in_every_command(capsys, tmp_path, command):
    bad = tmp_path / "bad.yaml"
    bad.write_text(Path(STRAIGHT).read_text().replace("robot: {}", "robot: {friction: -1}"))
    code, out, err = run(capsys, command[0], bad, *command[1:])
    assert code == 2 and out == ""
    assert one_line(err) == f"harp-nlp: error: {bad}: robot.friction: must be > 0, got -1"


# -- B: flags ---------------------------------------------------------------------------------
def test_vector_options_take_commas_and_spaces_alike(capsys):
    a = json.loads(run(capsys, "solve", STRAIGHT, "--method", "closed-form", "--tensions", "30,35,35", "--json")[1])
    b = json.loads(run(capsys, "solve", STRAIGHT, "--method", "closed-form", "--tensions", "30", "35", "35", "--json")[1])
    assert a["problem"]["tensions"] == b["problem"]["tensions"] == [30, 35, 35] and a["payload"] == b["payload"]
    s1 = json.loads(run(capsys, "tension-sweep", STRAIGHT, "--method", "closed-form", "--levels", "5,10",
                        "--offsets", "0,5,5", "--json")[1])["sweeps"][0]["rows"]
    s2 = json.loads(run(capsys, "tension-sweep", STRAIGHT, "--method", "closed-form", "--levels", "5", "10",
                        "--offsets", "0", "5", "5", "--json")[1])["sweeps"][0]["rows"]
    assert [r["tensions"] for r in s1] == [r["tensions"] for r in s2] == [[5, 10, 10], [10, 15, 15]]
    assert [r["payload"] for r in s1] == [r["payload"] for r in s2]
    e = json.loads(run(capsys, "envelope", STRAIGHT, "--sphere", "4", "--compare-tensions", "20,25,25", "--json")[1])
    assert e["envelopes"][1]["tensions"] == [20, 25, 25]
    # negative values in a comma list are values, not options
    assert run(capsys, "tension-sweep", STRAIGHT, "--method", "closed-form", "--levels", "10",
               "--offsets", "-5,0,0", "--json")[0] == 0


def test_vector_option_parsing_in_common():
    import argparse
    p = argparse.ArgumentParser()
    common.add_vector(p, "--stacks", item=common.count(1, 50))
    common.add_vector(p, "--levels")
    assert p.parse_args(["--stacks", "1,2", "5"]).stacks == [1, 2, 5]
    assert p.parse_args(["--levels", "1.5,2e1"]).levels == [1.5, 20.0]
    for bad in (["--stacks", "0,2"], ["--levels", "1,nan"], ["--levels", "1,,2"]):
        with pytest.raises(SystemExit):
            p.parse_args(bad)


def test_deprecated_flags_work_and_warn_once_naming_the_replacement(capsys, tmp_path):
    png = tmp_path / "s.png"
    code, out, err = run(capsys, "plot", STRAIGHT, "--method", "closed-form", "--out", png)
    assert code == 0 and png.stat().st_size > 1000
    assert err.count("warning") == 1 and "'plot --out' is deprecated, use 'plot --plot'" in err
    code, out, err = run(capsys, "plot", STRAIGHT, "--method", "closed-form", "--out", png)
    assert code == 0 and "warning" not in err                      # once per process
    code, out, err = run(capsys, "plot", STRAIGHT, "--method", "closed-form")
    assert code == 2 and one_line(err).startswith("harp-nlp plot: error: --plot: required")
    common._WARNED.clear()
    for argv in (["plot", STRAIGHT, "--out", png, "--bogus"], ["plot", tmp_path / "missing.yaml", "--out", png]):
        code, out, err = run(capsys, *argv)                         # refused: the error is the one line
        assert code == 2 and len(err.splitlines()) == 1 and "error" in err and "warning" not in err, err
    code, out, err = run(capsys, "plot", STRAIGHT, "--method", "closed-form", "--out", png)
    assert code == 0 and err.count("warning") == 1                 # the first use that ran
    common._WARNED.clear()
    with pytest.raises(SystemExit):                                # --help exits 0: it still warns
        main(["plot", STRAIGHT, "--out", str(png), "--help"])
    assert capsys.readouterr().err.count("'plot --out' is deprecated") == 1

    argv = ["uncertainty", STRAIGHT, "--tension-std", "1", "--samples", "500", "--json"]
    new = json.loads(run(capsys, *argv, "--require-payload", "1.8")[1])
    code, out, err = run(capsys, *argv, "--load", "1.8")
    old = json.loads(out)
    assert "'uncertainty --load' is deprecated, use 'uncertainty --require-payload'" in err
    assert old["require_payload"] == new["require_payload"] == 1.8
    assert old["probability_holds"] == new["probability_holds"]


def test_deploy_csv_is_a_file_and_the_bare_switch_still_prints(capsys, tmp_path):
    table = tmp_path / "d.csv"
    code, out, err = run(capsys, "deploy", STRAIGHT, "--csv", table, "--json")
    d = json.loads(out)
    rows = list(csv.DictReader(table.open()))
    assert code == 0 and err == "" and len(rows) == len(d["depths"]) == 20
    assert [float(r["payload"]) for r in rows] == pytest.approx([x["payload"] for x in d["depths"]], rel=1e-12)
    code, out, err = run(capsys, "deploy", STRAIGHT, "--csv", "-")
    assert code == 0 and err == "" and list(csv.DictReader(io.StringIO(out))) == rows
    code, out, err = run(capsys, "deploy", STRAIGHT, "--csv")               # the old stdout switch
    assert code == 0 and list(csv.DictReader(io.StringIO(out))) == rows
    assert "'deploy --csv' without a file is deprecated" in err and "--csv -" in err


def test_csv_dash_is_stdout_and_not_beside_json(capsys, tmp_path):
    table = tmp_path / "t.csv"
    argv = ["tension-sweep", STRAIGHT, "--method", "closed-form", "--levels", "5,10"]
    assert run(capsys, *argv, "--csv", table)[0] == 0
    code, out, err = run(capsys, *argv, "--csv", "-")
    assert code == 0 and err == "" and out.splitlines() == table.read_text().splitlines()
    for command in (argv, ["deploy", STRAIGHT]):
        code, out, err = run(capsys, *command, "--csv", "-", "--json")
        assert code == 2 and out == "" and "--csv: both print to stdout" in one_line(err)


# -- A.5: two distributions for one parameter -----------------------------------------------
@pytest.mark.parametrize("argv, option", [
    (["--friction-normal", "0.58,0.03", "--param", "friction=uniform:0.5,0.6"], "--friction-normal"),
    (["--friction-interval", "0.5,0.6", "--param", "friction=normal:0.58,0.03"], "--friction-interval"),
    (["--tension-std", "1", "--param", "tensions=interval:-1,1"], "--tension-std"),
    (["--param", "friction=uniform:0.5,0.6", "--param", "friction=uniform:0.5,0.7"], "--param"),
    (["--param", "tensions=normal:0,1", "--param", "tensions=normal:0,2"], "--param"),
])
def test_two_distributions_for_one_parameter_are_refused(capsys, argv, option):
    code, out, err = run(capsys, "uncertainty", STRAIGHT, *argv, "--samples", "100")
    assert code == 2 and out == ""
    line = one_line(err)
    assert line.startswith(f"harp-nlp uncertainty: error: {option}: two distributions for ")
    # and each option alone is accepted
    assert run(capsys, "uncertainty", STRAIGHT, *argv[:2], "--samples", "100")[0] == 0


# -- A.10: every output path is checked before the work --------------------------------------
@pytest.mark.parametrize("argv, work", [
    (["uncertainty", STRAIGHT, "--tension-std", "1", "--plot", "/proc/x.png"], "harp_nlp.studies.uncertainty.sample_payload"),
    (["deploy", STRAIGHT, "--plot", "/proc/x.png"], "harp_nlp.planning.deploy.plan_deployment"),
    (["deploy", STRAIGHT, "--csv", "/proc/x.csv"], "harp_nlp.planning.deploy.plan_deployment"),
    (["plan", STRAIGHT, "--target", "0.15,0,-0.05", "--out", "/proc/p.yaml"], "harp_nlp.planning.plan.plan_shape"),
    (["plan", STRAIGHT, "--target", "0.15,0,-0.05", "--plot", "/proc/p.png"], "harp_nlp.planning.plan.plan_shape"),
    (["optimize", STRAIGHT, "--tension-max", "35", "--plot", "/proc/o.png"], "harp_nlp.studies.optimize.optimize_tensions"),
    (["tension-sweep", STRAIGHT, "--csv", "/proc/t.csv"], "harp_nlp.studies.tension_sweep.sweep_tensions"),
    (["envelope", STRAIGHT, "--plane", "x-z", "--plot", "/proc/e.png"], "harp_nlp.studies.envelope.sweep_directions"),
    (["plot", STRAIGHT, "--plot", "/proc/s.png"], "harp_nlp.cli.solve.solve"),
    (["validate", str(ROOT / "examples" / "measurements.csv"), "--plot", "/proc/v.png"], "harp_nlp.studies.validation.predict"),
    (["study", STUDY, "--out", "/proc/r.csv"], "harp_nlp.studies.study.run_study"),
])
def test_unwritable_outputs_are_refused_before_the_work(capsys, monkeypatch, argv, work):
    """/proc takes no new files, even for root (whom os.access lets write anywhere)."""
    module, name = work.rsplit(".", 1)
    import importlib

    def no_work(*a, **k):
        raise AssertionError(f"{work} ran before the output was checked")
    monkeypatch.setattr(importlib.import_module(module), name, no_work)
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == "" and "cannot write '/proc/" in one_line(err)


def test_the_output_check_leaves_no_file_behind(tmp_path):
    f = tmp_path / "new.png"
    assert common.figure(str(f)) == str(f) and not f.exists()
    f.write_bytes(b"old")
    assert common.figure(str(f)) == str(f) and f.read_bytes() == b"old"


# -- A.11: the command-line's smaller ones ---------------------------------------------------
def test_counts_of_one_are_singular(capsys, tmp_path):
    one = tmp_path / "one.yaml"
    harp_nlp.Problem(robot=harp_nlp.Robot(links=1), shape=harp_nlp.shapes.straight(1), tensions=(20, 20, 20)).save(one)
    code, out, _ = run(capsys, "deploy", one)
    assert code == 0 and "1 depth\n" in out and "1 depths" not in out
    study = tmp_path / "s.yaml"
    study.write_text(f"problem: {STRAIGHT}\nvary:\n  robot.friction: [0.5]\ndesign: grid\n")
    code, out, _ = run(capsys, "study", study, "--out", tmp_path / "r.csv")
    assert code == 0 and "1 scenario in 1 chunk of 1 " in out
    assert common.plural(2, "chunk") == "2 chunks" and common.plural(0, "depth") == "0 depths"


@pytest.mark.parametrize("seed", ["1e29", "100000000000000000000000000000", "-1", "1.5"])
def test_a_bad_seed_is_refused_as_a_seed(capsys, seed):
    code, out, err = run(capsys, "uncertainty", STRAIGHT, "--tension-std", "1", "--seed", seed)
    line = one_line(err)
    assert code == 2 and "--seed" in line and "whole number >= 0 and <= 4294967295" in line
    assert "SI units" not in line and "magnitude" not in line


@pytest.mark.parametrize("flag", ["--require-payload", "--load"])
@pytest.mark.parametrize("value", ["nan", "inf", "-1"])
def test_a_load_that_is_not_a_finite_number_says_so(capsys, flag, value):
    code, out, err = run(capsys, "uncertainty", STRAIGHT, "--tension-std", "1", flag, value)
    line = one_line(err)
    assert code == 2 and flag in line and f"expected a finite number >= 0, got '{value}'" in line


def test_map_without_plot_is_refused(capsys, tmp_path, monkeypatch):
    def no_work(*a, **k):
        raise AssertionError("the study ran")
    monkeypatch.setattr("harp_nlp.studies.study.run_study", no_work)
    code, out, err = run(capsys, "study", STUDY, "--out", tmp_path / "r.csv", "--map", "tensions,robot.friction")
    assert code == 2 and "--map" in one_line(err) and "--plot" in one_line(err)


def test_common_number_helpers_replace_the_planning_copies():
    from harp_nlp.cli import planning
    assert not hasattr(planning, "_numbers") and not hasattr(planning, "_number")
    assert not hasattr(planning, "_one_line_errors")
    assert common.parse_numbers("1,-2,3e-1", "--x", 3, "three") == [1, -2, 0.3]
    assert common.parse_number("0", "--x") == 0 and common.parse_number(None, "--x") is None
    for text, kw in (("0", {"positive": True}), ("-1", {}), ("nan", {}), ("1e13", {})):
        with pytest.raises(common.OptionError) as e:
            common.parse_number(text, "--x", **kw)
        assert e.value.key == "--x"
    with pytest.raises(common.OptionError):
        common.parse_numbers("1,2", "--x", 3, "three")


# -- B: the API's names -----------------------------------------------------------------------
VERBS = ("add", "certify", "compute", "differentiate", "get", "guarantee", "load", "optimize", "plan",
         "run", "sample", "solve", "sweep", "view", "walk")   # walk_gait: the gait, step by step
#: accessors the issues named, kept as named (like numpy.get_include): the naming rule's one exception
ACCESSORS = ("c_include", "matlab_toolbox")


def test_public_functions_are_verb_phrases_and_old_names_warn_once():
    import inspect
    import warnings

    from harp_nlp.deprecations import FUNCTIONS
    functions = [n for n in harp_nlp.__all__ if inspect.isfunction(getattr(harp_nlp, n))]
    assert len(functions) >= 15
    bad = [n for n in functions if n.split("_")[0] not in VERBS and n not in ACCESSORS]
    assert not bad, bad
    for old, new in FUNCTIONS.items():
        assert old not in harp_nlp.__all__ and new in harp_nlp.__all__
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            first, second = getattr(harp_nlp, old), getattr(harp_nlp, old)
        assert first is second is getattr(harp_nlp, new)
        assert [str(w.message) for w in caught] == [f"harp_nlp.{old} is deprecated, use harp_nlp.{new} instead"]
        assert caught[0].category is DeprecationWarning and caught[0].filename == __file__


def test_old_names_are_not_imported_eagerly():
    """``import harp_nlp`` binds only the new names: an old one reaches __getattr__ (and
    warns), and no old name appears in dir()."""
    from harp_nlp.deprecations import FUNCTIONS
    assert not set(FUNCTIONS) & set(vars(harp_nlp))
    assert not set(FUNCTIONS) & set(dir(harp_nlp))


def test_uncertainty_types_are_importable_from_the_package():
    from harp_nlp import PARAMETERS, GuaranteedPayload, PayloadDistribution, Spec, Uncertainty
    from harp_nlp.model import uncertainty
    assert Uncertainty is uncertainty.Uncertainty and Spec is uncertainty.Spec
    assert "friction" in PARAMETERS
    u = Uncertainty().with_spec("friction", Spec("interval", 0.5, 0.6))
    problem = harp_nlp.load_problem(STRAIGHT)
    import dataclasses
    g = harp_nlp.guarantee_payload(dataclasses.replace(problem, uncertainty=u))
    assert isinstance(g, GuaranteedPayload)
    # the payload rises with friction: the guarantee is the payload at the interval's low end
    low = harp_nlp.solve(dataclasses.replace(problem, robot=dataclasses.replace(problem.robot, friction=0.5)),
                         method="closed-form")
    assert g.payload == pytest.approx(low.payload, rel=1e-9)
    d = harp_nlp.sample_payload(dataclasses.replace(problem, uncertainty=u), samples=50)
    assert isinstance(d, PayloadDistribution)


def test_the_load_to_hold_is_require_payload_in_python(recwarn):
    import dataclasses
    import warnings
    problem = dataclasses.replace(harp_nlp.load_problem(STRAIGHT),
                                  uncertainty=harp_nlp.Uncertainty().with_spec("tensions", harp_nlp.Spec("normal", 0, 1)))
    new = harp_nlp.sample_payload(problem, samples=300, seed=2, require_payload=1.85)
    with pytest.warns(DeprecationWarning, match="require_payload="):
        old = harp_nlp.sample_payload(problem, samples=300, seed=2, load=1.85)
    assert old.require_payload == new.require_payload == 1.85 and old.probability_holds == new.probability_holds
    assert 0 < new.probability_holds < 1
    assert new.probability_holds == pytest.approx(float((new.payloads >= 1.85).mean()), abs=0)
    with pytest.warns(DeprecationWarning, match="PayloadDistribution.require_payload"):
        assert new.load == 1.85
    with pytest.warns(DeprecationWarning, match="weakest_link_fractions"):
        assert new.weakest_links == new.weakest_link_fractions
    assert "load" not in new.to_dict() and new.to_dict()["require_payload"] == 1.85

    obstacles = [(0.11, 0.0, -0.025, 0.008)]
    keyword = harp_nlp.ValidityChecker(problem, require_payload=1.0, obstacles=obstacles)
    with pytest.warns(DeprecationWarning, match="require_payload=F"):
        positional = harp_nlp.ValidityChecker(problem, 1.0, obstacles)
    assert positional.require_payload == keyword.require_payload == 1.0
    assert list(positional.obstacles) == list(keyword.obstacles)
    phi, theta = harp_nlp.load_problem(VERTICAL_S).shape.phi, harp_nlp.load_problem(VERTICAL_S).shape.theta
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert keyword(phi, theta) == positional(phi, theta)
        assert keyword.payload(phi, theta) == positional.payload(phi, theta) > 1.0
    with pytest.raises(TypeError, match="require_payload"):
        harp_nlp.ValidityChecker(problem)


def test_study_run_time_is_time_s(tmp_path):
    study = tmp_path / "s.yaml"
    study.write_text(f"problem: {STRAIGHT}\nvary:\n  robot.friction: [0.5, 0.6]\ndesign: grid\n")
    run = harp_nlp.run_study(str(study))
    assert run.time_s > 0 and "time_s" in run.to_dict() and "seconds" not in run.to_dict()
    with pytest.warns(DeprecationWarning, match="StudyRun.time_s"):
        assert run.seconds == run.time_s


def test_dead_code_is_gone_and_one_plain_remains():
    from harp_nlp.planning import blocks, validity
    from harp_nlp.solvers import nlp, result
    from harp_nlp.studies import design
    assert not hasattr(blocks, "clearance_constraints")
    assert not hasattr(validity.ValidityChecker, "details")
    assert not hasattr(nlp.PayloadNLP, "solve_joint")
    assert not hasattr(design, "_plain") and design.plain is result.plain
    import numpy as np
    assert result.plain({"a": np.float64(1.5), "b": (np.int64(2), np.arange(2))}) == {"a": 1.5, "b": [2, [0, 1]]}
    assert type(result.plain(np.int64(3))) is int


@pytest.mark.parametrize("angles, coincide", [
    ((0, 120, -1e-13), True), ((-1e-13, 120, 0), True), ((0, 120, 360), True), ((359.9999999999, 120, 0), True),
    ((0, 120, 240), False), ((-90, 30, 150), False), ((0, 1e-6, 180), False),
])
def test_coincident_tendons_wrap_around_360(angles, coincide):
    from harp_nlp.model.robot import coincident_tendons
    assert bool(coincident_tendons(angles)) is coincide
    assert coincident_tendons([angles, (0, 120, 240)]).tolist() == [coincide, False]
    if coincide:
        with pytest.raises(harp_nlp.ProblemError, match="same angle"):
            harp_nlp.Robot(tendon_angles_deg=angles)


# -- the deprecation table: in the package, in the docs, and what the command line does ----
def test_the_deprecation_table_matches_the_command_line_and_the_docs():
    from harp_nlp.cli.common import _Deprecated
    from harp_nlp.cli.main import _parser
    from harp_nlp.deprecations import ARGUMENTS, ATTRIBUTES, FLAGS, FUNCTIONS, JSON_KEYS

    sub = next(a for a in _parser()._actions if a.dest == "command")
    aliases = {(cmd, s) for cmd, p in sub.choices.items() for a in p._actions if isinstance(a, _Deprecated)
               for s in a.option_strings}
    assert aliases == {(cmd, old.split()[0]) for cmd, old, _ in FLAGS if "(" not in old}
    page = (ROOT / "docs" / "reference" / "deprecated.md").read_text()
    from harp_nlp.deprecations import markdown
    assert markdown() in page                                   # the page holds the table verbatim
    for old, new in FUNCTIONS.items():
        assert f"`{old}`" in page and f"`{new}`" in page, old
    for row in [*ARGUMENTS, *ATTRIBUTES, *FLAGS, *JSON_KEYS]:
        for text in row[:3]:
            assert f"`{text}`" in page or text in ("plot", "uncertainty", "deploy", "study", "envelope"), text


def test_the_json_guide_runs_and_shows_what_the_code_prints(capsys, monkeypatch):
    """docs/guide/json.md: its Python block runs and prints what the page says; its console
    sample is the head of the real output."""
    import re
    page = (ROOT / "docs" / "guide" / "json.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", page, re.S)
    assert len(blocks) == 1
    monkeypatch.chdir(ROOT)
    exec(compile(blocks[0], "json.md", "exec"), {})
    printed = capsys.readouterr().out.strip()
    assert f"prints `{printed}`" in page
    # the page's last sample is the whole line (its opening one elides keys with "...")
    sample = re.findall(r"\$ harp-nlp solve problems/straight.yaml --method closed-form --json\n(.*?)\n```", page, re.S)[-1]
    code, out, _ = run(capsys, "solve", "problems/straight.yaml", "--method", "closed-form", "--json")
    real = json.loads(out)
    shown = sample.replace('"time_s": ...', '"time_s": 0').replace("[...]", "[]").replace("{...}", "{}")
    shown = json.loads(shown)
    assert list(shown) == list(real)
    assert all(shown[k] == real[k] for k in shown if k not in ("time_s", "links", "problem"))


def test_the_examples_in_the_docstrings_of_the_new_helpers_run():
    import doctest

    from harp_nlp.cli import common
    result = doctest.testmod(common)
    assert result.attempted >= 2 and result.failed == 0
