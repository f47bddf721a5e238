"""MkDocs hooks: the manual's generated pages, made at build time from the code itself.

Nothing generated is committed, so nothing generated can be stale:

- ``reference/cli.md``: the marker ``<!-- generate: cli -->`` becomes every command, every
  option and its default, walked from the argparse parsers of ``harp_nlp.cli.main``;
- ``reference/problem-file.md``: every key of a problem file, from ``harp_nlp.model.keys.KEYS``
  (the table the reader takes its allowed keys from);
- ``reference/limits.md``: ``<!-- generate: limits -->`` becomes the constants of
  ``harp_nlp/limits.py`` with their comments;
- ``reference/json-schemas.md``: the JSON Schemas of ``harp_nlp/schemas/*.json``;
- ``reference/api/``: the API reference, one page per layer (``API_PAGES``: solving first), a
  mkdocstrings entry for every name in ``harp_nlp.__all__`` under its public name, and the
  index page's table of them (``<!-- generate: api -->``);
- ``gallery/``: ``examples/README.md`` and one page per numbered example (its docstring, its
  figures, its source);
- ``contributing.md`` and ``changelog.md``: the repository's CONTRIBUTING.md and CHANGELOG.md;
- ``assets/logo.svg``: the site's logo and favicon, the vertical S drawn by the model.

Every page's plain-text references to the manual's pages (``docs/model.md §7``, as docstrings
write them) become links when the site is built (``link_references``).

``tests/test_docs.py`` imports this file and checks the generated text as well as the site.
"""
from __future__ import annotations

import argparse
import ast
import importlib
import inspect
import json
import re
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
MARKER = re.compile(r"<!-- generate: ([a-z-]+) -->")


# -- command line -------------------------------------------------------------------------------
def _subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _cell(text: Any) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _default(action: argparse.Action) -> str:
    if action.required:
        return "required"
    if isinstance(action, (argparse._StoreTrueAction, argparse._StoreFalseAction)):
        return "off" if isinstance(action, argparse._StoreTrueAction) else "on"
    d = action.default
    if d is None or d is argparse.SUPPRESS:
        return "-"
    if isinstance(d, (list, tuple)):
        return "`" + " ".join(map(str, d)) + "`"
    return f"`{d}`"


def command_options() -> dict[str, list[str]]:
    """Every command of ``harp-nlp`` and its option strings (``-h`` excluded)."""
    from harp_nlp.cli.main import _parser

    out = {}
    for name, sub in _subcommands(_parser()).items():
        out[name] = [s for a in sub._actions for s in a.option_strings if s not in ("-h", "--help")]
    return out


def cli_reference() -> str:
    """Markdown for every command: its description, usage, and a table of its arguments."""
    from harp_nlp.cli.main import _parser

    root = _parser()
    lines = []
    for name, sub in _subcommands(root).items():
        lines += [f"## `harp-nlp {name}`", ""]
        if sub.description:
            lines += [sub.description, ""]
        usage = sub.format_usage().replace("usage: ", "", 1).strip()
        lines += ["```text", usage, "```", "", "| argument | value | default | what it does |",
                  "|---|---|---|---|"]
        for a in sub._actions:
            if a.option_strings in (["-h", "--help"],):
                continue
            names = ", ".join(f"`{s}`" for s in a.option_strings) or f"`{a.metavar or a.dest}`"
            if a.choices and not isinstance(a, argparse._SubParsersAction):
                value = " \\| ".join(f"`{c}`" for c in a.choices)
            elif a.nargs == 0:
                value = "(flag)"
            else:
                metavar = a.metavar or a.dest.upper()
                value = f"`{metavar}`" + (" ..." if a.nargs in ("+", "*") else "")
            helptext = "" if a.help in (None, argparse.SUPPRESS) else a.help
            if a.help == argparse.SUPPRESS:
                helptext = "(hidden: a deprecated alias)"
            if a.option_strings:
                default = _default(a)
            else:                                   # a positional: required unless * or ?
                default = "required" if a.nargs not in ("*", "?") else _default(a)
            if helptext and "%(" in helptext:
                helptext = helptext % {**vars(a), "prog": sub.prog}
            lines.append(f"| {names} | {value} | {_cell(default)} | {_cell(helptext)} |")
        lines.append("")
    return "\n".join(lines)


# -- problem file ---------------------------------------------------------------------------
def problem_file_reference() -> str:
    """Markdown table of every key of a problem file, from ``harp_nlp.model.keys``."""
    from harp_nlp.model.keys import KEYS, REQUIRED

    def show(v: Any) -> str:
        if v is None:
            return "none"
        if v == REQUIRED:
            return "**required**"
        if v == {}:
            return "`{}`"
        if v == "":
            return '`""`'
        return f"`{json.dumps(v) if not isinstance(v, str) else v}`"

    lines = ["| key | type | default | unit | limit | meaning |", "|---|---|---|---|---|---|"]
    for k in KEYS:
        lines.append(f"| `{k.path}` | {_cell(k.type)} | {show(k.default)} | {_cell(k.unit)} | "
                     f"{_cell(k.limit)} | {_cell(k.description)} |")
    return "\n".join(lines)


# -- limits ------------------------------------------------------------------------------------
def limits_table() -> list[tuple[str, Any, str]]:
    """(name, value, comment) of every constant of ``harp_nlp/limits.py``, in source order; a
    constant without its own ``#:`` comment shares the one above it."""
    import harp_nlp.limits as limits

    rows, comment, last = [], [], ""
    for line in Path(limits.__file__).read_text().splitlines():
        if line.startswith("#:"):
            comment.append(line[2:].strip())
            continue
        m = re.match(r"^([A-Z_][A-Z0-9_]*)\s*=", line)
        if m:
            text = " ".join(comment) or last
            rows.append((m.group(1), getattr(limits, m.group(1)), text))
            last, comment = text, []
        elif not line.strip():
            comment = []
    return rows


def limits_reference() -> str:
    lines = ["| constant | value | what it bounds |", "|---|---|---|"]
    for name, value, text in limits_table():
        shown = f"{value:,}" if isinstance(value, int) else str(value)
        lines.append(f"| `{name}` | {shown} | {_cell(text)} |")
    return "\n".join(lines)


# -- JSON schemas ----------------------------------------------------------------------------
def schema_files() -> list[Path]:
    return sorted((ROOT / "harp_nlp" / "schemas").glob("*.json"))


def _type(spec: dict) -> str:
    t = spec.get("type", "")
    if isinstance(t, list):
        t = " or ".join(t)
    if "$ref" in spec:
        t = spec["$ref"].rsplit("/", 1)[-1]
    if "enum" in spec:
        t = " \\| ".join(f"`{json.dumps(v)}`" for v in spec["enum"])
    if "const" in spec:
        t = f"`{json.dumps(spec['const'])}`"
    return t or "any"


def _rows(props: dict, required: set, prefix: str, depth: int = 0):
    """(dotted key, spec, required) of an object's properties, and of the objects inside it
    (``links[].F_N``), two levels deep."""
    for k, spec in props.items():
        spec = spec if isinstance(spec, dict) else {}
        yield f"{prefix}{k}", spec, k in required
        if depth >= 2:
            continue
        inner, mark = spec, ""
        if spec.get("type") == "array" or "items" in spec:
            inner, mark = spec.get("items", {}) if isinstance(spec.get("items"), dict) else {}, "[]"
        if isinstance(inner.get("properties"), dict):
            yield from _rows(inner["properties"], set(inner.get("required", [])), f"{prefix}{k}{mark}.", depth + 1)


def json_schemas_reference() -> str:
    files = schema_files()
    if not files:
        return ("No schemas ship with this version yet: `harp_nlp/schemas/*.json` is where they "
                "go, and this page lists every one of them when they are there.")
    lines = []
    for f in files:
        schema = json.loads(f.read_text())
        lines += [f"## `{f.stem}`", ""]
        if schema.get("description"):
            lines += [schema["description"], ""]
        lines += [f"`{f.relative_to(ROOT)}`, `$id` `{schema.get('$id', '-')}`; `harp-nlp schema {f.stem}` "
                  "prints it.", ""]
        props = schema.get("properties", {})
        if props:
            required = set(schema.get("required", []))
            lines += ["| key | type | required | meaning |", "|---|---|---|---|"]
            for k, spec, req in _rows(props, required, ""):
                lines.append(f"| `{k}` | {_cell(_type(spec))} | {'yes' if req else ''} | "
                             f"{_cell(spec.get('description', ''))} |")
            lines.append("")
        lines += ["??? note \"The whole schema\"", "", "    ```json"]
        lines += ["    " + line for line in json.dumps(schema, indent=2).splitlines()]
        lines += ["    ```", ""]
    return "\n".join(lines)


# -- Python API ------------------------------------------------------------------------------
#: The pages of the API reference, in reading order: (file stem, title, what the page holds).
API_PAGES = (
    ("solving", "Solving", "Read a problem, solve it, read the result: the entry points and what they return."),
    ("planning", "Planning", "Shapes that hold the payload: plan, deploy, check, and the CasADi blocks."),
    ("studies", "Studies", "A designer's studies: tensions, envelopes, sensitivities, sweeps, study files."),
    ("uncertainty", "Uncertainty", "The payload when the robot's parameters are known to a tolerance."),
    ("model", "The model", "The robot, its shapes, the joint wrenches and the contact ([the model](../../model.md))."),
    ("errors", "Errors, constants and the rest", "The exception types, the constants, the C library and the viewer."),
)
#: Names placed by hand: the solving page opens with what a newcomer calls first.
API_FIRST = {"solving": ("load_problem", "solve", "solve_batch", "Result")}


def public(name: str) -> Any:
    """``harp_nlp.<name>``; a callable module (``harp_nlp.view``, once its subpackage is imported)
    stands for the function of the same name it holds."""
    import harp_nlp

    obj = getattr(harp_nlp, name)
    if inspect.ismodule(obj) and callable(obj) and callable(getattr(obj, name, None)):
        return getattr(obj, name)
    return obj


def public_names() -> list[str]:
    import harp_nlp

    return list(harp_nlp.__all__)


def _is_documented_object(obj: Any) -> bool:
    return inspect.isclass(obj) or inspect.isroutine(obj) or inspect.ismodule(obj)


def _definition(name: str) -> str:
    """The dotted path where ``harp_nlp.<name>`` is defined."""
    obj = public(name)
    if inspect.ismodule(obj):
        return obj.__name__
    return f"{obj.__module__}.{obj.__qualname__}"


def is_alias(name: str) -> bool:
    """Whether ``harp_nlp.<name>`` is defined under another name (``solve_batch`` is
    ``payload_batch``)."""
    return _definition(name).rsplit(".", 1)[-1] != name


def api_path(name: str) -> str:
    """What mkdocstrings renders for ``harp_nlp.<name>``, which is also the entry's anchor: the
    definition, or for an alias the public path itself, so that its heading and signature show
    the public name (an alias is imported in ``harp_nlp/__init__.py``, where griffe finds it)."""
    return f"harp_nlp.{name}" if is_alias(name) else _definition(name)


def api_layer(name: str) -> str:
    """The API page of ``harp_nlp.<name>``: one of ``API_PAGES``, by the module defining it."""
    for page, first in API_FIRST.items():
        if name in first:
            return page
    obj = public(name)
    if not _is_documented_object(obj):
        return "errors"                                      # the constants' table
    module = _definition(name)
    for prefix, page in (("harp_nlp.model.uncertainty", "uncertainty"),
                         ("harp_nlp.studies.uncertainty", "uncertainty"),
                         ("harp_nlp.solvers.", "solving"), ("harp_nlp.options.", "solving"),
                         ("harp_nlp.planning.", "planning"), ("harp_nlp.studies.", "studies"),
                         ("harp_nlp.model.", "model")):
        if module.startswith(prefix) or module == prefix.rstrip("."):
            return page
    return "errors"


def api_pages() -> dict[str, list[str]]:
    """Page stem -> the public names it documents, in reading order (constants excluded)."""
    out: dict[str, list[str]] = {stem: list(API_FIRST.get(stem, ())) for stem, _, _ in API_PAGES}
    for name in public_names():
        if _is_documented_object(public(name)) and name not in out[api_layer(name)]:
            out[api_layer(name)].append(name)
    return out


def constant_names() -> list[str]:
    return [n for n in public_names() if not _is_documented_object(public(n))]


def _constant_comment(module: str, name: str) -> str:
    source = Path(importlib.import_module(module).__file__).read_text().splitlines()
    for i, line in enumerate(source):
        if re.match(rf"^(?:[A-Z_, ]*\b{name}\b[A-Z_, ]*)=", line) or re.match(rf"^{name}\s*[:=]", line):
            comment = []
            j = i - 1
            while j >= 0 and source[j].startswith("#:"):
                comment.insert(0, source[j][2:].strip())
                j -= 1
            trailing = line.split("#:", 1)[1].strip() if "#:" in line else ""
            return " ".join(comment) or trailing
    return ""


def _constant_module(name: str) -> str:
    import harp_nlp

    for mod in ("harp_nlp.solvers.result", "harp_nlp.model.contact", "harp_nlp.solvers.solve",
                *sorted(m for m in _modules())):
        try:
            m = importlib.import_module(mod)
        except Exception:                                   # pragma: no cover - optional extras
            continue
        if name in vars(m) and vars(m)[name] is getattr(harp_nlp, name) and mod != "harp_nlp":
            return mod
    return "harp_nlp"


def _modules() -> list[str]:
    pkg = ROOT / "harp_nlp"
    out = []
    for f in pkg.rglob("*.py"):
        rel = f.relative_to(ROOT).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if any(p.startswith("_") for p in parts[1:]) or "cli" in parts:
            continue
        out.append(".".join(parts))
    return out


def constant_value(value: Any) -> str:
    """A constant as the table shows it: its repr, except that a table of functions (``METHODS``)
    shows its keys, not ``<function _nlp at 0x...>``."""
    if isinstance(value, dict) and any(callable(v) for v in value.values()):
        return "{" + ", ".join(f"{k!r}: ..." for k in value) + "}"
    return repr(value)


def _entry(name: str) -> list[str]:
    lines = []
    if not is_alias(name):                          # an alias's own anchor is harp_nlp.NAME
        lines += [f'<span id="harp_nlp.{name}"></span>', ""]
    lines += [f"::: {api_path(name)}", "    options:", f"      heading: \"harp_nlp.{name}\"",
              f"      toc_label: \"{name}\""]
    if inspect.ismodule(public(name)):              # its members with entries of their own: once
        shown = [n for n in public_names() if n != name and _is_documented_object(public(n))
                 and _definition(n).rsplit(".", 1)[0] == api_path(name)]
        lines.append("      filters: " + json.dumps(["!^_"] + [f"!^{n}$" for n in shown]))
    return lines + [""]


def api_page(stem: str) -> str:
    """The Markdown of one API page: a mkdocstrings entry per name; the last page also has the
    constants' table."""
    import harp_nlp

    title, intro = next((t, i) for s, t, i in API_PAGES if s == stem)
    lines = [f"# {title}", "", intro, ""]
    for name in api_pages()[stem]:
        lines += _entry(name)
    if stem == "errors":
        lines += ["## Constants", "", "| name | value | defined in | meaning |", "|---|---|---|---|"]
        for name in constant_names():
            module = _constant_module(name)
            lines.append(f"| <span id=\"harp_nlp.{name}\"></span>`harp_nlp.{name}` | "
                         f"`{_cell(constant_value(getattr(harp_nlp, name)))}` | `{module}` | "
                         f"{_cell(_constant_comment(module, name))} |")
    return "\n".join(lines) + "\n"


def api_index() -> str:
    """The API reference's first page: each page, what it holds and its names, linked."""
    pages = api_pages()
    lines = ["| page | what it holds | names |", "|---|---|---|"]
    for stem, title, intro in API_PAGES:
        names = pages[stem] + (constant_names() if stem == "errors" else [])
        links = ", ".join(f"[`{n}`]({stem}.md#harp_nlp.{n})" for n in names)
        lines.append(f"| [{title}]({stem}.md) | {_cell(intro)} | {links} |")
    return "\n".join(lines) + "\n"


# -- gallery -----------------------------------------------------------------------------------
def examples() -> list[Path]:
    """The numbered tutorials, ``examples/NN_name.py``, in order."""
    return sorted(p for p in EXAMPLES.glob("[0-9][0-9]_*.py"))


def example_doc(path: Path) -> str:
    return ast.get_docstring(ast.parse(path.read_text())) or ""


def _title(path: Path) -> str:
    number, _, rest = path.stem.partition("_")
    return f"{number}. {rest.replace('_', ' ')}"


def example_page(path: Path) -> str:
    doc = example_doc(path)
    first, _, body = doc.partition("\n")
    figures = sorted(set(re.findall(r"docs/figures/[\w.-]+\.png", path.read_text())),
                     key=path.read_text().index)
    lines = [f"# {_title(path)}", "", f"**{first.strip()}**", "", body.strip("\n"), "",
             "Run it from the repository root:", "", "```sh", f"python examples/{path.name}", "```", ""]
    if figures:
        lines += ["## What it draws", ""]
        for fig in figures:
            rel = fig.replace("docs/", "../", 1)
            lines += [f"![{Path(fig).stem}]({rel})", ""]
    lines += ["## The source", "", "```python", path.read_text().rstrip(), "```", ""]
    return "\n".join(lines)


def gallery_index() -> str:
    text = (EXAMPLES / "README.md").read_text()
    return re.sub(r"\]\((\d\d_\w+)\.py\)", r"](\1.md)", _root_links(text, depth=1))


def _root_links(text: str, depth: int) -> str:
    """Links written from the repository root (``docs/model.md``), or from a folder beside
    ``docs/`` (``../docs/model.md``), made relative to a page ``depth`` folders below the site
    root."""
    return re.sub(r"\]\((?:\.\./)?docs/", "](" + "../" * depth, text)


# -- the logo ------------------------------------------------------------------------------
LOGO_PROBLEM = ROOT / "problems" / "vertical_s.yaml"
LOGO_HEIGHTS = 4.0        #: the logo draws heights 4 × (the ±3° S would look straight at 48 px)


def logo_svg(problem_file: Path = LOGO_PROBLEM) -> str:
    """The site's logo and favicon, drawn as the snake figures are (``harp-nlp plot``): the
    vertical S seen from the side (heights ×``LOGO_HEIGHTS``), its links coloured by friction utilisation at its payload
    (viridis), the weakest joint ringed in red. Computed by the model when the site is built."""
    import numpy as np
    from matplotlib import cm, colors

    import harp_nlp
    from harp_nlp.model.kinematics import link_origins
    from harp_nlp.studies.plots import utilisation

    problem = harp_nlp.load_problem(problem_file)
    result = harp_nlp.solve(problem, method="closed-form")
    util = np.minimum(utilisation(problem, result.payload), 1.0)
    origins = link_origins(problem.shape.phi, problem.shape.theta, problem.robot.link_length)
    xz = origins[:, [0, 2]]                                          # O_0 (the base) .. O_n
    lo, hi = xz.min(axis=0), xz.max(axis=0)
    scale = 38.0 / (hi - lo)[0]
    pts = [(5 + (x - lo[0]) * scale, 24 - LOGO_HEIGHTS * (z - (lo[1] + hi[1]) / 2) * scale) for x, z in xz]
    out = ['<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 48 48" width="48" height="48">']
    for i, ((x0, y0), (x1, y1)) in enumerate(zip(pts, pts[1:])):
        colour = colors.to_hex(cm.viridis(util[i]))
        out.append(f'<line x1="{x0:.2f}" y1="{y0:.2f}" x2="{x1:.2f}" y2="{y1:.2f}" stroke="{colour}" '
                   'stroke-width="3.6" stroke-linecap="round"/>')
    wx, wy = pts[result.weakest_link - 1]                           # joint i: the origin of link i-1
    out.append(f'<circle cx="{wx:.2f}" cy="{wy:.2f}" r="3.6" fill="none" stroke="#e53935" stroke-width="1.5"/>')
    return "\n".join(out + ["</svg>", ""])


# -- the hooks ---------------------------------------------------------------------------------
GENERATED = {
    "contributing.md": lambda: _root_links((ROOT / "CONTRIBUTING.md").read_text(), depth=0),
    "changelog.md": lambda: _root_links((ROOT / "CHANGELOG.md").read_text(), depth=0),
    "gallery/index.md": gallery_index,
    "assets/logo.svg": logo_svg,
    **{f"reference/api/{stem}.md": (lambda stem=stem: api_page(stem)) for stem, _, _ in API_PAGES},
}
#: Markers of the committed pages, and what replaces each when the site is built.
MARKERS = {"cli": cli_reference, "limits": limits_reference, "problem-file": problem_file_reference,
           "json-schemas": json_schemas_reference, "api": api_index}


def pages() -> dict[str, str]:
    """Every generated page: site path -> Markdown."""
    out = {path: make() for path, make in GENERATED.items()}
    for ex in examples():
        out[f"gallery/{ex.stem}.md"] = example_page(ex)
    return out


API_INDEX = "reference/api/index.md"


def _api_nav(nav: list) -> None:
    """The nav entry of the API index (``Python API: reference/api/index.md``) becomes a section:
    the index, then one entry per page of ``API_PAGES``."""
    for i, entry in enumerate(nav):
        if not isinstance(entry, dict):
            continue
        for title, value in entry.items():
            if value == API_INDEX:
                nav[i] = {title: [API_INDEX] + [{t: f"reference/api/{s}.md"} for s, t, _ in API_PAGES]}
            elif isinstance(value, list):
                _api_nav(value)


def on_config(config, **kwargs):
    nav = config.get("nav") or []
    for i, entry in enumerate(nav):
        if isinstance(entry, dict) and "Gallery" in entry:
            nav[i] = {"Gallery": ["gallery/index.md"] + [{_title(ex): f"gallery/{ex.stem}.md"}
                                                         for ex in examples()]}
    _api_nav(nav)
    return config


def on_files(files, config, **kwargs):
    from mkdocs.structure.files import File

    for path, text in pages().items():
        files.append(File.generated(config, path, content=text))
    return files


def on_page_markdown(markdown, page, config, files, **kwargs):
    return MARKER.sub(lambda m: MARKERS[m.group(1)](), markdown)


#: A Sphinx role left in a docstring (``:func:`solve```), as mkdocstrings renders it.
ROLE = re.compile(r":(?:py:)?(?:func|class|meth|data|mod|attr|exc|obj):(?=<code)")


#: A reference written as plain text, as docstrings do (``docs/model.md §8.5``): the file, and
#: the section number if any.
REFERENCE = re.compile(r"docs/(?P<path>[\w/.-]+?\.md)(?P<section> §(?P<number>\d+(?:\.\d+)*))?")
#: What a reference must not be rewritten inside: code blocks, links, and tags themselves.
_KEEP = re.compile(r"<pre\b.*?</pre>|<a\b.*?</a>|<[^>]*>", re.S)


def section_anchor(path: str, number: str) -> str | None:
    """The anchor of the heading ``## N. Title`` / ``### N.M Title`` of ``docs/<path>``, as the toc
    extension makes it; None if there is no such section."""
    from markdown.extensions.toc import slugify

    for line in (ROOT / "docs" / path).read_text().splitlines():
        m = re.match(rf"^#+ {re.escape(number)}\.?\s+(.*)$", line)
        if m:
            return slugify(re.sub(r"[`*]", "", f"{number}{'' if '.' in number else '.'} {m.group(1)}"), "-")
    return None


def link_references(html: str, page_url: str, urls: dict[str, str]) -> str:
    """Plain-text references to the manual's pages (``docs/model.md §7``) in rendered HTML made
    links, outside code blocks and links; ``urls`` maps a page's source path to its URL. A
    reference to a missing page or section is left as it is (the docs test finds it)."""
    from mkdocs.utils import get_relative_url

    def link(m: re.Match) -> str:
        url = urls.get(m["path"])
        anchor = section_anchor(m["path"], m["number"]) if m["number"] else ""
        if url is None or anchor is None:
            return m[0]
        href = get_relative_url(url, page_url) + (f"#{anchor}" if anchor else "")
        return f'<a href="{href}">{m[0]}</a>'

    out, pos = [], 0
    for keep in _KEEP.finditer(html):
        out += [REFERENCE.sub(link, html[pos:keep.start()]), keep[0]]
        pos = keep.end()
    return "".join(out + [REFERENCE.sub(link, html[pos:])])


def on_page_content(html, page, config, files, **kwargs):
    urls = {f.src_uri: f.url for f in files.documentation_pages()}
    return link_references(ROLE.sub("", html), page.url, urls)
