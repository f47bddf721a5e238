"""Start-up: casadi (and scipy, matplotlib) are imported only by what needs them.

Each check runs in a fresh interpreter, since this one has imported everything already.
"""
import json
import subprocess
import sys

import pytest

import harp_nlp

from conftest import ROOT

HEAVY = ("casadi", "scipy", "matplotlib")
STRAIGHT = str(ROOT / "problems" / "straight.yaml")


def _fresh(code: str) -> dict:
    """Run ``code`` in a new interpreter; it prints one JSON object as its last line."""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                         cwd=ROOT)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


LOADED = f"[m for m in {HEAVY!r} if m in sys.modules]"


def test_import_and_a_closed_form_solve_skip_casadi_scipy_matplotlib():
    d = _fresh(f"""
import json, sys
import harp_nlp
before = {LOADED}
r = harp_nlp.solve(harp_nlp.load_problem({STRAIGHT!r}), method="closed-form")
many = harp_nlp.solve_many([harp_nlp.load_problem({STRAIGHT!r})] * 3, method="closed-form")
print(json.dumps({{"before": before, "after": {LOADED}, "payload": r.payload,
                  "many": [m.payload for m in many]}}))
""")
    assert d["before"] == [] and d["after"] == []
    exact = harp_nlp.solve(harp_nlp.load_problem(STRAIGHT), method="closed-form").payload
    assert d["payload"] == exact and d["many"] == [exact] * 3


def test_the_closed_form_command_skips_casadi():
    d = _fresh(f"""
import contextlib, io, json, sys
from harp_nlp.cli.main import main
with contextlib.redirect_stdout(io.StringIO()) as out:
    code = main(["solve", {STRAIGHT!r}, "--method", "closed-form", "--json"])
print(json.dumps({{"code": code, "payload": json.loads(out.getvalue())["payload"], "after": {LOADED}}}))
""")
    assert d["code"] == 0 and d["after"] == [] and d["payload"] > 0


def test_the_nlp_imports_casadi_when_it_builds():
    d = _fresh(f"""
import json, sys
import harp_nlp
from harp_nlp.solvers import nlp
mid = "casadi" in sys.modules
r = harp_nlp.solve(harp_nlp.load_problem({STRAIGHT!r}))
print(json.dumps({{"mid": mid, "after": "casadi" in sys.modules, "payload": r.payload}}))
""")
    assert d == {"mid": False, "after": True,
                 "payload": pytest.approx(harp_nlp.solve(harp_nlp.load_problem(STRAIGHT)).payload, abs=1e-9)}


def test_lazy_names_resolve_and_are_listed():
    d = _fresh("""
import json, sys
import harp_nlp
lazy = "harp_nlp.studies.optimize" in sys.modules
f = harp_nlp.optimize_tensions
print(json.dumps({"lazy_before": lazy, "module": f.__module__, "casadi": "casadi" in sys.modules,
                  "listed": sorted(set(harp_nlp.__all__) - set(dir(harp_nlp)))}))
""")
    assert d == {"lazy_before": False, "module": "harp_nlp.studies.optimize", "casadi": True, "listed": []}
    from harp_nlp.studies.optimize import TensionOptimum, optimize_tensions
    assert harp_nlp.optimize_tensions is optimize_tensions and harp_nlp.TensionOptimum is TensionOptimum
    for name in harp_nlp.__all__:
        assert getattr(harp_nlp, name) is not None
    with pytest.raises(AttributeError, match="no attribute 'optimise_tensions'"):
        harp_nlp.optimise_tensions


def test_bench_startup_times_fresh_processes_and_names_the_install(capsys):
    from harp_nlp.cli.main import main

    assert main(["bench", STRAIGHT, "--methods", "closed-form", "--repeat", "1", "--batch", "0",
                 "--many", "0", "--startup", "1", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    st = d["startup"]
    assert st["runs"] == 1 and st["heavy_imports"] == []
    assert st["install"]["kind"] in ("editable", "non-editable", "not installed")
    assert st["install"]["location"].endswith("harp_nlp")
    assert 0 < st["import_min_s"] <= st["import_median_s"]
    assert 0 < st["closed_form_cli_min_s"] <= st["closed_form_cli_median_s"]
    assert st["commands"]["closed_form_cli"].endswith("straight.yaml --method closed-form")
    t = d["targets"]["closed_form_cli_s"]
    assert t["value"] == st["closed_form_cli_median_s"] and t["met"] == (t["value"] <= 0.25)
