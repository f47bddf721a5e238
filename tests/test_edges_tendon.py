"""Regression tests of issue 22, sections A, B and F (first item): tendon friction at its edges.

A: mu_t is bounded (limits.MAX_TENDON_FRICTION) and so is the capstan exponent mu_t W_{k,i}
(limits.MAX_CAPSTAN_EXPONENT), refused before exp is taken, in Python and in the C library.
Each test fails on main (3e725e4).
"""
import json
import os
import shutil
import subprocess
import sys
import warnings
from dataclasses import replace

import numpy as np
import pytest

import harp_nlp
from harp_nlp import ProblemError, Robot
from harp_nlp import solve_batch
from harp_nlp.cli.main import main
from harp_nlp.limits import MAX_CAPSTAN_EXPONENT, MAX_TENDON_FRICTION
from harp_nlp.model.wrench import wraps_of
from harp_nlp.solvers import kernel
from conftest import ROOT

VERTICAL_S = ROOT / "problems" / "vertical_s.yaml"


def vertical_s(mu: float, bend_deg: float = 3.0, state: str = "pulled") -> harp_nlp.Problem:
    p = harp_nlp.load_problem(VERTICAL_S)
    shape = harp_nlp.shapes.s_curve(p.robot.links, bend_deg=bend_deg, direction_deg=0, split=10)
    return replace(p, robot=replace(p.robot, tendon_friction=mu), shape=shape, tendon_state=state)


def write(path, problem: harp_nlp.Problem):
    problem.save(path)
    return str(path)


# -- A: mu_t has an upper bound ------------------------------------------------------------------
@pytest.mark.parametrize("mu", [2.5, 100.0, 1e6, 1e12])
def test_tendon_friction_beyond_its_bound_is_refused_by_the_api_files_and_batches(mu, tmp_path, capsys):
    # on main: accepted up to 1e12; solve at 100 printed a LinAlgError traceback, study at 1e6 gave 0 N
    with pytest.raises(ProblemError) as e:
        Robot(tendon_friction=mu)
    assert e.value.key == "robot.tendon_friction" and f"<= {MAX_TENDON_FRICTION:g}" in str(e.value)
    f = tmp_path / "p.yaml"
    f.write_text(VERTICAL_S.read_text().replace("robot: {}", f"robot: {{tendon_friction: {mu}}}")
                 + "tendon_state: released\n")
    assert main(["solve", str(f)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(f) in err[0] and "robot.tendon_friction" in err[0]
    robot = Robot()
    zero = np.zeros((2, robot.links))
    with pytest.raises(ProblemError) as e:
        solve_batch(robot, zero, zero, [35.0] * 3, [0, 0, -1.0], params={"tendon_friction": [0.1, mu]},
                      tendon_state="worst")
    assert e.value.key == "params.tendon_friction[1]"


def test_the_bound_itself_is_accepted_and_finite_where_the_exponent_is_within_its_limit():
    p = vertical_s(MAX_TENDON_FRICTION, 3.0, "released")        # mu_t W = 2 x 5.98 rad = 12
    W = wraps_of(p.robot, p.shape.phi, p.shape.theta)
    assert 10 < MAX_TENDON_FRICTION * W.max() < MAX_CAPSTAN_EXPONENT
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        r = harp_nlp.solve(p, "closed-form")
        # the capstan law at the exponent's largest: the last segment carries T e^{mu_t W}
        T = np.array([link.tendon_tensions for link in r.links])
        assert np.isfinite(T).all()
        assert T[-1] == pytest.approx(35.0 * np.exp(MAX_TENDON_FRICTION * W[-1]), rel=1e-12)
        for state in harp_nlp.TENDON_STATES:
            q = replace(p, tendon_state=state)
            c = harp_nlp.solve(q, "closed-form")
            out = solve_batch(q.robot, q.shape.phi[None], q.shape.theta[None], q.tensions, q.load_direction,
                                tendon_state=state)
            assert np.isfinite(c.payload) and out["payload"][0] == pytest.approx(c.payload, rel=1e-9)


# -- A: the capstan exponent mu_t W is bounded, refused before exp ---------------------------------
@pytest.mark.parametrize("state", ["pulled", "released", "worst"])
def test_a_capstan_exponent_beyond_the_limit_is_refused_by_every_path_without_warnings(state, tmp_path, capsys,
                                                                                      monkeypatch):
    p = vertical_s(MAX_TENDON_FRICTION, 6.0, state)               # mu_t W = 2 x 12.06 rad = 24
    W = wraps_of(p.robot, p.shape.phi, p.shape.theta)
    assert MAX_TENDON_FRICTION * W.max() > MAX_CAPSTAN_EXPONENT
    args = (p.robot, p.shape.phi[None], p.shape.theta[None], p.tensions, p.load_direction)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        for method in ("closed-form", "nlp"):
            with pytest.raises(ProblemError, match="capstan exponent") as e:
                harp_nlp.solve(p, method)
            assert e.value.key == "robot.tendon_friction"
        with pytest.raises(ProblemError, match="capstan exponent"):             # one snake, in C
            solve_batch(*args, tendon_state=state)
        with pytest.raises(ProblemError, match="capstan exponent"):             # a batch, in C
            solve_batch(p.robot, np.tile(p.shape.phi, (3, 1)), np.tile(p.shape.theta, (3, 1)), p.tensions,
                          p.load_direction, params={"tendon_friction": [0.1, 0.2, 2.0]}, tendon_state=state)
        with monkeypatch.context() as m:                                        # numpy alone
            m.setattr(kernel, "_lib", None)
            with pytest.raises(ProblemError, match="capstan exponent"):
                solve_batch(*args, tendon_state=state)
    f = write(tmp_path / "p.yaml", p)
    assert main(["solve", f, "--method", "closed-form"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f in err[0] and "robot.tendon_friction" in err[0] and "capstan" in err[0]


def test_no_command_prints_a_runtime_warning_at_large_tendon_friction(tmp_path):
    # on main, at mu_t = 1e6: 12 RuntimeWarning lines in worst, a payload of 0 with exit 0 in study
    ok = write(tmp_path / "ok.yaml", vertical_s(MAX_TENDON_FRICTION, 3.0, "worst"))
    bad = write(tmp_path / "bad.yaml", vertical_s(MAX_TENDON_FRICTION, 6.0, "worst"))
    study = tmp_path / "study.yaml"
    study.write_text(f"name: mu\nproblem: {ok}\nvary:\n  robot.tendon_friction: [0.1, 2.0]\n"
                     "  tendon_state: [pulled, released, worst]\ndesign: grid\n")
    runs = [(["solve", ok, "--method", "closed-form"], 0), (["solve", ok, "--tendon-state", "released"], 0),
            (["study", str(study), "--out", str(tmp_path / "s.csv")], 0), (["solve", bad], 2),
            (["tension-sweep", bad, "--levels", "5,35,3"], 2)]
    for argv, code in runs:
        out = subprocess.run([sys.executable, "-W", "error::RuntimeWarning", "-m", "harp_nlp", *argv],
                             capture_output=True, text=True, timeout=300, cwd=tmp_path)
        assert out.returncode == code, (argv, out.stderr[-2000:])
        assert "Warning" not in out.stderr and "Traceback" not in out.stderr, (argv, out.stderr[-2000:])
        if code == 2:
            assert len(out.stderr.strip().splitlines()) == 1
    rows = (tmp_path / "s.csv").read_text().splitlines()[1:]
    assert len(rows) == 6 and all("nan" not in r for r in rows)


C_PROGRAM = r"""
#include <math.h>
#include <stdio.h>
#include "harp_payload.h"
int main(void)
{
    double phi[20], theta[20] = {0}, T[3] = {35, 35, 35}, per[20], tt[60];
    for (double bend = 3; bend <= 6; bend += 3)
        for (double mut = 2.0; mut <= 100.0; mut *= 50.0)
            for (int state = 0; state < 3; state++) {
                harp_robot r; harp_robot_default(&r, 20, 3);
                harp_load l; harp_load_default(&l);
                r.tendon_friction = mut;
                l.tendon_state = state;
                for (int i = 0; i < 20; i++) phi[i] = (i < 10 ? 1 : -1) * bend * 3.14159265358979323846 / 180;
                for (int i = 0; i < 20; i++) per[i] = -7.0;
                for (int i = 0; i < 60; i++) tt[i] = -7.0;
                harp_result out = {-7.0, -7, -7, per, tt};
                int rc = harp_payload(&r, &l, phi, theta, T, &out), same = out.payload == -7.0
                    && out.weakest_link == -7 && out.binding == -7, finite = 1;
                for (int i = 0; i < 20; i++) { same &= per[i] == -7.0; finite &= isfinite(per[i]) || per[i] > 0; }
                for (int i = 0; i < 60; i++) { same &= tt[i] == -7.0; finite &= isfinite(tt[i]); }
                printf("%g %g %d %d %d %d %.17g\n", bend, mut, state, rc, same, finite, tt[57]);
            }
    printf("%d %d %d\n", HARP_ECAPSTAN, HARP_ENUMERIC, HARP_ETENDON_FRICTION);
    return 0;
}
"""


def test_the_c_library_refuses_the_bound_and_the_exponent_leaving_out_as_it_was(tmp_path):
    # on main: mu_t = 100 returned HARP_ENUMERIC, 120 rc 0 with infinite tendon_tensions
    cc = os.environ.get("CC", "cc")
    if shutil.which(cc.split()[0]) is None:
        pytest.skip(f"no C compiler ({cc})")
    inc = harp_nlp.c_include()
    (tmp_path / "t.c").write_text(C_PROGRAM)
    build = subprocess.run([cc, "-std=c99", "-O2", "-Wall", "-Werror", f"-I{inc}", str(tmp_path / "t.c"),
                            os.path.join(inc, "harp_payload.c"), "-lm", "-o", str(tmp_path / "t")],
                           capture_output=True, text=True, timeout=120)
    assert build.returncode == 0, build.stderr
    lines = subprocess.run([str(tmp_path / "t")], capture_output=True, text=True, timeout=60).stdout.splitlines()
    capstan, numeric, friction = (int(x) for x in lines[-1].split())
    assert capstan not in (0, numeric) and capstan < 0 and friction < 0
    seen = {}
    for line in lines[:-1]:
        bend, mut, state, rc, same, finite, t_last = line.split()
        seen[float(bend), float(mut), int(state)] = (int(rc), int(same), int(finite), float(t_last))
    for state in range(3):
        rc, same, finite, t_last = seen[3.0, 2.0, state]            # mu_t W = 12: within the limit
        assert rc == 0 and finite and not same
        if state == 1:                                               # released: the capstan law
            p = vertical_s(2.0, 3.0, "released")
            W = wraps_of(p.robot, p.shape.phi, p.shape.theta)
            assert t_last == pytest.approx(35 * np.exp(2.0 * W[-1, 0]), rel=1e-9)
        assert seen[6.0, 2.0, state][:2] == (capstan, 1)             # mu_t W = 24: refused, out untouched
        assert seen[3.0, 100.0, state][:2] == (friction, 1)          # mu_t beyond 2


# -- B: the worst state inside the programs costs one wrench set, not one per vertex ----------------
def with_tendons(problem: harp_nlp.Problem, K: int, mu: float = 0.05) -> harp_nlp.Problem:
    angles = tuple(float(a) for a in np.arange(K) * 360.0 / K - 90.0)
    robot = replace(problem.robot, tendon_angles_deg=angles, tendon_friction=mu)
    return replace(problem, robot=robot, tensions=(35.0,) * K, tendon_state="worst")


def test_the_worst_tension_program_holds_the_searched_minimiser_not_every_vertex():
    # on main: 2K + 2 = 130 cases per joint for 64 tendons (past 120 s and 1.37 GB)
    from harp_nlp.studies.optimize import tension_basis

    p = with_tendons(harp_nlp.load_problem(VERTICAL_S), 64)
    U = np.array([[0, 0, -1.0], [0, 1.0, 0]])
    basis = tension_basis(p, U)
    assert len(basis["cases"]) <= len(U) + 2                    # the two far corners, then the minimisers
    # each case is the box search's minimiser: at the problem's tensions it is the worst wrench
    for d, u in enumerate(U):
        q = replace(p, load_direction=tuple(u))
        w = harp_nlp.solvers.solve.problem_wrenches(q)
        A_F, A_M = basis["cases"][2 + d]
        T = np.asarray(q.tensions)
        F0 = np.einsum("k,kni->ni", T, A_F) + basis["G_F"]
        M0 = np.einsum("k,kni->ni", T, A_M) + basis["G_M"]
        assert np.allclose(F0, w.F0, rtol=1e-12, atol=1e-12) and np.allclose(M0, w.M0, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("K", [3, 16])
def test_optimize_in_the_worst_state_is_certified_and_below_pulled(K):
    p = with_tendons(harp_nlp.load_problem(VERTICAL_S), K)
    best = harp_nlp.optimize_tensions(p, 0.0, 35.0)
    assert best.success
    worst = harp_nlp.solve(p.with_tensions(best.tensions), "closed-form").payload
    assert best.payload == worst
    start = harp_nlp.solve(p, "closed-form").payload            # equal tensions: a feasible point
    assert worst >= start * (1 - 1e-6)
    pulled = harp_nlp.optimize_tensions(replace(p, tendon_state="pulled"), 0.0, 35.0)
    assert worst <= pulled.payload * (1 + 1e-6)                  # the worst case holds less
    need = harp_nlp.optimize_tensions(p, 0.0, require_payload=0.5 * worst)
    assert need.success
    assert harp_nlp.solve(p.with_tensions(need.tensions), "closed-form").payload >= 0.5 * worst


def test_a_worst_plan_program_is_the_size_of_a_pulled_one():
    # on main: 8 wrench sets per joint (2^K vertices), 8x the constraints (168 s, 1.94 GB, failed)
    from harp_nlp.planning import plan as planning

    from harp_nlp.planning.deploy import depth_problem

    p = depth_problem(vertical_s(0.05, 3.0, "worst"), 6)
    sizes = {}
    for state in ("pulled", "worst"):
        q = replace(p, tendon_state=state)
        spec = planning._Spec.check(q, (0.045, 0, -0.01), None, 1e-6, None, None, None, [], None, False)
        _, prog, _ = planning._Planner(spec.key(), harp_nlp.Options()).nlp((0.0, 0.5, 1.0))
        sizes[state] = prog.bounds()["lbg"].size
    assert sizes["worst"] == sizes["pulled"]


def test_the_worst_state_is_refused_up_front_where_its_programs_have_no_bound(tmp_path, capsys):
    # on main: plan --deployable passed 7.45 GB at 120 s, deploy --require-payload 70 s to past 120 s,
    # optimize with 64 tendons past 120 s and 1.37 GB
    p = vertical_s(0.1, 3.0, "worst")
    with pytest.raises(ProblemError) as e:
        harp_nlp.plan_shape(p, (0.15, 0, -0.05), deployable=True)
    assert e.value.key == "tendon_state"
    with pytest.raises(ProblemError) as e:
        harp_nlp.plan_deployment(p, require_payload=1.0)
    assert e.value.key == "tendon_state"
    with pytest.raises(ProblemError) as e:
        harp_nlp.optimize_tensions(with_tendons(p, 17), 0.0, 35.0)
    assert e.value.key == "tendon_state" and "16 tendons" in str(e.value)
    f = write(tmp_path / "p.yaml", p)
    for argv in (["plan", f, "--target", "0.15,0,-0.05", "--deployable"], ["deploy", f, "--require-payload", "1"],
                 ["optimize", write(tmp_path / "k.yaml", with_tendons(p, 64)), "--tension-max", "35"]):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "tendon-state" in err[0].replace("_", "-"), err
    # the pulled state is not refused: the deployment still runs
    assert harp_nlp.plan_deployment(replace(p, tendon_state="pulled"), require_payload=1.0).depths


def test_a_worst_plan_is_certified_by_the_full_box_search():
    p = vertical_s(0.02, 3.0, "worst")
    plan = harp_nlp.plan_shape(p, (0.15, 0, -0.05))
    again = harp_nlp.solve(plan.problem, "closed-form")
    assert plan.payload == pytest.approx(again.payload, rel=1e-12) and again.payload > 0
    assert again.payload <= harp_nlp.solve(replace(plan.problem, tendon_state="pulled"), "closed-form").payload
    assert plan.tip_error < 1e-6


def test_the_sweep_method_is_refused_beyond_its_joints_before_any_solve(capsys):
    # on main: tension-sweep --method sweep with 100 levels and validate --method sweep ran past 120 s
    from harp_nlp.limits import MAX_SWEEP_JOINTS

    levels = ",".join(f"{5 + 0.5 * i:g}" for i in range(100))
    data = ROOT / "examples" / "measurements.csv"
    for argv in (["tension-sweep", str(VERTICAL_S), "--levels", levels, "--method", "sweep"],
                 ["validate", str(data), "--method", "sweep"]):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and f"more than {MAX_SWEEP_JOINTS}" in err[0] and "sweep" in err[0], err
    assert 100 * 20 > MAX_SWEEP_JOINTS                    # the 100 levels of 20 links


def test_every_command_that_takes_the_sweep_refuses_it_beyond_its_joints(tmp_path, capsys):
    """solve, plot, bench and ros2 bound the sweep as tension-sweep and validate do (the limits
    table's row): a 201-link snake by the sweep (about 30 s, and 1,000 links several minutes)
    is refused in one line before any solve, and plot writes no figure."""
    from harp_nlp.limits import MAX_SWEEP_JOINTS

    links = MAX_SWEEP_JOINTS + 1
    big = tmp_path / "big.yaml"
    big.write_text(f"robot: {{links: {links}}}\nshape: {{arc: {{bend_deg: 0.5, direction_deg: 0}}}}\n"
                   "tensions: [35, 35, 35]\n")
    figure = tmp_path / "big.png"
    for argv in (["solve", str(big), "--method", "sweep"], ["plot", str(big), "--method", "sweep", "--plot", str(figure)],
                 ["bench", str(big), "--startup", "0", "--batch", "0", "--memory", "0"],
                 ["ros2", str(big), "--method", "sweep"]):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and f"{links} joints for the sweep method, more than {MAX_SWEEP_JOINTS}" in err[0], err
        assert err[0].startswith(f"harp-nlp {argv[0]}: error: --method"), err
    assert not figure.exists()
    assert main(["solve", str(big), "--method", "closed-form"]) == 0          # the other methods take it
    capsys.readouterr()
