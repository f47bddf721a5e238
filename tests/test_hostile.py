"""Hypothesis properties over the input classes: random YAML text (aliases, nesting, key
types, number forms), random measurement CSVs and random option strings. Each input either
solves, or gives one line and exit status 2, within 10 s and 256 MB of traced memory; never a
traceback. (Bounded for CI: a fixed ``max_examples`` per property, ~15 s in all.)
"""
import contextlib
import io
import tempfile
import time
import tracemalloc
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import ROOT
from harp_nlp.cli.main import main

SECONDS, MEGABYTES = 10.0, 256
SMALL = "robot: {links: 3}\nshape: {arc: {bend_deg: 2}}\ntensions: [20, 20, 20]\n"   # a fast problem


def _bounded_main(argv, cwd: Path):
    """``main(argv)`` in ``cwd``: (exit status, stdout, stderr), asserting the bounds."""
    out, err = io.StringIO(), io.StringIO()
    tracemalloc.start()
    start = time.perf_counter()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), contextlib.chdir(cwd):
            try:
                code = main(argv)
            except SystemExit as e:              # --help and --version exit 0 by design
                assert e.code == 0, (argv, e.code)
                code = 0
    finally:
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    assert time.perf_counter() - start < SECONDS, argv
    assert peak < MEGABYTES << 20, (argv, peak)
    return code, out.getvalue(), err.getvalue()


def _answered(code, out, err, argv):
    assert code in (0, 1, 2), (argv, code)
    assert "Traceback" not in err, (argv, err)
    if code == 2:
        assert out == "" and len(err.strip().splitlines()) == 1, (argv, err)


# -- random YAML text ---------------------------------------------------------------------
NUMBER_FORMS = ["035", "020", "0b11", "1:10", "0x1F", "0o17", "1_000", ".inf", "-.inf", ".nan", "1e400",
                "-0", "1e-3", "20", "3", "0", "-1", "yes", "no", "null", "~", "true", "2001-12-14",
                "''", '"\\x1b[2J"', '"a\\rb"', "'20'", "!!int 35", "!!float 1", "!!str 5", "!!binary aGk="]
SCHEMA_KEYS = ["name", "robot", "shape", "tensions", "load", "gravity", "links", "friction",
               "link_length", "contact_radius", "straight", "arc", "helix", "bend_deg", "twist_deg",
               "joints_deg", "direction", "point", "tendon_angles_deg", "max_bend_deg", "<<"]
scalars = st.one_of(st.sampled_from(NUMBER_FORMS), st.integers(-10**20, 10**20).map(str),
                    st.floats(allow_nan=True, allow_infinity=True).map(repr),
                    st.text(st.characters(codec="utf-8"), max_size=6).map(lambda s: '"' + s.encode("unicode_escape").decode().replace('"', '\\"') + '"'))
keys = st.one_of(st.sampled_from(SCHEMA_KEYS), scalars, st.just("[a, b]"), st.just("{k: v}"), st.just("*a1"))


def _collections(children):
    seq = st.lists(children, max_size=4).map(lambda xs: "[" + ", ".join(xs) + "]")
    mp = st.lists(st.tuples(keys, children), max_size=4).map(
        lambda kv: "{" + ", ".join(f"? {k} : {v}" for k, v in kv) + "}")
    anchored = st.tuples(st.integers(0, 3), st.one_of(seq, mp)).map(lambda a: f"&a{a[0]} {a[1]}")
    return st.one_of(seq, mp, anchored, st.integers(0, 3).map(lambda i: f"*a{i}"))


values = st.recursive(scalars, _collections, max_leaves=12)


_NUMBER = st.sampled_from(["035", "020", "0o17", "0x10", "1e-3", "20", "3", "2.5", "+4", ".5", "1:10", "0b11"])
PLAUSIBLE = {"links": st.sampled_from(["1", "2", "3", "035", "0x3", "3.0", "&n 3"]), "bend": _NUMBER,
             "friction": st.sampled_from(["0.5", ".58", "1e-1", "035", "0o1"]),
             "tensions": st.lists(_NUMBER, min_size=3, max_size=3).map(lambda xs: "[" + ", ".join(xs) + "]"),
             "direction": st.sampled_from(["[1, 0, 0]", "[-1, 0, 0]", "[0, 1, 0]", "[0x1, 0, -1]", "[1e-3, 0, 0]"]),
             "name": st.sampled_from(['"a\\rb"', "yes", "035", "&nm x", '"\\x1b[2J"'])}


def _bomb(width: int, levels: int) -> str:
    """A billion-laughs value: each level holds ``width`` aliases of the one below."""
    chain = [f"&b0 [{', '.join(['x'] * width)}]"]
    chain += [f"&b{i} [{', '.join([f'*b{i - 1}'] * width)}]" for i in range(1, levels)]
    return "[" + ", ".join(chain) + "]"


@st.composite
def yaml_documents(draw):
    """A problem file, some of its values replaced by random ones (numbers in every form,
    anchors, aliases, bombs, deep nesting, odd keys); or, sometimes, random top-level keys."""
    slots = {"name": '"small"', "links": "3", "bend": "2", "tensions": "[20, 20, 20]",
             "direction": "[0, 0, -1]", "friction": "0.58"}
    for slot in draw(st.lists(st.sampled_from(sorted(slots)), max_size=3, unique=True)):
        slots[slot] = draw(st.one_of(PLAUSIBLE.get(slot, values), values,
                                     st.builds(_bomb, st.integers(1, 12), st.integers(1, 12)),
                                     st.integers(1, 3000).map(lambda n: "[" * n + "]" * n)))
    text = (f"name: {slots['name']}\nrobot: {{links: {slots['links']}, friction: {slots['friction']}}}\n"
            f"shape: {{arc: {{bend_deg: {slots['bend']}}}}}\ntensions: {slots['tensions']}\n"
            f"load: {{direction: {slots['direction']}}}\n")
    for _ in range(draw(st.integers(0, 2)) if draw(st.integers(0, 4)) == 0 else 0):
        text += f"{draw(keys)}: {draw(values)}\n"
    return text


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(yaml_documents())
def test_random_yaml_solves_or_gives_one_line(text):
    with tempfile.TemporaryDirectory() as d:
        Path(d, "p.yaml").write_text(text)
        argv = ["solve", "p.yaml", "--method", "closed-form"]
        code, out, err = _bounded_main(argv, Path(d))
        _answered(code, out, err, text)
        assert code == 2 or "payload" in out


# -- random measurement CSVs ------------------------------------------------------------------
COLUMNS = ["problem", "T1", "T2", "T3", "measured_payload", "T4", "T0", "extra", " problem ", "measured_payload"]
CELLS = ["small.yaml", "nope.yaml", "", "1e300", "nan", "-1", "0.5", "1.2", "abc", '"1,5"', "inf",
         "20", "0x10", " 2 ", "small.yaml\x00", "\ufeff1", "../small.yaml", "."]


@st.composite
def csv_texts(draw):
    header = draw(st.lists(st.sampled_from(COLUMNS), min_size=0, max_size=6))
    rows = draw(st.lists(st.lists(st.sampled_from(CELLS), min_size=0, max_size=7), max_size=5))
    bom = "\ufeff" if draw(st.booleans()) else ""
    newline = draw(st.sampled_from(["\n", "\r\n", "\r"]))
    return bom + newline.join([",".join(header)] + [",".join(r) for r in rows]) + newline


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(csv_texts(), st.sampled_from(["validate", "calibrate"]))
def test_random_csvs_solve_or_give_one_line(text, command):
    with tempfile.TemporaryDirectory() as d:
        Path(d, "small.yaml").write_text(SMALL)
        Path(d, "m.csv").write_text(text, newline="")
        argv = [command, "m.csv"] + (["--method", "closed-form"] if command == "validate" else [])
        _answered(*_bounded_main(argv, Path(d)), text)


# -- random option strings --------------------------------------------------------------------
COMMANDS = {
    "solve": ["--method", "--tensions", "--sensitivities", "--json"],
    "plot": ["--out", "--method"],
    "optimize": ["--tension-min", "--tension-max", "--budget", "--require-payload", "--minimize",
                 "--direction", "--json", "--plot"],
    "tension-sweep": ["--levels", "--offsets", "--method", "--csv", "--json", "--plot"],
    "envelope": ["--plane", "--sphere", "--points", "--compare-tensions", "--json", "--plot"],
    "validate": ["--method", "--json", "--plot"],
    "calibrate": ["--ring-radius", "--json"],
}
TOKENS = ["small.yaml", "m.csv", "nope.yaml", ".", "-", "", "out.png", "out.csv", "x.txt", "out.svg",
          "missing/x.png", "nlp", "closed-form", "bisection", "magic", "x-z", "y-z", "q-z", "total",
          "max", "0", "1", "2", "7", "20", "35", "-1", "1e9", "1e300", "nan", "inf", "-inf", "0x10",
          "1,0,0", "-1,0,-1", "0,0,0", "1,2", "a,b,c", "--", "-h", "--version", "--bogus", "=", "--json"]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(sorted(COMMANDS)), st.data())
def test_random_option_strings_answer_or_give_one_line(command, data):
    words = COMMANDS[command] + TOKENS
    argv = [command] + data.draw(st.lists(st.sampled_from(words), max_size=7))
    with tempfile.TemporaryDirectory() as d:
        Path(d, "small.yaml").write_text(SMALL)
        Path(d, "m.csv").write_text("problem,measured_payload\nsmall.yaml,0.2\nsmall.yaml,0.25\n")
        _answered(*_bounded_main(argv, Path(d)), argv)


def test_the_property_inputs_reach_real_solves():
    """The strategies above are not all refusals: the fast problem solves, and so does a CSV."""
    with tempfile.TemporaryDirectory() as d:
        Path(d, "small.yaml").write_text(SMALL)
        Path(d, "m.csv").write_text("problem,measured_payload\nsmall.yaml,0.2\n")
        assert _bounded_main(["solve", "small.yaml", "--method", "closed-form"], Path(d))[0] == 0
        assert _bounded_main(["validate", "m.csv", "--method", "closed-form"], Path(d))[0] == 0
    assert ROOT.is_dir()
