"""The manual cannot drift from the code (issue 17, issue 14 A.12).

- ``mkdocs build --strict`` succeeds, and no internal link or anchor of the built site is broken;
- every name in ``harp_nlp.__all__`` has a docstring and an entry on the API page;
- every command and option of ``harp-nlp`` is on the CLI page, and the key table is the reader's;
- every Python block of the README and of docs/ runs (``pycon`` blocks as doctests), blocks in
  one file sharing one namespace, in order, in a scratch directory that sees ``problems/`` and
  ``examples/``; a block meant not to run is marked ``<!-- no-run: why -->`` just above it;
- every console sample (a ``text`` block with ``$ harp-nlp ...`` lines) is run and its lines
  are found, in order, in the real output: the words equal, the numbers equal to the digits
  shown (times, which vary, excepted); ``...`` skips lines;
- every numbered example runs (small where it is long) and its figures are on its page.
"""
from __future__ import annotations

import contextlib
import doctest
import importlib.util
import inspect
import io
import os
import re
import shlex
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import pytest

import harp_nlp
from conftest import ROOT

pytest.importorskip("mkdocs", reason="the docs build needs the docs (or test) extra")


def _hooks():
    spec = importlib.util.spec_from_file_location("docs_hooks", ROOT / "docs" / "hooks.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


hooks = _hooks()


# -- the site --------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("site")
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    run = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(out)],
                         cwd=ROOT, capture_output=True, text=True, env=env, timeout=120)
    assert run.returncode == 0, run.stderr[-3000:]
    return out


class _Links(HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids, self.hrefs = set(), []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if a.get("id"):
            self.ids.add(a["id"])
        if tag == "a" and a.get("href"):
            self.hrefs.append(a["href"])
        if tag == "img" and a.get("src"):
            self.hrefs.append(a["src"])


def _parse(page: Path) -> _Links:
    p = _Links()
    p.feed(page.read_text())
    return p


def test_the_site_builds_strictly_with_every_page(site):
    for page in ("index.html", "getting-started/index.html", "reference/cli/index.html",
                 "reference/api/index.html", "reference/problem-file/index.html",
                 "reference/limits/index.html", "reference/json-schemas/index.html",
                 "gallery/index.html", "contributing/index.html", "changelog/index.html",
                 "performance/index.html", "model/index.html"):
        assert (site / page).exists(), page
    for ex in hooks.examples():
        assert (site / "gallery" / ex.stem / "index.html").exists(), ex.name


def test_no_internal_link_or_anchor_is_broken(site):
    pages = {p: _parse(p) for p in site.rglob("*.html")}
    broken = []
    for page, parsed in pages.items():
        if page.name == "404.html":                       # absolute links, by design
            continue
        for href in parsed.hrefs:
            if re.match(r"^(?:[a-z]+:|//)", href) or href.startswith("data:"):
                continue
            path, _, anchor = href.partition("#")
            target = (page.parent / path).resolve() if path else page
            if target.is_dir():
                target = target / "index.html"
            if not target.exists():
                broken.append(f"{page.relative_to(site)}: {href}")
            elif anchor and target.suffix == ".html":
                ids = pages[target].ids if target in pages else _parse(target).ids
                if anchor not in ids:
                    broken.append(f"{page.relative_to(site)}: {href} (no anchor)")
    assert not broken, broken[:20]


def _text(page: Path) -> str:
    return re.sub(r"<[^>]+>", "", page.read_text())


def test_every_public_name_has_a_docstring_and_is_on_the_api_page(site):
    import html

    page = site / "reference" / "api" / "index.html"
    ids, text = _parse(page).ids, html.unescape(_text(page))
    for name in harp_nlp.__all__:
        obj = hooks.public(name)
        if inspect.isclass(obj) or inspect.isroutine(obj) or inspect.ismodule(obj):
            assert (inspect.getdoc(obj) or "").strip(), f"harp_nlp.{name} has no docstring"
            assert hooks.api_path(name) in ids, f"harp_nlp.{name} is not on the API page"
        else:
            assert f"harp_nlp.{name}" in ids, f"the constant harp_nlp.{name} is not on the API page"
        assert f"harp_nlp.{name}" in text


def _public_objects():
    for name in harp_nlp.__all__:
        obj = hooks.public(name)
        if inspect.isclass(obj) or inspect.isroutine(obj) or inspect.ismodule(obj):
            yield name, obj


def test_every_public_docstring_is_numpy_style_with_an_example():
    """Parameters (or Attributes for a result), Returns for a function, and Examples."""
    missing = []
    for name, obj in _public_objects():
        doc = inspect.getdoc(obj) or ""
        sections = set(re.findall(r"^(\w+)\n-{3,}$", doc, re.M))
        want = {"Examples"}
        if inspect.isroutine(obj):
            want |= {"Returns"} | ({"Parameters"} if inspect.signature(obj).parameters else set())
        if inspect.isclass(obj) and not issubclass(obj, Exception) and not sections & {"Parameters", "Attributes"}:
            want.add("Parameters or Attributes")
        if not want <= sections:
            missing.append(f"{name}: {sorted(want - sections)}")
    assert not missing, missing


def _documented_parameters(doc: str) -> list[str]:
    m = re.search(r"^Parameters\n-+\n(.*?)(?=^\w+\n-{3,}$|\Z)", doc, re.M | re.S)
    names = []
    for line in (m.group(1) if m else "").splitlines():
        if line and not line[0].isspace():
            names += [n.strip().lstrip("*") for n in line.split(" : ")[0].split(",")]
    return names


def test_every_public_functions_parameters_are_documented():
    """The Parameters section names exactly the signature's parameters, in order."""
    wrong = []
    for name, obj in _public_objects():
        if not inspect.isroutine(obj):
            continue
        signature = [p for p in inspect.signature(obj).parameters.values()
                     if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
        documented = _documented_parameters(inspect.getdoc(obj) or "")
        if documented != [p.name for p in signature]:
            wrong.append(f"{name}: documented {documented}, signature {[p.name for p in signature]}")
    assert not wrong, wrong


def test_every_docstring_example_runs(scratch):
    """The examples of the API page are doctests, run in the scratch directory."""
    failures = []
    for name, obj in _public_objects():
        module = obj if inspect.ismodule(obj) else importlib.import_module(obj.__module__)
        test = doctest.DocTestParser().get_doctest(inspect.getdoc(obj) or "", dict(vars(module)),
                                                   f"harp_nlp.{name}", module.__file__, 0)
        runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
        out = io.StringIO()
        runner.run(test, out=out.write)
        if runner.failures:
            failures.append(out.getvalue())
    assert not failures, "\n".join(failures)


def test_every_command_and_option_is_on_the_cli_page(site):
    text = _text(site / "reference" / "cli" / "index.html")
    commands = hooks.command_options()
    assert {"solve", "plan", "deploy", "uncertainty", "study", "calibrate"} <= set(commands)
    for command, options in commands.items():
        assert f"harp-nlp {command}" in text, command
        for option in options:
            assert option in text, (command, option)


def test_the_key_table_is_the_readers():
    """Every key of the table is accepted where it is, every dataclass field has a key, every
    default is the dataclass's, and a key outside the table is refused at every level."""
    from dataclasses import fields

    from harp_nlp.model import keys, shapes, uncertainty

    robot = [f.name for f in fields(harp_nlp.Robot) if f.init]
    assert list(keys.children("robot")) == robot
    for name in robot:
        default = harp_nlp.Robot.__dataclass_fields__[name].default
        table = keys.key(f"robot.{name}").default
        assert (list(default) if isinstance(default, tuple) else default) == table, name
    assert keys.children("shape") == shapes.FORMS
    assert keys.children("uncertainty") == uncertainty.PARAMETERS
    assert keys.key("gravity").default == [0.0, 0.0, -9.81]
    assert keys.key("load.direction").default == [0.0, 0.0, -1.0]
    # a file with every robot key at its default reads; an extra key is refused at every level
    full = {k.name: k.default for k in keys.KEYS if k.parent == "robot" and k.default is not None}
    base = {"robot": full, "shape": {"straight": True}, "tensions": [1, 2, 3],
            "load": {"direction": [0, 0, -1], "point": [0, 0, 0]}, "gravity": [0, 0, -9.81], "name": "x"}
    p = harp_nlp.Problem.from_dict(base)
    assert p.robot == harp_nlp.Robot()
    for where in ("", "robot", "load"):
        bad = {**base, **({where: {**base[where], "bogus": 1}} if where else {"bogus": 1})}
        with pytest.raises(harp_nlp.ProblemError, match="unknown key 'bogus'"):
            harp_nlp.Problem.from_dict(bad)
    for form in ("arc", "s_curve", "helix"):
        args = {name: 3 for name in keys.children(f"shape.{form}")}
        args.pop("split", None)
        assert harp_nlp.Problem.from_dict({**base, "shape": {form: args}}).shape.joints == 20
        with pytest.raises(harp_nlp.ProblemError, match="unknown key"):
            harp_nlp.Problem.from_dict({**base, "shape": {form: {**args, "bogus": 1}}})


def test_the_references_are_generated_from_the_code():
    cli = hooks.cli_reference()
    for command, options in hooks.command_options().items():
        assert f"## `harp-nlp {command}`" in cli
        assert all(f"`{o}`" in cli for o in options)
    from harp_nlp import limits
    table = hooks.limits_reference()
    names = [n for n in vars(limits) if n.isupper()]
    assert names and all(f"`{n}`" in table for n in names)
    assert all(text for _, _, text in hooks.limits_table()), "every limit has a comment"
    from harp_nlp.model.keys import KEYS
    schema = hooks.problem_file_reference()
    assert all(f"`{k.path}`" in schema for k in KEYS)
    js = hooks.json_schemas_reference()
    assert all(f"`{f.stem}`" in js for f in hooks.schema_files())


# -- code blocks -----------------------------------------------------------------------------
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
FENCE = re.compile(r"^(?P<mark>(?:<!-- (?P<note>[^>]*) -->\n)?)```(?P<lang>[\w-]*)[^\n]*\n(?P<body>.*?)^```",
                   re.M | re.S)


def blocks(path: Path):
    """(language, body, note) of every fenced block of a Markdown file, in order."""
    return [(m["lang"], m["body"], m["note"] or "") for m in FENCE.finditer(path.read_text())]


@pytest.fixture
def scratch(tmp_path, monkeypatch):
    for name in ("problems", "examples", "docs"):
        (tmp_path / name).symlink_to(ROOT / name)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _runnable(path):
    return [b for b in blocks(path) if b[0] in ("python", "pycon") and not b[2].startswith("no-run:")]


@pytest.mark.parametrize("path", [d for d in DOCUMENTS if _runnable(d)],
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_every_python_block_runs(path, scratch):
    namespace: dict = {"__name__": "__docs__"}
    ran = 0
    for lang, body, note in _runnable(path):
        if lang == "python":
            exec(compile(body, f"{path.name} block", "exec"), namespace)  # noqa: S102 - our own docs
        else:
            test = doctest.DocTestParser().get_doctest(body, namespace, path.name, str(path), 0)
            runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
            out = io.StringIO()
            runner.run(test, out=out.write, clear_globs=False)
            namespace.update(test.globs)                 # a DocTest works on a copy
            assert runner.failures == 0, out.getvalue()
        ran += 1
    assert ran


def test_few_blocks_are_marked_not_to_run():
    marked = [(d.name, note) for d in DOCUMENTS for lang, _, note in blocks(d) if note.startswith("no-")]
    assert len(marked) <= 4, marked
    assert all(len(note) > len("no-run: ") + 10 for _, note in marked), "say why"


# -- console samples ---------------------------------------------------------------------------
NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")
TIME = re.compile(r"^\s*(?:ms|s|µs|us)\b")


def _tokens(line: str):
    """The line as words and numbers; a number followed by a time unit is a wildcard."""
    out, pos = [], 0
    for m in NUMBER.finditer(line):
        if m.start() > 0 and (line[m.start() - 1].isalnum() or line[m.start() - 1] == "_"):
            continue                                   # a digit inside a word (T1, x2)
        out.append(("w", " ".join(line[pos:m.start()].split())))
        out.append(("t" if TIME.match(line[m.end():]) else "n", m.group()))
        pos = m.end()
    out.append(("w", " ".join(line[pos:].split())))
    return [t for t in out if t != ("w", "")]


def _same_number(shown: str, actual: str) -> bool:
    s, a = float(shown), float(actual)
    if abs(s) < 1e-9 and abs(a) < 1e-9:
        return True
    mantissa = shown.lower().split("e")[0]
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    scale = 10.0 ** (int(shown.lower().split("e")[1]) if "e" in shown.lower() else 0)
    return abs(s - a) <= 0.5 * 10.0 ** -decimals * scale * (1 + 1e-9) + 1e-15


def line_matches(shown: str, actual: str) -> bool:
    if "..." in shown.strip():                       # a line shortened in the middle: the
        pieces = [re.escape(" ".join(x.split())) for x in shown.strip().split("...")]   # pieces, in order
        return re.fullmatch(".*".join(pieces), " ".join(actual.split())) is not None
    a, b = _tokens(shown), _tokens(actual)
    if len(a) != len(b):
        return False
    for (ka, va), (kb, vb) in zip(a, b):
        if ka == "w" or kb == "w":
            if (ka, va) != (kb, vb):
                return False
        elif ka == "n" and not _same_number(va, vb):
            return False
    return True


def samples():
    """(document, command, shown lines) of every console sample in the README and docs/: a
    ``harp-nlp`` command of a ``text`` or ``console`` block that shows its output or writes a
    file (``> FILE``) that a later command reads. A command shown alone is an instruction."""
    out = []
    for d in DOCUMENTS:
        for lang, body, note in blocks(d):
            if lang not in ("text", "console") or note.startswith("no-check:"):
                continue
            command, shown = None, []
            for line in body.splitlines() + ["$ end"]:
                if line.startswith("$ "):
                    if command and command.startswith("harp-nlp ") and (
                            any(x.strip() for x in shown) or " > " in command):
                        out.append((d, command, shown))
                    command, shown = line[2:], []
                else:
                    shown.append(line)
    return out


def _run_cli(command: str) -> str:
    from harp_nlp.cli.main import main

    argv = shlex.split(command)
    assert argv[0] == "harp-nlp", command
    argv, redirect = argv[1:], None
    if ">" in argv:
        argv, redirect = argv[:argv.index(">")], argv[argv.index(">") + 1]
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
        code = main(argv)
    assert code in (0, 1), (command, code)
    if redirect:
        Path(redirect).write_text(buf.getvalue())
        return ""                                      # the terminal shows nothing
    return buf.getvalue()


@pytest.mark.parametrize("document", sorted({d for d, _, _ in samples()}), ids=lambda p: str(p.relative_to(ROOT)))
def test_every_console_sample_is_what_the_command_prints(document, scratch):
    for d, command, shown in samples():
        if d != document:
            continue
        actual = _run_cli(command).splitlines()
        problem = sample_mismatch(shown, actual)
        assert problem is None, f"{d.name}: `{command}`: {problem}\nthe output:\n" + "\n".join(actual)


def sample_mismatch(shown: list[str], actual: list[str]) -> str | None:
    """Why ``shown`` is not ``actual`` (None if it is): consecutive lines must be consecutive
    output lines, ``...`` skips any number of lines, and a sample that does not end in ``...``
    ends where the output ends."""
    while shown and not shown[-1].strip():
        shown = shown[:-1]
    i, skip = 0, False
    for line in shown:
        if line.strip() == "...":
            skip = True
            continue
        while skip and i < len(actual) and not line_matches(line, actual[i]):
            i += 1
        if i >= len(actual) or not line_matches(line, actual[i]):
            return f"the sample's line\n  {line}\nis not the output's line {i + 1}"
        i, skip = i + 1, False
    if not skip and i < len(actual):
        return f"the output goes on after the sample (line {i + 1}: {actual[i]!r}); end the sample with ..."
    return None


def test_the_sample_matcher_can_fail():
    assert line_matches("payload       1.8700 N", "payload       1.87004 N")
    assert not line_matches("payload       1.8700 N", "payload       1.8710 N")
    assert not line_matches("weakest link  1 (force slip)", "weakest link  2 (force slip)")
    assert line_matches("solved by nlp, 20 joints in 70.1 ms", "solved by nlp, 20 joints in 5.2 ms")
    assert not line_matches("solved by nlp, 20 joints", "solved by nlp, 21 joints")
    out = ["a 1", "b 2", "c 3"]
    assert sample_mismatch(["a 1", "...", "c 3"], out) is None
    assert sample_mismatch(["a 1", "c 3"], out) is not None          # a line left out without ...
    assert sample_mismatch(["a 1", "b 2"], out) is not None          # the output goes on
    assert sample_mismatch(["a 1", "b 2", "..."], out) is None
    assert line_matches('{"a": 1, ..., "c": 3}', '{"a": 1, "b": [2], "c": 3}')
    assert not line_matches('{"a": 1, ..., "c": 3}', '{"a": 2, "b": [2], "c": 3}')


# -- the gallery ----------------------------------------------------------------------------
#: Arguments that keep each example small in the tests (the examples' own defaults are the
#: documented runs). OUT is a scratch directory.
SMALL = {
    "01_quickstart": [],
    "02_reproduce_paper": ["--markdown"],
    "03_random_scenarios": ["5", "0"],
    "05_plan_vs_random": ["--shapes", "20", "--targets", "1"],
    "06_make_measurements": ["--out", "OUT"],
    "07_make_figures": ["--out", "OUT", "--only", "snake_straight"],
    "08_make_planning_figures": ["--out", "OUT", "--only", "deploy_vertical_s"],
    "09_bench_planning": ["--repeat", "1", "--checks", "100", "--targets", "0"],
    "10_bench_uncertainty": ["--monte-carlo", "--repeat", "1"],
    "12_tendon_friction_figure": ["OUT/tendon_friction.png"],
    "13_harp_gait_figure": ["OUT/harp_gait.png"],
    "15_contacts_figure": ["OUT/resting_on_tissue.png"],
}
#: Examples that another test runs, and which test.
ELSEWHERE = {"04_ompl_planner": "tests/test_planning_ompl.py", "11_viewer_screenshot": "tests/test_view.py"}


def test_every_example_is_numbered_documented_and_run():
    stems = [p.stem for p in hooks.examples()]
    assert stems == sorted(SMALL.keys() | ELSEWHERE.keys())
    assert not [p for p in (ROOT / "examples").glob("*.py") if p.stem not in stems], "unnumbered example"
    index = (ROOT / "examples" / "README.md").read_text()
    for ex in hooks.examples():
        assert len(hooks.example_doc(ex).splitlines()[0]) > 20, f"{ex.name}: docstring says what it shows"
        assert f"({ex.name})" in index, f"examples/README.md does not list {ex.name}"
    for stem, test in ELSEWHERE.items():
        assert f"{stem}.py" in (ROOT / test).read_text()


@pytest.mark.parametrize("stem", sorted(SMALL))
def test_example_runs(stem, scratch, capsys, monkeypatch):
    """Each example runs as ``python examples/NN.py ARGS`` would, in this process (runpy), so
    that the imports and built programs of the other tests serve it too."""
    import runpy

    args = [a.replace("OUT", str(scratch)) for a in SMALL[stem]]
    path = ROOT / "examples" / f"{stem}.py"
    monkeypatch.setattr(sys, "argv", [str(path), *args])
    monkeypatch.setattr(sys, "path", list(sys.path))      # an example's sys.path.insert stays its own
    try:
        runpy.run_path(str(path), run_name="__main__")
    except SystemExit as e:
        assert e.code in (None, 0), f"{stem} exited with {e.code}"
    run = subprocess.CompletedProcess([], 0, capsys.readouterr().out, "")
    if stem == "02_reproduce_paper":          # the paper page shows exactly these tables
        paper = (ROOT / "docs" / "paper.md").read_text()
        rows = [line for line in run.stdout.splitlines() if line.startswith("|")]
        assert rows and all(row in paper for row in rows), [r for r in rows if r not in paper][:3]
    if stem == "06_make_measurements":        # the shipped example data are what it makes
        for name in ("measurements.csv", "measurements_tendon_friction.csv"):
            assert (scratch / name).read_text() == (ROOT / "examples" / name).read_text(), name
    if stem == "07_make_figures":
        assert (scratch / "snake_straight.png").stat().st_size > 10_000
    if stem == "12_tendon_friction_figure":
        assert (scratch / "tendon_friction.png").stat().st_size > 10_000
    if stem == "13_harp_gait_figure":                # the guide's table is what it prints
        assert (scratch / "harp_gait.png").stat().st_size > 10_000
        guide = (ROOT / "docs" / "guide" / "harp.md").read_text()
        rows = [line for line in run.stdout.splitlines() if line.startswith("|")]
        assert rows and all(row in guide for row in rows), [r for r in rows if r not in guide][:3]
    if stem == "15_contacts_figure":                 # the guide's table is what it prints
        assert (scratch / "resting_on_tissue.png").stat().st_size > 10_000
        guide = (ROOT / "docs" / "guide" / "loads-and-contacts.md").read_text()
        rows = [line for line in run.stdout.splitlines() if line.startswith("|")]
        assert rows and all(row in guide for row in rows), [r for r in rows if r not in guide][:3]
    if stem == "08_make_planning_figures":
        assert (scratch / "deploy_vertical_s.png").stat().st_size > 10_000


def test_each_examples_figures_are_on_its_page():
    for ex in hooks.examples():
        page = hooks.example_page(ex)
        for fig in re.findall(r"docs/figures/[\w.-]+\.png", ex.read_text()):
            assert (ROOT / fig).exists(), fig
            assert f"]({fig.replace('docs/', '../', 1)})" in page, (ex.name, fig)


# -- the front door ------------------------------------------------------------------------
def test_the_readme_is_a_front_door():
    readme = (ROOT / "README.md").read_text()
    assert len(readme.splitlines()) <= 200
    command = re.search(r"^(python3 -m venv .*pytest -q)$", readme, re.M).group(1)   # the last such line
    ci = " ".join((ROOT / ".ci" / "run").read_text().split())
    steps = [" ".join(step.split()) for step in command.split("&&")]
    assert all(step in ci for step in steps), ".ci/run runs the README's test command"
    assert ci.index(steps[-1]) > ci.index(steps[0]), "in the README's order"
    for page in ("docs/getting-started.md", "docs/reference/limits.md", "docs/guide/planning.md",
                 "docs/reference/cli.md", "docs/reference/api.md", "CONTRIBUTING.md", "CHANGELOG.md"):
        assert f"]({page}" in readme, page


def test_the_test_extra_builds_the_manual():
    import tomllib

    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    assert set(extras["docs"]) <= set(extras["test"])
    assert (ROOT / "mkdocs.yml").exists() and "docs/hooks.py" in (ROOT / "mkdocs.yml").read_text()


def test_the_readmes_links_resolve():
    """The README is read on its own (GitHub, PyPI): every relative link names a file that
    exists, and every anchor a heading of that file."""
    from markdown.extensions.toc import slugify

    readme = (ROOT / "README.md").read_text()
    for target in re.findall(r"\]\(([^)\s]+)\)", readme):
        if re.match(r"^[a-z]+:", target):
            continue
        path, _, anchor = target.partition("#")
        path = path or "README.md"                       # (#anchor): a heading of the README
        assert (ROOT / path).exists(), target
        if anchor:
            headings = re.findall(r"^#+ (.+)$", (ROOT / path).read_text(), re.M)
            slugs = {slugify(re.sub(r"[`*]", "", h), "-") for h in headings}
            assert anchor in slugs, target
