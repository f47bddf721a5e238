"""Statements of the manual checked against the code (issue 22 E, "docs that disagree with the
code"): each test reads the sentence from its page and computes what it states, so the page and
the code cannot drift apart again. Each failed on the pages before the fix."""
from __future__ import annotations

import json
import re
from dataclasses import replace
from pathlib import Path

import pytest

import harp_nlp
from harp_nlp.cli.main import _parser
from conftest import run

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


def page(name: str) -> str:
    """A page of docs/, its lines joined (a sentence may break anywhere)."""
    return re.sub(r"\s*\n\s*", " ", (DOCS / name).read_text())



def subparsers():
    return next(a for a in _parser()._actions if a.dest == "command").choices


def test_the_output_extensions_are_the_ones_the_options_take(capsys, tmp_path):
    """problem-files.md: "`--csv` wants `.csv`; `--plot` wants ...; `study --out` wants ...".
    Every output option of every command, given a ``.txt`` file, is refused before any work with
    the extensions stated for it, and every output option is stated."""
    from harp_nlp.cli.common import _Deprecated
    text = page("guide/problem-files.md")
    stated = {}
    for cmd, option, exts in re.findall(r"`(?:(\w[\w-]*) )?(--[a-z-]+)` wants ((?:`\.\w+`(?:, | or )?)+)", text):
        stated[(cmd or None, option)] = set(re.findall(r"`(\.\w+)`", exts))
    assert set(stated) == {(None, "--csv"), (None, "--plot"), ("study", "--out"), ("plan", "--out")}
    straight = str(ROOT / "problems" / "straight.yaml")
    base = {"plan": [straight, "--target", "0.15,0,-0.05"], "validate": [str(ROOT / "examples" / "measurements.csv")],
            "calibrate": [str(ROOT / "examples" / "measurements.csv")],
            "study": [str(ROOT / "examples" / "study_straight.yaml"), "--out", str(tmp_path / "s.csv")]}
    seen = set()
    for cmd, parser in subparsers().items():
        for action in parser._actions:
            if isinstance(action, _Deprecated):
                continue
            for option in action.option_strings:
                key = (cmd, option) if (cmd, option) in stated else (None, option)
                if key not in stated:
                    continue
                argv = [a for a in base.get(cmd, [straight]) if not (cmd == "study" and option == "--out")]
                if cmd == "study" and option == "--out":
                    argv = argv[:1]
                code, out, err = run(capsys, cmd, *argv, option, tmp_path / "out.txt")
                listed = re.search(r"expected a file ending in (.*)$", err.strip())
                assert code == 2 and out == "" and listed, (cmd, option, err)
                assert set(listed[1].split(" or ")) == stated[key], (cmd, option, err)
                seen.add(key)
    assert seen == set(stated) and list(tmp_path.iterdir()) == []
    others = {cmd for cmd, p in subparsers().items() for a in p._actions
              if "--out" in a.option_strings and not isinstance(a, _Deprecated)}
    assert others == {"study", "plan"}                                   # and no other command has --out


def test_the_worst_search_evaluates_the_vertices_the_guide_states():
    """tendon-friction.md: "the `2^K` vertices ... for up to 6 tendons, `2K + 2` of them beyond",
    and "32 closed-form evaluations per joint for three tendons"."""
    from harp_nlp.model import tendons
    text = page("guide/tendon-friction.md")
    limit = int(re.search(r"the `2\^K` vertices of each joint's box for up to (\d+) tendons, `2K \+ 2` of them beyond",
                          text)[1])
    per_joint = int(re.search(r"(\d+) closed-form evaluations per joint for three tendons", text)[1])
    assert limit == tendons.VERTEX_TENDONS
    golden = tendons.search_evaluations(1) - 2                      # one tendon: 2 vertices + its golden section
    for K in range(1, 12):
        vertices = 2 ** K if K <= limit else 2 * K + 2
        assert tendons.search_evaluations(K) == vertices + golden * K, K
        rows = tendons.box_vertices(K)
        assert len(rows) == len({tuple(r) for r in rows}) == vertices, K      # distinct vertices of the box
    assert tendons.search_evaluations(3) == per_joint


def test_the_uncertainty_guide_counts_the_experiments_it_calibrates_on(capsys, monkeypatch):
    """uncertainty.md: "The N experiments pin friction down to ±S", after calibrate on
    examples/measurements.csv, and the normal(mean, std) it shows: the fit's, to the digits shown."""
    monkeypatch.chdir(ROOT)
    text = page("guide/uncertainty.md")
    n, pm = re.search(r"The (\d+) experiments pin friction down to ±([\d.]+)", text).groups()
    shown = text[text.index("--friction-from calib.json"):]
    mean, std = re.search(r"friction ~ normal\(([\d.]+), ([\d.]+)\)", shown).groups()
    code, out, _ = run(capsys, "calibrate", "examples/measurements.csv", "--json")
    fit = json.loads(out)
    assert code == 0 and fit["experiments"] == int(n) == sum(1 for _ in open("examples/measurements.csv")) - 1
    assert f"{fit['friction']:.6f}" == mean and f"{fit['friction_std']:.6g}" == std
    assert f"{fit['friction_std']:.2g}" == pm


def test_the_cli_reference_names_the_sensitivities_key(capsys):
    """cli.md: "with `--sensitivities`, a `sensitivities` object": the key solve --json writes."""
    key = re.search(r"with `--sensitivities`, a `(\w+)` object", page("reference/cli.md"))[1]
    code, out, _ = run(capsys, "solve", ROOT / "problems" / "straight.yaml", "--method", "closed-form",
                       "--sensitivities", "--json")
    doc = json.loads(out)
    code2, plain, _ = run(capsys, "solve", ROOT / "problems" / "straight.yaml", "--method", "closed-form", "--json")
    assert code == code2 == 0 and set(doc) - set(json.loads(plain)) == {key}
    assert doc[key]["method"] == "closed-form" and len(doc[key]["d_tensions"]) == 3


def test_the_degenerate_table_s_axis_rows_hold_with_and_without_gravity():
    """problem-files.md's table of degenerate inputs: a load pulling along the axis lifts off at
    F = ΣT without gravity; with gravity a joint slips first at the force the row states."""
    text = page("guide/problem-files.md")
    assert "| load pulling along the axis, no gravity | `lift-off` at `F = ΣT` |" in text
    slip, total = map(float, re.search(r"\| load pulling along the axis, with gravity \| .*?`force slip` at "
                                       r"([\d.]+) N of `ΣT` = ([\d.]+) N on the straight snake \|", text).groups())
    straight = harp_nlp.load_problem(ROOT / "problems" / "straight.yaml")
    pulled = replace(straight, load_direction=(1.0, 0.0, 0.0))        # the straight snake lies along +x
    assert sum(pulled.tensions) == total
    for method in ("closed-form", "nlp"):
        weightless = harp_nlp.solve(replace(pulled, gravity=(0.0, 0.0, 0.0)), method)
        assert weightless.binding == "lift-off" and weightless.payload == pytest.approx(total, rel=1e-9)
        heavy = harp_nlp.solve(pulled, method)
        assert heavy.binding == "force slip" and round(heavy.payload, 2) == slip < total


def test_the_documented_error_lines_are_what_the_command_line_prints(capsys):
    """Every concrete usage-error line in the manual (``harp-nlp solve: error: --X: ...``) is the
    start of what the command prints for it, and every documented pattern has the same form."""
    examples = {"--method: invalid choice: 'magic'": ["--method", "magic"],
                "--bogus: unrecognized argument": ["--bogus"]}
    found = set()
    for path in [*DOCS.rglob("*.md"), ROOT / "README.md"]:
        text = path.read_text()
        assert "(see harp-nlp" not in text and "error: argument --" not in text.replace(
            "`harp-nlp: error: argument --X: ... (see ... --help)`", ""), path   # the old format, only as history
        for line in re.findall(r"`(harp-nlp solve: error: [^`]*)`", text):
            shown = line.replace(" (...)", "")
            tail = shown.split("error: ", 1)[1]
            argv = next(v for k, v in examples.items() if tail.startswith(k))
            code, out, err = run(capsys, "solve", ROOT / "problems" / "straight.yaml", *argv)
            assert code == 2 and out == "" and err.startswith(shown), (path.name, line, err)
            found.add(tail)
        for pattern in re.findall(r"`(harp-nlp(?: CMD)?: error: [^`]*)`", text):
            assert re.fullmatch(r"harp-nlp( CMD)?: error: (--OPTION|FILE: KEY): (\.\.\.|what is wrong)", pattern) \
                or pattern.startswith("harp-nlp: error: argument --X"), (path.name, pattern)
    assert len(found) == 2
