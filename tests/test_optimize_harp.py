"""optimize on a whole HARP (docs/model.md §9.2): locked outer against the carrier problem built
here from the model's words, locked inner against solve and a bisection over inner_tension, and
both refused; and the --locked audit of every command that solves a problem."""
import dataclasses
import json

import numpy as np
import pytest

import harp_nlp
from harp_nlp.cli.main import main
from harp_nlp.errors import ProblemError
from harp_nlp.studies.optimize import optimize_tensions
from conftest import ROOT

GAIT = ROOT / "problems" / "harp_gait.yaml"


def _harp(locked):
    return harp_nlp.load_problem(GAIT).with_locked(locked)


def _carrier_outer(p):
    """The outer snake carrying the inner links' weights (§9.2, locked outer), built here: the
    nested links share their frames, so each pair's weight acts at its mass-weighted centre."""
    r, inner = p.robot, p.robot.inner
    L = r.link_length
    com_o = np.array(r.com if r.com is not None else (-L / 2, 0, 0))
    com_i = np.array(inner.com if inner.com is not None else (-L / 2, 0, 0))
    m = r.link_mass + inner.link_mass
    com = (r.link_mass * com_o + inner.link_mass * com_i) / m
    robot = dataclasses.replace(r, inner=None, link_mass=m, com=tuple(com))
    return dataclasses.replace(p, robot=robot, inner_tension=None, locked="outer")


def _payload(p):
    return harp_nlp.solve(p, method="closed-form").payload


def test_locked_outer_equals_the_carrier_problem_and_solve_at_its_tensions():
    p = _harp("outer")
    opt = optimize_tensions(p, tension_min=2, tension_max=35)
    ref = optimize_tensions(_carrier_outer(p), tension_min=2, tension_max=35)
    assert opt.success and ref.success and opt.locked == "outer"
    assert opt.tensions == pytest.approx(ref.tensions, rel=1e-6, abs=1e-6)
    assert opt.payload == pytest.approx(ref.payload, rel=1e-9)
    # the certified payload is solve's of the whole HARP at the optimal tensions
    at = p.with_tensions(opt.tensions)
    assert opt.payload == pytest.approx(_payload(at), rel=1e-9)
    assert opt.payload == pytest.approx(harp_nlp.solve(at).payload, rel=1e-6)
    assert opt.payload >= _payload(p.with_tensions(35.0)) - 1e-9    # beats the box's corner
    # the inner snake's weight matters: the outer snake alone is another optimum
    alone = optimize_tensions(dataclasses.replace(p, robot=dataclasses.replace(p.robot, inner=None),
                                                  inner_tension=None), tension_min=2, tension_max=35)
    assert abs(alone.payload - opt.payload) > 1e-4


def test_locked_inner_maximises_the_central_cable():
    p = _harp("inner")
    opt = optimize_tensions(p, tension_max=60)
    assert opt.success and opt.locked == "inner" and len(opt.tensions) == 1
    T = opt.inner_tension
    assert 0 <= T <= 60 + 1e-9
    assert opt.payload == pytest.approx(_payload(dataclasses.replace(p, inner_tension=T)), rel=1e-9)
    assert opt.payload >= _payload(p) - 1e-9                      # the file's 30 N
    grid = [_payload(dataclasses.replace(p, inner_tension=t)) for t in np.linspace(0, 60, 25)]
    assert max(grid) <= opt.payload * (1 + 1e-6) + 1e-9


def test_locked_inner_least_tension_for_a_requirement_matches_a_bisection():
    p = _harp("inner")
    F = 0.5 * _payload(p)
    opt = optimize_tensions(p, require_payload=F)
    assert opt.success and opt.payload >= F
    holds = lambda t: _payload(dataclasses.replace(p, inner_tension=t)) >= F   # noqa: E731
    lo, hi = 0.0, p.inner_tension
    assert not holds(lo) and holds(hi)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if holds(mid) else (mid, hi)
    assert opt.inner_tension == pytest.approx(hi, rel=1e-4)
    assert holds(opt.inner_tension)


def test_both_locked_is_refused_saying_why(capsys):
    with pytest.raises(ProblemError) as e:
        optimize_tensions(_harp("both"), tension_max=35)
    assert e.value.key == "locked" and "share" in e.value.message
    assert main(["optimize", str(GAIT), "--tension-max", "35"]) == 2           # the file's locked: both
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "harp_gait.yaml: locked:" in err and "not built" in err
    assert main(["optimize", str(GAIT), "--tension-max", "35", "--locked", "both"]) == 2
    assert "--locked" in capsys.readouterr().err


def test_the_cli_names_the_state_and_the_central_cable(capsys):
    jsonschema = pytest.importorskip("jsonschema")
    from harp_nlp.cli.schema import load_schema

    v = jsonschema.Draft202012Validator(load_schema("optimize"))
    assert main(["optimize", str(GAIT), "--locked", "inner", "--tension-max", "60", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    v.validate(doc)
    opt = optimize_tensions(_harp("inner"), tension_max=60)
    assert doc["locked"] == "inner" and doc["tensions"] is None
    assert doc["inner_tension"] == pytest.approx(opt.inner_tension, rel=1e-9)
    assert not v.is_valid({**doc, "tensions": [1.0]}) and not v.is_valid({**doc, "locked": "both"})
    assert main(["optimize", str(GAIT), "--locked", "outer", "--tension-max", "35", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    v.validate(doc)
    assert doc["locked"] == "outer" and len(doc["tensions"]) == 3 and "inner_tension" not in doc
    assert not v.is_valid({**doc, "inner_tension": 1.0})
    assert main(["optimize", str(GAIT), "--locked", "inner", "--tension-max", "60"]) == 0
    out = capsys.readouterr().out
    assert "the inner snake locked" in out and "inner_tension" in out and "central cable optimised" in out
    assert main(["optimize", str(ROOT / "problems" / "straight.yaml"), "--tension-max", "35", "--json"]) == 0
    assert "locked" not in json.loads(capsys.readouterr().out)          # the outer snake alone: as before
