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
