"""Every name this release renamed, old -> new: the functions of ``harp_nlp``, keyword
arguments, attributes, command-line flags and JSON keys (issue 14, "one meaning per name").

The old names keep working for this release and warn once: a :class:`DeprecationWarning` in
Python, a ``harp-nlp: warning:`` line on stderr on the command line. JSON keys cannot warn: the
keys of :data:`JSON_KEYS` (issue 14) are gone, and each command's ``schema`` number
(``harp-nlp/CMD/1``) marks the new contract; those of :data:`JSON_ALIASES` (issue 22) are
printed under both names for this release. docs/reference/deprecated.md is this table in prose (the tests keep them equal).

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
    ("Plan.program_load", "Plan.nlp_payload"),
    ("Deployment.feasible", "Deployment.success"),
]

#: Command-line flags: (command, old flag, new flag).
FLAGS: list[tuple[str, str, str]] = [
    ("plot", "--out FIG", "--plot FIG"),
    ("uncertainty", "--load F", "--require-payload F"),
    ("deploy", "--csv (no FILE: CSV on stdout)", "--csv - (stdout) or --csv FILE"),
    ("calibrate", "--tendon-friction", "--fit-tendon-friction"),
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

#: JSON keys renamed in this release (issue 22, "one word for one thing"): (command, old key, new
#: key, why). Unlike :data:`JSON_KEYS`, the old key is still printed beside the new one, with the
#: same value, for this release (:func:`harp_nlp.cli.common.wrap_json`; the schemas mark it
#: ``"deprecated": true``); it goes in the next.
JSON_ALIASES: list[tuple[str, str, str, str]] = [
    ("plan", "program_load", "nlp_payload", "the program's uncertified load, as optimize's"),
    ("deploy", "feasible", "success", "as optimize's success, beside its reason"),
    ("envelope", "envelopes[].weakest_payload", "envelopes[].payload",
     "the least over the directions, as optimize's payload beside its payloads"),
    ("study", "summary.payload_quantiles", "summary.quantiles", "as uncertainty's quantiles"),
]

#: JSON values whose meaning changed in this release (no alias can keep them): (command, key,
#: old meaning, new meaning).
JSON_VALUES: list[tuple[str, str, str, str]] = [
    ("solve", "status", "solved for every snake that did not fail",
     "the snake's, in its links' words: solved, slips unloaded (payload 0), unbounded or failed"),
    ("plan", "guesses[].status", "IPOPT's return status (with what failed after it)",
     "ours, solved or failed; IPOPT's words are in guesses[].solver_status"),
]

#: Keys every ``--json`` object now carries first (new, not renamed).
HEADER_KEYS = ("schema", "name", "file", "time_s", "harp_nlp_version")


def markdown() -> str:
    """The tables above as Markdown (docs/reference/deprecated.md holds this text verbatim;
    regenerate with ``python -c "import harp_nlp.deprecations as d; print(d.markdown())"``)."""
    def table(head: tuple[str, ...], rows, code: int | None = None) -> list[str]:
        code = len(head) - (1 if head[-1] == "what changed" else 0) if code is None else code
        out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        out += ["| " + " | ".join(f"`{c}`" if i < code and c
                                  else c for i, c in enumerate(r)) + " |" for r in rows]
        return out + [""]
    lines = ["### Python functions (`harp_nlp.OLD`)", ""]
    lines += table(("old", "new"), sorted(FUNCTIONS.items()))
    lines += ["### Functions of the subpackages", ""] + table(("old", "new"), SUBPACKAGE_FUNCTIONS)
    lines += ["### Arguments", ""] + table(("old", "new"), ARGUMENTS)
    lines += ["### Attributes", ""] + table(("old", "new"), ATTRIBUTES)
    lines += ["### Command-line flags", ""] + table(("command", "old", "new"), FLAGS)
    lines += ["### JSON keys (`--json`)", ""] + table(("command", "old key", "new key", "what changed"), JSON_KEYS)
    lines += ["### JSON keys printed under both names for this release", ""]
    lines += table(("command", "old key", "new key", "what changed"), JSON_ALIASES)
    lines += ["### JSON values that changed meaning", ""]
    lines += table(("command", "key", "was", "now"), JSON_VALUES, code=2)
    return "\n".join(lines).rstrip() + "\n"
