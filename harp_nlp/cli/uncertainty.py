"""``harp-nlp uncertainty``: the payload's distribution (Monte Carlo on the batch closed form)
and its guaranteed lower bound over the box of bounded parameters."""
from __future__ import annotations

import argparse
import math
from dataclasses import replace

from ..errors import ProblemError, printable
from ..limits import MAX_SAMPLES
from ..model.problem import load_problem
from ..model.uncertainty import KINDS, PARAMETERS, Spec, Uncertainty
from .common import (EXIT_OK, OptionError, add_alias, add_locked, add_tendon_state, count, figure, nonnegative, numbers,
                     plural, print_json, real, tendon_clause, tendon_keys, with_locked, with_tendon_state)

#: --seed: a whole number in [0, 2^32 - 1] (numpy's generators take any; this is the usual range,
#: and the library's own check of numbers, <= 1e12, is not what a seed is refused for).
MAX_SEED = 2**32 - 1

_pair = numbers(2, "A,B")


def _spec_option(kind: str):
    def parse(text: str) -> Spec:
        a, b = _pair(text)
        try:
            return Spec(kind, a, b).checked("")
        except ProblemError as e:
            raise argparse.ArgumentTypeError(e.message) from None
    return parse


def _param(text: str) -> tuple[str, Spec]:
    """NAME=KIND:A,B, e.g. ``tensions=interval:-1,1``."""
    name, _, rest = text.partition("=")
    kind, _, values = rest.partition(":")
    if name not in PARAMETERS or kind not in KINDS:
        raise argparse.ArgumentTypeError(f"expected NAME=KIND:A,B with NAME in {', '.join(PARAMETERS)} and "
                                         f"KIND in {', '.join(KINDS)}, got {printable(repr(text))}")
    return name, _spec_option(kind)(values)


def register(sub: argparse._SubParsersAction) -> None:
    u = sub.add_parser("uncertainty", help="payload distribution and guaranteed payload under uncertain parameters",
                       description=(
                           "Monte Carlo of the payload over the file's 'uncertainty:' block (and the options "
                           "below, which override it), every sample solved by the batch closed form; and, "
                           "when every uncertain parameter is bounded (uniform or interval), the guaranteed "
                           "payload: the least over that box, found by optimisation and certified by the "
                           "closed form."))
    u.add_argument("file")
    u.add_argument("--samples", type=count(2, MAX_SAMPLES), default=10_000,
                   help=f"Monte Carlo samples (10000; at most {MAX_SAMPLES})")
    u.add_argument("--seed", type=count(0, MAX_SEED), default=0,
                   help="random seed (0): the same seed gives the same output")
    req = u.add_argument("--require-payload", type=nonnegative, metavar="F",
                         help="the probability of holding F newtons")
    add_alias(u, "--load", req)
    g = u.add_mutually_exclusive_group()
    g.add_argument("--friction-normal", type=_spec_option("normal"), metavar="MEAN,STD",
                   help="friction ~ normal(MEAN, STD)")
    g.add_argument("--friction-uniform", type=_spec_option("uniform"), metavar="LO,HI",
                   help="friction ~ uniform(LO, HI)")
    g.add_argument("--friction-interval", type=_spec_option("interval"), metavar="LO,HI",
                   help="friction within [LO, HI]: a box for the guaranteed payload")
    g.add_argument("--friction-from", metavar="CALIB.json",
                   help="normal(friction, friction_std) from 'harp-nlp calibrate --json' output; its "
                        "residual rms adds the predictive interval of a new measurement")
    u.add_argument("--tension-std", type=real, metavar="S",
                   help="every tension + normal(0, S) N")
    u.add_argument("--param", type=_param, action="append", metavar="NAME=KIND:A,B",
                   help="any parameter, e.g. tensions=interval:-1,1 or joint_angles_deg=normal:0,0.2 (repeatable)")
    u.add_argument("--json", action="store_true")
    u.add_argument("--plot", type=figure, metavar="PNG", help="histogram with quantiles, and weakest links")
    add_tendon_state(u)
    add_locked(u)
    u.set_defaults(run=_run)


def _block(args: argparse.Namespace, problem) -> tuple[Uncertainty, object | None]:
    """The file's block with the options applied, and the calibration if one was read."""
    from ..studies.uncertainty import friction_from_calibration

    unc = problem.uncertainty or Uncertainty()
    calib = None
    _one_distribution_each(args)
    try:                                  # every option's value is checked as the file's block is
        unc = Uncertainty(unc.specs)
    except ProblemError as e:
        raise (e if e.file else e.with_file(args.file)) from None
    for name, spec in args.param or []:
        unc = _with_option(unc, name, spec, "--param")
    friction = args.friction_normal or args.friction_uniform or args.friction_interval
    option = next((o for o, v in (("--friction-normal", args.friction_normal), ("--friction-uniform",
                   args.friction_uniform), ("--friction-interval", args.friction_interval)) if v is not None), None)
    if args.friction_from:
        calib = friction_from_calibration(args.friction_from)     # its own errors name its file
        friction, option = calib.spec, "--friction-from"
    if friction is not None:
        unc = _with_option(unc, "friction", friction, option)
    if args.tension_std is not None:
        if not 0 <= args.tension_std < float("inf"):
            raise OptionError(f"must be a finite number >= 0, got {args.tension_std:g}", "--tension-std")
        unc = _with_option(unc, "tensions", Spec("normal", 0.0, args.tension_std), "--tension-std")
    return unc, calib


def _with_option(unc: Uncertainty, name: str, spec: Spec, option: str) -> Uncertainty:
    """``unc`` with ``name`` set by a command-line option: a value the block refuses is the
    option's fault (``harp-nlp uncertainty: error: --param: uncertainty.friction...``), not the file's."""
    try:
        return unc.with_spec(name, spec)
    except ProblemError as e:
        raise OptionError(f"{e.key}: {e.message}" if e.key else e.message, option) from None


def _one_distribution_each(args: argparse.Namespace) -> None:
    """Two options giving one parameter a distribution are refused (the file's block is
    overridden by the options, but no option silently overrides another)."""
    given: dict[str, str] = {}
    friction = [o for o, v in (("--friction-normal", args.friction_normal), ("--friction-uniform", args.friction_uniform),
                               ("--friction-interval", args.friction_interval), ("--friction-from", args.friction_from))
                if v is not None]
    options = [(f"--param {name}=...", name) for name, _ in args.param or []]
    options += [(o, "friction") for o in friction]
    if args.tension_std is not None:
        options.append(("--tension-std", "tensions"))
    for option, name in options:
        if name in given:
            raise OptionError(f"two distributions for {name}: {given[name]} and {option}; give one",
                              option.split()[0])
        given[name] = option


def _run(args: argparse.Namespace) -> int:
    from ..studies.uncertainty import check_box_size, guarantee_payload, inputs, sample_payload

    problem = with_locked(with_tendon_state(load_problem(args.file), args), args, args.file)
    unc, calib = _block(args, problem)
    try:
        problem = replace(problem, uncertainty=unc)
        ins = inputs(problem)
        dist = sample_payload(problem, args.samples, args.seed, args.require_payload,
                              noise_std=calib.rms if calib is not None else None)
        guaranteed, why = None, "needs every uncertain parameter bounded: uniform or interval"
        if all(x.spec.bounded for x in ins):
            try:
                check_box_size(len(ins), problem.robot.links)
                guaranteed = guarantee_payload(problem, seed=args.seed)
            except ProblemError as e:
                if e.key != "uncertainty":
                    raise
                why = e.message
    except ProblemError as e:
        if e.key in ("samples", "seed", "require_payload"):     # the API's arguments are options here
            raise OptionError(e.message, "--" + e.key.replace("_", "-")) from None
        raise (e if e.file else e.with_file(args.file)) from None
    if args.plot:
        from ..studies import plots
        plots.distribution(dist, args.plot, title=f"{problem.name}: {unc.describe()}")
    if args.json:
        out = {"method": "closed-form batch", **tendon_keys(problem), **dist.to_dict(),
               "guaranteed": None if guaranteed is None else guaranteed.to_dict()}
        if guaranteed is None:
            out["guaranteed_note"] = why
        if calib is not None:
            out["calibration"] = {"file": calib.file, "friction": calib.spec.a, "friction_std": calib.spec.b,
                                  "rms": calib.rms}
        print_json("uncertainty", out, name=problem.name, file=args.file)
        return EXIT_OK
    print(report(problem, args.file, dist, guaranteed, calib, why))
    return EXIT_OK


def _n(x: float | None, se: float | None = None, unit: str = " N") -> str:
    """A value with its standard error to two significant digits (at least 4 decimals)."""
    if x is None:
        return "unbounded"
    d = 4 if not se else max(4, min(12, 1 - math.floor(math.log10(se))))
    return f"{x:.{d}f}" + ("" if se is None else f" ± {se:.{d}f}") + unit


def report(problem, file: str, dist, guaranteed, calib, why: str = "") -> str:
    """The text report of ``harp-nlp uncertainty`` (a whole HARP: its state line, as ``solve``'s)."""
    from .solve import inner_clause

    lines = [f"{printable(problem.name)}  ({printable(file)}): {plural(dist.samples, 'sample')}, seed {dist.seed}, "
             "batch closed form" + tendon_clause(problem) + inner_clause(problem),
             f"  uncertain     {problem.uncertainty.describe()}"]
    if calib is not None:
        lines.append(f"  friction from {printable(calib.file)} (calibrate): {calib.spec.a:.4f} ± {calib.spec.b:.4f}"
                     + (f", residual rms {calib.rms:.4f} N" if calib.rms is not None else ""))
    lines.append(f"  payload       mean {_n(dist.mean, dist.mean_se)}, std {_n(dist.std, dist.std_se)}"
                 f"   (± Monte Carlo standard errors)")
    lines.append("  quantiles     " + "   ".join(f"{k} %: {_n(dist.quantiles[k], dist.quantiles_se[k])}"
                                                 for k in dist.quantiles))
    if dist.predictive is not None:
        lines.append(f"  predictive    a new measurement (payload + noise of {dist.noise_std:.4f} N): "
                     + "   ".join(f"{k} %: {_n(v)}" for k, v in dist.predictive.items()))
    if dist.unbounded_fraction:
        lines.append(f"  unbounded     in {100 * dist.unbounded_fraction:.2f} % of the samples")
    if dist.require_payload is not None:
        lines.append(f"  holds {dist.require_payload:g} N   with probability {dist.probability_holds:.4f} ± "
                     f"{dist.probability_holds_se:.4f}")
    top = ", ".join(f"link {w['link']} {w['binding']} {100 * w['fraction']:.1f} %" if w["link"] else
                    f"unbounded {100 * w['fraction']:.1f} %" for w in dist.weakest_link_fractions[:4])
    more = len(dist.weakest_link_fractions) - 4
    lines.append(f"  weakest       {top}" + (f" (+{more} more)" if more > 0 else ""))
    imp = [d for d in dist.importance if d["share"] is not None]
    if imp:
        lines.append("  matters most  " + "; ".join(
            f"{d['parameter']} {d['share']:.2f}" for d in imp[:4]) +
            f"   (share of the payload's rank variance, SRRC^2; rank model R^2 = {imp[0]['r2']:.2f})")
    for name, mass in dist.truncated.items():
        if mass > 1e-6:
            lines.append(f"  truncated     {name}: {100 * mass:.3g} % of its normal lies outside its range")
    if guaranteed is not None:
        faces = list(guaranteed.at_bound.items())
        at = ", ".join(f"{k} = {guaranteed.parameters[k]:.6g} ({v})" for k, v in faces[:6])
        if len(faces) > 6:
            at += f" and {len(faces) - 6} more inputs on a face (--json lists them)"
        where = at or ("an interior point" if guaranteed.parameters else "the file's values (nothing uncertain)")
        if guaranteed.payload is None:
            lines.append(f"  guaranteed    unbounded over the box (no joint slips up to the load cap), at {where}")
        else:
            lines.append(f"  guaranteed    {_n(guaranteed.payload)} over the box (weakest link "
                         f"{guaranteed.weakest_link}, {guaranteed.binding}), at {where}")
    else:
        lines.append(f"  guaranteed    - ({why})")
    return "\n".join(lines)
