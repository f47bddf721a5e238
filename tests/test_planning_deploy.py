"""Follow-the-leader deployment against separate solves of each depth."""
import csv
import io
import json

import numpy as np
import pytest

import harp_nlp
from harp_nlp import Problem, Robot, shapes
from harp_nlp.cli.main import main
from harp_nlp.planning.deploy import depth_problem
from conftest import ROOT

VERTICAL_S = str(ROOT / "problems" / "vertical_s.yaml")


def separate(problem: Problem, k: int) -> Problem:
    """The depth-k snake built by hand: a k-link robot with the first k joints."""
    s = problem.shape
    return Problem(robot=Robot(**{**problem.robot.to_dict(), "links": k}),
                   shape=shapes.joints_deg(np.degrees(np.c_[s.phi[:k], s.theta[:k]]).tolist()),
                   tensions=problem.tensions, load_direction=problem.load_direction,
                   load_point=problem.load_point, gravity=problem.gravity)


@pytest.mark.parametrize("file", ["vertical_s.yaml", "nonplanar.yaml"])
def test_every_depth_agrees_with_a_separate_nlp_solve(file):
    problem = harp_nlp.load_problem(ROOT / "problems" / file)
    dep = harp_nlp.plan_deployment(problem)
    assert [d.depth for d in dep.depths] == list(range(1, 21))
    payloads = []
    for d in dep.depths:
        ref = harp_nlp.solve(separate(problem, d.depth))            # the NLP, an independent solver
        assert d.payload == pytest.approx(ref.payload, rel=1e-8, abs=1e-9)
        assert (d.weakest_link, d.binding) == (ref.weakest_link, ref.binding)
        payloads.append(ref.payload)
    assert dep.weakest_depth == int(np.argmin(payloads)) + 1
    # the full depth is the problem itself
    assert dep.depths[-1].payload == pytest.approx(harp_nlp.solve(problem).payload, rel=1e-8)
    # a shorter snake has a shorter lever arm: the payload falls as the snake deploys
    assert all(np.diff(payloads) < 0)


def test_required_payload_least_tensions_per_depth():
    problem = harp_nlp.load_problem(VERTICAL_S)
    dep = harp_nlp.plan_deployment(problem, require_payload=1.5)
    assert dep.feasible
    for d in dep.depths:
        assert harp_nlp.solve(separate(problem, d.depth).with_tensions(d.tensions), "closed-form").payload \
            >= 1.5 * (1 - 1e-9)
    for k in (3, 20):                                    # warm-started = cold-started optimum
        cold = harp_nlp.optimize_tensions(separate(problem, k), require_payload=1.5)
        assert dep.depths[k - 1].total_tension == pytest.approx(cold.total_tension, rel=1e-6)
    totals = [d.total_tension for d in dep.depths]
    assert dep.most_demanding_depth == int(np.argmax(totals)) + 1


def test_cli_deploy_json_csv_and_plot(capsys, tmp_path):
    fig = tmp_path / "dep.png"
    code = main(["deploy", VERTICAL_S, "--json", "--plot", str(fig)])
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and fig.stat().st_size > 10_000 and len(d["depths"]) == 20
    assert all({"depth", "payload", "weakest_link", "binding"} <= set(x) for x in d["depths"])
    assert d["weakest_depth"] == min(d["depths"], key=lambda x: x["payload"])["depth"]
    code = main(["deploy", VERTICAL_S, "--csv", "--require-payload", "1.5", "--tension-max", "35"])
    rows = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    assert code == 0 and len(rows) == 20 and float(rows[4]["certified_payload"]) >= 1.5 * (1 - 1e-9)
    assert max(float(rows[k][f"T{j}"]) for k in range(20) for j in (1, 2, 3)) <= 35 + 1e-9
    # a requirement the tensions cannot meet (a short arc, to keep it quick): the table, then
    # one line and exit 1
    short = tmp_path / "short.yaml"
    Problem(robot=Robot(links=6), shape=shapes.arc(6, 3, 0), tensions=(20, 20, 20)).save(short)
    code = main(["deploy", str(short), "--require-payload", "5", "--tension-max", "10"])
    out, err = capsys.readouterr()
    assert code == 1 and "none (" in out and len(err.strip().splitlines()) == 1
    assert err.startswith("harp-nlp: error: no tensions in [0, 10] N hold 5 N at depth(s)")


@pytest.mark.parametrize("argv, words", [
    (["--require-payload", "-1"], "--require-payload: expected a finite number >= 0"),
    (["--require-payload", "x"], "--require-payload: expected a finite number >= 0"),
    (["--require-payload", "1", "--tension-max", "-3"], "--tension-max: expected a finite number >= 0"),
    (["--plot", "{missing}/d.png"], "--plot: cannot write"),
])
def test_bad_deploy_options_one_line_exit_2(capsys, tmp_path, argv, words):
    code = main(["deploy", VERTICAL_S, *[a.replace("{missing}", str(tmp_path / "missing")) for a in argv]])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert err.startswith("harp-nlp deploy: error: ") and words in err, err


def test_depth_problem_checks_its_depth():
    problem = harp_nlp.load_problem(VERTICAL_S)
    assert depth_problem(problem, 20) is not problem and depth_problem(problem, 20).shape is problem.shape
    with pytest.raises(harp_nlp.ProblemError, match="depth: must be between 1 and 20"):
        depth_problem(problem, 0)
