"""``optimize --contacts`` (harp_nlp.studies.supported_tensions, docs/model.md §3.2): the tensions
co-optimised with the contact forces, against the unsupported optimum and ``solve``'s supported
payload at the file's tensions, certified independently (tests/reference.py's contact maps)."""
from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

import harp_nlp
from harp_nlp.model.body_contacts import BodyContact, in_cone

from test_body_contacts import _cli, _hanging_tip_problem, _holds_with, _random_problem, _tissue


def _certified(p: harp_nlp.Problem, opt) -> None:
    """The returned forces lie in their cones and under their caps, and with them every joint
    passes the closed-form test at the returned tensions and payload (1e-6 below it)."""
    for u, records in zip(opt.directions, opt.contact_forces):
        forces = np.array([f.force for f in records])
        assert in_cone(forces, p.contacts, rtol=1e-12).all()
        q = replace(p.with_tensions(opt.tensions), load_direction=tuple(u))
        assert _holds_with(q, forces, opt.payload * (1 - 1e-6)).all()


@pytest.mark.parametrize("seed", range(4))
def test_co_optimised_payload_is_at_least_unsupported_optimum_and_solve_at_the_file(seed):
    rng = np.random.default_rng(500 + seed)
    p = _random_problem(rng)
    opt = harp_nlp.optimize_tensions(p, tension_max=25.0, contacts=True)
    plain = harp_nlp.optimize_tensions(p.without_contacts(), tension_max=25.0)
    at_file = harp_nlp.solve(p).payload
    assert opt.success and plain.success
    assert opt.payload >= plain.payload * (1 - 1e-9)
    assert opt.payload >= at_file * (1 - 1e-9)
    assert all(0 <= t <= 25.0 for t in opt.tensions)
    _certified(p, opt)
    # the conservative companion: the closed form at the same tensions without the contacts
    bare = p.without_contacts().with_tensions(opt.tensions)
    assert opt.payload_unsupported == pytest.approx(harp_nlp.solve(bare, "closed-form").payload, rel=1e-12)
    assert opt.payload >= opt.payload_unsupported * (1 - 1e-9)


def test_the_shipped_tissue_file_gains_over_both_and_holds_with_its_forces():
    p = harp_nlp.load_problem(_tissue())
    opt = harp_nlp.optimize_tensions(p, tension_max=35.0, contacts=True)
    plain = harp_nlp.optimize_tensions(p.without_contacts(), tension_max=35.0)
    at_file = harp_nlp.solve(p)
    # friction and the caps hold more than either the unsupported optimum or the file's tensions
    assert opt.payload > 1.05 * max(plain.payload, at_file.payload)
    _certified(p, opt)
    for f, c in zip(opt.contact_forces[0], p.contacts):
        assert 0 <= f.normal_force <= c.max_force * (1 + 1e-12)


def test_require_payload_needs_no_more_tension_than_without_contacts():
    p = harp_nlp.load_problem(_tissue())
    F = harp_nlp.solve(p).payload                   # the file's tensions hold it with the supports
    opt = harp_nlp.optimize_tensions(p, require_payload=F, contacts=True)
    plain = harp_nlp.optimize_tensions(p.without_contacts(), require_payload=F)
    assert opt.success and plain.success
    assert opt.total_tension <= plain.total_tension * (1 + 1e-9)
    assert opt.total_tension <= sum(p.tensions) * (1 + 1e-9)  # solve's point is admissible too
    assert opt.payload >= F
    forces = np.array([f.force for f in opt.contact_forces[0]])
    assert in_cone(forces, p.contacts, rtol=1e-12).all()
    assert _holds_with(p.with_tensions(opt.tensions), forces, F).all()


@pytest.mark.parametrize("contact", [
    dict(link=5, normal=(0.0, 0.0, -1.0), friction=0.0, max_force=1.0),   # pushes along the load
    dict(link=3, normal=(0.0, 0.0, 1.0), friction=0.4, max_force=0.0),    # no force to give
])
def test_a_contact_that_cannot_help_leaves_the_optimum_unchanged(contact):
    p = _hanging_tip_problem(**contact)
    opt = harp_nlp.optimize_tensions(p, tension_max=25.0, contacts=True)
    plain = harp_nlp.optimize_tensions(p.without_contacts(), tension_max=25.0)
    assert opt.payload == pytest.approx(plain.payload, rel=1e-6)


def test_without_contacts_option_the_file_s_contacts_are_left_out_and_said_so():
    p = _hanging_tip_problem(link=3, normal=(0.0, 0.0, 1.0), friction=0.3, max_force=0.2)
    opt = harp_nlp.optimize_tensions(p, tension_max=25.0)
    plain = harp_nlp.optimize_tensions(p.without_contacts(), tension_max=25.0)
    assert opt.payload == plain.payload and opt.tensions == plain.tensions
    d = opt.to_dict()
    assert d["contacts_left_out"] == 1 and d["payload_unsupported"] == plain.payload
    assert "contacts_left_out" not in plain.to_dict()


def test_cli_optimize_contacts_json_validates_and_the_reports_say_what_they_did(capsys):
    import jsonschema
    from harp_nlp.cli.schema import load_schema

    code, out, _ = _cli(["optimize", _tissue(), "--tension-max", "35", "--contacts", "--json"], capsys)
    d = json.loads(out)
    jsonschema.validate(d, load_schema("optimize"))
    assert code == 0 and len(d["contact_forces"][0]) == 3 and d["payload"] > d["payload_unsupported"]
    code, out, _ = _cli(["optimize", _tissue(), "--tension-max", "35", "--json"], capsys)
    bare = json.loads(out)
    jsonschema.validate(bare, load_schema("optimize"))
    assert code == 0 and bare["contacts_left_out"] == 3 and bare["payload"] == bare["payload_unsupported"]
    assert bare["payload"] == pytest.approx(d["unsupported_optimum"], rel=1e-12)
    code, out, _ = _cli(["optimize", _tissue(), "--tension-max", "35"], capsys)
    assert code == 0 and "left out: this is payload_unsupported" in out
    code, out, _ = _cli(["optimize", _tissue(), "--tension-max", "35", "--contacts"], capsys)
    assert code == 0 and "link  12  direction [0, 0, -1]  force [" in out and "possible equilibrium" in out


def test_cli_optimize_contacts_on_a_file_without_contacts_is_refused(capsys):
    from pathlib import Path
    straight = str(Path(_tissue()).parent / "straight.yaml")
    code, out, err = _cli(["optimize", straight, "--tension-max", "35", "--contacts"], capsys)
    assert code == 2 and "--contacts" in err and "no contacts" in err and len(err.strip().splitlines()) == 1


def test_a_co_optimisation_above_the_limit_is_refused_before_any_program():
    from harp_nlp.limits import MAX_SUPPORTED_OPTIMIZE
    n = 300
    contacts = tuple(BodyContact(link=k, normal=(0.0, 0.0, 1.0), friction=0.3, max_force=0.5)
                     for k in range(10, 10 + 14))
    p = harp_nlp.Problem(robot=harp_nlp.Robot(links=n), tensions=(35, 35, 35), contacts=contacts)
    assert n * len(contacts) > MAX_SUPPORTED_OPTIMIZE
    with pytest.raises(harp_nlp.ProblemError) as e:
        harp_nlp.optimize_tensions(p, tension_max=35.0, contacts=True)
    assert e.value.key == "contacts" and "the limit of one co-optimisation" in str(e.value)
