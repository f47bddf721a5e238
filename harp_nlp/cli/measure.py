"""``harp-nlp validate`` and ``calibrate``: the model against measured payloads."""
from __future__ import annotations

import argparse
import sys

import numpy as np

from ..solvers.solve import METHODS
from .common import EXIT_FAILED, EXIT_OK, add_alias, check_sweep_joints, figure, print_json


#: why validate and calibrate have no --locked (docs/model.md §9.2)
MEASURED_STATE = ("Each row is solved in its problem file's state: a whole HARP's measurement is of one "
                  "locked state, which its file's locked: key names, so there is no --locked.")


def register(sub: argparse._SubParsersAction) -> None:
    v = sub.add_parser("validate", help="model against measured payloads (the paper's Table I)",
                       description=MEASURED_STATE)
    v.add_argument("data", help="measurement CSV: problem,T1..TK,measured_payload")
    v.add_argument("--method", choices=list(METHODS), default="nlp")
    v.add_argument("--json", action="store_true")
    v.add_argument("--plot", type=figure, metavar="PNG", help="predicted against measured")
    v.set_defaults(run=_validate)

    c = sub.add_parser("calibrate", help="fit the friction coefficient to measured payloads",
                       description=MEASURED_STATE)
    c.add_argument("data", help="measurement CSV: problem,T1..TK,measured_payload")
    c.add_argument("--ring-radius", action="store_true", help="fit r_c too")
    fit = c.add_argument("--fit-tendon-friction", action="store_true",
                         help="fit the tendon-channel friction mu_t too (needs bent shapes; docs/model.md §8)")
    add_alias(c, "--tendon-friction", fit)      # a value elsewhere (bench --tendon-friction MU)
    c.add_argument("--noise", choices=["absolute", "relative"], default="absolute",
                   help="the measurements' noise: absolute, one sigma in N (least squares, the default), or "
                        "relative, a fraction of the payload (weighted least squares, weights 1/measured^2)")
    c.add_argument("--json", action="store_true")
    c.set_defaults(run=_calibrate)


def _tendons(ms) -> tuple[dict, str]:
    """The measurements' ``tendon_state`` and ``tendon_friction`` (None where their problems
    differ), for the JSON, and the report's clause (:func:`.common.tendon_clause`)."""
    states = {m.problem.tendon_state for m in ms}
    mus = {float(m.problem.robot.tendon_friction) for m in ms}
    keys = {"tendon_state": states.pop() if len(states) == 1 else None,
            "tendon_friction": mus.pop() if len(mus) == 1 else None}
    from ..model.tendons import header
    return keys, header(keys["tendon_state"], keys["tendon_friction"])


def _validate(args: argparse.Namespace) -> int:
    from ..studies import validation

    ms = validation.read_measurements(args.data)
    check_sweep_joints(args.method, sum(m.problem.robot.links for m in ms), f"{len(ms)} experiments", "--method")
    tab = validation.table(ms, validation.predict(ms, args.method))
    tendons, clause = _tendons(ms)
    if args.plot:
        from ..studies import plots
        plots.predicted_measured(tab, args.plot)
    if args.json:
        print_json("validate", {"method": args.method, **tendons, **tab}, name=None, file=args.data)
        return EXIT_OK
    print(f"{args.data}: {tab['overall']['experiments']} experiments, model: {args.method}{clause}\n")
    print(f" {'configuration':<34} {'n':>3}  {'mean abs error':>20}  {'max error':>20}")
    for name, s in [*tab["configurations"].items(), ("overall", tab["overall"])]:
        pct = lambda x: "-" if x is None else f"{x:.2f}%"  # noqa: E731
        print(f" {name:<34.34} {s['experiments']:>3}  {s['mean_abs_error']:>9.3f} N ({pct(s['mean_abs_error_pct']):>7})"
              f"  {s['max_error']:>9.3f} N ({pct(s['max_error_pct']):>7})")
    print("\n percentages: of the configuration's largest measured payload (as the paper's Table I)")
    return EXIT_OK


def _calibrate(args: argparse.Namespace) -> int:
    from ..studies import validation

    from ..errors import ProblemError

    ms = validation.read_measurements(args.data)
    try:
        c = validation.calibrate(ms, ring_radius=args.ring_radius, tendon_friction=args.fit_tendon_friction,
                                 noise=args.noise)
    except ProblemError as e:
        raise (e if e.file else e.with_file(args.data)) from None
    status = EXIT_OK
    if c.trouble:                                  # the fit is shown, and refused
        print(f"harp-nlp: error: {args.data}: the fit is not usable: {'; '.join(c.trouble)}", file=sys.stderr)
        status = EXIT_FAILED
    tendons, clause = _tendons(ms)
    if args.json:                 # tendon_friction: the fitted mu_t, else the measurements' own
        print_json("calibrate", {**tendons, **c.to_dict()}, name=None, file=args.data)
        return status
    if c.tendon_friction is not None:
        clause = f"; tendons {tendons['tendon_state'] or 'several'}, mu_t fitted"
    fit = ("least squares of predicted - measured payload" if c.noise == "absolute"
           else "weighted least squares of (predicted - measured) / measured (relative noise)")
    print(f"{args.data}: {c.experiments} experiments, {fit}{clause}")
    print(f"  friction     mu_f = {c.friction:.4f} ± {c.friction_std:.4f} (1 sigma)")
    if c.ring_radius is not None:
        print(f"  ring radius  r_c  = {c.ring_radius * 1e3:.3f} ± {c.ring_radius_std * 1e3:.3f} mm")
    if c.tendon_friction is not None:
        print(f"  tendons      mu_t = {c.tendon_friction:.4f} ± {c.tendon_friction_std:.4f} (1 sigma),"
              f" correlation with mu_f {c.correlation:+.3f}")
    res = np.array(c.residuals)
    print(f"  residuals    rms {c.rms:.4f} N, max |.| {np.abs(res).max():.4f} N, mean {res.mean():+.4f} N"
          f" ({c.evaluations} model evaluations)")
    return status
