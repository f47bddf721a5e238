"""``harp-nlp view FILE``: the interactive 3D designer in the browser (docs/guide/viewer.md).

The command is registered whatever is installed; without viser (the ``view`` extra) it prints
one line naming the extra and exits 2. It listens on loopback unless ``--host`` says otherwise,
opens no browser unless ``--open`` is given, and stops cleanly on Ctrl-C (exit 0).
"""
from __future__ import annotations

import argparse
import sys

from ..errors import MissingDependencyError, ProblemError
from ..model.problem import load_problem
from .common import EXIT_INPUT, EXIT_OK, count, numbers

_obstacle = numbers(4, "X,Y,Z,R")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("view", help="interactive 3D designer in the browser (the view extra)", description=(
        "Serve a page that shows the snake in 3D (links coloured by friction utilisation, "
        "tendons, load, obstacles) with sliders for tensions, load, friction and shape, the "
        "closed-form payload following every change, planning to a dragged target and Save problem. "
        "A whole HARP's locked state is the page's state selector (from the file's locked:), so "
        "there is no --locked."))
    p.add_argument("file", help="problem file")
    p.add_argument("--port", type=count(0, 65535), default=8080, help="TCP port (8080; 0: a free one)")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (127.0.0.1: this machine only; 0.0.0.0 exposes it)")
    p.add_argument("--open", action="store_true", help="open the page in the default browser")
    p.add_argument("--obstacle", action="append", default=[], type=_obstacle, metavar="X,Y,Z,R",
                   help="a sphere to draw and plan around, m (repeatable)")
    p.set_defaults(run=_view)


def _view(args: argparse.Namespace) -> int:
    problem = load_problem(args.file)
    for k, o in enumerate(args.obstacle):
        if not o[3] > 0:
            raise ProblemError(f"#{k}: the radius must be > 0, got {o[3]:g}", key="--obstacle", file=args.file)
    try:
        import viser  # noqa: F401
    except ImportError:
        from ..view import MISSING
        print(f"harp-nlp: error: {MISSING}", file=sys.stderr)
        return EXIT_INPUT
    from ..view import view
    from ..view.app import Viewer

    try:
        viewer: Viewer = view(problem, port=args.port, host=args.host, open_browser=False,
                              obstacles=args.obstacle, block=False, file=args.file)
    except MissingDependencyError as e:
        print(f"harp-nlp: error: {e}", file=sys.stderr)
        return EXIT_INPUT
    except ProblemError as e:                  # e.g. an address this machine cannot listen on
        raise ProblemError(e.message, key=f"--{e.key}" if e.key else None, file=args.file) from None
    import signal
    import time

    def _terminate(signum, frame):          # SIGTERM (kill, a service manager) stops it like Ctrl-C
        raise KeyboardInterrupt
    signal.signal(signal.SIGTERM, _terminate)
    try:                                   # Ctrl-C from here on stops the server cleanly
        print(f"harp-nlp view: {args.file} at {viewer.url} (Ctrl-C to stop)", flush=True)
        if args.host not in ("127.0.0.1", "localhost", "::1"):
            print(f"harp-nlp view: listening on {args.host}: anyone who can reach this port can use "
                  "the viewer (no login, no encryption)", file=sys.stderr, flush=True)
        if args.open:
            import webbrowser
            webbrowser.open(viewer.url)
        while True:
            time.sleep(0.2)
    except KeyboardInterrupt:
        print("harp-nlp view: stopped", file=sys.stderr)
    finally:
        viewer.stop()
    return EXIT_OK
