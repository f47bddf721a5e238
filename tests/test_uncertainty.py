"""Payload under uncertainty: the uncertainty block, Monte Carlo on the batch closed form, the
guaranteed payload over a box, and calibration to prediction.

Expected numbers come from independent routes: the weightless straight snake's exact payload
formula, Gauss-Hermite quadrature, the per-problem NLP and closed-form solves, rotation vectors,
and plain sampling of the box.
"""
import json
import math
import subprocess
import sys
import time
from dataclasses import replace

import numpy as np
import pytest
from numpy.polynomial.hermite_e import hermegauss
from scipy.spatial.transform import Rotation
from scipy.special import ndtr, ndtri

import harp_nlp
from conftest import ROOT
from harp_nlp import Problem, ProblemError, Robot, solve_batch, shapes, solve
from harp_nlp.limits import MAX_BATCH_JOINTS, MAX_SAMPLES
from harp_nlp.model.kinematics import joint_rotations
from harp_nlp.model.scenarios import random_feasible_problem
from harp_nlp.model.uncertainty import Spec, Uncertainty
from harp_nlp.studies.uncertainty import draw, evaluate, inputs, perturbed_angles, sample_problems
from test_robustness import refused, run, write

STRAIGHT = ROOT / "problems" / "straight.yaml"
VERTICAL_S = ROOT / "problems" / "vertical_s.yaml"
BASE = "shape: {straight: true}\ntensions: [35, 35, 35]\n"


def block(**specs) -> Uncertainty:
    return Uncertainty(tuple(specs.items()))


# -- the block ----------------------------------------------------------------------------
def test_every_kind_of_block_round_trips(tmp_path):
    unc = block(friction=Spec("normal", 0.58, 0.03), contact_radius=Spec("uniform", 6.2e-3, 6.5e-3),
                ring_radius=Spec("interval", 4.5e-3, 5.5e-3), tendon_radius=Spec("normal", 4.95e-3, 1e-5),
                link_mass=Spec("uniform", 0.0, 2e-3),
                tensions=(Spec("normal", 0.0, 0.02, relative=True), None, Spec("interval", -1.0, 1.0)),
                joint_angles_deg=Spec("normal", 0.0, 0.25))
    p = Problem(robot=Robot(links=4), shape=shapes.arc(4, 2.0), tensions=(30.0, 35.0, 35.0), uncertainty=unc)
    q = harp_nlp.load_problem(p.save(tmp_path / "u.yaml"))
    assert q.uncertainty == p.uncertainty and q.to_dict() == p.to_dict()
    plain = Problem(tensions=(20.0,) * 3)                    # no block: the file has no key
    assert "uncertainty" not in plain.to_dict()
    assert harp_nlp.load_problem(plain.save(tmp_path / "p.yaml")).uncertainty is None


@pytest.mark.parametrize("text, words", [
    ("friction: {lognormal: [0.5, 0.1]}", ["uncertainty.friction.lognormal", "unknown distribution 'lognormal'"]),
    ("friction: {normal: [0.58, -0.03]}", ["uncertainty.friction.normal", "std must be >= 0"]),
    ("friction: {uniform: [0.7, 0.5]}", ["uncertainty.friction.uniform", "lo must be <= hi"]),
    ("tensions: {interval: [2, -2]}", ["uncertainty.tensions.interval", "lo must be <= hi"]),
    ("frction: {normal: [0.5, 0.1]}", ["uncertainty.frction", "unknown parameter", "friction"]),
    ("link_length: {normal: [8e-3, 1e-4]}", ["uncertainty.link_length", "unknown parameter"]),
    ("friction: {normal: [0.5, 0.1], uniform: [0, 1]}", ["uncertainty.friction", "exactly one"]),
    ("friction: {normal: [0.5]}", ["uncertainty.friction.normal", "expected 2 numbers"]),
    ("friction: {normal: [0.5, yes]}", ["uncertainty.friction.normal[1]", "expected a number"]),
    ("friction: 0.5", ["uncertainty.friction", "expected a distribution"]),
    ("friction: {normal: [-0.1, 0.01]}", ["uncertainty.friction.normal", "mean must be > 0"]),
    ("contact_radius: {uniform: [0, 1e-3]}", ["uncertainty.contact_radius.uniform", "lo must be >="]),
    ("link_mass: {normal: [1e-3, 1e-4], relative: true}", ["uncertainty.link_mass.relative", "only for tensions"]),
    ("tensions: {interval: [-40, 1]}", ["uncertainty.tensions.interval", "below 0"]),
    ("tensions: [{normal: [0, 1]}]", ["uncertainty.tensions", "expected 3 specs"]),
    ("tensions: {normal: [0, 1], relative: maybe}", ["uncertainty.tensions.relative", "true or false"]),
    ("joint_angles_deg: {uniform: [-100, 100]}", ["uncertainty.joint_angles_deg.uniform", "tolerance"]),
    ("[1, 2]", ["uncertainty", "expected a mapping"]),
])
def test_bad_blocks_get_one_line_and_exit_2(capsys, tmp_path, text, words):
    f = write(tmp_path, BASE + "uncertainty:\n  " + text + "\n" if not text.startswith("[") else
              BASE + "uncertainty: " + text + "\n")
    refused(*run(capsys, "uncertainty", f), str(f), *words)
    refused(*run(capsys, "solve", f, "--method", "closed-form"), *words)   # the schema, for every command


@pytest.mark.parametrize("argv, words", [
    (["--friction-normal", "0.58,-0.03"], ["--friction-normal", "std must be >= 0"]),
    (["--friction-interval", "0.64,0.52"], ["--friction-interval", "lo must be <= hi"]),
    (["--friction-normal", "0.58"], ["--friction-normal", "2 finite numbers"]),
    (["--param", "magic=normal:0,1"], ["--param", "NAME=KIND:A,B"]),
    (["--param", "friction=gamma:1,1"], ["--param", "NAME=KIND:A,B"]),
    (["--tension-std", "-1"], ["--tension-std", ">= 0"]),
    (["--samples", str(MAX_SAMPLES + 1)], ["--samples", f"<= {MAX_SAMPLES}"]),
    (["--samples", "1"], ["--samples"]),
    (["--load", "-1", "--tension-std", "1"], ["--load", ">= 0"]),
    (["--friction-normal", "0.5,0.1", "--friction-interval", "0.4,0.6"], ["not allowed with"]),
    ([], ["uncertainty", "no uncertain parameters"]),
])
def test_bad_options_get_one_line_and_exit_2(capsys, argv, words):
    start = time.perf_counter()
    refused(*run(capsys, "uncertainty", STRAIGHT, *argv), *words)
    assert time.perf_counter() - start < 3


def test_sizes_beyond_the_limits_are_refused_before_allocating():
    p = Problem(robot=Robot(links=1000), tensions=(35.0,) * 3,
                uncertainty=block(friction=Spec("normal", 0.58, 0.03)))
    start = time.perf_counter()
    with pytest.raises(ProblemError, match=f"more than {MAX_BATCH_JOINTS} joints"):
        harp_nlp.sample_payload(p, samples=MAX_BATCH_JOINTS // 1000 + 1)
    with pytest.raises(ProblemError, match=f"<= {MAX_SAMPLES}"):
        harp_nlp.sample_payload(p, samples=10**12)
    box = replace(p, uncertainty=block(joint_angles_deg=Spec("interval", -0.1, 0.1)))
    with pytest.raises(ProblemError, match="2000 uncertain inputs x 1000 links is beyond the limits"):
        harp_nlp.guarantee_payload(box)
    assert time.perf_counter() - start < 5                  # refused, not attempted


# -- Monte Carlo against exact results ------------------------------------------------------
def weightless_straight(mu: np.ndarray, T: float = 35.0, links: int = 5) -> np.ndarray:
    """README "The paper reproduced": without weight the straight snake's base joint slips at
    F = mu r_o sum(T) / sqrt((1 + mu^2) l^2 - mu^2 r_o^2), l = n L."""
    r = Robot(links=links)
    l, ro = r.links * r.link_length, r.contact_radius
    return mu * ro * 3 * T / np.sqrt((1 + mu**2) * l**2 - mu**2 * ro**2)


def test_the_distribution_of_the_weightless_straight_snake_is_exact():
    """Payload F(mu) is increasing, so its quantiles are F(mu's quantiles); its mean and std are
    Gauss-Hermite integrals. The estimates must lie within 4 of their own standard errors."""
    p = Problem(robot=Robot(links=5), tensions=(35.0,) * 3, gravity=(0.0, 0.0, 0.0),
                uncertainty=block(friction=Spec("normal", 0.58, 0.03)))
    assert solve(replace(p, uncertainty=None), "closed-form").payload == pytest.approx(
        weightless_straight(np.array(0.58)), rel=1e-12)
    load = 7.7                                         # near the median: P(holds) far from 0 and 1
    lo, hi = 0.3, 0.9                                  # F^-1(load) by bisection on the formula
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if weightless_straight(np.array(mid)) < load else (lo, mid)
    d = harp_nlp.sample_payload(p, samples=20_000, seed=3, require_payload=load)
    for k in ("5", "50", "95"):
        exact = weightless_straight(0.58 + 0.03 * ndtri(int(k) / 100))
        assert abs(d.quantiles[k] - exact) <= 4 * d.quantiles_se[k], k
    x, w = hermegauss(40)
    F = weightless_straight(0.58 + 0.03 * x)
    mean = (w @ F) / w.sum()
    std = math.sqrt((w @ (F - mean) ** 2) / w.sum())
    assert abs(d.mean - mean) <= 4 * d.mean_se and abs(d.std - std) <= 4 * d.std_se
    assert 0 < d.quantiles_se["50"] < 0.02 * d.std
    exact = 1 - ndtr((lo - 0.58) / 0.03)               # P(F(mu) >= load) = P(mu >= F^-1(load))
    assert 0.2 < exact < 0.8 and abs(d.probability_holds - exact) <= 4 * d.probability_holds_se


def test_standard_errors_match_the_spread_over_seeds():
    """The reported Monte Carlo errors are what independent repetitions show (within 40 %)."""
    p = Problem(robot=Robot(links=3), shape=shapes.arc(3, 4.0), tensions=(20.0,) * 3,
                uncertainty=block(friction=Spec("normal", 0.58, 0.05), tensions=Spec("normal", 0.0, 2.0)))
    runs = [harp_nlp.sample_payload(p, samples=400, seed=s) for s in range(40)]
    for stat, se in (("mean", "mean_se"), ("std", "std_se")):
        spread = np.std([getattr(r, stat) for r in runs], ddof=1)
        assert 0.6 < np.mean([getattr(r, se) for r in runs]) / spread < 1.4, stat
    for k in ("5", "50", "95"):
        spread = np.std([r.quantiles[k] for r in runs], ddof=1)
        assert 0.6 < np.mean([r.quantiles_se[k] for r in runs]) / spread < 1.6, k


def test_samples_are_the_problems_the_nlp_solves():
    """Every kind of parameter at once: the batch payloads of the draws equal the NLP's on the
    same draws built as Problems (an independent solver on the per-problem path)."""
    p = harp_nlp.load_problem(VERTICAL_S)
    unc = block(friction=Spec("normal", 0.58, 0.03), contact_radius=Spec("uniform", 6.0e-3, 6.6e-3),
                ring_radius=Spec("uniform", 4e-3, 6e-3), link_mass=Spec("normal", 1e-3, 2e-4),
                tensions=(Spec("normal", 0.0, 0.03, relative=True), Spec("interval", -1.0, 1.0), None),
                joint_angles_deg=Spec("normal", 0.0, 0.3))
    d = harp_nlp.sample_payload(replace(p, uncertainty=unc), samples=200, seed=5)
    ins = inputs(p, unc)
    assert len(ins) == 4 + 2 + 2 * p.robot.links and d.input_names == [x.name for x in ins]
    probs = sample_problems(p, d.inputs[:6], ins)
    for q, expect in zip(probs, d.payloads[:6]):
        assert solve(q, "nlp").payload == pytest.approx(expect, abs=1e-6)
    # weakest-link frequencies are those of per-problem closed-form solves of all the draws
    tally: dict = {}
    for q in sample_problems(p, d.inputs, ins):
        r = solve(q, "closed-form")
        tally[(r.weakest_link, r.binding)] = tally.get((r.weakest_link, r.binding), 0) + 1
    assert {(w["link"], w["binding"]): round(w["fraction"] * 200) for w in d.weakest_link_fractions} == tally
    assert len(tally) > 1 and sum(w["fraction"] for w in d.weakest_link_fractions) == pytest.approx(1.0)


def test_joint_angle_errors_add_rotation_vectors():
    """joint i rotates by phi about (0, cos theta, sin theta) (eq. 4); an error (dy, dz) adds to
    that rotation vector: the perturbed joint rotation is exp([0, by, bz]^)."""
    rng = np.random.default_rng(0)
    p = Problem(robot=Robot(links=5), shape=shapes.Shape(rng.uniform(-0.1, 0.1, 5), rng.uniform(-3, 3, 5)),
                tensions=(20.0,) * 3)
    err = rng.normal(0, 2.0, (4, 10))
    phi, theta = perturbed_angles(p, err)
    e = np.deg2rad(err).reshape(4, 5, 2)
    vec = np.stack([np.zeros((4, 5)), p.shape.phi * np.cos(p.shape.theta) + e[..., 0],
                    p.shape.phi * np.sin(p.shape.theta) + e[..., 1]], axis=-1)
    np.testing.assert_allclose(joint_rotations(phi, theta), Rotation.from_rotvec(vec.reshape(-1, 3))
                               .as_matrix().reshape(4, 5, 3, 3), atol=1e-14)
    limited = replace(p, robot=replace(p.robot, max_bend_deg=6.0))
    assert np.degrees(perturbed_angles(limited, err)[0]).max() <= 6.0 + 1e-12 < np.degrees(phi).max()


def test_truncated_normals_stay_in_range_and_say_how_much_was_cut():
    p = Problem(tensions=(1.0, 35.0, 35.0), uncertainty=block(
        link_mass=Spec("normal", 1e-3, 1e-3), tensions=Spec("normal", 0.0, 1.0)))
    ins = inputs(p)
    X = draw(ins, 50_000, np.random.default_rng(0))
    assert X.min(axis=0)[0] >= 0 and X[:, 1].min() >= 0
    assert ins[0].truncated == pytest.approx(ndtr(-1.0)) and ins[1].truncated == pytest.approx(ndtr(-1.0))
    # a truncated normal: the mean of N(1, 1) given > 0 is 1 + phi(1)/Phi(1)
    pdf = math.exp(-0.5) / math.sqrt(2 * math.pi)
    assert X[:, 1].mean() == pytest.approx(1 + pdf / ndtr(1.0), abs=0.02)
    d = harp_nlp.sample_payload(p, samples=1000)
    assert d.truncated["link_mass"] == pytest.approx(ndtr(-1.0))


def test_the_parameter_that_matters_most():
    p = harp_nlp.load_problem(STRAIGHT)
    friction = harp_nlp.sample_payload(p, 4000, uncertainty=block(
        friction=Spec("normal", 0.58, 0.03), tensions=Spec("normal", 0.0, 0.01)))
    tensions = harp_nlp.sample_payload(p, 4000, uncertainty=block(
        friction=Spec("normal", 0.58, 0.0005), tensions=Spec("normal", 0.0, 3.0)))
    assert friction.most_important == "friction" and tensions.most_important == "tensions"
    assert friction.importance[0]["share"] > 0.95 and tensions.importance[0]["share"] > 0.9
    sp = tensions.importance[0]["spearman"]                 # slackening the bottom tendon helps
    assert sp["T1"] < 0 < sp["T2"] and sp["T3"] > 0


def test_same_seed_same_output_and_the_json_keys(capsys):
    argv = ["uncertainty", STRAIGHT, "--friction-normal", "0.58,0.03", "--tension-std", "1",
            "--samples", "2000", "--load", "1.8", "--json"]
    def numbers(text):                                      # all but the header's time_s
        return {k: v for k, v in json.loads(text).items() if k != "time_s"}
    code, out, _ = run(capsys, *argv, "--seed", "7")
    assert code == 0
    assert numbers(run(capsys, *argv, "--seed", "7")[1]) == numbers(out)
    assert numbers(run(capsys, *argv, "--seed", "8")[1]) != numbers(out)
    d = json.loads(out)
    assert d["samples"] == 2000 and set(d["quantiles"]) == {"5", "50", "95"}
    assert d["quantiles"]["5"] < d["quantiles"]["50"] < d["quantiles"]["95"]
    assert 0 < d["probability_holds"] < 1 and d["std"] > 0 and d["mean"] > 0
    assert d["weakest_link_fractions"] == [{"link": 1, "binding": "force slip", "fraction": 1.0}]
    assert d["guaranteed"] is None                          # a normal has no box
    code, text, _ = run(capsys, *argv[:-1], "--seed", "7")
    assert code == 0 and f"{d['mean']:.4f}" in text and "holds 1.8 N" in text


# -- the guaranteed payload ------------------------------------------------------------------
def box_samples(p: Problem, unc: Uncertainty, count: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Payloads of ``count`` uniform samples of the box and of its vertices (the vertices last)."""
    ins = inputs(p, unc)
    lo, hi = np.array([x.range for x in ins]).T
    d = len(ins)
    X = lo + (hi - lo) * np.random.default_rng(seed).random((count, d))
    V = lo + (hi - lo) * ((np.arange(2**d)[:, None] >> np.arange(d)) & 1)
    return evaluate(p, ins, np.vstack([X, V]))["payload"], np.vstack([X, V])


def test_the_guaranteed_payload_is_the_least_over_the_box_at_a_vertex():
    """Straight snake (10 links), friction [0.52, 0.64] and every tension 35 +- 1 N: never above
    20,000 samples of the box, and within 1e-6 N of their minimum, which lies at a vertex."""
    p = Problem(robot=Robot(links=10), tensions=(35.0,) * 3)
    unc = block(friction=Spec("interval", 0.52, 0.64), tensions=Spec("interval", -1.0, 1.0))
    g = harp_nlp.guarantee_payload(p, unc)
    P, X = box_samples(p, unc, 20_000, seed=11)
    assert g.payload <= P[:20_000].min() + 1e-12
    assert int(np.argmin(P)) >= 20_000                        # the minimum is a vertex
    assert abs(g.payload - P.min()) <= 1e-6
    assert g.at_bound == {"friction": "lo", "T1": "hi", "T2": "lo", "T3": "lo"}
    q, = sample_problems(p, np.array([list(g.parameters.values())]), inputs(p, unc))
    assert solve(q, "nlp").payload == pytest.approx(g.payload, abs=1e-6)   # certified independently
    assert g.fixed_by_monotonicity == ["friction"]


def test_the_guaranteed_payload_of_a_curved_snake_with_many_parameters():
    """An 8-link vertical S over contact radius, link mass, tensions and joint angles (21
    inputs): never above 20,000 samples, and the certificate agrees with the NLP."""
    p = Problem(robot=Robot(links=8), shape=shapes.s_curve(8, 4.0), tensions=(35.0,) * 3)
    unc = block(contact_radius=Spec("interval", 6.1e-3, 6.6e-3), link_mass=Spec("interval", 0.5e-3, 2e-3),
                tensions=Spec("interval", -2.0, 2.0), joint_angles_deg=Spec("interval", -0.2, 0.2),
                ring_radius=Spec("uniform", 4e-3, 6e-3))
    g = harp_nlp.guarantee_payload(p, unc)
    ins = inputs(p, unc)
    lo, hi = np.array([x.range for x in ins]).T
    X = lo + (hi - lo) * np.random.default_rng(2).random((20_000, len(ins)))
    sampled = evaluate(p, ins, X)["payload"].min()
    assert g.payload <= sampled and g.payload <= g.sampled_minimum
    q, = sample_problems(p, np.array([list(g.parameters.values())]), ins)
    assert solve(q, "nlp").payload == pytest.approx(g.payload, abs=1e-6)
    assert all(lo[j] <= v <= hi[j] for j, v in enumerate(g.parameters.values()))


def test_a_normal_has_no_box():
    p = replace(harp_nlp.load_problem(STRAIGHT), uncertainty=block(friction=Spec("normal", 0.58, 0.03)))
    with pytest.raises(ProblemError, match="uncertainty.friction: a normal distribution has no bounded range"):
        harp_nlp.guarantee_payload(p)


@pytest.mark.parametrize("field", ["friction", "ring_radius"])
def test_the_payload_never_decreases_with_friction_or_ring_radius(field):
    """README's proof: the contact state of a wrench does not depend on mu_f or r_c, and every
    no-slip condition relaxes as they grow. Checked on 300 random feasible snakes."""
    rng = np.random.default_rng(4)
    probs = [random_feasible_problem(rng, links=8, tendons=3) for _ in range(300)]
    stack = lambda f: np.array([f(p) for p in probs])  # noqa: E731
    fields = ("link_length", "tendon_radius", "channel_length", "contact_radius", "ring_radius",
              "friction", "link_mass", "tendon_angles_deg")
    params = {k: stack(lambda p: getattr(p.robot, k)) for k in fields}
    params["com"] = stack(lambda p: p.robot.center_of_mass)
    args = (Robot(links=8), stack(lambda p: p.shape.phi), stack(lambda p: p.shape.theta),
            stack(lambda p: p.tensions), stack(lambda p: p.load_direction), stack(lambda p: p.gravity),
            stack(lambda p: p.load_point))
    a = solve_batch(*args, params=params)["payload"]
    assert a[0] == pytest.approx(solve(probs[0], "closed-form").payload, rel=1e-12)
    for scale in (1.02, 1.5):
        b = solve_batch(*args, params={**params, field: params[field] * scale})["payload"]
        both = np.isfinite(a) & np.isfinite(b)
        assert np.all(b[both] >= a[both] * (1 - 1e-9) - 1e-12) and not np.any(np.isinf(a) & np.isfinite(b))
        if field == "friction":
            assert np.mean(b > a * (1 + 1e-6)) > 0.5            # and it does grow, mostly


# -- calibration to prediction ----------------------------------------------------------------
def test_calibrate_json_becomes_the_friction_distribution(capsys, tmp_path):
    rows = (ROOT / "examples" / "measurements.csv").read_text().splitlines()
    data = write(tmp_path, "\n".join([rows[0]] + [r.replace("../problems", str(ROOT / "problems"))
                                                  for r in rows[1:] if "straight.yaml" in r]) + "\n", "m.csv")
    code, out, _ = run(capsys, "calibrate", data, "--json")
    assert code == 0
    calib = json.loads(out)
    f = tmp_path / "calib.json"
    f.write_text(out)
    code, out, _ = run(capsys, "uncertainty", STRAIGHT, "--friction-from", f, "--samples", "4000", "--json")
    d = json.loads(out)
    assert code == 0 and d["uncertainty"]["friction"] == {"normal": [calib["friction"], calib["friction_std"]]}
    assert d["calibration"]["rms"] == calib["rms"] and d["noise_std"] == calib["rms"]
    mu = calib["friction"] + calib["friction_std"] * ndtri(np.array([0.05, 0.5, 0.95]))
    p = harp_nlp.load_problem(STRAIGHT)
    for k, m in zip(("5", "50", "95"), mu):          # payload increasing in mu: quantiles map through
        assert d["quantiles"][k] == pytest.approx(solve(replace(p, robot=replace(p.robot, friction=m)),
                                                        "closed-form").payload, abs=4 * d["quantiles_se"][k] + 1e-9)
    width = d["predictive"]["95"] - d["predictive"]["5"]
    assert width == pytest.approx(2 * 1.6449 * math.hypot(calib["rms"], d["std"]), rel=0.05)


@pytest.mark.parametrize("text, words", [
    ("not json", ["not JSON"]),
    ("[1, 2]", ["expected a JSON object"]),
    ('{"friction": 0.55}', ["friction_std", "missing"]),
    ('{"friction": 0.55, "friction_std": -0.1}', ["friction_std", ">= 0"]),
    ('{"friction": "high", "friction_std": 0.1}', ["friction", "expected a number"]),
])
def test_bad_calibration_files_get_one_line(capsys, tmp_path, text, words):
    f = write(tmp_path, text, "calib.json")
    refused(*run(capsys, "uncertainty", STRAIGHT, "--friction-from", f), str(f), *words)


def test_the_figure_is_written(capsys, tmp_path):
    png = tmp_path / "dist.png"
    code, out, _ = run(capsys, "uncertainty", VERTICAL_S, "--friction-normal", "0.58,0.03",
                       "--param", "joint_angles_deg=normal:0,0.3", "--samples", "500", "--plot", png)
    assert code == 0 and png.stat().st_size > 10_000 and "weakest" in out


def test_the_new_names_load_no_scipy_dask_or_pyarrow_on_import():
    code = ("import sys, harp_nlp; f = (harp_nlp.sample_payload, harp_nlp.guarantee_payload, "
            "harp_nlp.run_study); print(sorted(m for m in ('scipy', 'dask', 'distributed', 'pyarrow') "
            "if m in sys.modules), all(n in harp_nlp.__all__ for n in "
            "('sample_payload', 'guarantee_payload', 'run_study')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert out.stdout.split() == ["[]", "True"], out.stderr
