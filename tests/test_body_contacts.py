"""Contacts along the body (docs/model.md §3.2): the file's checks, and the whole-snake program
against an independent derivation of the contact wrench (tests/reference.py's loop-by-loop
frames) and an independent dense search over the admissible forces of small snakes."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

import harp_nlp
from harp_nlp.model.body_contacts import BodyContact, in_cone
from harp_nlp.model.contact import holds
from harp_nlp.model.wrench import JointWrench

import reference


def _problem(links=5, contacts=(), shape=None, tensions=(12.0, 9.0, 14.0), **kw) -> harp_nlp.Problem:
    return harp_nlp.Problem(robot=harp_nlp.Robot(links=links), shape=shape, tensions=tensions,
                            contacts=contacts, **kw)


def _reference_maps(p: harp_nlp.Problem) -> np.ndarray:
    """(C, n, 6, 3): a unit force e_j at P_c = T_k p_c and its moment about every O_{i-1},
    i <= k, loop by loop (docs/model.md §3.1), from the reference's 4x4 frames."""
    T = reference.frames(p.shape.phi, p.shape.theta, p.robot.link_length)
    out = np.zeros((len(p.contacts), p.robot.links, 6, 3))
    for c, contact in enumerate(p.contacts):
        P = reference.point(T[contact.link], contact.point)
        for i in range(1, contact.link + 1):
            for j in range(3):
                e = np.eye(3)[j]
                out[c, i - 1, :3, j] = e
                out[c, i - 1, 3:, j] = np.cross(P - T[i - 1][:3, 3], e)
    return out


def _holds_with(p: harp_nlp.Problem, forces: np.ndarray, load) -> np.ndarray:
    """Every joint's closed-form test at ``load`` with the forces, the wrench added independently;
    ``forces`` (..., C, 3) and ``load`` broadcast: (..., n)."""
    w = p.without_contacts().wrenches()
    forces = np.asarray(forces, dtype=float)
    lead = forces.shape[:-2]
    add = np.einsum("cnij,...cj->...ni", _reference_maps(p), forces)
    b = lambda a: np.broadcast_to(a, lead + a.shape)  # noqa: E731
    sw = JointWrench(w.F0 + add[..., :3], b(w.F1), w.M0 + add[..., 3:], b(w.M1), b(w.frame))
    return holds(sw, p.robot, np.broadcast_to(np.asarray(load, dtype=float)[..., None], lead + (w.joints,)))


def _forces(result) -> np.ndarray:
    return np.array([f.force for f in result.contact_forces])


def _random_problem(rng: np.random.Generator) -> harp_nlp.Problem:
    n = int(rng.integers(3, 7))
    shape = harp_nlp.shapes.Shape(np.radians(rng.uniform(-4, 4, n)), np.radians(rng.uniform(-180, 180, n)))
    contacts = []
    for _ in range(int(rng.integers(1, 3))):
        normal = rng.normal(size=3)
        normal[2] = abs(normal[2]) + 0.5                        # mostly from below
        contacts.append(BodyContact(link=int(rng.integers(1, n + 1)), normal=tuple(normal),
                                    friction=float(rng.uniform(0, 0.6)), max_force=float(rng.uniform(0.05, 1.0)),
                                    point=tuple(rng.uniform(-4e-3, 4e-3, 3))))
    return _problem(n, tuple(contacts), shape, tuple(rng.uniform(5, 25, 3)))


def _grid(c: BodyContact, k: int = 14, rings: int = 6, spokes: int = 16) -> np.ndarray:
    """A dense set of admissible forces of one contact (M, 3): normal forces 0..cap, the cone's
    rings and spokes (the independent search)."""
    b = c.tangents()
    out = [np.zeros(3)]
    for fn in np.linspace(0, c.max_force, k)[1:]:
        for r in np.linspace(0, c.friction * fn, rings) if c.friction > 0 else [0.0]:
            for a in (np.linspace(0, 2 * np.pi, spokes, endpoint=False) if r > 0 else [0.0]):
                out.append(fn * b[0] + r * (np.cos(a) * b[1] + np.sin(a) * b[2]))
    return np.array(out)


def _dense_search(p: harp_nlp.Problem) -> np.ndarray:
    """Every combination of the contacts' grids: (M, C, 3)."""
    grids = [_grid(c, 10 if len(p.contacts) > 1 else 16, 4 if len(p.contacts) > 1 else 6,
                   10 if len(p.contacts) > 1 else 20) for c in p.contacts]
    return np.array([np.array(combo) for combo in itertools.product(*grids)])


# -- the file ---------------------------------------------------------------------------------
def test_contacts_round_trip_and_the_normal_is_normalised(tmp_path):
    p = _problem(contacts=({"link": 2, "normal": [0, 0, 4], "friction": 0.3, "max_force": 0.5,
                            "point": [1e-3, 0, 0]},))
    c = p.contacts[0]
    assert c.normal == (0.0, 0.0, 1.0) and c.friction == 0.3 and c.max_force == 0.5
    q = harp_nlp.load_problem(p.save(tmp_path / "p.yaml"))
    assert q.contacts == p.contacts
    assert harp_nlp.Problem.from_dict(p.to_dict()).contacts == p.contacts


@pytest.mark.parametrize("entry, key, words", [
    ({"link": 2, "normal": [0, 0, 0], "max_force": 1}, "contacts[0].normal", "zero vector"),
    ({"link": 2, "normal": [0, 0, 1]}, "contacts[0].max_force", "missing"),
    ({"link": 6, "normal": [0, 0, 1], "max_force": 1}, "contacts[0].link", "<= 5"),
    ({"link": 2, "normal": [0, 0, 1], "max_force": 1, "friction": -0.1}, "contacts[0].friction", ">= 0"),
    ({"link": 2, "normal": [0, 0, 1], "max_force": -1}, "contacts[0].max_force", ">= 0"),
    ({"link": 2, "normal": [0, 1], "max_force": 1}, "contacts[0].normal", ""),
    ({"link": 2, "normal": [0, 0, 1], "max_force": 1, "mu": 1}, "contacts[0].mu", "unknown key"),
])
def test_a_bad_contact_names_its_key(entry, key, words):
    with pytest.raises(harp_nlp.ProblemError) as e:
        _problem(contacts=({"link": 2, "normal": [0, 0, 1], "max_force": 1}, entry))
    assert e.value.key == key.replace("[0]", "[1]") and words in str(e.value)


def test_contacts_refuse_the_inner_snake_and_worst():
    c = ({"link": 2, "normal": [0, 0, 1], "max_force": 1},)
    with pytest.raises(harp_nlp.ProblemError, match="worst"):
        _problem(contacts=c, tendon_state="worst")
    with pytest.raises(harp_nlp.ProblemError) as e:
        harp_nlp.Problem(robot=harp_nlp.Robot(links=5, inner=harp_nlp.InnerSnake()), tensions=(9, 9, 9),
                         contacts=c)
    assert e.value.key == "contacts"


def test_the_contact_map_is_the_reference_lever_arm():
    rng = np.random.default_rng(3)
    p = _random_problem(rng)
    f = rng.normal(size=(len(p.contacts), 3))
    want = np.einsum("cnij,cj->ni", _reference_maps(p), f)
    got = np.einsum("cnij,cj->ni", p.contact_maps(), f)
    assert np.allclose(got[:, :3], want[:, :3], rtol=0, atol=1e-14)
    assert np.allclose(got[:, 3:], want[:, 3:], rtol=0, atol=1e-16)


# -- the program ----------------------------------------------------------------------------------
@pytest.mark.parametrize("seed", range(8))
def test_random_problems_are_certified_maximal_and_above_the_unsupported(seed):
    rng = np.random.default_rng(100 + seed)
    p = _random_problem(rng)
    r = harp_nlp.solve(p)
    assert r.status == "solved" and r.bounded, r.support_note
    f = _forces(r)
    assert in_cone(f, p.contacts, rtol=1e-12).all()                      # cones and caps
    assert r.payload >= r.payload_unsupported
    assert r.payload_unsupported == pytest.approx(harp_nlp.solve(p.without_contacts()).payload, rel=1e-12)
    assert _holds_with(p, f, r.payload * (1 - 1e-9)).all()                # every joint, independently
    # the independent dense search: nothing admissible at 1.001 x payload
    search = _dense_search(p)
    assert not _holds_with(p, search, 1.001 * r.payload).all(axis=-1).any()
    # and the search is not blind: it finds forces at the unsupported payload (f = 0 among them)
    assert _holds_with(p, search, r.payload_unsupported * (1 - 1e-9)).all(axis=-1).any()


@pytest.mark.parametrize("seed", range(4))
def test_required_support_is_zero_at_the_unsupported_payload_and_least_between(seed):
    rng = np.random.default_rng(200 + seed)
    p = _random_problem(rng)
    p = p.__class__(**{**{k: getattr(p, k) for k in p.__dataclass_fields__}, "contacts": p.contacts[:1]})
    r = harp_nlp.solve(p)
    Fu = r.payload_unsupported * (1 - 1e-9)
    zero = harp_nlp.solve(p, require_payload=Fu).required
    assert zero.status == "found" and zero.total == 0.0
    assert _holds_with(p, np.array([f.force for f in zero.forces]), Fu).all()
    if r.payload <= r.payload_unsupported * (1 + 1e-6):
        return                                                            # the contact cannot help
    F = 0.5 * (r.payload + r.payload_unsupported)
    need = harp_nlp.solve(p, require_payload=F).required
    assert need.status == "found" and need.total > 0
    forces = np.array([f.force for f in need.forces])
    assert in_cone(forces, p.contacts, rtol=1e-12).all()
    assert _holds_with(p, forces, F).all()
    assert need.total == pytest.approx(sum(f.normal_force for f in need.forces), rel=1e-12)
    # the dense search's least normal force that holds F is no smaller (to its resolution)
    search = _dense_search(p)
    ok = _holds_with(p, search, F).all(axis=-1)
    if ok.any():
        n = np.asarray(p.contacts[0].normal)
        assert need.total <= (search[ok, 0] @ n).min() * (1 + 1e-9)
    over = harp_nlp.solve(p, require_payload=1.01 * r.payload).required
    assert over.status == "none exist" and over.total is None and over.forces is None


def _hanging_tip_problem(**contact) -> harp_nlp.Problem:
    return _problem(5, (BodyContact(**contact),), harp_nlp.shapes.arc(5, bend_deg=2))


@pytest.mark.parametrize("contact", [
    dict(link=5, normal=(0.0, 0.0, -1.0), friction=0.0, max_force=1.0),   # pushes along the load
    dict(link=3, normal=(0.0, 0.0, 1.0), friction=0.4, max_force=0.0),    # no force to give
])
def test_a_contact_that_cannot_help_leaves_the_payload_unchanged(contact):
    p = _hanging_tip_problem(**contact)
    r = harp_nlp.solve(p)
    assert r.payload == pytest.approx(r.payload_unsupported, rel=1e-9)
    assert r.payload_unsupported == harp_nlp.solve(p.without_contacts()).payload


def test_a_supporting_contact_helps_and_a_larger_cap_helps_more():
    one = harp_nlp.solve(_hanging_tip_problem(link=3, normal=(0.0, 0.0, 1.0), friction=0.3, max_force=0.2))
    two = harp_nlp.solve(_hanging_tip_problem(link=3, normal=(0.0, 0.0, 1.0), friction=0.3, max_force=0.4))
    assert one.payload > one.payload_unsupported * 1.01
    assert two.payload >= one.payload * (1 - 1e-9)


def test_solve_many_takes_contacts_one_by_one_and_require_payload_needs_contacts():
    p = _hanging_tip_problem(link=3, normal=(0.0, 0.0, 1.0), friction=0.3, max_force=0.2)
    a, b = harp_nlp.solve_many([p, p.without_contacts()])
    assert a.payload == harp_nlp.solve(p).payload and b.payload == a.payload_unsupported
    with pytest.raises(harp_nlp.ProblemError) as e:
        harp_nlp.solve(p.without_contacts(), require_payload=1.0)
    assert e.value.key == "require_payload"


# -- the command line ---------------------------------------------------------------------------
def _tissue() -> str:
    from pathlib import Path
    return str(Path(__file__).resolve().parents[1] / "problems" / "resting_on_tissue.yaml")


def _cli(argv, capsys):
    from harp_nlp.cli.main import main
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_reports_contacts_and_no_contacts_gives_the_unsupported_payload(capsys):
    import json
    code, out, _ = _cli(["solve", _tissue(), "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and d["payload"] > d["payload_unsupported"] > 0 and len(d["contact_forces"]) == 3
    code, out, _ = _cli(["solve", _tissue(), "--no-contacts", "--json"], capsys)
    bare = json.loads(out)
    assert code == 0 and bare["payload"] == d["payload_unsupported"] and "contact_forces" not in bare
    code, out, _ = _cli(["solve", _tissue()], capsys)
    assert "payload_unsupported" in out and "link  10  mu_e 0.3  max 0.5 N" in out


@pytest.mark.parametrize("argv, words", [
    (["plan", "TISSUE", "--target", "0.15,0,-0.05"], "contacts: planning does not take contacts"),
    (["solve", "TISSUE", "--no-contacts", "--require-payload", "1"], "--require-payload"),
    (["solve", "TISSUE", "--require-payload", "-1"], "--require-payload"),
])
def test_cli_refusals_are_one_line_with_status_2(argv, words, capsys):
    code, out, err = _cli([a.replace("TISSUE", _tissue()) for a in argv], capsys)
    assert code == 2 and words in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
