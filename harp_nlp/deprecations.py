"""Every name this release renamed, old -> new: the functions of ``harp_nlp``, keyword
arguments, attributes, command-line flags and JSON keys (issue 14, "one meaning per name").

The old names keep working for this release and warn once: a :class:`DeprecationWarning` in
Python, a ``harp-nlp: warning:`` line on stderr on the command line. JSON keys cannot warn:
their old names are gone, and each command's ``schema`` number (``harp-nlp/CMD/1``) marks the
new contract. docs/reference/deprecated.md is this table in prose (the tests keep them equal).

No imports: this module is read by ``harp_nlp/__init__.py`` before anything else.
"""
from __future__ import annotations

#: ``harp_nlp.OLD`` -> ``harp_nlp.NEW``: public functions are verb phrases.
FUNCTIONS: dict[str, str] = {
    "contact_state": "solve_contact",
    "deployment": "plan_deployment",
    "envelope": "sweep_directions",
    "guaranteed_payload": "guarantee_payload",
    "hold_certificate": "certify_hold",
    "hold_constraints": "add_hold_constraints",
    "joint_wrenches": "compute_joint_wrenches",
    "payload_batch": "solve_batch",
    "payload_distribution": "sample_payload",
    "sensitivities": "differentiate_payload",
    "solver": "get_solver",
    "tension_sweep": "sweep_tensions",
}

#: Functions of the subpackages: (old, new). ``planning.joint_wrenches`` (CasADi) shared its
#: name, not its signature, with the numpy ``harp_nlp.joint_wrenches``.
SUBPACKAGE_FUNCTIONS: list[tuple[str, str]] = [
    ("harp_nlp.planning.joint_wrenches", "harp_nlp.planning.symbolic_wrenches"),
]

#: Keyword and positional arguments: (old use, new use).
ARGUMENTS: list[tuple[str, str]] = [
    ("payload_distribution(..., load=F)", "sample_payload(..., require_payload=F)"),
    ("ValidityChecker(problem, F, obstacles, ...)", "ValidityChecker(problem, require_payload=F, obstacles=...)"),
]

#: Attributes of result objects: (old, new).
ATTRIBUTES: list[tuple[str, str]] = [
    ("PayloadDistribution.load", "PayloadDistribution.require_payload"),
    ("PayloadDistribution.weakest_links", "PayloadDistribution.weakest_link_fractions"),
    ("StudyRun.seconds", "StudyRun.time_s"),
]

#: Command-line flags: (command, old flag, new flag).
FLAGS: list[tuple[str, str, str]] = [
    ("plot", "--out FIG", "--plot FIG"),
    ("uncertainty", "--load F", "--require-payload F"),
    ("deploy", "--csv (no FILE: CSV on stdout)", "--csv - (stdout) or --csv FILE"),
]

#: JSON keys of ``--json`` output: (command, old key, new key, what changed). Dotted paths;
#: ``[]`` is every item of a list.
JSON_KEYS: list[tuple[str, str, str, str]] = [
    ("uncertainty", "load", "require_payload", "the load whose probability of holding is reported"),
    ("uncertainty", "weakest_links", "weakest_link_fractions",
     "how often each (link, binding) is the weakest: weakest_links is a per-direction list elsewhere"),
    ("study", "seconds", "time_s", "time is time_s in every command"),
    ("study", "summary.weakest_link", "summary.weakest_link_counts",
     "a histogram {\"link K\": count}: weakest_link is one link number elsewhere"),
    ("envelope", "envelopes[].payload", "envelopes[].payloads", "one per direction, as optimize's payloads"),
    ("envelope", "envelopes[].weakest_link", "envelopes[].weakest_links",
     "one per direction, as optimize's; null (was 0) where the payload is unbounded"),
    ("envelope", "envelopes[].binding", "envelopes[].bindings", "one per direction; null (was \"\") where unbounded"),
]

#: Keys every ``--json`` object now carries first (new, not renamed).
HEADER_KEYS = ("schema", "name", "file", "time_s", "harp_nlp_version")


def markdown() -> str:
    """The tables above as Markdown (docs/reference/deprecated.md holds this text verbatim;
    regenerate with ``python -c "import harp_nlp.deprecations as d; print(d.markdown())"``)."""
    def table(head: tuple[str, ...], rows) -> list[str]:
        out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        out += ["| " + " | ".join(f"`{c}`" if i < len(head) - (1 if head[-1] == "what changed" else 0) and c
                                  else c for i, c in enumerate(r)) + " |" for r in rows]
        return out + [""]
    lines = ["### Python functions (`harp_nlp.OLD`)", ""]
    lines += table(("old", "new"), sorted(FUNCTIONS.items()))
    lines += ["### Functions of the subpackages", ""] + table(("old", "new"), SUBPACKAGE_FUNCTIONS)
    lines += ["### Arguments", ""] + table(("old", "new"), ARGUMENTS)
    lines += ["### Attributes", ""] + table(("old", "new"), ATTRIBUTES)
    lines += ["### Command-line flags", ""] + table(("command", "old", "new"), FLAGS)
    lines += ["### JSON keys (`--json`)", ""] + table(("command", "old key", "new key", "what changed"), JSON_KEYS)
    return "\n".join(lines).rstrip() + "\n"
