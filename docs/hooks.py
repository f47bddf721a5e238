"""MkDocs hooks: the manual's generated pages, made at build time from the code itself.

Nothing generated is committed, so nothing generated can be stale:

- ``reference/cli.md``: the marker ``<!-- generate: cli -->`` becomes every command, every
  option and its default, walked from the argparse parsers of ``harp_nlp.cli.main``;
- ``reference/problem-file.md``: every key of a problem file, from ``harp_nlp.model.keys.KEYS``
  (the table the reader takes its allowed keys from);
- ``reference/limits.md``: ``<!-- generate: limits -->`` becomes the constants of
  ``harp_nlp/limits.py`` with their comments;
- ``reference/json-schemas.md``: the JSON Schemas of ``harp_nlp/schemas/*.json``;
- ``reference/api.md``: a mkdocstrings entry for every name in ``harp_nlp.__all__``;
- ``gallery/``: ``examples/README.md`` and one page per numbered example (its docstring, its
  figures, its source);
- ``contributing.md`` and ``changelog.md``: the repository's CONTRIBUTING.md and CHANGELOG.md.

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
GROUPS = (("model", "The model"), ("solvers", "Solving"), ("studies", "Studies"),
          ("planning", "Planning"), ("", "Errors, options and the rest"))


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


def api_path(name: str) -> str:
    """The dotted path where ``harp_nlp.<name>`` is defined (what mkdocstrings renders)."""
    obj = public(name)
    if inspect.ismodule(obj):
        return obj.__name__
    return f"{obj.__module__}.{obj.__qualname__}"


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


def api_reference() -> str:
    """A mkdocstrings entry for each public class, function and module of ``harp_nlp``, grouped
    by layer; the constants in a table."""
    import harp_nlp

    groups: dict[str, list[str]] = {g: [] for g, _ in GROUPS}
    constants = []
    for name in public_names():
        obj = public(name)
        if not _is_documented_object(obj):
            constants.append(name)
            continue
        path = api_path(name)
        layer = path.split(".")[1] if path.count(".") >= 2 else ""
        groups[layer if layer in groups else ""].append(name)
    lines = ["Every public name of `harp_nlp` (`harp_nlp.__all__`), generated from its docstring. "
             "Import them from the package itself: `harp_nlp.solve`, `harp_nlp.Problem`, ...", ""]
    for layer, title in GROUPS:
        if not groups[layer]:
            continue
        lines += [f"## {title}", ""]
        for name in groups[layer]:
            lines += [f"::: {api_path(name)}", "    options:", f"      heading: \"harp_nlp.{name}\"", ""]
    lines += ["## Constants", "", "| name | value | defined in | meaning |", "|---|---|---|---|"]
    for name in constants:
        value = getattr(harp_nlp, name)
        module = _constant_module(name)
        lines.append(f"| <span id=\"harp_nlp.{name}\"></span>`harp_nlp.{name}` | `{_cell(repr(value))}` | "
                     f"`{module}` | {_cell(_constant_comment(module, name))} |")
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
    """Links written from the repository root (``docs/model.md``), made relative to a page
    ``depth`` folders below the site root."""
    return re.sub(r"\]\(docs/", "](" + "../" * depth, text)


# -- the hooks ---------------------------------------------------------------------------------
GENERATED = {
    "contributing.md": lambda: _root_links((ROOT / "CONTRIBUTING.md").read_text(), depth=0),
    "changelog.md": lambda: _root_links((ROOT / "CHANGELOG.md").read_text(), depth=0),
    "gallery/index.md": gallery_index,
}
#: Markers of the committed pages, and what replaces each when the site is built.
MARKERS = {"cli": cli_reference, "limits": limits_reference, "problem-file": problem_file_reference,
           "json-schemas": json_schemas_reference, "api": api_reference}


def pages() -> dict[str, str]:
    """Every generated page: site path -> Markdown."""
    out = {path: make() for path, make in GENERATED.items()}
    for ex in examples():
        out[f"gallery/{ex.stem}.md"] = example_page(ex)
    return out


def on_config(config, **kwargs):
    nav = config.get("nav") or []
    for i, entry in enumerate(nav):
        if isinstance(entry, dict) and "Gallery" in entry:
            nav[i] = {"Gallery": ["gallery/index.md"] + [{_title(ex): f"gallery/{ex.stem}.md"}
                                                         for ex in examples()]}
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


def on_page_content(html, page, config, files, **kwargs):
    return ROLE.sub("", html)
