import json

import pytest

from harp_nlp.cli.main import main

SMALL = """name: small
robot: {links: 3}
shape: {arc: {bend_deg: 2, direction_deg: 30}}
tensions: [6, 7, 8]
"""


@pytest.fixture
def small(tmp_path):
    f = tmp_path / "small.yaml"
    f.write_text(SMALL)
    return str(f)


def test_bench_json_measures_every_method_against_the_sweep(capsys, small):
    assert main(["bench", small, "--repeat", "3", "--sweep-repeat", "1", "--batch", "20", "--many", "0",
                 "--startup", "0", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    rows = d["problems"][0]["methods"]
    assert set(rows) == {"nlp", "nlp+warm", "closed-form", "sweep"}
    for name, row in rows.items():
        assert 0 < row["warm_min_ms"] <= row["warm_median_ms"] <= row["warm_max_ms"]
        assert row["speedup_vs_sweep"] == pytest.approx(
            rows["sweep"]["warm_median_ms"] / row["warm_median_ms"])
    assert rows["nlp"]["max_dpayload"] < 1e-6 and rows["nlp+warm"]["max_dpayload"] < 1e-6
    assert rows["closed-form"]["max_dpayload"] == 0.0
    assert 0 < rows["sweep"]["max_dpayload"] < 0.05
    assert rows["sweep"]["lm_solves"] > 0 and rows["nlp"]["ipopt_iterations"] > 0
    assert d["batch"]["snakes"] == 20 and d["batch"]["joint_payloads_per_s"] > 0
    assert d["machine"]["cores"] >= 1


def test_bench_table_and_bad_file(capsys, small, tmp_path):
    assert main(["bench", small, "--repeat", "2", "--methods", "nlp", "closed-form", "--batch", "0",
                 "--many", "0", "--startup", "0"]) == 0
    out = capsys.readouterr().out
    assert "45-55 s per 20-link snake" in out and "closed-form" in out and "x sweep" in out
    bad = tmp_path / "bad.yaml"
    bad.write_text("shape: {straight: true}\ntensions: [1, 1]\n")
    assert main(["bench", str(bad)]) == 2
    assert "tensions" in capsys.readouterr().err
