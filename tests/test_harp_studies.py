"""A whole HARP (docs/model.md §9) in the studies, the uncertainty block, the envelope and the
planner: each row is the solve of its own problem in its locked state."""
from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

import harp_nlp
from harp_nlp import Problem, solve
from harp_nlp.cli.main import main
from harp_nlp.errors import ProblemError
from harp_nlp.model.uncertainty import Spec, Uncertainty
from harp_nlp.studies.design import study_from_dict

GAIT = "problems/harp_gait.yaml"


def _small(locked: str, links: int = 8) -> Problem:
    return Problem.from_dict({"robot": {"links": links, "inner": {}}, "locked": locked,
                              "shape": {"s_curve": {"bend_deg": 3.0, "direction_deg": 0.0, "split": links // 2}},
                              "tensions": [20, 20, 20], "inner_tension": 30.0})


@pytest.mark.parametrize("locked", ["outer", "inner", "both"])
def test_a_study_over_the_inner_friction_equals_separate_solves(locked):
    base = _small(locked)
    study = study_from_dict({"problem": base.to_dict(),
                             "vary": {"robot.inner.friction": [0.45, 0.58, 0.8], "inner_tension": [15.0, 45.0]}})
    rows = study.compute(0, study.scenarios)
    assert study.scenarios == 6
    for b in range(6):
        mu, T = rows["robot.inner.friction"][b], rows["inner_tension"][b]
        p = dataclasses.replace(base, robot=dataclasses.replace(base.robot, inner=dataclasses.replace(
            base.robot.inner, friction=float(mu))), inner_tension=float(T))
        r = solve(p, "closed-form")
        assert rows["payload"][b] == pytest.approx(r.payload, rel=1e-9)
        assert rows["weakest_link"][b] == r.weakest_link and rows["binding"][b] == r.binding
    if locked == "outer":                       # the inner's friction and cable do nothing here
        assert np.ptp(rows["payload"]) == 0.0
    else:                                       # ... and here they matter
        assert np.ptp(rows["payload"]) > 1e-3


def test_a_study_refuses_inner_keys_without_robot_inner_and_checks_them():
    with pytest.raises(ProblemError) as e:
        study_from_dict({"problem": "problems/straight.yaml", "vary": {"robot.inner.friction": [0.5]}})
    assert e.value.key == "vary.robot.inner.friction" and "robot.inner" in e.value.message
    with pytest.raises(ProblemError) as e:
        study_from_dict({"problem": _small("both").to_dict(), "vary": {"robot.inner.channel_length": [9e-3]}})
    assert e.value.key == "vary.robot.inner.channel_length"


def test_uncertainty_over_the_inner_tension_brackets_the_solves_at_its_ends():
    """The guaranteed payload over inner_tension in [20, 60] is the least of a dense set of solves;
    where those are monotone in the tension it is the solve at the weaker end."""
    for locked in ("inner", "both"):
        p = _small(locked)
        box = Uncertainty((("inner_tension", Spec("interval", 20.0, 60.0)),))
        g = harp_nlp.guarantee_payload(p, box)
        dense = np.array([solve(dataclasses.replace(p, inner_tension=float(T)), "closed-form").payload
                          for T in np.linspace(20.0, 60.0, 41)])
        assert g.payload <= dense.min() * (1 + 1e-9)
        assert g.payload == pytest.approx(dense.min(), rel=1e-6)
        if np.all(np.diff(dense) >= 0):          # monotone: the lower end
            assert g.parameters["inner_tension"] == 20.0 and g.payload == pytest.approx(dense[0], rel=1e-12)
        d = harp_nlp.sample_payload(p, samples=64, uncertainty=box)
        assert dense.min() * (1 - 1e-9) <= np.min(d.payloads) and np.max(d.payloads) <= dense.max() * (1 + 1e-9)


def test_uncertainty_over_the_inner_friction_is_monotone_and_needs_robot_inner():
    p = _small("inner")
    box = Uncertainty((("inner.friction", Spec("interval", 0.5, 0.6)),))
    g = harp_nlp.guarantee_payload(p, box)
    lo = dataclasses.replace(p, robot=dataclasses.replace(p.robot, inner=dataclasses.replace(p.robot.inner, friction=0.5)))
    assert g.payload == pytest.approx(solve(lo, "closed-form").payload, rel=1e-12)
    assert "inner.friction" in g.fixed_by_monotonicity
    with pytest.raises(ProblemError) as e:
        harp_nlp.guarantee_payload(harp_nlp.load_problem("problems/straight.yaml"), box)
    assert e.value.key == "uncertainty.inner.friction"
    with pytest.raises(ProblemError):
        Uncertainty((("inner.load_share", Spec("interval", 0.2, 1.5)),))


def test_envelope_in_the_inner_state_reports_the_central_cable(capsys):
    """Regression: the header printed the outer cables' [20, 20, 20] N, which are slack there."""
    assert main(["envelope", GAIT, "--locked", "inner", "--sphere", "20", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["envelopes"][0]["tensions"] == [30.0]
    assert main(["envelope", GAIT, "--locked", "inner", "--sphere", "20"]) == 0
    assert "inner cable T = [30] N" in capsys.readouterr().out
    assert main(["envelope", GAIT, "--locked", "outer", "--sphere", "20", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["envelopes"][0]["tensions"] == [20.0, 20.0, 20.0]
    assert main(["envelope", GAIT, "--locked", "inner", "--compare-tensions", "5,5,5"]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_plan_of_a_whole_harp_is_the_outer_state_and_refuses_the_others(capsys):
    from harp_nlp.planning.plan import PlanError, plan_shape

    p = _small("outer")
    plan = plan_shape(p, (0.066, 0.0, -0.01))
    assert plan.problem.robot.inner == p.robot.inner and plan.problem.inner_tension == p.inner_tension
    r = solve(plan.problem, "closed-form")                  # the file's problem, outer locked
    assert plan.payload == pytest.approx(r.payload, rel=1e-12) and plan.gait is None
    alone = plan_shape(p.single_snake(), (0.066, 0.0, -0.01))   # the carrier's own plan
    assert plan.payload == pytest.approx(alone.payload, rel=1e-9)
    for locked in ("inner", "both"):
        with pytest.raises(ProblemError) as e:
            plan_shape(p.with_locked(locked), (0.066, 0.0, -0.01))
        assert e.value.key == "locked"
    assert main(["plan", GAIT, "--target", "0.15,0,-0.05"]) == 2          # the file is locked: both
    assert "--deployable" in capsys.readouterr().err
    try:                                                    # deployable: every step of the gait
        d = plan_shape(p.with_locked("both"), (0.066, 0.0, -0.01), deployable=True)
    except PlanError as e:
        assert "gait step" in str(e)
    else:
        g = harp_nlp.walk_gait(d.problem)
        assert g.holds and d.gait["holds"] and d.gait["payload"] == g.steps[g.weakest].payload
        assert d.payload == pytest.approx(solve(d.problem, "closed-form").payload, rel=1e-12)


def test_a_gait_step_that_slips_unloaded_does_not_hold():
    """Regression: Gait.holds took a step that slips unloaded (payload 0) as holding 0 N."""
    p = dataclasses.replace(_small("both", 4), robot=dataclasses.replace(
        _small("both", 4).robot, inner=dataclasses.replace(_small("both", 4).robot.inner, friction=0.05)))
    g = harp_nlp.walk_gait(p)
    slips = [s for s in g.steps if s.status == "slips unloaded"]
    assert slips and all(s.payload == 0.0 for s in slips)
    assert not g.holds
