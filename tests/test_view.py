"""The viewer (harp-nlp view, harp_nlp.view): its design state and geometry without a browser,
the command's refusals and Ctrl-C, and the page in a real headless Chromium (playwright driving
Debian's /usr/bin/chromium with software WebGL). One server and one browser for the module;
every wait is bounded."""
from __future__ import annotations

import io
import json
import math
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import harp_nlp
from harp_nlp import ProblemError, load_problem, solve
from harp_nlp.cli.main import main
from harp_nlp.model.body_contacts import BodyContact
from harp_nlp.view.design import Design
from harp_nlp.view.scene import geometry, quaternion_z_to, segments

ROOT = Path(__file__).resolve().parents[1]
STRAIGHT = ROOT / "problems" / "straight.yaml"
CHROMIUM = "/usr/bin/chromium"
ARGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--no-sandbox"]
WAIT_MS = 20_000                       #: bound of every wait on the page
VIEWPORT = {"width": 1280, "height": 800}      #: the window of issue 23's readout and latency


def _cli_payload(path: Path) -> float:
    """The payload that ``harp-nlp solve FILE --method closed-form --json`` prints."""
    out = subprocess.run([sys.executable, "-m", "harp_nlp", "solve", str(path), "--method", "closed-form",
                          "--json"], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)["payload"]


# -- without a browser ---------------------------------------------------------------------------
def test_design_refuses_bad_values_and_keeps_its_state():
    d = Design(load_problem(STRAIGHT))
    before = d.readout().payload
    for key, value, field in (("load_direction", "0,0,0", "load.direction"), ("load_direction", "1,2", "load.direction"),
                              ("tensions[1]", -3, "T2"), ("robot.friction", 0, "friction μ_f"),
                              ("gravity", "a,b,c", "gravity"), ("load", float("nan"), "load F"),
                              ("shape.form", "spiral", "shape.form"), ("method", "guess", "method")):
        with pytest.raises(ProblemError) as e:
            d.set(key, value)
        assert str(e.value).startswith(f"{field}: "), str(e.value)
    assert d.readout().payload == before                     # nothing changed
    assert d.undo_stack == []


@pytest.mark.parametrize("key, text, message", [
    ("tensions[0]", "abc", "T1: not a number"),
    ("tensions[0]", "NaN", "T1: not a number"),
    ("tensions[0]", "", "T1: not a number"),
    ("tensions[0]", "1e9", "T1: 1e+09 N is above the range 0 to 1000 N"),
    ("robot.friction", "19", "friction μ_f: 19 is above the range 0.01 to 2"),
    ("robot.links", "2.5", "links: not a whole number: 2.5"),
    ("robot.links", "1001", "links: 1001 is above the range 1 to 1000"),
    ("robot.contact_radius", "-0.001", "contact radius r_o: -0.001 m is below the range 0.0001 to 1 m"),
    ("robot.link_mass", "inf", "link mass: not a number"),
])
def test_number_box_refuses_a_bad_value_naming_the_field(key, text, message):
    """Regression (issue 23): the slider's own box emptied ``abc`` and read ``1e9`` as 19; every
    number box is now parsed and checked against the limits table before anything is solved."""
    d = Design(load_problem(STRAIGHT))
    before = d.state()
    with pytest.raises(ProblemError) as e:
        d.set(key, text)
    assert str(e.value) == message
    assert d.state() == before


def test_number_boxes_take_what_a_slider_cannot_reach():
    """Tensions past the old 100 N slider end, and 1e2 as 100: the closed form's payload."""
    p = load_problem(STRAIGHT)
    d = Design(p)
    d.set("tensions[1]", "250")
    d.set("tensions[2]", "1e2")
    assert d.problem.tensions == (35.0, 250.0, 100.0)
    assert d.readout().payload == solve(p.with_tensions([35, 250, 100]), method="closed-form").payload
    assert {c.key: c for c in d.controls()}["tensions[1]"].high >= 250     # the slider's span follows


def test_undo_merges_one_control_s_keystrokes_and_reset_goes_back_to_the_file():
    p = load_problem(STRAIGHT)
    d = Design(p)
    for text in ("5", "50"):                                 # typing 50: two values, one step
        d.set("tensions[1]", text)
    d.set("robot.friction", 0.3)
    assert len(d.undo_stack) == 2
    assert d.undo() and d.problem.robot.friction == p.robot.friction and d.problem.tensions[1] == 50
    assert d.undo() and d.problem == p
    assert not d.undo()
    d.set("robot.links", 12)
    d.reset()
    assert d.problem == p and d.undo() and d.problem.robot.links == 12       # reset is a step too
    other = load_problem(ROOT / "problems" / "nonplanar.yaml")
    d.open(other)
    d.set("tensions[0]", 10)
    d.reset()                                                # reset: to the file last opened
    assert d.problem == other


def _closed(problem) -> float | None:
    return solve(problem, method="closed-form").payload


NONPLANAR = ROOT / "problems" / "nonplanar.yaml"
#: The designer's controls: (key, text typed, the problem it makes from problems/nonplanar.yaml:
#: bent, so that the channel length counts, and twisted, so that a 1 mm ring makes torsion bind).
DESIGNER = [
    ("robot.links", "12", lambda p: replace(p, robot=replace(p.robot, links=12),
                                            shape=harp_nlp.shapes.helix(12, bend_deg=3, twist_deg=18))),
    ("robot.link_length", "0.01", lambda p: replace(p, robot=replace(p.robot, link_length=0.01))),
    ("robot.channel_length", "0.005", lambda p: replace(p, robot=replace(p.robot, channel_length=0.005))),
    ("robot.contact_radius", "0.007", lambda p: replace(p, robot=replace(p.robot, contact_radius=0.007))),
    ("robot.ring_radius", "0.001", lambda p: replace(p, robot=replace(p.robot, ring_radius=0.001))),
    ("robot.tendon_radius", "0.004", lambda p: replace(p, robot=replace(p.robot, tendon_radius=0.004))),
    ("robot.link_mass", "0.01", lambda p: replace(p, robot=replace(p.robot, link_mass=0.01))),
    ("robot.tendon_angles_deg", "-80,30,150", lambda p: replace(p, robot=replace(p.robot, tendon_angles_deg=(-80, 30, 150)))),
    ("load_point", "0,0.002,0", lambda p: replace(p, load_point=(0.0, 0.002, 0.0))),
]


@pytest.mark.parametrize("key, text, make", DESIGNER, ids=[k for k, _, _ in DESIGNER])
def test_designer_control_gives_the_closed_form_of_the_problem_it_makes(key, text, make):
    p = load_problem(NONPLANAR)
    d = Design(p)
    d.set(key, text)
    expected = make(p)
    assert d.problem.to_dict() == expected.to_dict()
    assert d.readout().payload == _closed(expected) != _closed(p)


def test_links_keep_the_shape_form_and_tendon_count_follows_the_angles():
    vs = load_problem(ROOT / "problems" / "vertical_s.yaml")
    d = Design(vs)
    assert d.set("robot.links", "8") is True                 # a new layout: the shape's rows
    assert d.problem.shape.spec == {"s_curve": {"bend_deg": 3.0, "direction_deg": 0.0, "split": 8}}
    assert d.readout().payload == _closed(replace(vs, robot=replace(vs.robot, links=8),
                                                  shape=harp_nlp.shapes.s_curve(8, bend_deg=3, direction_deg=0,
                                                                                split=8)))
    assert d.set("robot.tendon_angles_deg", "0,90,180,270") is True
    assert d.problem.tensions == (*vs.tensions, vs.tensions[-1])
    assert [c.label for c in d.controls() if c.group == "tensions"] == [
        "T1 (0°) [N]", "T2 (90°) [N]", "T3 (180°) [N]", "T4 (270°) [N]"]
    with pytest.raises(ProblemError, match="tendon angles: expected 3 to 64 angles"):
        d.set("robot.tendon_angles_deg", "0,90")


def test_design_tension_change_is_the_closed_form_at_that_tension():
    p = load_problem(STRAIGHT)
    d = Design(p)
    d.set("tensions[2]", 12.5)
    assert d.readout().payload == solve(p.with_tensions([35, 35, 12.5]), method="closed-form").payload
    # the shape form's parameters: an s-curve with 3 deg at 10 joints is problems/vertical_s.yaml
    d = Design(p)
    assert d.set("shape.form", "s_curve") is True             # new layout: the form's sliders
    d.set("shape.bend_deg", 3.0)
    d.set("shape.split", 10)
    vs = load_problem(ROOT / "problems" / "vertical_s.yaml")
    assert d.readout().payload == solve(vs, method="closed-form").payload
    keys = [c.key for c in d.controls()]
    assert {"shape.bend_deg", "shape.direction_deg", "shape.split"} <= set(keys)
    d.set("shape.form", "joints_deg")                         # one (phi, theta) pair per joint
    assert sum(k.startswith("shape.joints_deg[") for k in (c.key for c in d.controls())) == 2 * 20
    assert d.readout().payload == pytest.approx(solve(vs, method="closed-form").payload, rel=1e-9)


def test_saved_yaml_solves_back_to_the_same_payload(tmp_path):
    d = Design(load_problem(ROOT / "problems" / "nonplanar.yaml"))
    d.set("tensions[0]", 27.5)
    d.set("robot.friction", 0.41)
    d.set("shape.twist_deg", 25.0)
    f = tmp_path / "saved.yaml"
    f.write_text(d.problem_yaml())
    assert _cli_payload(f) == d.readout().payload


def test_tendon_friction_and_state_are_controls_where_the_model_has_them():
    from dataclasses import fields

    if "tendon_friction" not in {f.name for f in fields(harp_nlp.Robot)}:
        pytest.skip("this model has no tendon friction (robot.tendon_friction, issue 15)")
    vs = load_problem(ROOT / "problems" / "vertical_s.yaml")
    d = Design(vs)
    keys = {c.key: c for c in d.controls()}
    assert keys["tendon_state"].options == ("pulled", "released", "worst")
    d.set("robot.tendon_friction", 0.1)
    d.set("tendon_state", "worst")
    expected = replace(vs, robot=replace(vs.robot, tendon_friction=0.1), tendon_state="worst")
    assert d.readout().payload == solve(expected, method="closed-form").payload
    with pytest.raises(ProblemError, match="tendon_state"):
        d.set("tendon_state", "loose")


def test_nlp_on_demand_and_plan_to_a_target_agree_with_the_closed_form():
    p = load_problem(STRAIGHT)
    p6 = replace(p, robot=replace(p.robot, links=6), shape=harp_nlp.shapes.straight(6))
    d = Design(p6)
    d.set("method", "nlp")
    nlp, closed = d.readout("nlp"), d.readout()
    assert nlp.result.method == "nlp" and nlp.payload == pytest.approx(closed.payload, rel=1e-6)
    target = geometry(p6).tip + np.array([-0.002, 0.0, 0.008])
    plan = d.plan(target)
    assert plan.tip_error <= 1e-6
    assert np.linalg.norm(geometry(plan.problem).tip - target) <= 1e-6      # the viewer's kinematics too
    assert plan.payload == solve(plan.problem, method="closed-form").payload
    with pytest.raises(harp_nlp.PlanError, match="reach"):
        d.plan([1.0, 0.0, 0.0])


TISSUE = ROOT / "problems" / "resting_on_tissue.yaml"
HARP = ROOT / "problems" / "harp_gait.yaml"


def _with_contact(problem, k: int, **change):
    contacts = list(problem.contacts)
    contacts[k] = replace(contacts[k], **change)
    return replace(problem, contacts=tuple(contacts))


def test_contacts_friction_cap_and_click_give_the_supported_solve():
    """Issue 25: the contacts' mu_e and caps are controls, a click adds a contact (at the link's
    origin, normal against gravity, mu_e and cap from the new-contact boxes), and every readout
    is solve's certified supported payload, payload_unsupported beside it; the colours are the
    utilisation with the certified forces: the weakest joint at 1, none above."""
    p = load_problem(TISSUE)
    d = Design(p)
    r = d.readout()
    expected = solve(p, method="closed-form")
    assert r.payload == expected.payload > r.result.payload_unsupported == _closed(p.without_contacts())
    assert r.utilisation[r.result.weakest_link - 1] == pytest.approx(1.0, abs=1e-6)
    assert np.all(r.utilisation <= 1 + 1e-6)
    d.set("contacts[0].friction", "0.05")
    d.set("contacts[2].max_force", "0.2")
    changed = _with_contact(_with_contact(p, 0, friction=0.05), 2, max_force=0.2)
    assert d.problem.to_dict() == changed.to_dict()
    assert d.readout().payload == _closed(changed) != expected.payload
    d.set("new_contact.friction", "0.4")
    d.set("new_contact.max_force", "0.3")
    assert d.set("add_contact", 16)                            # a new row of controls
    added = replace(changed, contacts=(*changed.contacts, BodyContact(
        link=16, normal=(0, 0, 1), friction=0.4, max_force=0.3, point=(0, 0, 0))))
    assert d.problem.to_dict() == added.to_dict()
    assert d.readout().payload == _closed(added) > _closed(changed)
    d.set("add_contact", 18)                                   # each click its own undo step
    assert d.undo() and d.problem.to_dict() == added.to_dict()
    for key, text, message in (("contacts[0].friction", "-1", "contact 1 μ_e: -1 is below the range 0 to 2"),
                               ("contacts[1].max_force", "abc", "contact 2 max force: not a number")):
        with pytest.raises(ProblemError) as e:
            d.set(key, text)
        assert str(e.value) == message
    assert d.problem.to_dict() == added.to_dict()


def test_whole_harp_state_and_gait_scrubber_give_solve_and_walk_gait():
    """Issue 24: each locked state's readout is solve's; the loose snake is drawn grey (no
    utilisation) and the carrier's weakest joint is at 1 (in inner, at the inner contact: with
    the outer contact it is not); the gait scrubber's full-depth steps are solve's, its other
    steps walk_gait's, the gait computed once per design."""
    p = load_problem(HARP)
    d = Design(p)
    for state in ("both", "inner", "outer"):
        d.set("locked", state)
        r, expected = d.readout(), solve(p.with_locked(state), method="closed-form")
        assert r.payload == expected.payload and r.result.locked == state
        drawn = {"outer": (True, False), "inner": (False, True), "both": (True, True)}[state]
        assert (r.utilisation is not None, r.inner_utilisation is not None) == drawn   # loose: grey
        carrier = np.fmax(*(u for u in (r.utilisation, r.inner_utilisation) if u is not None)) \
            if state == "both" else (r.inner_utilisation if state == "inner" else r.utilisation)
        assert carrier[expected.weakest_link - 1] == pytest.approx(1.0, abs=1e-6), state
        assert np.all(carrier <= 1 + 1e-6), state
        if state == "both":
            assert r.result.payload_single == expected.payload_single <= r.payload
    assert d.readout().gait is None and d._gait is None          # the scrubber unused: no gait
    n = p.robot.links
    d.set("gait.step", 2)                                         # depth n by default
    step = d.readout().gait
    assert (step.outer_links, step.inner_links, step.locked) == (n, n, "outer")
    assert step.payload == _closed(p.with_locked("outer"))
    gait = d._gait[1]
    d.set("gait.step", 1)
    assert d.readout().gait.payload == _closed(p.with_locked("both")) and d._gait[1] is gait   # once per design
    d.set("gait.depth", 5)
    d.set("gait.step", 3)
    step = d.readout().gait
    assert (step.outer_links, step.inner_links, step.action) == (5, 6, "advance inner")
    assert step.payload == harp_nlp.walk_gait(p).steps[6 * 4 + 2].payload
    d.set("inner_tension", "60")
    assert d.readout().gait.payload == harp_nlp.walk_gait(replace(p, inner_tension=60.0)).steps[6 * 4 + 2].payload
    d.set("gait.depth", n)
    assert d.readout().gait is None and "only steps 1 and 2" in d.readout().gait_note


def test_geometry_tendons_sit_at_the_tendon_radius_of_a_straight_snake():
    p = load_problem(STRAIGHT)
    g, r = geometry(p), p.robot
    assert g.origins[-1] == pytest.approx([r.length, 0, 0])
    # straight: every channel point at (x, r cos a_k, r sin a_k), eq. (1)
    for k, a in enumerate(np.deg2rad(r.tendon_angles_deg)):
        assert np.allclose(g.tendons[k, :, 1:], [r.tendon_radius * np.cos(a), r.tendon_radius * np.sin(a)])
    assert segments(g.tendons).shape == (r.tendons * (2 * r.links + 1), 2, 3)
    for d in ([1, 0, 0], [0, -1, 0], [0, 0, -1], [0.3, -0.2, 0.9]):
        q = quaternion_z_to(np.array(d, float))
        w, v = q[0], q[1:]
        z = np.array([0.0, 0.0, 1.0])
        rotated = z + 2 * w * np.cross(v, z) + 2 * np.cross(v, np.cross(v, z))
        assert rotated == pytest.approx(np.array(d) / np.linalg.norm(d))


def test_slipping_joints_are_coloured_apart_from_the_viridis_scale():
    from harp_nlp.view.scene import SLIP, colours, viridis

    u = np.array([0.0, 0.5, 1.0, 1.0 + 1e-9, 1.2, np.inf, np.nan])
    rgb = colours(u)
    assert (rgb[:4] == viridis(u[:4])).all()                 # 1 to rounding: the weakest at the payload
    assert (rgb[4:] == SLIP).all() and not (viridis(np.linspace(0, 1, 256)) == SLIP).all(axis=1).any()


def test_scale_bar_is_a_round_quarter_of_the_snake():
    from harp_nlp.view.scene import scale_bar

    assert [scale_bar(L) for L in (0.17, 1.0, 0.04, 0.2)] == [0.02, 0.2, 0.01, 0.05]


def test_bar_chart_has_a_joint_axis_and_no_scale_when_every_joint_is_unbounded():
    from harp_nlp.view.page import bars

    chart = bars([1.0, 2.0, np.inf, 4.0], weakest=1)
    assert "max 4 N" in chart and all(f">{k}</text>" in chart for k in (1, 2, 4)) and ">joint<" in chart
    unbounded = bars([np.inf] * 20, weakest=None)
    assert "every joint unbounded" in unbounded and " N;" not in unbounded


def test_target_gizmo_starts_clear_of_the_tip_and_the_load_arrow():
    """Regression (issue 23): it started 0.17 snake lengths from the load arrow's head, inside
    the gizmo's own 0.25-length arrows."""
    from harp_nlp.view.app import TARGET

    for name in ("straight", "vertical_s", "horizontal_s", "nonplanar"):
        p = load_problem(ROOT / "problems" / f"{name}.yaml")
        g, L = geometry(p), p.robot.length
        arrow = g.tip + np.linspace(0, 1, 101)[:, None] * 0.2 * L * np.asarray(p.load_direction)
        assert np.linalg.norm(arrow - TARGET * L, axis=1).min() > 0.25 * L, name


def test_view_without_viser_is_one_line_naming_the_extra(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "viser", None)          # import viser raises ImportError
    assert main(["view", str(STRAIGHT)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "'.[view]'" in err
    with pytest.raises(harp_nlp.MissingDependencyError, match=r"\.\[view\]"):
        harp_nlp.view(load_problem(STRAIGHT), block=False)


def test_view_refuses_bad_input_in_one_line(capsys, tmp_path):
    assert main(["view", str(tmp_path / "missing.yaml")]) == 2
    assert main(["view", str(STRAIGHT), "--obstacle", "1,2,3"]) == 2
    assert main(["view", str(STRAIGHT), "--obstacle", "0.1,0,0,-1"]) == 2
    assert main(["view", str(STRAIGHT), "--port", "70000"]) == 2
    assert main(["view", str(STRAIGHT), "--host", "256.1.1.1", "--port", "0"]) == 2     # refused, not hung
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 5 and all(line.startswith("harp-nlp") for line in err)
    with pytest.raises(ProblemError, match="obstacles"):
        harp_nlp.view(load_problem(STRAIGHT), obstacles=[(0, 0, 0)], block=False)
    with pytest.raises(ProblemError, match="port"):
        harp_nlp.view(load_problem(STRAIGHT), port=-1, block=False)


# -- the server --------------------------------------------------------------------------------
viser = pytest.importorskip("viser", reason="the view extra (viser) is not installed")


def test_ctrl_c_stops_the_server_cleanly():
    proc = subprocess.Popen([sys.executable, "-m", "harp_nlp", "view", str(STRAIGHT), "--port", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        line = proc.stdout.readline()                       # bounded: the server starts or exits
        assert "http://127.0.0.1:" in line, line + proc.stderr.read()
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=20) == 0
        assert "stopped" in proc.stderr.read()
    finally:
        if proc.poll() is None:
            proc.kill()


# -- in the browser ----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def viewer():
    v = harp_nlp.view(load_problem(STRAIGHT), port=0, block=False, file=str(STRAIGHT))
    yield v
    v.stop()


@pytest.fixture(scope="module")
def browser():
    if not os.path.exists(CHROMIUM):
        pytest.skip(f"no browser: {CHROMIUM} is missing (apt-get install chromium)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    with sync_api.sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        context = b.new_context(viewport=VIEWPORT, accept_downloads=True)
        yield context                                    # tabs of one window share the page's cache
        b.close()


def _open(browser, viewer):
    page = browser.new_page()
    page.set_default_timeout(WAIT_MS)
    page.goto(viewer.url)
    page.wait_for_selector("#harp-payload")
    return page


@pytest.fixture(scope="module")
def page(browser, viewer):
    """One tab for the module's tests (a page load costs seconds of software WebGL); each test
    reads the state it starts from off the page (:func:`_page_problem`)."""
    p = _open(browser, viewer)
    yield p
    p.close()


def _payload(page) -> str:
    return page.inner_text("#harp-payload").strip()


def _sliders(page):
    return page.get_by_role("slider")


def _page_problem(page) -> harp_nlp.Problem:
    """problems/straight.yaml with the tensions, friction and load direction the page shows
    (sliders: T1, T2, T3, load, friction)."""
    values = [float(_sliders(page).nth(i).get_attribute("aria-valuenow")) for i in range(5)]
    direction = [float(x) for x in _text_box(page, "load direction").input_value().split(",")]
    p = load_problem(STRAIGHT)
    return harp_nlp.Problem(robot=replace(p.robot, friction=values[4]), shape=p.shape, tensions=tuple(values[:3]),
                            load_direction=tuple(direction), gravity=p.gravity, name=p.name)


def _text_box(page, label: str):
    """viser's text input in the row of ``label`` (its <label for> names another element)."""
    return page.locator(f"xpath=//label[normalize-space()='{label}']/../../..//input")


def _closed_form(problem) -> str:
    return f"{solve(problem, method='closed-form').payload:.4f}"


def _move_slider(page, index: int, key: str, presses: int) -> float:
    """Press ``key`` on the index-th slider ``presses`` times; its new value."""
    thumb = _sliders(page).nth(index)
    thumb.focus()
    for _ in range(presses):
        thumb.press(key)
    return float(thumb.get_attribute("aria-valuenow"))


def _shows(page, expected: str) -> str:
    """The payload shown once it is ``expected`` (key presses reach the server one by one), or
    after the bounded wait: what the page shows then."""
    try:
        page.wait_for_function("x => document.querySelector('#harp-payload').textContent.trim() === x",
                               arg=expected, timeout=10_000)
    except Exception:  # noqa: BLE001 - playwright's TimeoutError; the caller's assert reports it
        pass
    return _payload(page)


def _wait_for_change(page, old: str) -> str:
    page.wait_for_function("old => document.querySelector('#harp-payload').textContent.trim() !== old", arg=old)
    return _payload(page)


def test_page_shows_the_payload_of_solve_closed_form(page, tmp_path):
    shown = _payload(page)
    decimals = len(shown.split(".")[1])
    assert decimals >= 3
    f = tmp_path / "shown.yaml"
    _page_problem(page).save(f)
    assert shown == f"{_cli_payload(f):.{decimals}f}"
    assert page.inner_text("#harp-weakest") == str(solve(load_problem(f), method="closed-form").weakest_link)


def test_screenshot_example_saves_the_page(page, tmp_path):
    """examples/11_viewer_screenshot.py (docs/figures/viewer.png), on this module's page."""
    import importlib.util

    from PIL import Image

    spec = importlib.util.spec_from_file_location("shot", ROOT / "examples" / "11_viewer_screenshot.py")
    shot = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(shot)
    out = shot.capture(page, str(tmp_path / "viewer.png"))
    assert Image.open(out).size == (page.viewport_size["width"], page.viewport_size["height"])
    assert page.locator(".mantine-Notification-closeButton").count() == 0


def test_canvas_is_not_blank(page):
    from PIL import Image

    canvas = page.locator("canvas").first
    box = canvas.bounding_box()
    png = page.screenshot(clip=box, animations="disabled", caret="initial")
    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float)
    assert img.std() > 10, f"canvas looks blank: pixel std {img.std():.2f}"
    colours = len(np.unique(img.reshape(-1, 3).astype(int) // 16, axis=0))
    assert colours > 20, f"only {colours} colour bins on the canvas"


def test_tension_slider_then_save_give_the_closed_form_at_the_new_tension(page, tmp_path):
    before = _page_problem(page)
    old = _payload(page)
    t1 = _move_slider(page, 0, "ArrowRight", 3)              # T1 + 1.5 N (step 0.5)
    assert t1 == before.tensions[0] + 1.5
    new = _closed_form(before.with_tensions([t1, *before.tensions[1:]]))
    assert new != old and _shows(page, new) == new
    with page.expect_download() as info:
        page.get_by_role("button", name="Save problem").click()
    saved = tmp_path / "saved.yaml"
    info.value.save_as(saved)
    assert load_problem(saved).tensions == (t1, *before.tensions[1:])
    assert f"{_cli_payload(saved):.4f}" == new


def test_bad_value_gets_an_inline_message_and_the_server_keeps_serving(page):
    before, shown = _page_problem(page), _payload(page)
    box = _text_box(page, "load direction")
    box.fill("0,0,0")
    box.press("Enter")
    page.wait_for_selector("#harp-message")
    assert "load.direction" in page.inner_text("#harp-message")
    assert _payload(page) == shown
    box.fill("1,0,-1")                                       # a good value clears the message
    box.press("Enter")
    new = _closed_form(replace(before, load_direction=(1.0, 0.0, -1.0)))
    assert _shows(page, new) == new
    assert page.locator("#harp-message").count() == 0
    box.fill("0,0,-1")
    box.press("Enter")
    assert _shows(page, _closed_form(before)) == _closed_form(before)


def test_two_tabs_at_once_and_a_closed_tab_frees_its_session(browser, viewer, page):
    before = set(viewer.sessions)
    other = _open(browser, viewer)
    try:
        new = set(viewer.sessions) - before
        assert len(new) == 1                                 # the other tab's own session
        mine, start = _page_problem(page), _payload(page)
        fresh = _closed_form(load_problem(STRAIGHT))
        assert _payload(other) == fresh                      # a new tab starts from the file
        t2 = _move_slider(other, 1, "ArrowRight", 4)          # the other tab: T2 + 2 N
        expected = _closed_form(load_problem(STRAIGHT).with_tensions([35, t2, 35]))
        assert _shows(other, expected) == expected
        assert _payload(page) == start                       # each tab its own design
        t3 = _move_slider(page, 2, "ArrowLeft", 2)            # and this one still answers
        expected = _closed_form(mine.with_tensions([*mine.tensions[:2], t3]))
        assert _shows(page, expected) == expected
    finally:
        other.close()
    deadline = time.monotonic() + 10
    while new & set(viewer.sessions) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not new & set(viewer.sessions)


def test_latency_script_sees_each_key_press_reach_the_readout(page, viewer):
    """.ci/viewer_latency.py's timing (keydown to the readout's new text, in the page) on this
    page: every press is seen, and the readout then shows the closed form at the new T1. No
    bound on the time (performance is the script's, quoted in the viewer guide, not a test's)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("latency", ROOT / ".ci" / "viewer_latency.py")
    latency = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(latency)
    before = _page_problem(page)
    times = [page.evaluate(latency.PRESS, "ArrowLeft") for _ in range(4)]      # T1 - 2 N (step 0.5)
    assert all(math.isfinite(t) for t in times), times
    expected = _closed_form(before.with_tensions([before.tensions[0] - 2, *before.tensions[1:]]))
    assert _shows(page, expected) == expected
    assert len(_session(viewer).update_ms) >= 4                 # the server's share, timed per change


def _choose(page, label: str, option: str) -> None:
    """Pick ``option`` in viser's dropdown (a Mantine Select) of the row ``label``; for "open",
    once the page holds the new problem's controls."""
    def pick():
        page.get_by_role("combobox", name=label, exact=True).click()
        page.get_by_role("option", name=option, exact=True).click()
    _rebuilding(page, pick) if label == "open" else pick()


def _rebuilding(page, act) -> None:
    """Do ``act`` (open, reset, undo: the server rebuilds every control) and wait until the
    page has dropped the old controls, so that the next edit reaches a new one."""
    old = _text_box(page, "load direction").element_handle()
    act()
    page.wait_for_function("el => !el.isConnected", arg=old)


def test_method_nlp_on_demand_replaces_the_readout(page):
    problem = _page_problem(page)
    nlp = solve(problem, method="nlp")
    _choose(page, "method", "nlp")
    page.wait_for_function("() => document.body.innerText.includes('(NLP (IPOPT))')", timeout=30_000)
    assert _payload(page) == f"{nlp.payload:.4f}"
    assert page.inner_text("#harp-weakest") == str(nlp.weakest_link)
    _choose(page, "method", "closed-form")
    page.wait_for_function("() => document.body.innerText.includes('(closed form)')")


def _session(viewer):
    """The module page's session (the first tab of the module's viewer)."""
    return viewer.sessions[min(viewer.sessions)]


def _box(page, label: str):
    """The number box labelled ``label`` (every slider has one above it)."""
    return _text_box(page, label)


def _type(page, label: str, text: str) -> None:
    box = _box(page, label)
    box.fill(text)
    box.press("Tab")


def _reset(page) -> None:
    _rebuilding(page, page.get_by_role("button", name="Reset to file").click)


def _undo(page) -> None:
    _rebuilding(page, page.get_by_role("button", name="Undo").click)


#: In the page, at one instant: each of the readout and the message (when there is one) as
#: [left, top, right, bottom] and whether it is on top at its own middle; null: no readout.
_HEADER_BOXES = """() => {
    if (!document.querySelector('#harp-payload')) return null;
    const out = {};
    for (const s of ['#harp-payload', '#harp-message']) {
        const el = document.querySelector(s);
        if (!el) continue;
        const r = el.getBoundingClientRect();
        const hit = document.elementFromPoint(r.left + 2, (r.top + r.bottom) / 2);
        out[s] = [r.left, r.top, r.right, r.bottom, r.width > 0 && r.height > 0 && el.contains(hit)];
    }
    return out;
}"""


def _header_in_view(page, what: str = "") -> None:
    """The readout (and the message, when there is one) inside the window and on top, read in
    one evaluation (the header is re-rendered on every answer)."""
    page.wait_for_function(_HEADER_BOXES)                    # the header's html present
    boxes = page.evaluate(_HEADER_BOXES)
    for selector, (left, top, right, bottom, on_top) in boxes.items():
        inside = left >= 0 and top >= 0 and right <= VIEWPORT["width"] and bottom <= VIEWPORT["height"]
        assert inside and on_top, (what, selector, boxes)


def test_tab_title_names_the_problem(page):
    assert page.title() == "harp-nlp view · straight snake, equal tensions"


def test_bad_number_shows_a_message_naming_the_field_and_solves_nothing(page, viewer):
    """Regression (issue 23): ``abc`` and ``NaN`` were emptied silently, ``1e9`` read as 19, an
    out-of-range friction solved while typing."""
    session, shown = _session(viewer), _payload(page)
    for label, text, message in (("T1 (-90°) [N]", "abc", "T1: not a number"),
                                 ("T1 (-90°) [N]", "NaN", "T1: not a number"),
                                 ("T1 (-90°) [N]", "1e9", "T1: 1e+09 N is above the range 0 to 1000 N"),
                                 ("friction μ_f", "19", "friction μ_f: 19 is above the range 0.01 to 2")):
        before = session.generation
        box = _box(page, label)
        box.fill(text)
        page.wait_for_function("m => (document.querySelector('#harp-message') || {}).textContent?.includes(m)",
                               arg=message)
        _header_in_view(page)
        assert session.generation == before and _payload(page) == shown       # nothing solved
        assert box.input_value() == text                                      # the box keeps what was typed
        box.fill(_text_of(session, label))
        page.wait_for_function("() => !document.querySelector('#harp-message')")
    problem = _page_problem(page)
    _type(page, "T1 (-90°) [N]", "150")                                      # past the old 100 N end
    expected = _closed_form(problem.with_tensions([150, *problem.tensions[1:]]))
    assert _shows(page, expected) == expected
    assert float(_sliders(page).nth(0).get_attribute("aria-valuenow")) == 150
    _type(page, "T1 (-90°) [N]", f"{problem.tensions[0]:g}")
    assert _shows(page, _closed_form(problem)) == _closed_form(problem)


def _text_of(session, label: str) -> str:
    from harp_nlp.view.app import _text

    ctl = next(c for c in session.design.controls() if c.label == label)
    return _text(ctl.value)


def test_designer_controls_on_the_page_show_the_closed_form(page):
    """Each new control typed on the page (problems/nonplanar.yaml opened from the list): the
    closed form of the problem it makes, the readout in sight at 1280 x 800; Undo takes it back."""
    p = load_problem(NONPLANAR)
    labels = {c.key: c.label for c in Design(p).controls()}
    try:
        _choose(page, "open", "nonplanar.yaml")
        assert _shows(page, _closed_form(p)) == _closed_form(p)
        for key, text, make in DESIGNER:
            _type(page, labels[key], text)
            expected = _closed_form(make(p))
            assert _shows(page, expected) == expected, key
            _header_in_view(page)
            _undo(page)
            assert _shows(page, _closed_form(p)) == _closed_form(p), key
    finally:
        _choose(page, "open", "straight.yaml")
    assert _shows(page, _closed_form(load_problem(STRAIGHT))) == _closed_form(load_problem(STRAIGHT))


def test_readout_stays_in_view_after_every_control(page, viewer):
    """Regression (issue 23): the readout sat at the top of the scrolling panel. Every control
    is edited in turn (the panel scrolls to it); the readout stays inside the window."""
    session = _session(viewer)
    try:
        for ctl in session.design.controls():
            if ctl.kind in ("slider", "number") or ctl.kind == "text":
                box = _box(page, ctl.label)
                box.scroll_into_view_if_needed()
                old = box.input_value()
                box.fill(old + "0" if ctl.kind == "text" else old)     # bad text for a vector: a message
                box.press("Tab")
                _header_in_view(page, ctl.key)
                box.fill(old)
                box.press("Tab")
            elif ctl.kind == "dropdown" and ctl.key != "method":
                _choose(page, ctl.label, str(ctl.value))
            elif ctl.kind == "checkbox":
                page.get_by_role("checkbox", name=ctl.label).click()
                page.get_by_role("checkbox", name=ctl.label).click()
            _header_in_view(page, ctl.key)
        page.get_by_role("button", name="plan", exact=True).scroll_into_view_if_needed()
        _header_in_view(page)
    finally:
        _reset(page)


def _plan(page, outcome: str) -> None:
    """Press plan and wait (bounded: an IPOPT run) for the plan text to start with ``outcome``."""
    page.get_by_role("button", name="plan", exact=True).click()
    page.wait_for_function("o => (document.querySelector('#harp-plan') || {}).textContent?.startsWith(o)",
                           arg=outcome, timeout=60_000)


def _fresh_scene(browser, problem) -> dict:
    """The scene a new tab draws for ``problem`` (a viewer of its own)."""
    v = harp_nlp.view(problem, port=0, block=False)
    try:
        p = _open(browser, v)
        try:
            s = _session(v)
            with s.lock:
                return s.scene_state()
        finally:
            p.close()
    finally:
        v.stop()


def _same_as_fresh(browser, session) -> None:
    with session.lock:
        mine = session.scene_state()
        problem = session.design.problem
    fresh = _fresh_scene(browser, problem)
    mine.pop("/target"), fresh.pop("/target")                # where the user dragged the gizmo
    assert sorted(mine) == sorted(fresh), set(mine) ^ set(fresh)
    assert mine == fresh, [k for k in mine if mine[k] != fresh[k]]


def test_scene_equals_a_fresh_page_after_unbounded_plans_and_edits(page, viewer, browser):
    """Regression (issue 23): the weakest-link marker stayed when the payload became unbounded,
    and the pink planned snake when a later plan failed."""
    session = _session(viewer)
    box = _text_box(page, "load direction")
    try:
        box.fill("-1,0,0")                                   # along the straight snake: unbounded
        box.press("Enter")
        assert _shows(page, "unbounded") == "unbounded"
        assert page.inner_text("#harp-weakest") == "-"
        assert "max 1 N" not in page.inner_text("#harp-bars-caption")
        _same_as_fresh(browser, session)
        box.fill("0,0,-1")
        box.press("Enter")
        page.wait_for_function("() => document.querySelector('#harp-weakest').textContent === '1'")
        _same_as_fresh(browser, session)
        _plan(page, "planned")
        with session.lock:
            assert "/planned" in session.scene_state()
        session.target.position = (3 * load_problem(STRAIGHT).robot.length, 0.0, 0.0)   # out of reach
        _plan(page, "no plan")
        _same_as_fresh(browser, session)
        with session.lock:
            state = session.scene_state()
        assert "'weakest link 1'" in state["/snake/weakest/label"][-1]            # the page's wording
        assert {"/frame/axes", "/frame/base", "/frame/scale", "/frame/gravity"} <= set(state)
        for label, text in (("links", "12"), ("tendon angles [°]", "-90,0,90,180"), ("T4 (180°) [N]", "20"),
                            ("contact radius r_o [m]", "0.005"), ("friction μ_f", "0.3"), ("gravity [m/s²]", "0,-9.81,0"),
                            ("load point [m]", "0,0.003,0"), ("ring radius r_c [m]", "0.001")):
            if label in ("links", "tendon angles [°]"):     # the server rebuilds every control
                _rebuilding(page, lambda: _type(page, label, text))
            else:
                _type(page, label, text)
            page.wait_for_function("() => !document.querySelector('#harp-message')")
        _choose(page, "shape", "arc")
        _type(page, "bend [°]", "4")
        _undo(page)                                          # back to the 3° bend
        expected = _closed_form(session.design.problem)
        assert _shows(page, expected) == expected
        _same_as_fresh(browser, session)
    finally:
        from harp_nlp.view.app import TARGET
        session.target.position = tuple(TARGET * load_problem(STRAIGHT).robot.length)
        _reset(page)


def test_scene_equals_a_fresh_page_after_each_change_that_keeps_the_geometry(page, viewer, browser):
    """The changes that only recolour (a tension, friction) and those that replace the design
    (reset, open), each compared with a fresh page: on problems/vertical_s.yaml T1 = 10 N
    moves the weakest link from 11 to 1 without a redraw of the snake, and drops a plan."""
    session = _session(viewer)
    vs = load_problem(ROOT / "problems" / "vertical_s.yaml")
    weakest = "() => document.querySelector('#harp-weakest').textContent"
    try:
        _choose(page, "open", "vertical_s.yaml")
        assert _shows(page, _closed_form(vs)) == _closed_form(vs)
        assert page.evaluate(weakest) == str(solve(vs, method="closed-form").weakest_link) == "11"
        _same_as_fresh(browser, session)
        _plan(page, "planned")
        with session.lock:
            assert "/planned" in session.scene_state()
        for label, text, tensions in (("T1 (-90°) [N]", "10", (10, 35, 35)), ("T2 (30°) [N]", "80", (10, 80, 35))):
            with session.lock:
                key = session.drawn["/snake"]["key"]
            _type(page, label, text)
            expected = vs.with_tensions(list(tensions))
            assert _shows(page, _closed_form(expected)) == _closed_form(expected)
            assert page.evaluate(weakest) == str(solve(expected, method="closed-form").weakest_link)
            with session.lock:
                assert session.drawn["/snake"]["key"] == key         # recoloured, not redrawn
            _same_as_fresh(browser, session)
        _type(page, "friction μ_f", "0.3")
        slipping = _closed_form(replace(expected, robot=replace(vs.robot, friction=0.3)))
        assert _shows(page, slipping) == slipping
        _same_as_fresh(browser, session)
        _reset(page)
        assert _shows(page, _closed_form(vs)) == _closed_form(vs)
        _same_as_fresh(browser, session)
    finally:
        _choose(page, "open", "straight.yaml")
    assert _shows(page, _closed_form(load_problem(STRAIGHT))) == _closed_form(load_problem(STRAIGHT))
    _same_as_fresh(browser, session)


def _text_is(page, selector: str, expected: str) -> str:
    """The text of ``selector`` once it is ``expected``, or after the bounded wait: what it is then."""
    try:
        page.wait_for_function("([s, x]) => (document.querySelector(s) || {}).textContent?.trim() === x",
                               arg=[selector, expected], timeout=10_000)
    except Exception:  # noqa: BLE001 - playwright's TimeoutError; the caller's assert reports it
        pass
    el = page.query_selector(selector)
    return el.inner_text().strip() if el else ""


def test_contacts_on_the_page_show_the_supported_solve_and_a_click_adds_one(page, viewer, browser):
    """Issue 25 on the page: problems/resting_on_tissue.yaml shows solve's supported payload and
    payload_unsupported; the mu_e slider's box and a click on a link (the link's own click
    handler, as the canvas calls it) change the readout to solve's of the problem they make; the
    scene then equals a fresh page's, forces and all."""
    session, p = _session(viewer), load_problem(TISSUE)
    try:
        _choose(page, "open", "resting_on_tissue.yaml")
        assert _shows(page, _closed_form(p)) == _closed_form(p)
        assert _text_is(page, "#harp-unsupported", _closed_form(p.without_contacts())) == \
            _closed_form(p.without_contacts())
        with session.lock:
            assert {"/snake/contacts/0", "/snake/support/0", "/snake/support/2"} <= set(session.scene_state())
        _same_as_fresh(browser, session)
        _type(page, "contact 1 (link 8) μ_e", "0.05")
        changed = _with_contact(p, 0, friction=0.05)
        assert _shows(page, _closed_form(changed)) == _closed_form(changed)
        _header_in_view(page)
        _same_as_fresh(browser, session)
        page.get_by_role("checkbox", name="click a link to add a contact").click()
        deadline = time.time() + 10
        while not session.design.click_adds and time.time() < deadline:
            time.sleep(0.05)
        _rebuilding(page, lambda: session._clicked(16))          # a new row of controls
        added = replace(changed, contacts=(*changed.contacts, BodyContact(link=16, normal=(0, 0, 1),
                                                                          friction=0.3, max_force=0.5)))
        assert _shows(page, _closed_form(added)) == _closed_form(added) != _closed_form(changed)
        assert session.design.problem.to_dict() == added.to_dict()
        assert _box(page, "contact 4 (link 16) μ_e").input_value() == "0.3"
        _same_as_fresh(browser, session)
    finally:
        _choose(page, "open", "straight.yaml")
    assert _shows(page, _closed_form(load_problem(STRAIGHT))) == _closed_form(load_problem(STRAIGHT))


def test_whole_harp_on_the_page_state_selector_and_gait_scrubber(page, viewer, browser):
    """Issue 24 on the page: problems/harp_gait.yaml draws the inner snake; each locked state
    shows solve's payload and the scene equals a fresh page's in that state; the gait scrubber
    shows walk_gait's step (at full depth, solve's)."""
    session, p = _session(viewer), load_problem(HARP)
    n = p.robot.links
    try:
        _choose(page, "open", "harp_gait.yaml")
        assert _shows(page, _closed_form(p)) == _closed_form(p)
        single = f"{solve(p, method='closed-form').payload_single:.4f}"
        assert _text_is(page, "#harp-single", single) == single
        with session.lock:
            assert {f"/snake/inner/link{n}", "/snake/inner/cable"} <= set(session.scene_state())
        for state in ("inner", "outer", "both"):
            _choose(page, "locked state", state)
            expected = _closed_form(p.with_locked(state))
            assert _shows(page, expected) == expected, state
            assert _text_is(page, "#harp-locked", state) == state
            _same_as_fresh(browser, session)
        _type(page, "gait step", "2")                          # depth n: the outer-locked state
        outer = _closed_form(p.with_locked("outer"))
        assert _text_is(page, "#harp-gait-payload", outer) == outer
        _type(page, "gait depth", "5")
        _type(page, "gait step", "3")
        step = f"{harp_nlp.walk_gait(p).steps[6 * 4 + 2].payload:.4f}"
        assert _text_is(page, "#harp-gait-payload", step) == step
        _header_in_view(page)
        assert _payload(page) == _closed_form(p)              # the scrubber leaves the design alone
    finally:
        _choose(page, "open", "straight.yaml")
    assert _shows(page, _closed_form(load_problem(STRAIGHT))) == _closed_form(load_problem(STRAIGHT))


def test_open_a_shipped_problem_upload_one_undo_and_reset(page, viewer, tmp_path):
    vs = load_problem(ROOT / "problems" / "vertical_s.yaml")
    try:
        _choose(page, "open", "vertical_s.yaml")
        assert _shows(page, _closed_form(vs)) == _closed_form(vs)
        page.wait_for_function("() => document.title === 'harp-nlp view · vertical S, equal tensions'")
        _type(page, "T2 (30°) [N]", "20")
        assert _shows(page, _closed_form(vs.with_tensions([35, 20, 35]))) == _closed_form(vs.with_tensions([35, 20, 35]))
        _reset(page)                                         # to the file last opened
        assert _shows(page, _closed_form(vs)) == _closed_form(vs)
        _undo(page)                                          # the reset undone
        assert _shows(page, _closed_form(vs.with_tensions([35, 20, 35]))) == _closed_form(vs.with_tensions([35, 20, 35]))
        mine = replace(vs, tensions=(30.0, 31.0, 32.0), name="uploaded")
        mine.save(tmp_path / "mine.yaml")
        with page.expect_file_chooser() as chooser:
            page.get_by_role("button", name="Open a problem file…").click()
        chooser.value.set_files(str(tmp_path / "mine.yaml"))
        assert _shows(page, _closed_form(mine)) == _closed_form(mine)
        (tmp_path / "bad.yaml").write_text("robot: {friction: -1}\nshape: {straight: true}\ntensions: [1, 1, 1]\n")
        with page.expect_file_chooser() as chooser:
            page.get_by_role("button", name="Open a problem file…").click()
        chooser.value.set_files(str(tmp_path / "bad.yaml"))
        page.wait_for_function("() => (document.querySelector('#harp-message') || {}).textContent"
                               "?.includes('bad.yaml: robot.friction: must be > 0')")
        assert _payload(page) == _closed_form(mine)          # still the last good problem
    finally:
        _choose(page, "open", "straight.yaml")
    assert _shows(page, _closed_form(load_problem(STRAIGHT))) == _closed_form(load_problem(STRAIGHT))


def test_save_picture_downloads_the_canvas_as_png(page, tmp_path):
    from PIL import Image

    with page.expect_download() as info:
        page.get_by_role("button", name="Save picture").click()
    assert info.value.suggested_filename.endswith(".png")
    info.value.save_as(tmp_path / "shot.png")
    img = Image.open(tmp_path / "shot.png")
    assert img.format == "PNG" and min(img.size) > 100
    pixels = np.asarray(img.convert("RGB"), dtype=float)
    assert pixels.std() > 10                                 # the snake, not a blank frame


def test_plan_button_shows_the_certified_plan_and_its_shape_can_be_used(page, viewer):
    """Last: the tab then holds the planned shape, which _page_problem does not read."""
    from harp_nlp.view.app import TARGET

    problem = _page_problem(page)
    plan = harp_nlp.plan_shape(problem, TARGET * problem.robot.length)
    _plan(page, "planned")
    text = page.inner_text("#harp-plan")
    assert f"payload {plan.payload:.4f} N" in text, text
    page.get_by_role("button", name="use the planned shape").click()
    expected = f"{plan.payload:.4f}"
    assert _shows(page, expected) == expected
    page.get_by_role("slider").first.wait_for()
    values = [float(_sliders(page).nth(i).get_attribute("aria-valuenow")) for i in range(3)]
    assert values == list(plan.problem.tensions)
