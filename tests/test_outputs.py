"""Silently wrong or overwritten output (issue 22, D): an output never overwrites an input, a
failing command writes no file, failed and unbounded rows differ, one convention for an
unbounded payload in every CSV, numbers with underscores refused, no option silently ignored,
and every check made before the work, blaming the option that was given."""
import csv
import json
import os
from dataclasses import replace
from types import SimpleNamespace

import pytest
import yaml

import harp_nlp
from conftest import ROOT, run

STRAIGHT = str(ROOT / "problems" / "straight.yaml")
VERTICAL_S = str(ROOT / "problems" / "vertical_s.yaml")
#: A short snake pushed sideways without gravity: no joint slips, at any tension or depth.
PUSHED = """name: pushed
robot: {links: 3}
shape: {straight: true}
tensions: [20, 20, 20]
load: {direction: [-1, 0, 0]}
gravity: [0, 0, 0]
"""



def _csv(path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


# -- an output that names an input ---------------------------------------------------------------
@pytest.mark.parametrize("name, argv", [
    ("same.png", ["plot", "{in}", "--plot", "{out}"]),
    ("same.csv", ["tension-sweep", "{in}", "--csv", "{out}", "--method", "closed-form"]),
    ("same.yaml", ["plan", "{in}", "--out", "{out}", "--target", "0.15,0,-0.05"]),
    ("same.png", ["deploy", "{in}", "--plot", "{out}"]),
])
@pytest.mark.parametrize("spelling", ["same", "dot", "hard link"])
def test_an_output_naming_the_input_is_refused_and_the_input_kept(capsys, tmp_path, monkeypatch, name, argv,
                                                                   spelling):
    monkeypatch.chdir(tmp_path)
    text = (ROOT / "problems" / "straight.yaml").read_text()
    (tmp_path / name).write_text(text)
    out = {"same": name, "dot": f"./{name}", "hard link": f"link{os.path.splitext(name)[1]}"}[spelling]
    if spelling == "hard link":
        os.link(name, out)
    code, stdout, err = run(capsys, *[a.replace("{in}", name).replace("{out}", out) for a in argv])
    assert code == 2 and stdout == "" and len(err.strip().splitlines()) == 1, err
    option = argv[argv.index("{out}") - 1]
    assert err.startswith(f"harp-nlp {argv[0]}: error: {option}: ") and "overwrite the input" in err
    assert (tmp_path / name).read_text() == text


def test_a_study_refuses_to_write_its_results_over_its_own_file(capsys, tmp_path):
    study = tmp_path / "s.csv"
    text = f"name: s\nproblem: {STRAIGHT}\nvary:\n  tensions: [5, 35]\ndesign: grid\n"
    study.write_text(text)
    code, out, err = run(capsys, "study", study, "--out", study)
    assert code == 2 and err.startswith("harp-nlp study: error: --out: ") and study.read_text() == text


# -- a failing command writes no file -----------------------------------------------------------
def test_a_failing_deploy_leaves_the_csv_and_writes_no_plot(capsys, tmp_path):
    table, figure = tmp_path / "existing.csv", tmp_path / "dep.png"
    table.write_text("kept\n")
    code, out, err = run(capsys, "deploy", VERTICAL_S, "--require-payload", "5", "--tension-max", "10",
                         "--csv", table, "--plot", figure)
    assert code == 1 and len(err.strip().splitlines()) == 1
    assert err.startswith("harp-nlp: error: no tensions in [0, 10] N hold 5 N") and "nothing written to" in err
    assert table.read_text() == "kept\n" and not figure.exists()
    # the same command that succeeds writes both, the CSV's tensions filled
    code, out, err = run(capsys, "deploy", VERTICAL_S, "--require-payload", "0.5", "--tension-max", "35",
                         "--csv", table, "--plot", figure)
    rows = _csv(table)
    assert code == 0 and figure.stat().st_size > 0 and len(rows) == 20
    assert all(float(r["certified_payload"]) >= 0.5 for r in rows)
    assert all(float(r["total_tension"]) == pytest.approx(sum(float(r[f"T{k}"]) for k in (1, 2, 3))) for r in rows)


def _fail_at(level: float):
    """``solve`` for the tension sweep, failing at one level (the solver's own failure is rare
    and slow to provoke; the command's handling of it is what is tested)."""
    from harp_nlp.studies import tension_sweep

    real = tension_sweep.solve

    def solve(problem, method):
        if problem.tensions[0] == level:
            return SimpleNamespace(payload=None, weakest_link=None, binding=None, status="failed")
        return real(problem, method)
    return solve


def test_a_tension_sweep_says_failed_not_unbounded_and_writes_no_file(capsys, tmp_path, monkeypatch):
    from harp_nlp.studies import tension_sweep

    monkeypatch.setattr(tension_sweep, "solve", _fail_at(10.0))
    table, figure = tmp_path / "t.csv", tmp_path / "t.png"
    code, out, err = run(capsys, "tension-sweep", STRAIGHT, "--levels", "5,10,35", "--method", "closed-form",
                         "--csv", table, "--plot", figure)
    rows = {float(line.split()[0]): line for line in out.splitlines()[2:]}
    assert code == 1 and "failed" in rows[10.0] and "unbounded" not in out
    assert rows[35.0].split()[4] == f"{harp_nlp.solve(harp_nlp.load_problem(STRAIGHT), 'closed-form').payload:.4f}"
    assert err.startswith("harp-nlp: error: the solver (closed-form) failed at") and "level 10 N" in err
    assert not table.exists() and not figure.exists()
    code, out, _ = run(capsys, "tension-sweep", STRAIGHT, "--levels", "5,10", "--method", "closed-form", "--json")
    assert [r["status"] for r in json.loads(out)["sweeps"][0]["rows"]] == ["solved", "failed"]


def test_plot_of_a_failed_solve_writes_no_figure(capsys, tmp_path, monkeypatch):
    from harp_nlp.cli import solve as cli_solve

    failed = SimpleNamespace(status="failed", links=[SimpleNamespace(link=1, status="failed")])
    monkeypatch.setattr(cli_solve, "solve", lambda problem, method: failed)
    figure = tmp_path / "f.png"
    code, out, err = run(capsys, "plot", STRAIGHT, "--plot", figure)
    assert code == 1 and not figure.exists() and "failed at joint(s) [1]" in err and "nothing written" in err


# -- one convention for an unbounded payload in every CSV ---------------------------------------
def test_an_unbounded_payload_is_inf_with_weakest_link_0_in_every_csv(capsys, tmp_path):
    pushed = tmp_path / "pushed.yaml"
    pushed.write_text(PUSHED)
    assert not harp_nlp.solve(harp_nlp.load_problem(pushed), "closed-form").bounded
    code, _, _ = run(capsys, "tension-sweep", pushed, "--levels", "5,20", "--method", "closed-form",
                     "--csv", tmp_path / "t.csv")
    sweep = _csv(tmp_path / "t.csv")
    code2, _, _ = run(capsys, "deploy", pushed, "--csv", tmp_path / "d.csv")
    deploy = _csv(tmp_path / "d.csv")
    (tmp_path / "s.yaml").write_text("name: s\nproblem: pushed.yaml\nvary:\n  tensions: [5, 20]\ndesign: grid\n")
    code3, _, _ = run(capsys, "study", tmp_path / "s.yaml", "--out", tmp_path / "s.csv")
    study = _csv(tmp_path / "s.csv")
    assert (code, code2, code3) == (0, 0, 0) and len(sweep) == 2 and len(deploy) == 3 and len(study) == 2
    for r in sweep + deploy + study:
        assert (r["payload"], r["weakest_link"], r["binding"]) == ("inf", "0", "")
        assert float(r["payload"]) == float("inf")
    guide = (ROOT / "docs" / "guide" / "json.md").read_text()
    assert "`inf`" in guide and "weakest link `0`" in guide


def test_the_gait_csv_takes_the_one_convention_for_an_unbounded_step(capsys, tmp_path):
    """gait's CSV (issue 24, merged after issue 22 D) wrote an unbounded step's payload, margin
    and weakest link as empty cells, as only a failed solve is."""
    doc = yaml.safe_load((ROOT / "problems" / "harp_gait.yaml").read_text())
    doc["shape"], doc["load"] = {"straight": True}, {**doc.get("load", {}), "direction": [-1.0, 0.0, 0.0]}
    f = tmp_path / "along.yaml"
    f.write_text(yaml.safe_dump(doc))
    code, _, _ = run(capsys, "gait", f, "--csv", tmp_path / "g.csv")
    rows = _csv(tmp_path / "g.csv")
    unbounded = [r for r in rows if r["status"] == "unbounded"]
    assert code == 0 and unbounded and len(unbounded) == len(rows)
    for r in unbounded:
        assert (r["payload"], r["margin"], r["weakest_link"], r["binding"]) == ("inf", "inf", "0", "")


# -- numbers with underscores -------------------------------------------------------------------
def test_a_measured_payload_or_tension_with_an_underscore_is_refused(capsys, tmp_path):
    for header, row, key in [("problem,measured_payload", "straight.yaml,1_9", "line 2: measured_payload"),
                             ("problem,T1,T2,T3,measured_payload", "straight.yaml,3_5,35,35,1.9", "line 2: T1")]:
        data = tmp_path / "m.csv"
        data.write_text(f"{header}\n{row}\n")
        (tmp_path / "straight.yaml").write_text((ROOT / "problems" / "straight.yaml").read_text())
        code, out, err = run(capsys, "validate", data, "--method", "closed-form")
        assert code == 2 and out == "" and key in err and "expected a number" in err, err
    data.write_text("problem,measured_payload\nstraight.yaml,1.9\n")              # the plain number is read
    from harp_nlp.studies.validation import read_measurements
    assert read_measurements(data)[0].measured == 1.9


@pytest.mark.parametrize("argv, option", [
    (["solve", STRAIGHT, "--tensions", "3_5"], "--tensions"),
    (["solve", STRAIGHT, "--tensions", "35,3_5,35"], "--tensions"),
    (["tension-sweep", STRAIGHT, "--levels", "1_0"], "--levels"),
    (["uncertainty", STRAIGHT, "--samples", "1_000"], "--samples"),
    (["uncertainty", STRAIGHT, "--tension-std", "1_0"], "--tension-std"),
    (["uncertainty", STRAIGHT, "--require-payload", "1_0"], "--require-payload"),
    (["plan", STRAIGHT, "--target", "0.1_5,0,-0.05"], "--target"),
    (["deploy", STRAIGHT, "--require-payload", "1_0"], "--require-payload"),
    (["study", str(ROOT / "examples" / "study_straight.yaml"), "--out", "x.csv", "--connect-timeout", "1_0"],
     "--connect-timeout"),
    (["bench", STRAIGHT, "--tendon-friction", "0_1"], "--tendon-friction"),
])
def test_command_line_numbers_with_underscores_are_refused(capsys, tmp_path, monkeypatch, argv, option):
    monkeypatch.chdir(tmp_path)                      # nothing is written here, were a number read
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1 and option in err, err


# -- options that would be ignored ---------------------------------------------------------------
def test_envelope_points_need_a_plane_and_are_honoured_with_one(capsys):
    code, out, err = run(capsys, "envelope", STRAIGHT, "--points", "10")
    assert code == 2 and out == "" and err.startswith("harp-nlp envelope: error: --points: ")
    code, out, _ = run(capsys, "envelope", STRAIGHT, "--plane", "x-z", "--points", "10", "--json")
    env = json.loads(out)["envelopes"][0]
    assert code == 0 and len(env["payloads"]) == 10


def test_optimize_minimize_needs_a_required_payload(capsys):
    code, out, err = run(capsys, "optimize", STRAIGHT, "--minimize", "max", "--tension-max", "35")
    assert code == 2 and out == "" and err.startswith("harp-nlp optimize: error: --minimize: ")
    code, out, _ = run(capsys, "optimize", STRAIGHT, "--minimize", "max", "--require-payload", "1", "--json")
    d = json.loads(out)
    assert code == 0 and d["payload"] >= 1 and max(d["tensions"]) == pytest.approx(min(d["tensions"][1:]))


# -- checks before the work, blaming what was given ----------------------------------------------
def test_bench_refuses_a_negative_tendon_friction_before_benchmarking(capsys, monkeypatch):
    from harp_nlp.studies import bench

    def benchmarked(*a, **k):
        raise AssertionError("benchmarked before the options were checked")
    monkeypatch.setattr(bench, "bench_problem", benchmarked)
    code, out, err = run(capsys, "bench", STRAIGHT, "--tendon-friction", "-1")
    assert code == 2 and out == "" and "--tendon-friction" in err and len(err.strip().splitlines()) == 1


def test_optimize_blames_an_unholdable_required_payload_not_a_tension_never_given(capsys):
    code, out, err = run(capsys, "optimize", STRAIGHT, "--require-payload", "1e12")
    assert code == 2 and out == "" and err.startswith("harp-nlp optimize: error: --require-payload: "), err
    assert "--tensions" not in err and "1e+12" in err
    with pytest.raises(harp_nlp.ProblemError) as e:
        harp_nlp.optimize_tensions(harp_nlp.load_problem(STRAIGHT), require_payload=1e12)
    assert e.value.key == "require_payload"


def test_uncertainty_accepts_tendon_friction_from_zero_and_blames_options_not_the_file(capsys):
    p = harp_nlp.load_problem(VERTICAL_S)
    code, out, err = run(capsys, "uncertainty", VERTICAL_S, "--param", "tendon_friction=interval:0,0.2",
                         "--samples", "200", "--json")
    d = json.loads(out)
    ends = [harp_nlp.solve(replace(p, robot=replace(p.robot, tendon_friction=mu)), "closed-form").payload
            for mu in (0.0, 0.2)]
    assert code == 0, err
    assert d["guaranteed"]["payload"] <= min(ends) * (1 + 1e-9)        # the least over the box
    assert 0 <= d["guaranteed"]["parameters"]["tendon_friction"] <= 0.2
    code, out, err = run(capsys, "uncertainty", STRAIGHT, "--param", "friction=interval:0,0.2")
    assert code == 2 and err.startswith("harp-nlp uncertainty: error: --param: ") and "straight.yaml" not in err
    code, out, err = run(capsys, "uncertainty", STRAIGHT, "--friction-normal", "-0.1,0.01")
    assert code == 2 and err.startswith("harp-nlp uncertainty: error: --friction-normal: "), err


def test_a_gait_that_does_not_hold_writes_no_file_and_names_the_tendons(capsys, tmp_path):
    """gait (issue 24), merged after issue 22 D and E: a gait that does not hold the requirement
    (exit 1) writes neither its CSV nor its plot, and its JSON names tendon_state and mu_t."""
    table, figure = tmp_path / "existing.csv", tmp_path / "gait.png"
    table.write_text("kept\n")
    gait = str(ROOT / "problems" / "harp_gait.yaml")
    code, out, err = run(capsys, "gait", gait, "--require-payload", "1e3", "--csv", table, "--plot", figure)
    assert code == 1 and len(err.strip().splitlines()) == 1 and "nothing written to" in err
    assert table.read_text() == "kept\n" and not figure.exists()
    code, out, _ = run(capsys, "gait", gait, "--json")
    doc = json.loads(out)
    assert code == 0 and doc["tendon_state"] == "pulled" and doc["tendon_friction"] == 0.0
