"""``harp-nlp schema [COMMAND]``: the JSON Schema (draft 2020-12) of a command's ``--json``
output, shipped in ``harp_nlp/schemas/COMMAND.json`` (docs/guide/json.md)."""
from __future__ import annotations

import argparse
import json
from importlib import resources

from .common import EXIT_OK, SCHEMA_VERSIONS


def load_schema(command: str) -> dict:
    """The JSON Schema of ``harp-nlp COMMAND --json`` (a dict)."""
    return json.loads(resources.files("harp_nlp.schemas").joinpath(f"{command}.json").read_text("utf-8"))


def register(sub: argparse._SubParsersAction) -> None:
    s = sub.add_parser("schema", help="the JSON Schema of a command's --json output", description=(
        "Print the JSON Schema (draft 2020-12) that a command's --json output validates against; "
        "without COMMAND, list the commands that have one with their schema ids."))
    s.add_argument("name", nargs="?", choices=list(SCHEMA_VERSIONS), metavar="COMMAND",
                   help=f"one of {', '.join(SCHEMA_VERSIONS)}")
    s.set_defaults(run=_run)


def _run(args: argparse.Namespace) -> int:
    if args.name is None:
        for command, version in SCHEMA_VERSIONS.items():
            print(f"{command:<14} harp-nlp/{command}/{version}")
        return EXIT_OK
    print(json.dumps(load_schema(args.name), indent=2))
    return EXIT_OK
