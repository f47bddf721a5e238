"""validate and calibrate on the example data and on synthetic data of known friction."""
import dataclasses
import json

import numpy as np
import pytest

import harp_nlp
from harp_nlp.studies import validation
from harp_nlp.cli.main import main
from conftest import ROOT

DATA = str(ROOT / "examples" / "measurements.csv")


def test_validate_example_data_reproduces_table_statistics_by_hand(capsys):
    assert main(["validate", DATA, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    rows = d["rows"]
    assert len(rows) == 120 and d["overall"]["experiments"] == 120
    # each row's prediction is the solver's payload at that row's tensions
    r = rows[0]
    p = harp_nlp.load_problem(ROOT / "problems" / "straight.yaml").with_tensions(r["tensions"])
    assert r["predicted"] == pytest.approx(harp_nlp.solve(p).payload, rel=1e-12)
    # the table's numbers, recomputed independently from the rows
    for name, s in d["configurations"].items():
        e = [abs(x["predicted"] - x["measured"]) for x in rows if x["configuration"] == name]
        top = max(x["measured"] for x in rows if x["configuration"] == name)
        assert s["mean_abs_error"] == pytest.approx(np.mean(e)) and s["max_error"] == pytest.approx(max(e))
        assert s["max_error_pct"] == pytest.approx(100 * max(e) / top)
    # the example data were made with mu_f = 0.55 and 0.05 N of noise; the model (0.58) errs
    # by a few percent, and a mean absolute error near 0.05 N is what that noise alone gives
    assert 0.04 < d["overall"]["mean_abs_error"] < 0.09
    assert d["overall"]["max_error"] < 0.3


def test_calibrate_example_data_recovers_the_friction_it_was_made_with(capsys):
    assert main(["calibrate", DATA, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert 0 < d["friction_std"] < 0.01
    assert abs(d["friction"] - 0.55) < 3 * d["friction_std"]
    assert d["rms"] == pytest.approx(0.05, rel=0.3)         # the noise it was made with
    assert main(["calibrate", DATA, "--ring-radius"]) == 1  # torsion never binds: r_c undetermined
    assert "do not determine ring_radius" in capsys.readouterr().err


def test_calibration_recovers_a_known_friction_within_its_uncertainty(tmp_path):
    # synthetic two-link experiments, like the paper's Fig. 5b calibration rig
    true_mu, rng = 0.47, np.random.default_rng(5)
    prob = tmp_path / "two.yaml"
    prob.write_text("robot: {links: 2}\nshape: {straight: true}\ntensions: [10, 10, 10]\n")
    p = harp_nlp.load_problem(prob)
    truth = dataclasses.replace(p, robot=dataclasses.replace(p.robot, friction=true_mu))
    lines = ["problem,T1,T2,T3,measured_payload"]
    for T in (5, 10, 15, 20, 25, 30):
        exact = harp_nlp.solve(truth.with_tensions(T), "closed-form").payload
        for _ in range(3):
            lines.append(f"two.yaml,{T},{T},{T},{exact + rng.normal(0, 0.1):.4f}")
    csv = tmp_path / "rig.csv"
    csv.write_text("\n".join(lines) + "\n")
    c = validation.calibrate(validation.read_measurements(csv))
    assert c.friction_std > 0 and abs(c.friction - true_mu) < 3 * c.friction_std
    assert c.friction_std < 0.02
    # and the residuals are what the model at that friction leaves
    ms = validation.read_measurements(csv)
    res = validation.predict(ms, "closed-form", friction=c.friction) - [m.measured for m in ms]
    np.testing.assert_allclose(res, c.residuals, atol=1e-9)


@pytest.mark.parametrize("content, words", [
    ("problem,measured_payload\nnope.yaml,1\n", "problem nope.yaml"),
    ("problem,T1,T2,T3,measured_payload\n../problems/straight.yaml,1,2,3,x\n", "line 2: measured_payload: expected a number"),
    ("problem,T1,T2,T3,measured_payload\n../problems/straight.yaml,1,,3,1\n", "give all tension columns or none"),
    ("problem,T1,T2,measured_payload\n../problems/straight.yaml,1,2,1\n", "has 3 tendons"),
    ("problem,T1,T2,T3,measured_payload\n../problems/straight.yaml,1,-2,3,1\n", "line 2: tensions[1]: must be >= 0"),
    ("problem,payload\n", "missing column 'measured_payload'"),
    ("problem,T2,measured_payload\n", "T1..TK in order"),
    ("problem,measured_payload,weight\n", "unknown column 'weight'"),
    ("problem,measured_payload\n../problems/straight.yaml,-1\n", "must be >= 0"),
    ("problem,measured_payload\n../problems/straight.yaml\n", "expected 2 fields"),
    ("", "empty"),
    ("problem,measured_payload\n", "no experiments"),
])
def test_bad_measurement_files_give_one_line_errors(tmp_path, capsys, content, words):
    f = tmp_path / "examples_like" / "data.csv"
    f.parent.mkdir()
    (tmp_path / "problems").symlink_to(ROOT / "problems")
    f.write_text(content)
    assert main(["validate", str(f)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and err.startswith(f"harp-nlp: error: {f}")
    assert words in err
