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
- every numbered example runs (small where it is long) and its figures are on its page;
- the API reference is a page per layer (solving first), its headings and signatures under the
  public names (``harp_nlp.solve_batch`` over ``solve_batch(...)``), its constants shown as values
  (issue 23);
- the prose (issue 23): no paragraph over 150 words, each guide page opening with an example,
  install lines from the clone (``pip install '.[view]'``, within 80 characters), every
  reference to a page of the manual a link (in the Markdown and in the built site);
- the site has a repository link, a light/dark toggle, and the snake as logo and favicon, and
  the home page's screenshots come from ``examples/14_manual_screenshots.py``.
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


def test_the_site_has_a_repository_link_a_light_dark_toggle_and_the_snake_as_logo(site):
    """Issue 23: the site had no repository link, no theme toggle, no favicon and no logo."""
    home = (site / "index.html").read_text()
    assert re.search(r'<a href="https?://[^"]+" title="Go to repository" class="md-source"', home)
    palette = re.search(r'data-md-component="palette">(.*?)</form>', home, re.S).group(1)
    assert 'data-md-color-scheme="default"' in palette and 'data-md-color-scheme="slate"' in palette
    assert '<link rel="icon" href="assets/logo.svg">' in home and '<img src="assets/logo.svg"' in home
    logo = (site / "assets" / "logo.svg").read_text()
    problem = harp_nlp.load_problem(hooks.LOGO_PROBLEM)
    assert logo.count("<line ") == problem.robot.links, "one stroke a link"
    util = re.findall(r'stroke="(#[0-9a-f]{6})"', logo)
    assert len(set(util)) > 5, "coloured by utilisation"
    ring = re.search(r'<circle cx="([\d.]+)"', logo)
    joint = harp_nlp.solve(problem, method="closed-form").weakest_link        # 11 on the vertical S
    assert ring and f'x1="{ring.group(1)}"' in logo.split("<line ")[joint], "the weakest joint ringed"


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


def _api_page(site: Path, stem: str) -> Path:
    return site / "reference" / "api" / stem / "index.html"


def test_every_public_name_has_a_docstring_and_is_on_one_api_page(site):
    import html

    pages = hooks.api_pages()
    placed = [n for names in pages.values() for n in names] + hooks.constant_names()
    assert sorted(placed) == sorted(harp_nlp.__all__), "each public name on exactly one page"
    for name in harp_nlp.__all__:
        obj = hooks.public(name)
        stem = hooks.api_layer(name)
        page = _api_page(site, stem)
        ids, text = _parse(page).ids, html.unescape(_text(page))
        if inspect.isclass(obj) or inspect.isroutine(obj) or inspect.ismodule(obj):
            assert (inspect.getdoc(obj) or "").strip(), f"harp_nlp.{name} has no docstring"
            assert hooks.api_path(name) in ids, f"harp_nlp.{name} is not on the API page {stem}"
        assert f"harp_nlp.{name}" in ids, f"harp_nlp.{name} has no public anchor on the API page {stem}"
        assert f"harp_nlp.{name}" in text


def test_the_api_reference_is_a_page_per_layer_solving_first(site):
    """Issue 23: one ~56,000 px page that opened with ContactState became a page per layer; the
    solving page opens with what a newcomer calls first."""
    stems = [stem for stem, _, _ in hooks.API_PAGES]
    assert stems == ["solving", "planning", "studies", "uncertainty", "model", "errors"]
    assert hooks.api_pages()["solving"][:4] == ["load_problem", "solve", "solve_batch", "Result"]
    index = _parse(site / "reference" / "api" / "index.html")
    for stem in stems:
        assert _api_page(site, stem).exists(), stem
        assert f"{stem}/" in index.hrefs, f"the API index does not link {stem}"
    layers = {stem: [hooks.api_layer(n) for n in names] for stem, names in hooks.api_pages().items()}
    assert all(set(v) <= {stem} for stem, v in layers.items())
    assert hooks.api_layer("plan_shape") == "planning" and hooks.api_layer("Robot") == "model"
    assert hooks.api_layer("sample_payload") == "uncertainty" and hooks.api_layer("HarpError") == "errors"


def _headings_and_signatures(page: Path) -> dict[str, tuple[str, str | None]]:
    """Each mkdocstrings entry of a built page: anchor -> (heading text, its signature's text or
    None when the entry shows none)."""
    import html

    text = page.read_text()
    heads = list(re.finditer(r'<h\d id="([^"]+)" class="doc doc-heading">(.*?)</h\d>', text, re.S))
    out = {}
    for i, h in enumerate(heads):
        after = text[h.end():heads[i + 1].start() if i + 1 < len(heads) else len(text)]
        sig = re.match(r'\s*<div class="doc-signature highlight"><pre><span></span><code>(.*?)</code>', after, re.S)
        labels = r"<small.*?</small>|<[^>]+>"                 # the labels (dataclass), the tags
        heading = html.unescape(re.sub(labels, "", h.group(2), flags=re.S)).replace("¶", "").strip()
        out[h.group(1)] = (heading, html.unescape(re.sub(r"<[^>]+>", "", sig.group(1))) if sig else None)
    return out


def test_api_headings_and_signatures_carry_the_public_names(site):
    """Issue 23: the heading harp_nlp.solve_batch sat over the signature payload_batch(...)."""
    aliases = [n for n in harp_nlp.__all__ if hooks._is_documented_object(hooks.public(n)) and hooks.is_alias(n)]
    assert {"solve_batch", "solve_contact", "compute_joint_wrenches"} <= set(aliases)
    for stem, names in hooks.api_pages().items():
        entries = _headings_and_signatures(_api_page(site, stem))
        for name in names:
            heading, signature = entries[hooks.api_path(name)]
            assert heading == f"harp_nlp.{name}", (stem, name, heading)
            obj = hooks.public(name)
            if inspect.isroutine(obj):
                assert signature is not None, (stem, name)
            if signature is not None:
                assert signature.startswith(f"{name}("), (stem, name, signature[:60])
    solve_batch = _headings_and_signatures(_api_page(site, "solving"))["harp_nlp.solve_batch"][1]
    assert "payload_batch" not in solve_batch and "\n    robot: Robot," in solve_batch   # black: one a line


def test_the_constants_table_shows_values_not_object_addresses(site):
    text = _text(_api_page(site, "errors"))
    assert "harp_nlp.METHODS" in text and " at 0x" not in text
    for name in harp_nlp.METHODS:
        assert repr(name) in hooks.constant_value(harp_nlp.METHODS)
    assert hooks.constant_value(harp_nlp.STATUSES) == repr(harp_nlp.STATUSES)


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


def test_the_limits_table_covers_every_command_method_and_state():
    """limits.md's "Every command, method and state" (issue 22): a row for every command of the
    parser (and none for a command that is gone), every method any command's ``--method`` or
    ``bench --methods`` offers, every tendon state and every locked state."""
    from harp_nlp.cli.main import _parser
    from harp_nlp.model.inner import LOCKED_STATES
    from harp_nlp.model.tendons import TENDON_STATES
    from harp_nlp.solvers.solve import METHODS
    from harp_nlp.studies.bench import METHODS as BENCH_METHODS

    text = (ROOT / "docs" / "reference" / "limits.md").read_text()
    section = text.split("\n## Every command, method and state\n", 1)[1].split("\n## ", 1)[0]
    first = [row.split("|")[1].strip() for row in section.splitlines()
             if row.startswith("| ") and not row.startswith("|---")]
    commands = [cell.removeprefix("`harp-nlp ").removesuffix("`") for cell in first if cell.startswith("`harp-nlp ")]
    assert sorted(commands) == sorted(hooks.command_options()), "one row per command"
    offered = set(METHODS) | set(BENCH_METHODS)
    for sub in hooks._subcommands(_parser()).values():
        offered |= {c for a in sub._actions if "--method" in a.option_strings for c in a.choices or ()}
    named = {name.removeprefix("locked: ") for name in re.findall(r"`([^`]+)`", " ".join(first))}
    assert offered - {"nlp+warm"} <= named and "`nlp+warm`" in section, offered - named
    assert set(TENDON_STATES) <= named and set(LOCKED_STATES) <= named
    for row in section.splitlines():                  # every row states a bound and a measured case
        if row.startswith("| ") and not row.startswith(("|---", "| command", "| method", "| state")):
            assert len([c for c in row.split("|")[1:-1] if c.strip()]) == 3, row


# -- code blocks -----------------------------------------------------------------------------
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
FENCE = re.compile(r"^(?P<mark>(?:<!-- (?P<note>[^>]*) -->\n)?)```(?P<lang>[\w-]*)[^\n]*\n(?P<body>.*?)^```",
                   re.M | re.S)


def blocks_of(text: str):
    """(language, body, note) of every fenced block of Markdown text, in order."""
    return [(m["lang"], m["body"], m["note"] or "") for m in FENCE.finditer(text)]


def blocks(path: Path):
    return blocks_of(path.read_text())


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


# -- the prose -------------------------------------------------------------------------------
#: Every Markdown file the site renders or GitHub shows on its own.
PROSE = [*DOCUMENTS, ROOT / "CONTRIBUTING.md", ROOT / "CHANGELOG.md", ROOT / "examples" / "README.md"]
MAX_WORDS = 150
#: What is not a prose paragraph: headings, tables, list items, HTML, admonition titles, maths.
NOT_PROSE = re.compile(r"^(?:[|#<]|[-*+] |\d+\. |!!!|\?\?\?|\$\$)")
FENCED = re.compile(r"^ *```.*?^ *```|<!--.*?-->", re.M | re.S)


def prose_paragraphs(text: str) -> list[str]:
    """The prose paragraphs of Markdown text (blocks between blank lines, code, lists and tables
    aside), each as one line."""
    out = []
    for block in re.split(r"\n\s*\n", FENCED.sub("\n\n", text)):
        lines = [line.strip() for line in block.splitlines() if line.strip()]
        end = next((i for i, line in enumerate(lines) if NOT_PROSE.match(line)), len(lines))
        if end:                                           # the prose before a list or table
            out.append(" ".join(lines[:end]))
    return out


def test_no_prose_paragraph_is_longer_than_150_words():
    """Issue 23: the paper page had an 829-word paragraph, the C library page 470 words."""
    texts = {str(p.relative_to(ROOT)): p.read_text() for p in PROSE}
    texts |= {f"(generated) {path}": text for path, text in hooks.pages().items()}
    long = [f"{where}: {len(p.split())} words: {p[:70]}..." for where, text in texts.items()
            for p in prose_paragraphs(text) if len(p.split()) > MAX_WORDS]
    assert not long, "\n".join(long)


def test_the_paragraph_counter_can_fail():
    words = " ".join(["word"] * 151)
    assert [len(p.split()) for p in prose_paragraphs(f"# Title\n\n{words}\n\nshort one\n")] == [151, 2]
    assert prose_paragraphs(f"- {words}\n\n| {words} |\n\n```text\n{words}\n```\n") == []
    assert prose_paragraphs(f"Two words\n- {words}\n") == ["Two words"]
    assert len(prose_paragraphs(f"!!! note\n\n    {words}\n")[0].split()) == 151   # an admonition's body


#: Words a guide page may say before its first example.
OPENING_WORDS = 120
#: Guide pages whose examples another test runs (C, not Python), and which.
RUN_ELSEWHERE = {"c-library.md": "tests/test_clib.py",      # the C program of its Compile section
                 "ros2.md": "tests/test_ros2.py"}           # its Python block, where the ros extra is


def test_each_guide_page_opens_with_what_it_does_and_an_example():
    """Issue 23: each guide page says what the reader can do and shows an example before the
    discussion; the page runs (a Python block or a console sample the tests check)."""
    checked = {d for d, _, _ in samples()}
    late, unchecked = [], []
    for page in sorted((ROOT / "docs" / "guide").glob("*.md")):
        text = page.read_text()
        first = FENCE.search(text)
        opening = FENCED.sub("", text[:first.start()] if first else text)
        if not first or len(re.sub(r"[#|`*]", " ", opening).split()) > OPENING_WORDS:
            late.append(page.name)
        if not _runnable(page) and page not in checked and page.name not in RUN_ELSEWHERE:
            unchecked.append(page.name)
    assert not late, f"no example in the first {OPENING_WORDS} words: {late}"
    assert not unchecked, f"nothing on the page is run by the tests: {unchecked}"
    for name, test in RUN_ELSEWHERE.items():                 # the test that runs it reads the page
        assert f"docs/guide/{name}" in (ROOT / test).read_text(), (name, test)


#: ``pip install`` and what it installs, in the prose and the code blocks.
PIP_INSTALL = re.compile(r"pip install ((?:[^`\n&;#]|\\\n)*)")


def install_lines(text: str) -> list[str]:
    return [m[0].strip() for m in PIP_INSTALL.finditer(text)]


def installs_the_clone(line: str) -> bool:
    """Whether ``pip install ...`` installs the clone (``.``, ``'.[view]'``) and names no release
    of the package (``harp-nlp``, ``'harp_nlp[view]>=0.1'``)."""
    args = [a.strip("'\"") for a in line.split()[2:] if not a.startswith("-")]
    release = any(re.fullmatch(r"harp[-_]nlp(?:\[[\w,]+\])?(?:[<>=!~].*)?", a, re.I) for a in args)
    return bool(args) and re.fullmatch(r"\.(?:\[[\w,]+\])?", args[0]) is not None and not release


def test_install_lines_install_from_the_clone():
    """Issue 23: the viewer and Dask guides said ``pip install 'harp-nlp[view]'``, as if there
    were a release on a package index. Every install line installs the clone (``.``), with the
    extra it needs, and fits a code block at 1280 px (80 characters: Material shows 83 there)."""
    texts = {str(p.relative_to(ROOT)): p.read_text() for p in PROSE}
    texts |= {f"(generated) {path}": text for path, text in hooks.pages().items()}
    wrong, wide = [], []
    for where, text in texts.items():
        for line in install_lines(text):
            if not installs_the_clone(line):
                wrong.append(f"{where}: {line}")
        for lang, body, _ in blocks_of(text):
            if lang in ("sh", "bash", "console", "text", ""):      # shell blocks (not sources)
                wide += [f"{where}: {line}" for line in body.splitlines() if "pip install" in line and len(line) > 80]
    assert not wrong, wrong
    assert not wide, wide


def test_the_built_site_installs_from_the_clone_only(site):
    """No built page names a release to install, the generated ones (docstrings, CLI help)
    included: ``harp-nlp[view]``, ``pip install harp_nlp``."""
    import html

    release = re.compile(r"harp[-_]nlp\[[\w,]+\]|pip install (?:-\S+ )*['\"]?harp[-_]nlp\b", re.I)
    wrong = [f"{page.relative_to(site)}: {m}" for page in site.rglob("*.html")
             for m in release.findall(html.unescape(_text(page)))]
    assert not wrong, wrong[:10]


def test_the_install_check_can_fail():
    assert install_lines("run `pip install 'harp-nlp[view]'`") == ["pip install 'harp-nlp[view]'"]
    assert install_lines("```sh\npip install -e '.[test]' && pytest\n```") == ["pip install -e '.[test]'"]
    assert installs_the_clone("pip install -e '.[test]'") and installs_the_clone("pip install '.[view]' in the clone")
    assert not installs_the_clone("pip install 'harp-nlp[view]'") and not installs_the_clone("pip install harp_nlp")
    assert not installs_the_clone("pip install . harp-nlp==0.1") and not installs_the_clone("pip install")


#: A reference to a page of the manual written as text, not as a link.
UNLINKED = re.compile(r"(?<![/\w])docs/[\w/.-]+\.md\b")


def unlinked_references(text: str) -> list[str]:
    """``docs/...md`` references outside links and code blocks (a link's text or target is fine)."""
    text = FENCED.sub("", text)
    text = re.sub(r"\[[^\]]*\]\([^)]*\)", "", text)           # [text](target)
    return UNLINKED.findall(text)


def test_references_to_the_manuals_pages_are_links():
    """Issue 23: 39 references like "docs/model.md §7" were plain text. In the Markdown pages
    each is a link; in the built site (the docstrings of the API pages too) none is left plain."""
    sources = [p for p in PROSE if p.name != "CHANGELOG.md"]       # the changelog: its history
    plain = [f"{p.relative_to(ROOT)}: {r}" for p in sources for r in unlinked_references(p.read_text())]
    assert not plain, plain


def test_the_built_site_links_every_reference_to_its_pages(site):
    plain = []
    for page in site.rglob("*.html"):
        html = page.read_text()
        article = re.search(r"<article\b.*?</article>", html, re.S)
        body = re.sub(r"<pre\b.*?</pre>|<a\b.*?</a>|<[^>]*>", "", article[0] if article else "", flags=re.S)
        plain += [f"{page.relative_to(site)}: {m}" for m in re.findall(r"docs/[\w/.-]+\.md(?: §[\d.]+)?", body)]
    assert not plain, plain[:20]


def test_the_reference_checks_can_fail():
    assert unlinked_references("the defaults of docs/model.md §7, and") == ["docs/model.md"]
    assert unlinked_references("the [defaults](model.md#7-default) and [docs/model.md](docs/model.md)") == []
    urls = {"model.md": "model/"}
    html = hooks.link_references("<p>see docs/model.md §7 and docs/nope.md</p>", "reference/api/model/", urls)
    assert '<a href="../../../model/#7-default-robot-the-papers-prototype">docs/model.md §7</a>' in html
    assert "and docs/nope.md</p>" in html                                  # no such page: left plain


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
ELSEWHERE = {"04_ompl_planner": "tests/test_planning_ompl.py", "11_viewer_screenshot": "tests/test_view.py",
             "14_manual_screenshots": "tests/test_docs.py"}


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
        # issue 23: the headline (35 N, the paper's numbers) first, not behind a sideways scroll
        assert rows[0].startswith("| shape | T=35 | paper at 35 N | weakest link at 35 N | T=5 |"), rows[0]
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


def _png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n", path
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


def test_the_screenshots_example_takes_the_viewer_and_three_manual_pages(site, tmp_path, monkeypatch):
    """Issue 23: the home page's screenshots are made by ``examples/14_manual_screenshots.py``,
    here on the site this file built; each is the page at 1280 × 800, the viewer showing its payload."""
    pytest.importorskip("playwright.sync_api")
    pytest.importorskip("viser")
    if not Path("/usr/bin/chromium").exists():
        pytest.skip("no /usr/bin/chromium")
    import runpy

    path = ROOT / "examples" / "14_manual_screenshots.py"
    monkeypatch.setattr(sys, "argv", [str(path), "--site", str(site), "--out", str(tmp_path)])
    monkeypatch.setattr(sys, "path", list(sys.path))
    runpy.run_path(str(path), run_name="__main__")
    shots = sorted(p.name for p in tmp_path.glob("screenshot_*.png"))
    assert shots == ["screenshot_api.png", "screenshot_getting_started.png", "screenshot_solving.png",
                     "screenshot_viewer.png"]
    home = (ROOT / "docs" / "index.md").read_text()
    for name in shots:
        assert _png_size(tmp_path / name) == (1280, 800), name
        assert (tmp_path / name).stat().st_size > 20_000, f"{name}: a blank page"
        assert f"(figures/{name})" in home and (ROOT / "docs" / "figures" / name).exists(), name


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
    # the test command, on two lines so that it fits a code block at 1280 px
    command = " && ".join(re.search(r"^(python3 -m venv .*)\n(pip install .*pytest -q)$", readme, re.M).groups())
    ci = " ".join((ROOT / ".ci" / "run").read_text().split())
    steps = [" ".join(step.split()) for step in command.split("&&")]
    assert all(step in ci for step in steps), ".ci/run runs the README's test command"
    assert ci.index(steps[-1]) > ci.index(steps[0]), "in the README's order"
    for page in ("docs/getting-started.md", "docs/reference/limits.md", "docs/guide/planning.md",
                 "docs/reference/cli.md", "docs/reference/api/index.md", "CONTRIBUTING.md", "CHANGELOG.md"):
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
