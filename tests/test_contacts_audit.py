"""Every command and API entry that takes a problem either honours ``contacts:`` or refuses it in
one line naming the key (exit status 2); none ignores it (docs/model.md §3.2, the table of what
takes contacts)."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

import harp_nlp
from harp_nlp.model.body_contacts import BodyContact

from test_body_contacts import _cli, _hanging_tip_problem, _tissue

SUPPORT = dict(link=3, normal=(0.0, 0.0, 1.0), friction=0.3, max_force=0.2)


def _tissue_with(tmp_path: Path, **extra) -> str:
    data = yaml.safe_load(Path(_tissue()).read_text())
    data.update(extra)
    path = tmp_path / "tissue.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


def _refused(code: int, err: str, file: str) -> None:
    line = err.strip()
    assert code == 2 and len(line.splitlines()) == 1 and "Traceback" not in err
    assert f"{file}: contacts: " in line and "does not take contacts along the body" in line


# -- refusals on the command line ----------------------------------------------------------------
@pytest.mark.parametrize("argv", [
    ["deploy", "FILE"],
    ["deploy", "FILE", "--require-payload", "1"],
    ["envelope", "FILE", "--plane", "x-z"],
    ["solve", "FILE", "--sensitivities"],
    ["plan", "FILE", "--target", "0.15,0,-0.05"],
])
def test_cli_commands_that_do_not_model_contacts_refuse_them(argv, capsys):
    code, _, err = _cli([_tissue() if a == "FILE" else a for a in argv], capsys)
    _refused(code, err, _tissue())


def test_cli_uncertainty_refuses_contacts(tmp_path, capsys):
    f = _tissue_with(tmp_path, uncertainty={"friction": {"normal": [0.58, 0.03]}})
    code, _, err = _cli(["uncertainty", f, "--samples", "20"], capsys)
    _refused(code, err, f)
    code, _, err = _cli(["uncertainty", f, "--friction-interval", "0.52,0.64"], capsys)   # the guarantee too
    _refused(code, err, f)


def test_cli_study_refuses_a_base_problem_with_contacts(tmp_path, capsys):
    study = tmp_path / "study.yaml"
    study.write_text(yaml.safe_dump({"problem": _tissue(), "vary": {"robot.friction": [0.5, 0.6]}}))
    code, _, err = _cli(["study", str(study), "--out", str(tmp_path / "out.csv")], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert "problem: base problem: contacts: a study does not take contacts along the body" in err


def test_cli_bench_names_contacts_when_no_file_is_left_for_the_method_rows(capsys):
    code, _, err = _cli(["bench", _tissue()], capsys)
    assert code == 2 and "no contacts:" in err and len(err.strip().splitlines()) == 1


# -- refusals in the API -------------------------------------------------------------------------
def _refuses(call) -> None:
    with pytest.raises(harp_nlp.ProblemError) as e:
        call()
    assert e.value.key == "contacts" and "does not take contacts along the body" in str(e.value)


def test_api_entries_that_do_not_model_contacts_refuse_them():
    from harp_nlp.model.uncertainty import Spec, Uncertainty
    from harp_nlp.studies.design import study_from_dict
    from harp_nlp.studies.envelope import sphere_directions

    p = _hanging_tip_problem(**SUPPORT)
    friction = Uncertainty((("friction", Spec("interval", 0.52, 0.64)),))
    _refuses(lambda: harp_nlp.plan_deployment(p))
    _refuses(lambda: harp_nlp.plan_deployment(p, require_payload=1.0))
    _refuses(lambda: harp_nlp.sweep_directions(p, sphere_directions(10)))
    _refuses(lambda: harp_nlp.differentiate_payload(p))
    _refuses(lambda: harp_nlp.sample_payload(p, 20, uncertainty=friction))
    _refuses(lambda: harp_nlp.guarantee_payload(p, friction))
    _refuses(lambda: harp_nlp.ValidityChecker(p, require_payload=0.1))
    _refuses(lambda: harp_nlp.plan_shape(p, (0.04, 0.0, -0.01)))
    with pytest.raises(harp_nlp.ProblemError) as e:
        study_from_dict({"problem": p.to_dict(), "vary": {"robot.friction": [0.5, 0.6]}})
    assert e.value.key == "problem" and "contacts: a study does not take contacts" in str(e.value)


def test_the_inner_snake_and_the_worst_tendon_state_refuse_contacts():
    # so the gait and the both-locked state never see contacts (they need robot.inner)
    with pytest.raises(harp_nlp.ProblemError) as e:
        harp_nlp.Problem(robot=harp_nlp.Robot(links=5, inner={}), tensions=(10, 10, 10),
                         contacts=(BodyContact(**SUPPORT),))
    assert e.value.key == "contacts"
    with pytest.raises(harp_nlp.ProblemError) as e:
        harp_nlp.Problem(robot=harp_nlp.Robot(links=5, tendon_friction=0.1), tensions=(10, 10, 10),
                         contacts=(BodyContact(**SUPPORT),), tendon_state="worst")
    assert e.value.key == "tendon_state" and "contacts" in str(e.value)


# -- what honours them ---------------------------------------------------------------------------
def test_the_released_state_is_solved_with_its_own_segment_tensions():
    from dataclasses import replace
    p = _hanging_tip_problem(**SUPPORT)
    p = replace(p, robot=replace(p.robot, tendon_friction=0.15), tendon_state="released")
    r = harp_nlp.solve(p)
    bare = harp_nlp.solve(p.without_contacts())
    pulled = harp_nlp.solve(replace(p, tendon_state="pulled").without_contacts())
    assert r.payload_unsupported == pytest.approx(bare.payload, rel=1e-9)
    assert abs(bare.payload - pulled.payload) > 1e-3 * pulled.payload     # the state matters
    assert r.payload >= r.payload_unsupported * (1 - 1e-9)


def test_tension_sweep_takes_contacts_and_reports_the_unsupported_payload_beside(capsys):
    import jsonschema
    from harp_nlp.cli.schema import load_schema

    p = harp_nlp.load_problem(_tissue())
    rows = harp_nlp.sweep_tensions(p, [10.0, 35.0])
    for row in rows:
        q = p.with_tensions(row["tensions"])
        assert row["payload"] == harp_nlp.solve(q).payload
        assert row["payload_unsupported"] == harp_nlp.solve(q.without_contacts()).payload
        assert row["payload"] > row["payload_unsupported"]
    code, out, _ = _cli(["tension-sweep", _tissue(), "--levels", "10,35", "--json"], capsys)
    d = json.loads(out)
    jsonschema.validate(d, load_schema("tension-sweep"))
    assert code == 0 and [r["payload"] for r in d["sweeps"][0]["rows"]] == [r["payload"] for r in rows]
    code, out, _ = _cli(["tension-sweep", _tissue(), "--levels", "10", "--csv", "-"], capsys)
    header, line = out.strip().splitlines()
    assert header.endswith(",payload_unsupported") and float(line.split(",")[-1]) == rows[0]["payload_unsupported"]


def test_validate_predicts_the_supported_payload(tmp_path, capsys):
    f = _tissue_with(tmp_path)
    (tmp_path / "data.csv").write_text("problem,T1,T2,T3,measured_payload\ntissue.yaml,20,20,20,1.5\n")
    code, out, _ = _cli(["validate", str(tmp_path / "data.csv"), "--json"], capsys)
    d = json.loads(out)
    supported = harp_nlp.solve(harp_nlp.load_problem(f).with_tensions(20.0)).payload
    assert code == 0 and d["rows"][0]["predicted"] == pytest.approx(supported, rel=1e-12)


def test_the_figure_s_utilisation_takes_the_certified_contact_forces():
    from harp_nlp.studies.plots import utilisation
    p = harp_nlp.load_problem(_tissue())
    r = harp_nlp.solve(p)
    forces = [f.force for f in r.contact_forces]
    with_forces = utilisation(p, r.payload * (1 - 1e-6), forces)
    without = utilisation(p, r.payload * (1 - 1e-6))
    assert with_forces.max() <= 1.0                   # every joint holds with its support
    assert without.max() > 1.0                        # above payload_unsupported some joint slips without it
