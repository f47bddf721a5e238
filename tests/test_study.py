"""Design studies: the study file, its scenarios, and runs in this process and on a real Dask
LocalCluster (one for the module): equal rows, a killed worker, an interrupted run resumed."""
import json
import os
import signal
import sys
import time

import numpy as np
import pytest

import harp_nlp
from conftest import ROOT
from harp_nlp import solve
from harp_nlp.limits import MAX_STUDY_SCENARIOS
from harp_nlp.studies.design import load_study
from harp_nlp.studies.study import TARGET_SECONDS, auto_chunk, chunk_size, read_results, run_study
from test_robustness import refused, run, write

PROBLEMS = ROOT / "problems"
GRID = f"""problem: {PROBLEMS / 'straight.yaml'}
vary:
  robot.contact_radius: {{range: [5.0e-3, 8.0e-3], steps: 7}}
  robot.friction: [0.4, 0.5, 0.58, 0.7]
  tensions: {{range: [5, 35], steps: 7}}
design: grid
"""
#: Every kind of key: a shape argument, a direction list, per-tendon tensions, a robot field.
MIXED = f"""problem: {PROBLEMS / 'vertical_s.yaml'}
vary:
  shape.s_curve.bend_deg: [1, 3]
  load.direction: [[0, 0, -1], [0, 1, 0], [-1, 0, 0]]
  T1: {{range: [20, 35], steps: 3}}
  robot.link_mass: [0, 2.0e-3]
"""


@pytest.fixture(scope="module")
def client():
    """One real LocalCluster of 2 single-threaded worker processes for the module."""
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def rows(path):
    r = read_results(path)
    return {k: v.tolist() for k, v in r.items()}


# -- the study file -------------------------------------------------------------------------
def test_scenarios_are_the_problems_the_solvers_solve(tmp_path):
    """Each row equals a per-problem closed-form solve of that scenario built by hand."""
    f = write(tmp_path, MIXED, "study.yaml")
    out = tmp_path / "r.csv"
    run_study(f, out, chunk=5)
    r = read_results(out)
    assert list(r) == ["shape.s_curve.bend_deg", "load.direction", "T1", "robot.link_mass", "payload",
                       "weakest_link", "binding"]
    assert len(r["payload"]) == 2 * 3 * 3 * 2
    base = harp_nlp.load_problem(PROBLEMS / "vertical_s.yaml")
    from dataclasses import replace
    for i in (0, 7, 20, 35):
        p = replace(base, robot=replace(base.robot, link_mass=float(r["robot.link_mass"][i])),
                    shape=harp_nlp.shapes.s_curve(20, float(r["shape.s_curve.bend_deg"][i]), 0.0, 10),
                    tensions=(float(r["T1"][i]), 35.0, 35.0), load_direction=tuple(r["load.direction"][i]))
        res = solve(p, "closed-form")
        assert r["payload"][i] == (np.inf if res.payload is None else pytest.approx(res.payload, rel=1e-12))
        assert r["weakest_link"][i] == (res.weakest_link or 0) and r["binding"][i] == (res.binding or "")
    study = load_study(f)                                   # the same scenarios as Problems
    assert [solve(q, "closed-form").payload for q in study.problems(6, 9)] == pytest.approx(r["payload"][6:9], rel=1e-12)
    # the first key varies slowest, as a grid is read
    assert r["shape.s_curve.bend_deg"][:18].tolist() == [1.0] * 18 and r["robot.link_mass"][:2].tolist() == [0, 2e-3]


def test_formats_and_chunkings_give_the_same_rows(tmp_path):
    f = write(tmp_path, GRID, "study.yaml")
    a = run_study(f, tmp_path / "a.parquet", chunk=50)
    b = run_study(f, tmp_path / "b.csv", chunk=7)
    assert (a.chunks, b.chunks, a.scenarios) == (4, 28, 196)
    assert rows(tmp_path / "a.parquet") == rows(tmp_path / "b.csv")
    mem = run_study(f, chunk=30).columns                    # no out: rows in memory
    assert {k: v.tolist() for k, v in mem.items()} == rows(tmp_path / "a.parquet")
    assert not (tmp_path / "a.parquet.parts").exists()
    manifest = json.loads((tmp_path / "a.parquet.study.json").read_text())
    assert manifest["complete"] and manifest["chunk"] == 50 and manifest["scenarios"] == 196


def test_a_random_design_is_seeded_and_independent_of_chunking(tmp_path):
    text = GRID.replace("design: grid", "design: {random: 300, seed: 4}").replace(
        "{range: [5.0e-3, 8.0e-3], steps: 7}", "{range: [5.0e-3, 8.0e-3]}")
    f = write(tmp_path, text, "study.yaml")
    a = run_study(f, chunk=1000).columns
    b = run_study(f, chunk=13).columns
    assert all(np.array_equal(a[k], b[k]) for k in a)
    assert a["robot.contact_radius"].min() >= 5e-3 and a["robot.contact_radius"].max() <= 8e-3
    assert len(np.unique(a["robot.contact_radius"])) == 300   # a continuous range
    assert set(a["robot.friction"]) == {0.4, 0.5, 0.58, 0.7}
    assert set(a["tensions"]) <= set(np.linspace(5, 35, 7))   # steps: drawn from the grid's values
    other = run_study(write(tmp_path, text.replace("seed: 4", "seed: 5"), "s5.yaml"), chunk=1000).columns
    assert not np.array_equal(a["robot.friction"], other["robot.friction"])


@pytest.mark.parametrize("text, words", [
    (GRID.replace("problem:", "problme:"), ["problme", "did you mean 'problem'"]),
    ("vary: {robot.friction: [0.5]}\n", ["problem: missing"]),
    (GRID.replace("straight.yaml", "missing.yaml"), ["problem", "no base problem file", "missing.yaml"]),
    (GRID.replace("robot.friction", "robot.frction"), ["vary.robot.frction", "cannot vary", "robot.friction"]),
    (GRID.replace("robot.friction", "robot.links"), ["vary.robot.links", "shares the base problem's links"]),
    (GRID.replace("robot.friction", "T4"), ["vary.T4", "3 tendons"]),
    (GRID.replace("[5, 35], steps: 7", "[35, 5], steps: 7"), ["vary.tensions.range", "lo must be <= hi"]),
    (GRID.replace("steps: 7}\n  robot", "steps: 0}\n  robot"), ["vary.robot.contact_radius.steps", ">= 1"]),
    (GRID.replace("steps: 7}\n  robot", "steps: 2.5}\n  robot"), ["vary.robot.contact_radius.steps", "whole number"]),
    (GRID.replace("steps: 7}\n  robot", "step: 7}\n  robot"), ["vary.robot.contact_radius.step", "unknown key"]),
    (GRID.replace(", steps: 7}\n  robot", "}\n  robot"), ["vary.robot.contact_radius", "a grid needs steps"]),
    (GRID.replace("0.4, 0.5", "-0.4, 0.5"), ["vary.robot.friction", "-0.4", "must be > 0"]),
    (GRID.replace("0.4, 0.5", "0.4, high"), ["vary.robot.friction[1]", "expected a number"]),
    (GRID.replace("[0.4, 0.5, 0.58, 0.7]", "[]"), ["vary.robot.friction", "at least one value"]),
    (GRID.replace("design: grid", "design: {random: -5}"), ["design.random", ">= 1"]),
    (GRID.replace("design: grid", "design: latin"), ["design", "'grid' or {random: N"]),
    (GRID.replace("design: grid", "  T1: [1, 2]\ndesign: grid"), ["vary.tensions", "not both"]),
    (GRID.replace("robot.friction: [0.4, 0.5, 0.58, 0.7]", "robot.channel_length: [5e-3, 9e-3]"),
     ["vary.robot.channel_length", "below link_length"]),
    (GRID.replace("steps: 7}\n  robot", "steps: 100000}\n  robot").replace("[5, 35], steps: 7", "[5, 35], steps: 100000"),
     ["vary", f"more than {MAX_STUDY_SCENARIOS}"]),
    (GRID.replace("robot.friction: [0.4, 0.5, 0.58, 0.7]", "shape.arc.bend_deg: [1, 2]"),
     ["vary.shape.arc.bend_deg", "not arc"]),
    (GRID.replace("robot.friction: [0.4, 0.5, 0.58, 0.7]", "load.direction: [[0, 0, 0]]"),
     ["vary.load.direction[0]", "zero vector"]),
    (GRID.replace("robot.friction: [0.4, 0.5, 0.58, 0.7]", "shape: [{straight: true}, {arc: {}}]"),
     ["vary.shape[1].arc.bend_deg", "missing"]),
    ("vary: [1, 2]\nproblem: x.yaml\n", ["no base problem file"]),
    ("- a\n- b\n", ["expected a mapping"]),
])
def test_bad_study_files_get_one_line_and_exit_2(capsys, tmp_path, text, words):
    f = write(tmp_path, text, "study.yaml")
    start = time.perf_counter()
    refused(*run(capsys, "study", f, "--out", tmp_path / "r.csv"), str(f), *words)
    assert time.perf_counter() - start < 2 and not (tmp_path / "r.csv").exists()


@pytest.mark.parametrize("argv, words", [
    (["--out", "r.txt"], ["--out", ".parquet or .csv"]),
    (["--workers", "0"], ["--workers", ">= 1"]),
    (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], ["not allowed with"]),
    (["--chunk", "0"], ["--chunk"]),
    (["--plot", "map.png", "--map", "tensions,nothing"], ["--map", "expected X,Y"]),
])
def test_bad_options_get_one_line_and_exit_2(capsys, tmp_path, monkeypatch, argv, words):
    monkeypatch.chdir(tmp_path)
    f = write(tmp_path, GRID, "study.yaml")
    if "--out" not in argv:
        argv = ["--out", "r.csv", *argv]
    refused(*run(capsys, "study", f, *argv), *words)


def test_parquet_without_pyarrow_says_which_extra(capsys, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    code, out, err = run(capsys, "study", write(tmp_path, GRID, "s.yaml"), "--out", tmp_path / "r.parquet")
    assert code == 1 and "pip install '.[parquet]'" in err and len(err.strip().splitlines()) == 1


def test_chunks_are_sized_for_the_target():
    assert chunk_size(1e-4) == 5000 and chunk_size(1.0) == 1 and chunk_size(1e-4) * 1e-4 >= 0.1
    ticks = iter([0.0, 0.256])                              # the pilot's 512 scenarios take 0.256 s
    study = load_study(ROOT / "examples" / "study_straight.yaml")
    assert auto_chunk(study, timer=lambda: next(ticks)) == chunk_size(0.256 / min(512, study.scenarios))
    assert TARGET_SECONDS >= 0.1
    big = load_study(ROOT / "examples" / "study_design_1e6.yaml")      # 10^6 scenarios
    fake = lambda: (lambda t=iter([0.0, 512e-4]): lambda: next(t))()  # noqa: E731  1e-4 s each
    assert auto_chunk(big, timer=fake()) == 5000                       # 0.5 s
    assert auto_chunk(big, workers=100, timer=fake()) == 2500          # 4 chunks a worker
    assert auto_chunk(big, workers=1000, timer=fake()) == 1000         # 1 a worker: >= 0.1 s each
    assert auto_chunk(big, workers=30, timer=fake()) == 5000           # enough chunks already


# -- runs: in process, on the cluster, interrupted, a worker killed ---------------------------
def test_two_workers_equal_this_process_row_for_row(tmp_path, client):
    f = write(tmp_path, MIXED, "study.yaml")
    here = run_study(f, tmp_path / "here.parquet", chunk=5)
    there = run_study(f, tmp_path / "there.parquet", chunk=4, client=client)
    assert there.workers == 2 and there.computed == there.chunks == 9 and here.workers is None
    assert rows(tmp_path / "here.parquet") == rows(tmp_path / "there.parquet")


def test_a_worker_killed_mid_run_and_every_row_exactly_once(tmp_path, client):
    f = write(tmp_path, GRID.replace("steps: 7}\n  robot", "steps: 70}\n  robot"), "study.yaml")   # 1960
    pids = client.run(os.getpid)
    killed = []

    def kill_one(index, done, total):
        if not killed:
            victim = sorted(pids.values())[0]
            os.kill(victim, signal.SIGKILL)
            killed.append(victim)

    r = run_study(f, tmp_path / "k.parquet", chunk=40, client=client, on_chunk=kill_one)
    assert killed and r.chunks == 49 and r.computed == 49
    got = rows(tmp_path / "k.parquet")
    keys = list(zip(got["robot.contact_radius"], got["robot.friction"], got["tensions"]))
    assert len(keys) == 1960 == len(set(keys))             # every scenario, exactly once
    assert got == rows_in_process(f, tmp_path)
    client.wait_for_workers(2, timeout=60)                  # the nanny restarted it
    assert killed[0] not in client.run(os.getpid).values()


def rows_in_process(f, tmp_path):
    run_study(f, tmp_path / "ref.parquet", chunk=200)
    return rows(tmp_path / "ref.parquet")


def test_an_interrupted_study_resumes(capsys, tmp_path, client):
    f = write(tmp_path, GRID, "study.yaml")
    out = tmp_path / "r.csv"

    def stop(index, done, total):
        if done == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_study(f, out, chunk=10, on_chunk=stop)
    assert not out.exists() and len(list((tmp_path / "r.csv.parts").glob("chunk-*.csv"))) == 3
    with pytest.raises(KeyboardInterrupt):                  # on the cluster, stopped again
        run_study(f, out, client=client, on_chunk=lambda i, done, total: stop(i, done - 4, total))
    finished = len(list((tmp_path / "r.csv.parts").glob("chunk-*.csv")))
    assert finished >= 6
    r = run_study(f, out)                                   # the earlier chunk size is kept
    assert (r.chunk, r.chunks, r.skipped, r.computed) == (10, 20, finished, 20 - finished)
    assert rows(out) == rows(run_study(f, tmp_path / "all.csv", chunk=64).out)
    again = run_study(f, out)                               # complete: nothing to do
    assert (again.computed, again.skipped) == (0, 20)
    # a changed study may not reuse the chunks: --fresh discards them
    with pytest.raises(KeyboardInterrupt):
        run_study(f, out, chunk=10, on_chunk=stop, fresh=True)
    g = write(tmp_path, GRID.replace("0.7]", "0.75]"), "changed.yaml")
    refused(*run(capsys, "study", g, "--out", out), "--out", "another study", "--fresh")
    refused(*run(capsys, "study", f, "--out", out, "--chunk", "11"), "--chunk 10")
    code, text, _ = run(capsys, "study", g, "--out", out, "--fresh")
    assert code == 0 and "196 scenarios" in text


def test_the_command_on_a_scheduler_address_with_a_payload_map(capsys, tmp_path, client):
    f = write(tmp_path, GRID, "study.yaml")
    png = tmp_path / "map.png"
    code, out, err = run(capsys, "study", f, "--out", tmp_path / "r.parquet", "--scheduler",
                         client.scheduler.address, "--chunk", "50", "--plot", png, "--json")
    d = json.loads(out)
    assert code == 0 and d["workers"] == 2 and d["scenarios"] == 196 and d["computed"] == 4
    assert d["columns"] == ["robot.contact_radius", "robot.friction", "tensions", "payload", "weakest_link", "binding"]
    assert d["summary"]["bounded"] == 196 and png.stat().st_size > 10_000
