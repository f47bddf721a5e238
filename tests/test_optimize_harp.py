"""optimize on a whole HARP (docs/model.md §9.2): locked outer against the carrier problem built
here from the model's words, locked inner against solve and a bisection over inner_tension, locked
both against solve(both) at its tensions, the box's corners and the scaled file tensions; and the
--locked audit of every command that solves a problem."""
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


def _both_at(p, T, Ti, method="nlp"):
    """solve with both snakes locked at outer tensions T and central cable Ti."""
    at = dataclasses.replace(p.with_tensions(list(T)), inner_tension=float(Ti), locked="both")
    return harp_nlp.solve(at, method=method).payload


def test_both_locked_maximises_every_cable_and_reports_solve_at_its_tensions():
    p = _harp("both")
    opt = optimize_tensions(p, tension_max=35)
    assert opt.success and opt.locked == "both" and len(opt.tensions) == 3
    T, Ti = np.array(opt.tensions), opt.inner_tension
    assert (T >= -1e-12).all() and (T <= 35 + 1e-9).all() and 0 <= Ti <= 35 + 1e-9
    # the reported payload is solve(both)'s at the reported tensions, and the closed-form search agrees
    assert opt.payload == pytest.approx(_both_at(p, T, Ti), rel=1e-12)
    assert opt.payload == pytest.approx(_both_at(p, T, Ti, "closed-form"), rel=1e-5)
    assert opt.total_tension == pytest.approx(T.sum() + Ti, rel=1e-12)
    # at least the file's tensions' and the locked-outer optimum's, evaluated with both locked
    assert opt.payload >= harp_nlp.solve(p).payload
    outer = optimize_tensions(_harp("outer"), tension_max=35)
    assert outer.success
    assert opt.payload >= _both_at(p, outer.tensions, p.inner_tension) > outer.payload
    # and every corner of the tension box (outer cables and central cable at 0 or 35 N)
    corners = [_both_at(p, c[:3], c[3]) for c in np.array(np.meshgrid(*[[0.0, 35.0]] * 4)).reshape(4, -1).T]
    assert max(q for q in corners if q is not None) <= opt.payload * (1 + 1e-6)
    # the program is reported as solved, its own load next to the certified one
    assert opt.extra["start"] == "program" and opt.nlp_payload == pytest.approx(opt.payload, rel=1e-5)


def test_both_locked_least_total_tension_beats_scaling_the_files_tensions():
    p = _harp("both")
    F = 1.2 * harp_nlp.solve(p).payload
    opt = optimize_tensions(p, require_payload=F)
    assert opt.success and opt.payload >= F
    assert opt.payload == pytest.approx(_both_at(p, opt.tensions, opt.inner_tension), rel=1e-12)
    # the file's cables scaled along themselves (bisection on the factor) need at least this total
    T0 = np.r_[p.tensions, p.inner_tension]
    holds = lambda c: (_both_at(p, c * T0[:3], c * T0[3]) or np.inf) >= F   # noqa: E731
    lo, hi = 1.0, 4.0
    assert not holds(lo) and holds(hi)
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if holds(mid) else (mid, hi)
    assert opt.total_tension <= hi * T0.sum()


def test_both_locked_falls_back_to_a_certified_start_when_the_program_fails(monkeypatch):
    import harp_nlp.studies.optimize_both as ob

    real = ob._program

    def failing(*a, **k):
        T, load, stats = real(*a, **k)
        return T * 0.5, 1e6, {**stats, "success": False, "return_status": "Restoration_Failed"}

    monkeypatch.setattr(ob, "_program", failing)
    p = _harp("both")
    opt = optimize_tensions(p, tension_max=35)
    assert opt.success and opt.extra["start"] in ("start", "locked outer's optimum")
    assert opt.nlp_payload is None and opt.payload < 1e6
    assert opt.payload == pytest.approx(_both_at(p, opt.tensions, opt.inner_tension), rel=1e-12)
    assert opt.payload >= harp_nlp.solve(p).payload


def test_both_locked_on_the_cli(capsys):
    jsonschema = pytest.importorskip("jsonschema")
    from harp_nlp.cli.schema import load_schema

    v = jsonschema.Draft202012Validator(load_schema("optimize"))
    assert main(["optimize", str(GAIT), "--tension-max", "35", "--json"]) == 0      # the file's locked: both
    doc = json.loads(capsys.readouterr().out)
    v.validate(doc)
    opt = optimize_tensions(_harp("both"), tension_max=35)
    assert doc["locked"] == "both" and doc["payload"] == pytest.approx(opt.payload, rel=1e-12)
    assert doc["inner_tension"] == pytest.approx(opt.inner_tension, rel=1e-12) and len(doc["tensions"]) == 3
    assert not v.is_valid({**doc, "inner_tension": None}) and not v.is_valid({**doc, "tensions": None})
    assert main(["optimize", str(GAIT), "--tension-max", "35", "--require-payload", "1"]) == 0
    out = capsys.readouterr().out
    assert "both snakes locked" in out and "inner_tension" in out and "certified by solve" in out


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


#: the commands that solve a problem file and take --locked (issue 24); the rest say in their help
#: why it does not apply (every command of `harp-nlp --help` is in one of the two)
LOCKED = {"solve", "plot", "optimize", "tension-sweep", "envelope", "plan", "uncertainty", "ros2"}
EXPLAINED = {"deploy": "outer snake alone", "gait": "every state", "bench": "does not apply",
             "validate": "problem file's state", "calibrate": "problem file's state",
             "study": "base problem's locked", "view": "state selector"}


def _commands():
    from harp_nlp.cli.main import _parser

    action = next(a for a in _parser()._actions if a.__class__.__name__ == "_SubParsersAction")
    return action.choices


def test_every_command_that_solves_a_problem_takes_locked_or_says_why_not():
    commands = _commands()
    assert set(commands) == LOCKED | set(EXPLAINED) | {"schema"}
    for name in LOCKED:
        opts = {o for a in commands[name]._actions for o in a.option_strings}
        assert "--locked" in opts, name
    for name, why in EXPLAINED.items():
        opts = {o for a in commands[name]._actions for o in a.option_strings}
        assert "--locked" not in opts and why in " ".join(commands[name].description.split()), name


@pytest.mark.parametrize("name,extra", [
    ("solve", ["--method", "closed-form"]), ("plot", []), ("optimize", ["--tension-max", "35"]),
    ("tension-sweep", ["--levels", "10", "--method", "closed-form"]), ("envelope", ["--sphere", "4"]),
    ("plan", ["--target", "0.15,0,-0.05"]), ("uncertainty", ["--tension-std", "1"]), ("ros2", [])])
def test_locked_inner_without_an_inner_snake_is_one_line_exit_2(name, extra, capsys, tmp_path):
    if name == "plot":
        extra = ["--plot", str(tmp_path / "x.png")]
    argv = [name, str(ROOT / "problems" / "straight.yaml"), *extra, "--locked", "inner"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--locked" in err and "robot.inner" in err, err


def test_locked_on_ros2_reaches_the_node_problem(monkeypatch):
    """ros2's --locked sets the problem the node solves (the ROS extra need not be installed:
    the node is stopped where it would start)."""
    import harp_nlp.cli.ros2 as cli_ros2
    from harp_nlp import ros

    seen = []
    real = cli_ros2.with_locked
    monkeypatch.setattr(cli_ros2, "with_locked", lambda p, a, f: seen.append(real(p, a, f)) or seen[-1])
    monkeypatch.setattr(ros, "why_unavailable", lambda: "stopped by the test")
    assert main(["ros2", str(GAIT), "--locked", "inner"]) == 2
    assert [p.locked for p in seen] == ["inner"] and harp_nlp.load_problem(GAIT).locked == "both"


def test_both_locked_is_bounded_before_the_program_is_built(monkeypatch):
    import harp_nlp.studies.optimize_both as ob
    from harp_nlp import limits

    assert ob.MAX_BOTH_TENSION_JOINTS == limits.MAX_BOTH_TENSION_JOINTS
    built = []
    monkeypatch.setattr(ob, "_program", lambda *a, **k: built.append(1))
    monkeypatch.setattr(ob, "MAX_BOTH_TENSION_JOINTS", 39)          # 20 links x 2 directions = 40
    with pytest.raises(ProblemError) as e:
        optimize_tensions(_harp("both"), tension_max=35, directions=[[0, 0, -1], [1, 0, 0]])
    assert e.value.key == "direction" and "20 x 2" in e.value.message and not built
    monkeypatch.setattr(ob, "MAX_BOTH_TENSION_LINKS", 19)
    with pytest.raises(ProblemError) as e:
        optimize_tensions(_harp("both"), tension_max=35)
    assert e.value.key == "robot.links" and "got 20" in e.value.message and not built
