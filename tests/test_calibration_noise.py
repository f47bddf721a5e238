"""calibrate under relative noise (issue 22, F): the measured payload's error a fixed fraction
of it, as a scale's error is. Ordinary least squares reports a standard error of mu_f well
below the spread of its estimates across seeds; weighted least squares (``noise="relative"``,
weights 1/measured^2) reports the spread. Checked on a 3-link rig whose payloads span 100x,
against the estimates' own spread over seeded repeats of the experiment."""
import json

import numpy as np
import pytest

import harp_nlp
from harp_nlp.cli.main import main
from harp_nlp.studies.validation import Measurement, calibrate
from conftest import ROOT

TRUE, RELATIVE, SEEDS = 0.55, 0.01, 12


def _fits(noise: str) -> np.ndarray:
    rig = harp_nlp.Problem(robot=harp_nlp.Robot(links=3, friction=TRUE), tensions=(10, 10, 10))
    rows = [rig.with_tensions(T) for T in (1, 2, 5, 10, 20, 50, 100)]
    exact = np.array([harp_nlp.solve(q, "closed-form").payload for q in rows])
    assert exact.max() / exact.min() > 50                      # heavy loads: the noisiest
    out = []
    for seed in range(SEEDS):
        measured = exact * (1 + RELATIVE * np.random.default_rng(seed).standard_normal(exact.size))
        c = calibrate([Measurement("rig", q, float(m), k + 2) for k, (q, m) in enumerate(zip(rows, measured))],
                      noise=noise)
        assert c.noise == noise
        out.append((c.friction, c.friction_std))
    return np.array(out)


def test_relative_noise_reports_the_spread_of_mu_f_across_seeds_where_least_squares_does_not():
    """The ratio of the estimates' spread (the standard deviation over the seeds) to the mean
    reported sigma: 1 within the spread's own sampling error (about 21 % for 12 seeds, so
    0.6..1.6 is 2.5 of them), where least squares' is about sqrt(m sum P^4 / (sum P^2)^2) = 2.1
    for these payloads (its J and its noise both grow with the payload)."""
    weighted, plain = _fits("relative"), _fits("absolute")
    ratio_weighted = weighted[:, 0].std(ddof=1) / weighted[:, 1].mean()
    ratio_plain = plain[:, 0].std(ddof=1) / plain[:, 1].mean()
    assert 0.6 < ratio_weighted < 1.6                          # its sigma is the estimates' spread
    assert ratio_plain > 2                                     # least squares' sigma is too small
    assert weighted[:, 0].std(ddof=1) < plain[:, 0].std(ddof=1)   # and the weighted estimate is tighter
    assert abs(weighted[:, 0].mean() - TRUE) < 3 * weighted[:, 1].mean() / np.sqrt(SEEDS)


def test_calibrate_noise_option_and_its_refusals(capsys, tmp_path):
    data = str(ROOT / "examples" / "measurements.csv")
    assert main(["calibrate", data, "--noise", "relative", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    ms = harp_nlp.studies.validation.read_measurements(data)
    direct = calibrate(ms, noise="relative")
    assert d["noise"] == "relative" and d["friction"] == pytest.approx(direct.friction, rel=1e-12)
    measured = np.array([m.measured for m in ms])
    assert np.allclose(np.array(d["residuals"]) + measured, np.array(direct.residuals) + measured)
    assert d["rms"] == pytest.approx(float(np.sqrt(np.mean(np.square(d["residuals"])))))
    zero = tmp_path / "zero.csv"
    (tmp_path / "straight.yaml").write_text((ROOT / "problems" / "straight.yaml").read_text())
    zero.write_text("problem,measured_payload\nstraight.yaml,1.9\nstraight.yaml,0\nstraight.yaml,1.8\n")
    assert main(["calibrate", str(zero), "--noise", "relative"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"harp-nlp: error: {zero}: line 3: measured_payload: a payload of 0") and len(err.splitlines()) == 1
    with pytest.raises(harp_nlp.ProblemError, match="noise"):
        calibrate(ms, noise="percent")
