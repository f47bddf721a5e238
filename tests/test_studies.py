"""Tension sweeps, envelopes, plots and their commands."""
import csv
import dataclasses
import json

import numpy as np
import pytest

import harp_nlp
from harp_nlp.studies import envelope as studies
from harp_nlp.studies.tension_sweep import tension_sweep
from harp_nlp.cli.main import main
from conftest import ROOT

STRAIGHT = str(ROOT / "problems" / "straight.yaml")
NONPLANAR = str(ROOT / "problems" / "nonplanar.yaml")


def test_tension_sweep_is_linear_in_tension_without_gravity():
    p = dataclasses.replace(harp_nlp.load_problem(NONPLANAR), gravity=(0.0, 0.0, 0.0))
    levels = np.array([5, 10, 20, 35])
    pay = np.array([r["payload"] for r in tension_sweep(p, levels)])
    np.testing.assert_allclose(pay / levels, pay[0] / 5, rtol=1e-8)       # through the origin
    # a pattern T = (t, t + 5, t + 5) is not a ray, but the payload is homogeneous of degree
    # one in the whole tension vector: doubling (5, 10, 10) doubles it
    a, b = (tension_sweep(p, [t], o)[0]["payload"] for t, o in ((5, (0, 5, 5)), (10, (0, 10, 10))))
    assert b == pytest.approx(2 * a, rel=1e-8)


def test_envelope_weakest_direction_is_the_minimum_of_a_dense_sample():
    p = harp_nlp.load_problem(NONPLANAR)
    coarse = studies.envelope(p, studies.sphere_directions(300))
    dense = studies.envelope(p, studies.sphere_directions(20000), refine=False)
    assert coarse.weakest_payload <= np.min(dense.payload) + 1e-9
    assert coarse.weakest_payload >= np.min(dense.payload) - 0.01     # the sample is dense
    # and the weakest direction's payload is what solve() gives for that direction
    again = harp_nlp.solve(dataclasses.replace(p, load_direction=tuple(coarse.weakest_direction)))
    assert again.payload == pytest.approx(coarse.weakest_payload, rel=1e-6)


def test_plane_envelope_and_polar_plot(tmp_path, capsys):
    out = tmp_path / "env.png"
    assert main(["envelope", STRAIGHT, "--plane", "y-z", "--points", "72", "--compare-tensions",
                 "30", "35", "35", "--json", "--plot", str(out)]) == 0
    d = json.loads(capsys.readouterr().out)
    a, b = d["envelopes"]
    assert a["tensions"] == [35.0, 35.0, 35.0] and b["tensions"] == [30.0, 35.0, 35.0]
    i = d["envelopes"][0]["angles_deg"].index(270.0)                      # straight down, -z
    assert a["payloads"][i] == pytest.approx(harp_nlp.solve(harp_nlp.load_problem(STRAIGHT)).payload, rel=1e-9)
    assert a["payload"] <= min(x for x in a["payloads"] if x is not None) + 1e-9
    assert out.stat().st_size > 10_000


def test_tension_sweep_cli_csv_json_plot(tmp_path, capsys):
    f, png = tmp_path / "s.csv", tmp_path / "s.png"
    assert main(["tension-sweep", STRAIGHT, "--levels", "5", "20", "--offsets", "0", "5", "5",
                 "--csv", str(f), "--plot", str(png), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["sweeps"][0]["rows"]
    table = list(csv.DictReader(f.open()))
    assert [r["T2"] for r in table] == ["10.0", "25.0"]
    assert float(table[1]["payload"]) == pytest.approx(rows[1]["payload"])
    ref = harp_nlp.solve(harp_nlp.load_problem(STRAIGHT).with_tensions([20, 25, 25]))
    assert rows[1]["payload"] == pytest.approx(ref.payload, rel=1e-12)
    assert png.stat().st_size > 10_000
    assert main(["tension-sweep", STRAIGHT, "--offsets", "0", "5"]) == 2
    assert main(["tension-sweep", STRAIGHT, NONPLANAR, "--levels", "10", "--json"]) == 0
    two = json.loads(capsys.readouterr().out)["sweeps"]
    assert [s["name"] for s in two] == ["straight snake, equal tensions", "non-planar helix, equal tensions"]


def test_optimize_cli(capsys, tmp_path):
    png = tmp_path / "o.png"
    assert main(["optimize", STRAIGHT, "--tension-min", "2", "--tension-max", "35", "--json",
                 "--plot", str(png)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["tensions"] == pytest.approx([2, 35, 35], abs=1e-6) and d["payload"] > 2.2
    assert png.stat().st_size > 10_000
    assert main(["optimize", STRAIGHT, "--require-payload", "1.5", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["payload"] >= 1.5 - 1e-9 and sum(d["tensions"]) < 105
    assert main(["optimize", STRAIGHT]) == 2
    assert main(["optimize", STRAIGHT, "--tension-max", "-3"]) == 2
    assert "--tension-max" in capsys.readouterr().err


def test_plot_cli(tmp_path, capsys):
    png = tmp_path / "p.png"
    assert main(["plot", STRAIGHT, "--plot", str(png)]) == 0
    assert png.stat().st_size > 20_000


def test_utilisation_is_one_at_the_weakest_joint():
    from harp_nlp.studies.plots import utilisation
    p = harp_nlp.load_problem(NONPLANAR)
    r = harp_nlp.solve(p)
    u = utilisation(p, r.payload)
    assert u[r.weakest_link - 1] == pytest.approx(1.0, abs=1e-7)
    assert np.all(u <= 1 + 1e-7)


def test_missing_matplotlib_is_one_line_not_a_traceback(tmp_path, capsys, monkeypatch):
    import builtins
    real = builtins.__import__

    def no_matplotlib(name, *a, **k):
        if name == "matplotlib" or name.startswith("matplotlib."):
            raise ImportError(name)
        return real(name, *a, **k)
    monkeypatch.setattr(builtins, "__import__", no_matplotlib)
    assert main(["plot", STRAIGHT, "--plot", str(tmp_path / "x.png")]) == 1
    err = capsys.readouterr().err
    assert err.strip() == "harp-nlp: error: plots need matplotlib: pip install matplotlib"
