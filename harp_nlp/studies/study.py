"""Running a design study in chunks: in this process, on a local Dask cluster, or on any Dask
cluster (docs/guide/studies-dask.md).

- The scenarios are cut into chunks sized for about :data:`TARGET_SECONDS` of work each
  (timed on a pilot batch, or ``chunk=``), so a task is long against Dask's per-task cost.
- Each chunk is written as it completes, atomically, to ``OUT.parts/chunk-NNNNNN.EXT``, and
  ``OUT.study.json`` records the study's digest and the chunk size. A rerun of the same study
  skips the chunks on disk: a stopped run, or a worker that died, loses nothing finished.
- When every chunk is there, they are joined in scenario order into ``OUT`` (Parquet by
  pyarrow, or CSV, by its extension) and the parts are removed. The rows are the same however
  the chunks were computed (scenario ``i`` is a pure function of the study and ``i``).
"""
from __future__ import annotations

import contextlib
import csv
import json
import os
import shutil
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..errors import HarpError, MissingDependencyError, ProblemError, SolverError, deprecated
from ..limits import MAX_BATCH_JOINTS
from .design import Study, compute_chunk, load_study, study_from_dict

#: Seconds of work per chunk that the automatic chunk size aims at (tasks of >= ~100 ms even
#: when the pilot's estimate is off by a few times).
TARGET_SECONDS = 0.5
#: The least work per chunk when chunks are made smaller to balance several workers.
MIN_SECONDS = 0.1
#: Scenarios of the pilot batch that times one scenario.
PILOT = 512
FORMATS = (".parquet", ".csv")
#: Seconds to reach a Dask scheduler (``--connect-timeout``) before the study gives up.
CONNECT_TIMEOUT = 5.0
#: The address schemes of Dask's communication layers.
SCHEMES = ("tcp", "tls", "ucx", "inproc", "ws", "wss")


@dataclass
class StudyRun:
    """What :func:`run_study` did.

    Attributes
    ----------
    scenarios : int
        Scenarios of the study.
    chunk, chunks : int
        Scenarios per chunk, and chunks.
    computed, skipped : int
        Chunks computed in this run, and found finished on disk.
    time_s : float
        Wall time.
    out : str or None
        The results file.
    workers : int or None
        Dask workers (None: in this process).
    columns : dict or None
        The rows, column by column, when no ``out`` was given.

    Examples
    --------
    >>> import harp_nlp
    >>> run = harp_nlp.run_study("examples/study_straight.yaml")
    >>> run.chunks, run.computed, run.skipped, run.out
    (1, 1, 0, None)
    """

    scenarios: int
    chunk: int
    chunks: int
    computed: int                 #: chunks computed in this run
    skipped: int                  #: chunks found finished on disk
    time_s: float                 #: wall time of the run, s
    out: str | None = None
    workers: int | None = None
    columns: dict[str, Any] | None = field(default=None, repr=False)

    @property
    def seconds(self) -> float:
        """Deprecated: :attr:`time_s`."""
        deprecated("StudyRun.seconds", "StudyRun.time_s")
        return self.time_s

    def to_dict(self) -> dict[str, Any]:
        return {k: v for k, v in vars(self).items() if k != "columns"}


def run_study(study: Study | str | os.PathLike, out: str | os.PathLike | None = None, *,
              workers: int | None = None, scheduler: str | None = None, client: Any = None,
              chunk: int | None = None, progress: bool = False, fresh: bool = False,
              on_chunk: Callable[[int, int, int], None] | None = None,
              connect_timeout: float = CONNECT_TIMEOUT) -> StudyRun:
    """Run a design study (a :class:`Study` or a study file) and write its rows to ``out``.

    Scenarios are computed in chunks, each written as it completes to ``OUT.parts/``, so a
    stopped run resumes where it was; the rows are those of any chunking, in scenario order
    (docs/guide/studies-dask.md).

    Parameters
    ----------
    study : Study or str or os.PathLike or Mapping
        The study: a :class:`Study`, a study file, or a study file's data as a mapping (its
        ``problem`` path relative to the working directory).
    out : str or os.PathLike, optional
        A ``.parquet`` (needs pyarrow) or ``.csv`` file; None keeps the rows in memory
        (``StudyRun.columns``, no checkpoints).
    workers : int, optional
        A ``LocalCluster`` of that many single-threaded worker processes.
    scheduler : str, optional
        The address of a running Dask scheduler.
    client : distributed.Client, optional
        A client to run on (e.g. of a ``dask_jobqueue`` cluster).
    chunk : int, optional
        Scenarios per task (default: timed for about 0.5 s each).
    progress : bool
        A tqdm bar on stderr.
    fresh : bool
        Discard the chunks of an earlier run.
    on_chunk : callable, optional
        Called as ``on_chunk(index, done, total)`` after each chunk.
    connect_timeout : float
        Seconds to wait for ``scheduler`` before giving up (a malformed address is bad input).

    Returns
    -------
    StudyRun
        ``scenarios``, ``chunks``, ``computed``, ``skipped``, ``out``, and a ``summary``.

    Raises
    ------
    ProblemError
        If the study is malformed, beyond ``MAX_STUDY_SCENARIOS``, or another study owns ``out``.
    MissingDependencyError
        If pyarrow or Dask is needed and missing.

    Examples
    --------
    >>> import harp_nlp
    >>> run = harp_nlp.run_study("examples/study_straight.yaml")          # in memory
    >>> run.scenarios, len(run.columns["payload"])
    (196, 196)
    """
    start_time = time.perf_counter()
    if scheduler is not None:
        scheduler = scheduler_address(scheduler)
    if not (isinstance(connect_timeout, (int, float)) and 0 < connect_timeout <= 3600):
        raise ProblemError(f"expected seconds in (0, 3600], got {connect_timeout!r}", key="--connect-timeout")
    if client is None and (scheduler is not None or workers is not None):
        _distributed()
    if isinstance(study, Mapping):                 # a study file's data ("problem" relative to .)
        study = study_from_dict(study)
    elif not isinstance(study, (Study, str, os.PathLike)):
        raise ProblemError(f"expected a Study, a study file's path or its data (a mapping), got "
                           f"{type(study).__name__}", key="study")
    if not isinstance(study, Study):
        study = load_study(study)
    fmt = output_format(out) if out is not None else None
    with (StudyLock(out) if out is not None else contextlib.nullcontext()):
        return _run_locked(study, out, fmt, workers, scheduler, client, chunk, progress, fresh, on_chunk,
                           connect_timeout, start_time)


def _run_locked(study: Study, out, fmt, workers, scheduler, client, chunk, progress, fresh, on_chunk,
                connect_timeout, start_time) -> StudyRun:
    """:func:`run_study` once its lock on ``out`` is held."""
    S = study.scenarios
    store = _Store(Path(out), fmt, study) if out is not None else None
    if store is not None and fresh:
        store.clear()
    if store is not None:
        store.refuse_another()
    if store is not None and (m := store.finished()) is not None:       # nothing left to do
        return StudyRun(scenarios=S, chunk=m["chunk"], chunks=m["chunks"], computed=0, skipped=m["chunks"],
                        time_s=time.perf_counter() - start_time, out=str(out))
    saved = store.saved_chunk() if store is not None else None
    if chunk is not None and saved is not None and chunk != saved:
        raise ProblemError(f"{store.parts} holds chunks of {saved} scenarios from an earlier run of this "
                           f"study: rerun with --chunk {saved}, or --fresh to start again", key="--chunk")
    on_dask = client is not None or scheduler is not None or workers is not None
    with (_dask(client, scheduler, workers, connect_timeout) if on_dask else contextlib.nullcontext()) as c:
        n_workers = len(c.scheduler_info().get("workers", {})) if c is not None else None
        size = saved or chunk or auto_chunk(study, workers=n_workers or 1)
        size = max(1, min(size, S, MAX_BATCH_JOINTS // study.problem.robot.links))
        C = -(-S // size)
        if store is not None:
            store.begin(size, C)
            done = store.done(C)
        else:
            done = set()
        todo = [i for i in range(C) if i not in done]
        memory: dict[int, dict[str, Any]] = {}
        bar = _bar(progress, S, sum(_rows(i, size, S) for i in done))
        finished = [len(done)]

        def finish(index: int, rows: dict[str, Any]) -> None:
            if store is not None:
                store.write(index, rows)
            else:
                memory[index] = rows
            finished[0] += 1
            bar.update(_rows(index, size, S))
            if on_chunk is not None:
                on_chunk(index, finished[0], C)

        try:
            if c is not None:
                _on_cluster(c, study, todo, size, finish)
            else:
                for i in todo:
                    finish(i, compute_chunk(study, i, size))
        finally:
            bar.close()
    columns = None
    if store is not None:
        store.join(C)
    else:
        columns = _concat([memory[i] for i in range(C)], study)
    return StudyRun(scenarios=S, chunk=size, chunks=C, computed=len(todo), skipped=len(done),
                    time_s=time.perf_counter() - start_time, out=None if out is None else str(out),
                    workers=n_workers, columns=columns)


def auto_chunk(study: Study, target: float = TARGET_SECONDS, workers: int = 1,
               timer: Callable[[], float] = time.perf_counter) -> int:
    """Scenarios per chunk for about ``target`` seconds of work, from a timed pilot batch of
    the study's first scenarios (whose rows are not kept). With several workers and fewer
    than 4 such chunks each, the chunks are cut smaller (down to :data:`MIN_SECONDS` of work)
    into a multiple of the workers, so that all finish together."""
    n = min(PILOT, study.scenarios)
    compute_chunk(study, 0, min(8, n))                    # imports and caches warm
    t0 = timer()
    compute_chunk(study, 0, n)
    per = max(timer() - t0, 1e-9) / n
    S = study.scenarios
    size = chunk_size(per, target)
    if workers > 1 and -(-S // size) < 4 * workers:
        rounds = max(1, min(4, int(per * S / (workers * MIN_SECONDS))))
        size = -(-S // (workers * rounds))
    return size


def chunk_size(seconds_per_scenario: float, target: float = TARGET_SECONDS) -> int:
    """Scenarios that take ``target`` seconds at ``seconds_per_scenario``."""
    return max(1, int(np.ceil(target / seconds_per_scenario)))


def _rows(index: int, size: int, S: int) -> int:
    return min(size, S - index * size)


def output_format(out: str | os.PathLike) -> str:
    """The output's format from its extension (".parquet" or ".csv"), pyarrow checked for Parquet."""
    ext = Path(out).suffix.lower()
    if ext not in FORMATS:
        raise ProblemError(f"expected a file ending in {' or '.join(FORMATS)}, got {str(out)!r}", key="out")
    if ext == ".parquet":
        _pyarrow()
    return ext


def _pyarrow():
    try:
        import pyarrow
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        raise MissingDependencyError("Parquet output needs pyarrow: pip install '.[parquet]' in "
                                     "harp_nlp's clone (or write .csv)") from None
    return pyarrow


def _bar(enabled: bool, total: int, initial: int):
    try:
        from tqdm import tqdm
    except ImportError:                                    # pragma: no cover - tqdm is a dependency
        enabled = False
    if not enabled:
        class _Null:
            def update(self, n: int) -> None: ...
            def close(self) -> None: ...
        return _Null()
    return tqdm(total=total, initial=initial, unit="scenario", unit_scale=True, file=sys.stderr,
                desc="study", smoothing=0.1)


# -- Dask ------------------------------------------------------------------------------------


def scheduler_address(text: str) -> str:
    """``text`` if it is a Dask scheduler address (``[SCHEME://]HOST:PORT``, SCHEME one of
    :data:`SCHEMES`, PORT 1..65535; or ``inproc://...``), checked before any work.

    Parameters
    ----------
    text : str
        The address, e.g. ``tcp://10.0.0.5:8786`` or ``10.0.0.5:8786``.

    Returns
    -------
    str
        ``text`` unchanged.

    Raises
    ------
    ProblemError
        A malformed address (key ``--scheduler``): bad input, exit 2 from the CLI.

    Examples
    --------
    >>> scheduler_address("tcp://10.0.0.5:8786")
    'tcp://10.0.0.5:8786'
    """
    import re

    shown = repr(text)
    m = re.fullmatch(r"(?:([a-z]+)://)?(\[[0-9A-Fa-f:.]+\]|[^\s:/\[\]]+):([0-9]{1,5})", str(text))
    if m is None and str(text).startswith("inproc://") and not re.search(r"\s", str(text)):
        return str(text)
    if m is None or (m.group(1) or "tcp") not in SCHEMES or not 1 <= int(m.group(3)) <= 65535:
        raise ProblemError(f"expected a Dask scheduler address [SCHEME://]HOST:PORT (SCHEME one of "
                           f"{', '.join(SCHEMES)}; PORT 1..65535), e.g. tcp://10.0.0.5:8786, got {shown}",
                           key="--scheduler")
    return str(text)


def _distributed():
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise MissingDependencyError("--workers and --scheduler need Dask: pip install "
                                     "'.[cluster]' in harp_nlp's clone") from None
    return Client, LocalCluster


class _dask:
    """The client to run on: the caller's, one connected to ``scheduler``, or a new
    LocalCluster of ``workers`` single-threaded processes (closed afterwards)."""

    def __init__(self, client: Any, scheduler: str | None, workers: int | None,
                 timeout: float = 5.0):
        self.given, self.scheduler, self.workers, self.timeout = client, scheduler, workers, timeout
        self.made: list[Any] = []

    def __enter__(self):
        if self.given is not None:
            return self.given
        Client, LocalCluster = _distributed()
        if self.scheduler is not None:
            try:
                c = Client(self.scheduler, timeout=f"{self.timeout}s")
            except (OSError, TimeoutError, ValueError) as e:
                raise SolverError(f"cannot reach the Dask scheduler at {self.scheduler} within "
                                  f"{self.timeout:g} s (--connect-timeout): "
                                  f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}") from None
            self.made.append(c)
            return c
        cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        self.made.append(cluster)
        c = Client(cluster)
        self.made.append(c)
        return c

    def __exit__(self, *exc) -> None:
        for thing in reversed(self.made):
            thing.close()


def _on_cluster(client: Any, study: Study, todo: list[int], size: int,
                finish: Callable[[int, dict[str, Any]], None]) -> None:
    """Submit every chunk still to do and write each as it completes (any order)."""
    from distributed import as_completed

    import uuid

    tag = f"{study.digest[:12]}-{uuid.uuid4().hex[:8]}"       # one run's keys never meet another's
    futures = {client.submit(compute_chunk, study, i, size, key=f"harp-study-{tag}-{i}", pure=False): i
               for i in todo}
    try:
        for fut in as_completed(futures):
            i = futures[fut]
            try:
                rows = fut.result()
            except Exception as e:
                if isinstance(e, (ProblemError, SolverError)):
                    raise
                raise SolverError(f"chunk {i} failed on the cluster ({type(e).__name__}: "
                                  f"{str(e).splitlines()[0] if str(e) else ''}); rerun to resume") from None
            finish(i, rows)
            fut.release()
    finally:
        client.cancel(list(futures))


# -- the lock on --out -----------------------------------------------------------------------
class StudyLocked(HarpError):
    """Another live run holds the study's output (its lock ``OUT.lock``)."""


class StudyLock:
    """``OUT.lock``, created with O_EXCL and holding ``{"pid", "host", "started"}``: one run per
    output at a time. A lock left by a process of this host that is gone (a killed run) is taken
    over; one held by a live process, or by another host, refuses the run at once, naming it.
    Removed when the run ends (normally or by an exception)."""

    def __init__(self, out: str | os.PathLike):
        self.path = Path(str(out) + ".lock")
        self.mine: str | None = None

    def __enter__(self) -> "StudyLock":
        import socket

        me = json.dumps({"pid": os.getpid(), "host": socket.gethostname(), "started": time.time()})
        for _ in range(3):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                holder = self._read()
                if holder is None or not self._stale(holder[1]):
                    raise StudyLocked(self._refusal(holder)) from None
                self._take_over(holder[0])
                continue
            with os.fdopen(fd, "w") as f:
                f.write(me)
            self.mine = me
            return self
        raise StudyLocked(self._refusal(self._read()))

    def __exit__(self, *exc) -> None:
        if self.mine is not None and self._read() is not None and self._read()[0] == self.mine:
            self.path.unlink(missing_ok=True)
        self.mine = None

    def _read(self) -> tuple[str, dict] | None:
        try:
            text = self.path.read_text()
            d = json.loads(text)
            return (text, d) if isinstance(d, dict) else (text, {})
        except FileNotFoundError:
            return None
        except (OSError, ValueError):
            return ("", {})

    @staticmethod
    def _stale(holder: dict) -> bool:
        """The holder is a process of this host that no longer runs."""
        import socket

        pid = holder.get("pid")
        if holder.get("host") != socket.gethostname() or not isinstance(pid, int) or pid <= 0:
            return False
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        except PermissionError:                   # alive, another user's
            return False
        return False

    def _take_over(self, text: str) -> None:
        """Remove the stale lock whose content is ``text`` (and no newer one)."""
        aside = self.path.with_name(f"{self.path.name}.{os.getpid()}.stale")
        try:
            os.rename(self.path, aside)
        except FileNotFoundError:
            return
        if aside.read_text() != text:             # a newer lock moved aside: put it back
            try:
                os.link(aside, self.path)
            except FileExistsError:
                pass
        aside.unlink(missing_ok=True)

    def _refusal(self, holder: tuple[str, dict] | None) -> str:
        d = holder[1] if holder else {}
        who = (f"process {d.get('pid')} on {d.get('host')}" if d.get("pid") else "an unreadable lock")
        since = (time.strftime(" since %Y-%m-%d %H:%M:%S", time.localtime(d["started"]))
                 if isinstance(d.get("started"), (int, float)) else "")
        return (f"{str(self.path)[:-len('.lock')]}: another study run holds this "
                f"output ({who}{since}, lock {self.path}); wait for it, or remove the lock if that run is gone")


# -- files ----------------------------------------------------------------------------------
class _Store:
    """The output file, its manifest ``OUT.study.json`` and the chunks ``OUT.parts/``."""

    def __init__(self, out: Path, fmt: str, study: Study):
        self.out, self.fmt, self.study = out, fmt, study
        self.parts = Path(str(out) + ".parts")
        self.manifest = Path(str(out) + ".study.json")

    def _read_manifest(self) -> dict[str, Any] | None:
        if not self.manifest.is_file() or not self.parts.is_dir():
            return None
        try:
            m = json.loads(self.manifest.read_text())
        except (OSError, ValueError):
            return None
        if m.get("digest") != self.study.digest:
            raise ProblemError(f"{self.parts} holds chunks of another study (or another version of "
                               f"this one): rerun with --fresh to discard them, or choose another --out",
                               key="--out")
        return m

    def refuse_another(self) -> None:
        """The results of a different study, finished or not, are not replaced without --fresh."""
        try:
            m = json.loads(self.manifest.read_text())
        except (OSError, ValueError):
            return
        if m.get("digest") != self.study.digest:
            raise ProblemError(f"{self.out} holds the results of another study (or another version "
                               "of this one): rerun with --fresh to replace them, or choose another --out",
                               key="--out")

    def finished(self) -> dict[str, Any] | None:
        """The manifest of a complete run of this study whose output is there, else None."""
        try:
            m = json.loads(self.manifest.read_text())
        except (OSError, ValueError):
            return None
        ok = m.get("complete") and m.get("digest") == self.study.digest and self.out.is_file()
        return m if ok and not self.parts.is_dir() else None

    def saved_chunk(self) -> int | None:
        m = self._read_manifest()
        return int(m["chunk"]) if m else None

    def clear(self) -> None:
        shutil.rmtree(self.parts, ignore_errors=True)
        self.manifest.unlink(missing_ok=True)

    def begin(self, chunk: int, chunks: int) -> None:
        self.parts.mkdir(exist_ok=True)
        self._write_manifest(chunk, chunks, complete=False)
        self.chunk = chunk

    def _write_manifest(self, chunk: int, chunks: int, complete: bool) -> None:
        m = {"study": self.study.file, "name": self.study.name, "digest": self.study.digest,
             "scenarios": self.study.scenarios, "chunk": chunk, "chunks": chunks,
             "columns": list(self.study.columns), "complete": complete, "harp_nlp": __version__,
             "definition": self.study.to_dict()}
        _atomic_text(self.manifest, json.dumps(m, indent=1))

    def path(self, index: int) -> Path:
        return self.parts / f"chunk-{index:06d}{self.fmt}"

    def done(self, chunks: int) -> set[int]:
        return {i for i in range(chunks) if self.path(i).is_file()}

    def write(self, index: int, rows: dict[str, Any]) -> None:
        tmp = self.path(index).with_suffix(".tmp")
        if self.fmt == ".parquet":
            import pyarrow.parquet as pq
            pq.write_table(_table(rows, self.study), tmp)
        else:
            with open(tmp, "w", newline="") as f:
                _csv_rows(csv.writer(f), rows, self.study)
        os.replace(tmp, self.path(index))

    def join(self, chunks: int) -> None:
        """Join the chunks in order into OUT (atomically) and remove them."""
        tmp = self.out.with_name(self.out.name + ".tmp")
        if self.fmt == ".parquet":
            import pyarrow.parquet as pq
            writer = None
            try:
                for i in range(chunks):
                    t = pq.read_table(self.path(i))
                    if writer is None:
                        meta = {b"harp_nlp.study": json.dumps({"digest": self.study.digest,
                                                               "definition": self.study.to_dict()}).encode()}
                        writer = pq.ParquetWriter(tmp, t.schema.with_metadata(meta))
                    writer.write_table(t.replace_schema_metadata(writer.schema.metadata))
            finally:
                if writer is not None:
                    writer.close()
        else:
            with open(tmp, "w", newline="") as f:
                csv.writer(f).writerow(self.study.columns)
                for i in range(chunks):
                    with open(self.path(i), newline="") as part:
                        shutil.copyfileobj(part, f)
        os.replace(tmp, self.out)
        self._write_manifest(self.chunk, chunks, complete=True)
        shutil.rmtree(self.parts, ignore_errors=True)


def _atomic_text(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _table(rows: dict[str, Any], study: Study):
    pa = _pyarrow()
    arrays = {}
    for a in study.axes:
        v = rows[a.key]
        if a.kind == "shape":
            arrays[a.key] = pa.array([_shape_label(s) for s in v], pa.string())
        elif a.kind == "vector":
            arrays[a.key] = pa.FixedSizeListArray.from_arrays(pa.array(np.ravel(v), pa.float64()), 3)
        else:
            arrays[a.key] = pa.array(v)
    arrays["payload"] = pa.array(rows["payload"], pa.float64())
    arrays["weakest_link"] = pa.array(rows["weakest_link"], pa.int64())
    arrays["binding"] = pa.array(rows["binding"].tolist(), pa.string())
    return pa.table(arrays)


def _csv_rows(w: Any, rows: dict[str, Any], study: Study) -> None:
    cols = []
    for a in study.axes:
        v = rows[a.key]
        if a.kind == "shape":
            cols.append([_shape_label(s) for s in v])
        elif a.kind == "vector":
            cols.append([json.dumps(list(map(float, x))) for x in v])
        else:
            cols.append(np.asarray(v).tolist())
    cols += [rows["payload"].tolist(), rows["weakest_link"].tolist(), rows["binding"].tolist()]
    w.writerows(zip(*cols))


def _shape_label(spec: dict[str, Any]) -> str:
    """A shape spec as one line of JSON (the problem file's form), e.g. {"arc": {"bend_deg": 3}}."""
    return json.dumps(spec, sort_keys=True)


def _concat(parts: list[dict[str, Any]], study: Study) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k in study.columns:
        vals = [p[k] for p in parts]
        out[k] = sum(vals, []) if isinstance(vals[0], list) else np.concatenate(vals)
    return out


def read_results(path: str | os.PathLike, columns: list[str] | None = None) -> dict[str, Any]:
    """A study's rows as columns (all, or ``columns``): numpy arrays (vectors (N, 3); shapes
    and bindings as text). Parquet needs pyarrow; CSV is read with the csv module."""
    path = Path(path)
    if path.suffix.lower() == ".parquet":
        _pyarrow()
        import pyarrow.parquet as pq
        t = pq.read_table(path, columns=columns)
        out = {}
        for name in t.column_names:
            col = t.column(name).combine_chunks()
            if hasattr(col, "flatten") and str(col.type).startswith("fixed_size_list"):
                out[name] = col.flatten().to_numpy().reshape(-1, 3)
            else:
                out[name] = np.asarray(col.to_pylist()) if str(col.type) == "string" else col.to_numpy()
        return out
    with open(path, newline="") as f:                # only the wanted columns are kept
        reader = csv.reader(f)
        header = next(reader)
        keep = [k for k, name in enumerate(header) if columns is None or name in columns]
        cols: list[list[str]] = [[] for _ in keep]
        for row in reader:
            for c, k in zip(cols, keep):
                c.append(row[k])
    out = {}
    for name, col in zip((header[k] for k in keep), cols):
        if name == "binding":
            out[name] = np.asarray(col, dtype=str)
        elif name == "weakest_link" or name.endswith(".split"):
            out[name] = np.asarray(col, dtype=np.int64)
        elif col and col[0].startswith("["):
            out[name] = np.asarray([json.loads(x) for x in col], dtype=float)
        elif col and col[0].startswith("{"):
            out[name] = np.asarray(col, dtype=str)
        else:
            out[name] = np.asarray(col, dtype=float)
    return out

