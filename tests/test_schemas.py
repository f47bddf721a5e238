"""Every command's --json validates against its shipped JSON Schema (harp_nlp/schemas/CMD.json,
``harp-nlp schema CMD``), on the shipped problems, measurements and studies.

The runs are small (few samples, levels and directions) and in-process; the outputs are
produced once per module.
"""
from __future__ import annotations

import contextlib
import io
import json
import re
from pathlib import Path

import pytest

jsonschema = pytest.importorskip("jsonschema")

from harp_nlp import __version__
from harp_nlp.cli.common import SCHEMA_VERSIONS, wrap_json
from harp_nlp.cli.main import main
from harp_nlp.cli.schema import load_schema

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "problems").glob("*.yaml"))
STUDIES = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "examples").glob("study_*.yaml"))
DATA = "examples/measurements.csv"
TENDON_DATA = "examples/measurements_tendon_friction.csv"
SMALL = "{small}"      #: a 3-link snake at 5 N written by run_json (the sweep is slow on 20 links)

#: (command, argv after the command): each command on the shipped inputs, kept small.
CASES = [
    *[("solve", [f, "--method", "closed-form"]) for f in PROBLEMS],
    ("solve", ["problems/straight.yaml", "--sensitivities"]),
    ("solve", ["problems/nonplanar.yaml", "--method", "bisection", "--sensitivities"]),
    ("solve", ["problems/straight.yaml", "--method", "closed-form", "--tensions", "0,0,0"]),
    ("solve", ["problems/resting_on_tissue.yaml", "--require-payload", "2.2"]),
    ("solve", ["problems/resting_on_tissue.yaml", "--require-payload", "9"]),      # none exist
    ("optimize", ["problems/straight.yaml", "--tension-max", "35"]),
    ("optimize", ["problems/vertical_s.yaml", "--require-payload", "1", "--tension-max", "35",
                  "--direction", "0,0,-1", "--direction", "1,0,0"]),
    ("tension-sweep", ["problems/straight.yaml", "problems/vertical_s.yaml", "--levels", "5,20",
                       "--offsets", "0,5,5", "--method", "closed-form"]),
    ("tension-sweep", ["problems/nonplanar.yaml", "--levels", "10", "--method", "closed-form"]),
    ("envelope", ["problems/straight.yaml", "--plane", "x-z", "--points", "8", "--compare-tensions", "20"]),
    ("envelope", ["problems/vertical_s.yaml", "--sphere", "12"]),
    ("plan", ["problems/straight.yaml", "--target", "0.15,0,-0.05"]),
    ("deploy", ["problems/straight.yaml"]),
    ("gait", ["problems/harp_gait.yaml"]),
    ("deploy", ["problems/vertical_s.yaml", "--require-payload", "1.5", "--tension-max", "35"]),
    ("validate", [DATA, "--method", "closed-form"]),
    ("calibrate", [DATA]),                           # its rows of straight.yaml (run_json)
    ("uncertainty", ["problems/straight.yaml", "--tension-std", "1", "--samples", "200",
                     "--require-payload", "1.8"]),
    ("uncertainty", ["problems/vertical_s.yaml", "--param", "friction=interval:0.5,0.6", "--samples", "100"]),
    ("bench", ["problems/straight.yaml", "--repeat", "1", "--sweep-repeat", "1", "--methods", "closed-form",
               "--batch", "0", "--many", "1", "--stacks", "1", "--many-repeat", "1", "--startup", "0"]),
    ("bench", ["problems/straight.yaml", "--repeat", "1", "--sweep-repeat", "1", "--methods", "closed-form",
               "--batch", "50", "--memory", "20", "--many", "0", "--startup", "0"]),   # batch, C library, memory
    ("bench", ["problems/resting_on_tissue.yaml", "problems/straight.yaml", "--repeat", "4", "--sweep-repeat", "1",
               "--methods", "closed-form", "--batch", "0", "--many", "0", "--startup", "0"]),   # the contacts row
    *[("study", [f]) for f in STUDIES],
    # every method, and every option that adds or changes keys (issue 22 E)
    ("solve", [SMALL, "--method", "sweep"]),                         # the sweep's lm_solves, restarts
    ("solve", ["problems/vertical_s.yaml", "--method", "closed-form", "--tendon-state", "worst",
               "--sensitivities"]),                                  # d_tendon_friction null
    ("solve", ["problems/vertical_s.yaml", "--tendon-state", "released", "--sensitivities"]),
    ("bench", [SMALL, "--repeat", "1", "--sweep-repeat", "1", "--methods", "closed-form,sweep,nlp,nlp+warm",
               "--batch", "0", "--many", "0", "--startup", "1", "--tendon-friction", "0.1"]),
    ("calibrate", [TENDON_DATA, "--fit-tendon-friction"]),           # tendon_friction(_std), correlation
    ("validate", [DATA, "--method", "bisection"]),
    ("optimize", ["problems/straight.yaml", "--budget", "100"]),
    ("optimize", ["problems/straight.yaml", "--require-payload", "1", "--minimize", "max"]),
    ("optimize", ["problems/vertical_s.yaml", "--tension-max", "35", "--tendon-state", "released"]),
    ("optimize", ["problems/harp_gait.yaml", "--tension-max", "35", "--locked", "outer"]),   # locked
    ("optimize", ["problems/harp_gait.yaml", "--require-payload", "0.1", "--locked", "inner"]),  # inner_tension
    ("tension-sweep", ["problems/straight.yaml", "--levels", "10", "--method", "bisection"]),
    ("tension-sweep", ["problems/vertical_s.yaml", "--levels", "10,20", "--method", "closed-form",
                       "--tendon-state", "worst"]),
    ("envelope", ["problems/vertical_s.yaml", "--sphere", "6", "--tendon-state", "released"]),
    ("plan", ["problems/straight.yaml", "--target", "0.15,0,-0.05", "--require-payload", "1"]),
    ("deploy", ["problems/vertical_s.yaml", "--tendon-state", "released"]),
    ("uncertainty", ["problems/straight.yaml", "--friction-interval", "0.52,0.64"]),
]


def _small_study(path: str, tmp: Path) -> str:
    """A study file as shipped, with its sizes cut (steps 2, random designs of 50), so that the
    shipped 10^6-scenario design is validated in well under a second."""
    text = (ROOT / path).read_text()
    text = re.sub(r"steps: \d+", "steps: 2", text)
    text = re.sub(r"random: \d+", "random: 50", text)
    text = re.sub(r"sphere: \d+", "sphere: 4", text)
    text = re.sub(r"problem: (\S+)", lambda m: f"problem: {(ROOT / path).parent / m.group(1)}", text)
    out = tmp / Path(path).name
    out.write_text(text)
    return str(out)


def _few_measurements(path: str, tmp: Path, configurations=("straight",)) -> str:
    """The shipped measurements of the straight snake only (a fit of 21 rows, not 120), or of
    other ``configurations`` (a fit of mu_t needs a bent one)."""
    lines = (ROOT / path).read_text().splitlines()
    rows = [l.replace("../", f"{(ROOT / path).parent.parent}/", 1) for l in lines[1:]
            if any(f"/{c}.yaml" in l for c in configurations)]
    out = tmp / f"{Path(path).stem}_{'_'.join(configurations)}.csv"
    out.write_text("\n".join([lines[0], *rows]) + "\n")
    return str(out)


def run_json(command: str, argv: list[str], tmp: Path) -> dict:
    if command in ("calibrate", "validate") and (command == "calibrate" or "bisection" in argv):
        bent = ("straight", "vertical_s") if "--fit-tendon-friction" in argv else ("straight",)
        argv = [_few_measurements(argv[0], tmp, bent), *argv[1:]]
    if SMALL in argv:
        small = tmp / "small.yaml"
        text = (ROOT / "problems" / "straight.yaml").read_text().replace("robot: {}", "robot: {links: 3}")
        small.write_text(text.replace("tensions: [35, 35, 35]", "tensions: [5, 5, 5]"))   # a short sweep
        argv = [str(small) if a == SMALL else a for a in argv]
    if command == "study":
        argv = [_small_study(argv[0], tmp), "--out", str(tmp / (Path(argv[0]).stem + ".csv")), "--fresh"]
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
        code = main([command, *argv, "--json"])
    assert code == 0, (command, argv)
    return json.loads(out.getvalue())


@pytest.fixture(scope="module")
def outputs(tmp_path_factory, monkeypatch_module):
    tmp = tmp_path_factory.mktemp("json")
    return [(c, a, run_json(c, a, tmp)) for c, a in CASES]


@pytest.fixture(scope="module")
def monkeypatch_module():
    mp = pytest.MonkeyPatch()
    mp.chdir(ROOT)
    yield mp
    mp.undo()


def test_every_command_with_json_has_a_case_and_a_schema():
    assert {c for c, _ in CASES} == set(SCHEMA_VERSIONS)
    for command in SCHEMA_VERSIONS:
        schema = load_schema(command)
        jsonschema.Draft202012Validator.check_schema(schema)
        assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
        assert schema["properties"]["schema"]["const"] == f"harp-nlp/{command}/{SCHEMA_VERSIONS[command]}"
        assert schema["additionalProperties"] is False
        assert {"schema", "name", "file", "time_s", "harp_nlp_version"} <= set(schema["required"])


def test_every_json_output_validates_against_its_schema(outputs):
    for command, argv, doc in outputs:
        validator = jsonschema.Draft202012Validator(load_schema(command))
        errors = [f"{'/'.join(map(str, e.absolute_path))}: {e.message}" for e in validator.iter_errors(doc)]
        assert not errors, (command, argv, errors[:5])


def test_every_json_output_carries_the_header(outputs):
    for command, argv, doc in outputs:
        assert list(doc)[:5] == ["schema", "name", "file", "time_s", "harp_nlp_version"]
        assert doc["schema"] == f"harp-nlp/{command}/1" and doc["harp_nlp_version"] == __version__
        assert doc["time_s"] >= 0
        if command not in ("bench", "tension-sweep", "validate", "calibrate") or len(doc.get("files", [1])) == 1:
            assert doc["file"] is not None
        if command in ("solve", "optimize", "plan", "deploy", "envelope", "uncertainty") and argv[0] != SMALL:
            assert doc["name"] and doc["file"] == argv[0]


def test_the_schemas_catch_drift(outputs):
    """A renamed key, a key of the wrong type and an unknown key are each refused: the schemas
    are strict where the object is ours."""
    for command, _, doc in outputs[:1] + [o for o in outputs if o[0] == "uncertainty"][:1]:
        v = jsonschema.Draft202012Validator(load_schema(command))
        assert v.is_valid(doc)
        assert not v.is_valid({**doc, "seconds": 1.0})                       # unknown key
        assert not v.is_valid({k: x for k, x in doc.items() if k != "time_s"})  # missing key
        assert not v.is_valid({**doc, "time_s": "1 s"})                      # wrong type
        assert not v.is_valid({**doc, "schema": "harp-nlp/other/1"})
    solve = next(d for c, _, d in outputs if c == "solve")
    v = jsonschema.Draft202012Validator(load_schema("solve"))
    link = {**solve["links"][0], "payload_N": 1.0}
    assert not v.is_valid({**solve, "links": [link]})


def test_one_key_one_meaning_across_commands(outputs):
    """time is time_s everywhere (never ``seconds``); weakest_links is a per-direction list
    (optimize, envelope: beside payloads), weakest_link one link number; the histograms are
    weakest_link_fractions (uncertainty) and weakest_link_counts (study); the load to hold is
    require_payload."""
    def keys(x, path=""):
        if isinstance(x, dict):
            for k, v in x.items():
                yield k, v
                yield from keys(v)
        elif isinstance(x, list):
            for v in x:
                yield from keys(v)

    for command, argv, doc in outputs:
        for k, v in keys(doc):
            assert k != "seconds" and not (k == "load" and not isinstance(v, dict)), (command, k)
            if k == "weakest_links":
                assert command in ("optimize", "envelope") and all(x is None or isinstance(x, int) for x in v)
            if k == "weakest_link" and command != "bench":
                assert v is None or isinstance(v, int), (command, k, v)
    unc = next(d for c, _, d in outputs if c == "uncertainty")
    assert unc["require_payload"] == 1.8 and sum(w["fraction"] for w in unc["weakest_link_fractions"]) == pytest.approx(1)
    study = next(d for c, _, d in outputs if c == "study")
    assert sum(study["summary"]["weakest_link_counts"].values()) == study["scenarios"]


def test_schema_command_prints_the_shipped_schema_and_lists_the_commands(capsys):
    assert main(["schema", "solve"]) == 0
    assert json.loads(capsys.readouterr().out) == load_schema("solve")
    assert main(["schema"]) == 0
    listed = capsys.readouterr().out.split()
    assert all(c in listed and f"harp-nlp/{c}/1" in listed for c in SCHEMA_VERSIONS)
    assert main(["schema", "nosuch"]) == 2
    assert capsys.readouterr().err.startswith("harp-nlp schema: error: ")


def test_wrap_json_keeps_the_body_and_puts_the_contract_first():
    d = wrap_json("solve", {"time_s": 0.5, "payload": 1.0, "name": "x"}, name="n", file="f.yaml")
    assert list(d) == ["schema", "name", "file", "time_s", "harp_nlp_version", "payload"]
    assert d["time_s"] == 0.5 and d["name"] == "n"


def test_the_schemas_are_package_data():
    """``pip install .`` ships them: pyproject lists harp_nlp/schemas/*.json as package data."""
    import tomllib
    tool = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert "harp_nlp.schemas" in tool["packages"] and tool["package-data"]["harp_nlp.schemas"] == ["*.json"]
    shipped = {p.stem for p in (ROOT / "harp_nlp" / "schemas").glob("*.json")}
    assert shipped == set(SCHEMA_VERSIONS)


def test_every_json_names_the_tendon_state_and_mu_t(outputs):
    """Every object on a problem carries the problem's ``tendon_state`` and ``tendon_friction``
    (per sweep in tension-sweep, per problem in bench; the measurements' in validate and calibrate,
    or the fit's mu_t; a study's base problem's, null where the study varies it),
    as the tendon-friction guide promises (issue 22 E: only solve did)."""
    for command, argv, doc in outputs:
        where = {"tension-sweep": "sweeps", "bench": "problems"}
        where = doc[where[command]] if command in where else [doc]      # bench: per problem
        for d in where:
            assert d["tendon_state"] in ("pulled", "released", "worst", None), (command, argv)
            assert d["tendon_friction"] is None or d["tendon_friction"] >= 0, (command, argv)
        if "--tendon-state" in argv:
            assert {d["tendon_state"] for d in where} == {argv[argv.index("--tendon-state") + 1]}
    fit = next(d for c, a, d in outputs if c == "calibrate" and "--fit-tendon-friction" in a)
    assert 0 < fit["tendon_friction"] < 1 and fit["tendon_friction_std"] > 0 and -1 <= fit["correlation"] <= 1


def test_renamed_keys_are_printed_under_both_names_for_one_release(outputs):
    """deprecations.JSON_ALIASES: the old key holds the new key's value, and the schema marks it
    deprecated."""
    from harp_nlp.cli.common import _alias
    from harp_nlp.deprecations import JSON_ALIASES

    def values(doc, path):
        head, *tail = path
        key = head.rstrip("[]")
        if key not in doc:
            return []
        if not tail:
            return [doc[key]]
        items = doc[key] if head.endswith("[]") else [doc[key]]
        return [v for item in items for v in values(item, tail)]

    seen = set()
    for command, argv, doc in outputs:
        for cmd, old, new, _ in JSON_ALIASES:
            if cmd == command:
                new_v, old_v = values(doc, new.split(".")), values(doc, old.split("."))
                assert new_v and new_v == old_v, (command, old, new)
                seen.add((cmd, old))
                schema = json.dumps(load_schema(command))
                assert '"deprecated": true' in schema
    assert seen == {(c, o) for c, o, _, _ in JSON_ALIASES}
    plan = next(d for c, _, d in outputs if c == "plan")
    assert {g["status"] for g in plan["guesses"]} <= {"solved", "failed"} and "solved" in {g["status"] for g in plan["guesses"]}
    assert all(g["solver_status"] for g in plan["guesses"])
    env = next(d for c, _, d in outputs if c == "envelope")["envelopes"][0]
    assert env["payload"] <= min(x for x in env["payloads"] if x is not None) + 1e-9   # refined: at most the sampled
