"""Reading input files safely: bounded text, and YAML as version 1.2 reads it, refused fast
when hostile (docs/reference/limits.md).

- Files are read up to :data:`~harp_nlp.limits.MAX_FILE_BYTES` (``/dev/zero`` is refused after
  one bounded read); ``-`` is standard input; a UTF-8 byte-order mark is dropped.
- Before any YAML node is built, one pass over the parser's events (iterative, so 2,000 levels
  of nesting cost nothing) bounds the nesting depth and the node count *with every alias
  expanded*, so an alias bomb is refused before it exists.
- Scalars resolve as in the YAML 1.2 core schema: ``035`` is 35 (not 29, as YAML 1.1 has it),
  ``0o17`` and ``0x1F`` are octal and hex, ``1e-3`` is a float; ``1:10``, ``0b11``, ``1_000``,
  ``yes`` and dates stay text, which the schema then refuses as "expected a number".
- Only plain data is built (null, bool, int, float, str, list, mapping); other tags, keys that
  are not scalars, and duplicate keys are refused.
"""
from __future__ import annotations

import re
import sys
from typing import Any

import yaml

from ..errors import ProblemError
from ..limits import MAX_FILE_BYTES, MAX_YAML_DEPTH, MAX_YAML_NODES

_Parser = getattr(yaml, "cyaml", None) and yaml.cyaml.CParser   # the C parser where PyYAML has it


def read_text(path: Any) -> str:
    """A file's UTF-8 text (``-``: standard input), at most ``MAX_FILE_BYTES``; any defect
    raises :class:`ProblemError` naming the file."""
    file = str(path)
    if not file:
        raise ProblemError("empty file name", file="''")
    try:
        if file == "-":
            if sys.stdin is None:
                raise ProblemError("no standard input to read", file="-")
            data = sys.stdin.buffer.read(MAX_FILE_BYTES + 1)
        else:
            with open(file, "rb") as f:
                data = f.read(MAX_FILE_BYTES + 1)
    except OSError as e:
        raise ProblemError(f"cannot read the file ({e.strerror or type(e).__name__})", file=file) from None
    if len(data) > MAX_FILE_BYTES:
        raise ProblemError(f"larger than {MAX_FILE_BYTES} bytes, the limit for an input file", file=file)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise ProblemError(f"not UTF-8 text (byte {e.start})", file=file) from None


def load_yaml(text: str, file: str) -> Any:
    """The data of one YAML document, bounded and YAML 1.2 (see the module docstring)."""
    try:
        _bound(text)
        return yaml.load(text, Loader=_Loader)  # noqa: S506 - restricted to plain data below
    except yaml.YAMLError as e:
        raise ProblemError(f"not valid YAML: {_reason(e)}", file=file) from None
    except _TooLarge as e:
        raise ProblemError(str(e), file=file) from None


class _TooLarge(Exception):
    pass


def _bound(text: str) -> None:
    """Refuse nesting deeper than MAX_YAML_DEPTH and more than MAX_YAML_NODES nodes with aliases
    expanded, from the event stream alone."""
    loader = _Loader(text)
    try:
        sizes: dict[str, int] = {}               # anchor -> expanded node count
        stack: list[list[Any]] = []              # open collections: [anchor, count]
        while loader.check_event():
            ev = loader.get_event()
            if isinstance(ev, (yaml.SequenceStartEvent, yaml.MappingStartEvent)):
                stack.append([ev.anchor, 1])
                if len(stack) > MAX_YAML_DEPTH:
                    raise _TooLarge(f"nested deeper than {MAX_YAML_DEPTH} levels")
                continue
            if isinstance(ev, (yaml.SequenceEndEvent, yaml.MappingEndEvent)):
                anchor, size = stack.pop()
            elif isinstance(ev, yaml.ScalarEvent):
                anchor, size = ev.anchor, 1
            elif isinstance(ev, yaml.AliasEvent):
                anchor, size = None, sizes.get(ev.anchor, 1)
            else:
                continue
            if anchor is not None:
                sizes[anchor] = size
            if stack:
                stack[-1][1] += size
                size = stack[-1][1]
            if size > MAX_YAML_NODES:
                raise _TooLarge(f"more than {MAX_YAML_NODES} YAML nodes with aliases expanded")
    finally:
        loader.dispose()


# -- YAML 1.2 core schema ---------------------------------------------------------------------
_INT = re.compile(r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$")
_FLOAT = re.compile(r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
                    r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$")
_BOOL = re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$")
_NULL = re.compile(r"^(?:~|null|Null|NULL|)$")


class _Resolver(yaml.resolver.BaseResolver):
    yaml_implicit_resolvers: dict = {}


for _tag, _regexp, _first in (
        ("tag:yaml.org,2002:null", _NULL, ["~", "n", "N", ""]),
        ("tag:yaml.org,2002:bool", _BOOL, list("tTfF")),
        ("tag:yaml.org,2002:int", _INT, list("-+0123456789")),
        ("tag:yaml.org,2002:float", _FLOAT, list("-+0123456789.")),
):
    _Resolver.add_implicit_resolver(_tag, _regexp, _first)


class _Constructor(yaml.constructor.SafeConstructor):
    """Plain data only, YAML 1.2 scalars; non-scalar and duplicate keys refused. Every scalar
    constructor checks its node, so an explicit tag on the wrong node (``!!map [1]``,
    ``!!bool maybe``, ``!!int 0b11``) is a one-line error too."""

    yaml_constructors: dict = {}

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        if not isinstance(node, yaml.MappingNode):
            raise yaml.constructor.ConstructorError(None, None, "expected a mapping", node.start_mark)
        seen = set()
        for key_node, _ in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                raise yaml.constructor.ConstructorError(
                    None, None, "a key must be a plain word, not a list or mapping", key_node.start_mark)
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key '{key}'", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)

    def construct_sequence(self, node: yaml.SequenceNode, deep: bool = False) -> list:
        if not isinstance(node, yaml.SequenceNode):
            raise yaml.constructor.ConstructorError(None, None, "expected a list", node.start_mark)
        return super().construct_sequence(node, deep=deep)

    def _scalar(self, node: yaml.Node, pattern: re.Pattern, what: str) -> str:
        """A scalar node's text, which must match ``pattern`` (YAML 1.2 core schema)."""
        if not isinstance(node, yaml.ScalarNode):
            raise yaml.constructor.ConstructorError(None, None, f"expected {what}", node.start_mark)
        value = node.value
        if len(value) > 40:                           # no number needs more than 40 characters
            raise yaml.constructor.ConstructorError(None, None, f"too long for {what} ({len(value)} "
                                                    "characters)", node.start_mark)
        if not pattern.match(value):
            raise yaml.constructor.ConstructorError(None, None, f"not {what}: {value!r}", node.start_mark)
        return value

    def construct_yaml_null(self, node: yaml.Node) -> None:
        self._scalar(node, _NULL, "null")

    def construct_yaml_bool(self, node: yaml.Node) -> bool:
        return self._scalar(node, _BOOL, "true or false").lower() == "true"

    def construct_yaml_int(self, node: yaml.Node) -> int:
        value = self._scalar(node, _INT, "an integer")
        sign, digits = (-1, value[1:]) if value[0] == "-" else (1, value.lstrip("+"))
        base = {"0o": 8, "0x": 16}.get(digits[:2], 10)
        return sign * int(digits[2:] if base != 10 else digits, base)

    def construct_yaml_float(self, node: yaml.Node) -> float:
        value = self._scalar(node, _FLOAT, "a number")
        return float(value.replace(".inf", "inf").replace(".Inf", "inf").replace(".INF", "inf")
                     .lower().replace(".nan", "nan"))


for _tag, _method in (("null", "construct_yaml_null"), ("bool", "construct_yaml_bool"),
                      ("int", "construct_yaml_int"), ("float", "construct_yaml_float"),
                      ("str", "construct_yaml_str"), ("seq", "construct_yaml_seq"),
                      ("map", "construct_yaml_map")):
    _Constructor.add_constructor(f"tag:yaml.org,2002:{_tag}", getattr(_Constructor, _method))
_Constructor.add_constructor(None, _Constructor.construct_undefined)

if _Parser is not None:
    class _Loader(_Parser, _Constructor, _Resolver):
        def __init__(self, stream: str):
            _Parser.__init__(self, stream)
            _Constructor.__init__(self)
            _Resolver.__init__(self)
else:                                                        # pragma: no cover - libyaml absent
    class _Loader(yaml.reader.Reader, yaml.scanner.Scanner, yaml.parser.Parser,
                  yaml.composer.Composer, _Constructor, _Resolver):
        def __init__(self, stream: str):
            yaml.reader.Reader.__init__(self, stream)
            yaml.scanner.Scanner.__init__(self)
            yaml.parser.Parser.__init__(self)
            yaml.composer.Composer.__init__(self)
            _Constructor.__init__(self)
            _Resolver.__init__(self)


def _reason(e: yaml.YAMLError) -> str:
    mark = getattr(e, "problem_mark", None)
    problem = getattr(e, "problem", None) or str(e).splitlines()[0]
    return f"line {mark.line + 1}, column {mark.column + 1}: {problem}" if mark else problem
