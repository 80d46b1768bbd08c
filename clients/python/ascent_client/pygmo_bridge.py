"""pygmo bridge: Ascent problems evaluated on Ascent workers, for pygmo's algorithms.

* :class:`AscentProblem` is a pygmo user-defined problem (UDP) for any Ascent problem spec
  (the ``[problem]`` table of a job file: a ZDT/DTLZ benchmark or a winged-cone ascent problem,
  docs/jobs.md). Its ``fitness`` and ``batch_fitness`` send the decision vectors to
  ``ascent-worker`` processes (``ascent.v1.Evaluator/EvaluateBatch``) and compose the stage
  objectives from the raw vectors that come back, as the coordinator does.
* :class:`AscentBFE` is a pygmo user-defined batch evaluator (UDBFE): ``pg.bfe(AscentBFE())``
  evaluates a whole batch (a population, an NSGA-II generation) on the workers at once.
* :class:`WorkerPool` is the transport under both: it splits a batch into contiguous chunks,
  one per worker, sends them concurrently, retries a failed chunk on another worker, and
  either returns every result in request order or raises; it never drops a point.

Workers are given by address (``workers=["http://127.0.0.1:50061", ...]``, the URLs that
``ascent workers`` lists) or found through a coordinator (``coordinator="http://host:50051"``:
its ``ListWorkers`` gives each registered worker's advertised URL; only healthy ones are used).

Example (a coordinator on the default address with registered workers)::

    import pygmo as pg
    from ascent_client.pygmo_bridge import AscentProblem, AscentBFE

    prob = pg.problem(AscentProblem({"benchmark": {"name": "zdt1", "dim": 30}}))
    algo = pg.algorithm(pg.nsga2(gen=100, seed=1))
    algo.extract(pg.nsga2).set_bfe(pg.bfe(AscentBFE()))   # one batch per generation
    pop = algo.evolve(pg.population(prob, size=100, b=pg.bfe(AscentBFE()), seed=1))

pygmo itself is not imported here (a UDP is a plain class); numpy is needed.

The problem's bounds, raw names and default objectives come from a worker's
``DescribeProblem`` (the worker builds the problem as it does for ``EvaluateBatch``), so the
bridge keeps no copy of the simulator's tables.
"""

from __future__ import annotations

import json
import math
import os
import queue
import re
import threading
import time
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping, Sequence

import grpc

try:
    import numpy as np
except ImportError as e:  # pragma: no cover - the message is the point
    raise ImportError(
        "ascent_client.pygmo_bridge needs numpy (and pygmo to run pygmo's algorithms): "
        "pip install 'ascent-client[pygmo]' (from a checkout: pip install 'clients/python[pygmo]')"
    ) from e

from ._generated.ascent.v1 import ascent_pb2 as pb
from ._generated.ascent.v1 import ascent_pb2_grpc as pb_grpc
from .client import AscentClient, _read_token, make_channel
from .jobspec import JobSpecError, _problem, _toml

__all__ = [
    "FAILED_RAW_VALUE",
    "AscentBFE",
    "AscentProblem",
    "BatchResult",
    "Evaluation",
    "EvaluationError",
    "ProblemSpecError",
    "WorkerError",
    "WorkerPool",
    "compose",
    "parse_objective",
]

#: Every raw value of a vector that could not be evaluated, as the coordinator fills it in
#: (moo/src/archipelago.rs ``FAILED_RAW_VALUE``), with ``on_error="penalty"``.
FAILED_RAW_VALUE = 1.0e20

# Status codes after which a chunk is sent to another worker: the worker is gone, hung, or
# failed this call (a panic ends the call UNKNOWN/INTERNAL). Every other code is the caller's
# problem (a bad spec, a bad token, a message over the limit) and is raised at once.
_RETRY_CODES = frozenset(
    {
        grpc.StatusCode.UNAVAILABLE,
        grpc.StatusCode.DEADLINE_EXCEEDED,
        grpc.StatusCode.UNKNOWN,
        grpc.StatusCode.INTERNAL,
        grpc.StatusCode.CANCELLED,
        grpc.StatusCode.ABORTED,
        grpc.StatusCode.RESOURCE_EXHAUSTED,
        grpc.StatusCode.DATA_LOSS,
    }
)


# -- errors ----------------------------------------------------------------------------------


class ProblemSpecError(JobSpecError):
    """A bad problem spec, as the worker refused it (``INVALID_ARGUMENT``): ``field`` is the
    field the worker named (e.g. ``problem.benchmark.name``), ``message`` its words, ``worker``
    the worker that said so. Local checks raise :class:`~ascent_client.JobSpecError` (its base)
    before anything is sent."""

    def __init__(self, field: str, message: str, worker: str = ""):
        super().__init__(field, message)
        self.worker = worker


def _spec_error(details: str, worker: str) -> ProblemSpecError:
    """A worker's INVALID_ARGUMENT message (``field: message``) as a :class:`ProblemSpecError`."""
    field_, _, msg = details.partition(": ")
    if not msg:
        field_, msg = "problem", details
    return ProblemSpecError(field_, msg, worker=worker)


class WorkerError(RuntimeError):
    """No worker could evaluate a chunk (every one tried failed, or none is known), or a worker
    refused the call for a reason that another worker would share (a missing token, a message
    over the limit). ``attempts`` lists ``(worker, status code name, details)`` of the chunk."""

    def __init__(self, message: str, attempts: Sequence[tuple[str, str, str]] = ()):
        super().__init__(message)
        self.attempts = list(attempts)


class EvaluationError(RuntimeError):
    """A worker evaluated the batch but could not evaluate this vector (``on_error="raise"``):
    ``index`` in the batch, ``x``, and the worker's ``reason`` (e.g. ``decision variable x[3] =
    2 is outside its bounds [0, 1]`` or a simulator failure)."""

    def __init__(self, index: int, x: Sequence[float], reason: str):
        super().__init__(f"vector {index} of the batch could not be evaluated: {reason}")
        self.index = index
        self.x = list(x)
        self.reason = reason


# -- objective expressions -------------------------------------------------------------------

_NUMBER = re.compile(
    r"^[+-]?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|inf|infinity|nan)$", re.I
)


def parse_objective(expr: str, names: Sequence[str]) -> list[tuple[float, int]]:
    """The terms ``(coefficient, index into names)`` of an objective expression: ``term (('+' |
    '-') term)*`` with ``term = [number '*'] name``, a leading sign allowed, whitespace ignored
    (``"f1"``, ``"f4+f5"``, ``"0.5*c_E+p_Emon"``, ``"f1 - 1e-3*c_E"``). The same grammar as the
    coordinator's (shared/src/objectives.rs ``ObjectiveExpr::parse_with``); raises
    ``ValueError`` naming the expression and, for an unknown name, the known ones."""
    if not isinstance(expr, str):
        raise ValueError(f"must be a string, got {expr!r}")
    text = "".join(expr.split())
    if not text:
        raise ValueError(f"objective `{expr}` is malformed: empty expression")
    terms: list[tuple[float, int]] = []
    i, n = 0, len(text)
    while i < n:
        sign = 1.0
        if text[i] in "+-":
            if text[i] == "-":
                sign = -1.0
            i += 1
        start = i
        while i < n and text[i] not in "+-":
            # An exponent in a coefficient (1e-3*f1) is part of the term.
            if (
                text[i] in "eE"
                and i + 1 < n
                and text[i + 1] in "+-"
                and i > start
                and all(c in "0123456789." for c in text[start:i])
            ):
                i += 2
                continue
            i += 1
        term = text[start:i]
        if not term:
            raise ValueError(f"objective `{expr}` is malformed: empty term")
        if "*" in term:
            c_text, name = term.split("*", 1)
            if not _NUMBER.match(c_text):
                raise ValueError(f"objective `{expr}` is malformed: bad coefficient `{c_text}`")
            coef = float(c_text)
            if not math.isfinite(coef):
                raise ValueError(f"objective `{expr}` is malformed: coefficient is not finite")
        else:
            coef, name = 1.0, term
        try:
            idx = list(names).index(name)
        except ValueError:
            raise ValueError(
                f"unknown raw objective `{name}` in `{expr}`; known: {', '.join(names)}"
            ) from None
        terms.append((sign * coef, idx))
    return terms


def compose(terms: Sequence[tuple[float, int]], raw: Sequence[float]) -> float:
    """``sum(coef * raw[index])`` in term order, as the coordinator composes an objective
    (moo/src/objective.rs: a plain sum; Rust's float sum starts at -0.0)."""
    v = -0.0
    for c, i in terms:
        v += c * raw[i]
    return v


# -- transport -------------------------------------------------------------------------------


@dataclass(frozen=True)
class Evaluation:
    """One decision vector's evaluation: the full raw vector (names in
    :attr:`BatchResult.names`) and feasibility, or the worker's reason why it failed."""

    raw: tuple[float, ...] | None
    feasible: bool
    error: str | None = None


@dataclass(frozen=True)
class BatchResult:
    """Every vector's :class:`Evaluation`, in request order, and the raw names."""

    names: tuple[str, ...]
    results: tuple[Evaluation, ...]
    #: ``(worker, chunk start, chunk end)`` of every chunk, as answered.
    served_by: tuple[tuple[str, int, int], ...] = ()
    #: Chunks sent again after a failure.
    retries: int = 0


@dataclass
class _Chunk:
    start: int
    stop: int
    tried: list[str] = field(default_factory=list)
    attempts: list[tuple[str, str, str]] = field(default_factory=list)


#: The largest request a chunk makes (bytes, roughly): a quarter of the 64 MiB message limit.
_CHUNK_BYTES = 16 * 1024 * 1024

# Channels are shared by every copy of a problem in a process (pygmo copies problems often),
# and never across processes (a gRPC channel does not survive a fork).
_CHANNELS: dict[tuple, tuple[grpc.Channel, Any]] = {}
_CHANNELS_LOCK = threading.Lock()


def _evaluator(address: str, token: str | None, tls: tuple) -> Any:
    key = (os.getpid(), address, token, tls)
    with _CHANNELS_LOCK:
        hit = _CHANNELS.get(key)
        if hit is None:
            ch = make_channel(address, token=token, tls_ca=tls[0], tls_cert=tls[1], tls_key=tls[2])
            hit = (ch, pb_grpc.EvaluatorStub(ch))
            _CHANNELS[key] = hit
        return hit[1]


def _norm_address(a: str) -> str:
    a = a.strip()
    if not a:
        raise ValueError("a worker address is empty")
    return a if "://" in a else f"http://{a}"


class WorkerPool:
    """Ascent workers to evaluate on: ``workers`` (addresses, ``http://host:port`` or
    ``host:port``) or, when it is None, the healthy workers that the ``coordinator`` lists
    (default ``ASCENT_COORDINATOR`` or ``http://127.0.0.1:50051``), looked up at first use and
    again when every known worker has failed a chunk.

    ``worker_token`` / ``worker_token_file``: the workers' token, if they require one (default
    ``ASCENT_WORKER_TOKEN_FILE`` or ``ASCENT_WORKER_TOKEN``, as ``ascent-worker`` reads it);
    ``token`` / ``token_file``: the coordinator's client token (as :class:`AscentClient`);
    ``tls_ca``, ``tls_cert``, ``tls_key``: TLS for ``https://`` workers and coordinator.
    ``timeout_s``: deadline of one ``EvaluateBatch`` call; ``chunk_size``: the largest chunk
    (default: one chunk per worker); ``wait_for_workers_s``: how long to wait for a coordinator
    to list a healthy worker; ``failure_cooldown_s``: how long a worker whose call failed is
    given chunks only when no other worker is free for them (so that a dead or hung worker does
    not cost every batch a retry or a timeout).

    Picklable: the pickle holds the configuration, and connections are made again lazily in the
    process that unpickles it (pygmo's ``mp_island`` and ``mp_bfe`` pickle problems)."""

    def __init__(
        self,
        workers: Iterable[str] | None = None,
        coordinator: str | None = None,
        *,
        worker_token: str | None = None,
        worker_token_file: str | os.PathLike | None = None,
        token: str | None = None,
        token_file: str | os.PathLike | None = None,
        tls_ca: str | os.PathLike | None = None,
        tls_cert: str | os.PathLike | None = None,
        tls_key: str | os.PathLike | None = None,
        timeout_s: float = 300.0,
        chunk_size: int | None = None,
        wait_for_workers_s: float = 10.0,
        failure_cooldown_s: float = 30.0,
    ):
        if isinstance(workers, str):
            workers = [workers]
        self._given = None if workers is None else [_norm_address(w) for w in workers]
        if self._given is not None and not self._given:
            raise ValueError("workers: the list is empty")
        if self._given is not None and coordinator is not None:
            raise ValueError("give workers or coordinator, not both")
        self.coordinator = (
            None
            if self._given is not None
            else (coordinator or os.environ.get("ASCENT_COORDINATOR") or "http://127.0.0.1:50051")
        )
        if chunk_size is not None and chunk_size < 1:
            raise ValueError(f"chunk_size must be >= 1, got {chunk_size}")
        if not timeout_s > 0:
            raise ValueError(f"timeout_s must be > 0, got {timeout_s}")
        self._config = dict(
            worker_token=worker_token,
            worker_token_file=None if worker_token_file is None else os.fspath(worker_token_file),
            token=token,
            token_file=None if token_file is None else os.fspath(token_file),
            tls=tuple(None if p is None else os.fspath(p) for p in (tls_ca, tls_cert, tls_key)),
        )
        self.timeout_s = float(timeout_s)
        self.chunk_size = chunk_size
        self.wait_for_workers_s = float(wait_for_workers_s)
        self.failure_cooldown_s = float(failure_cooldown_s)
        self._init_runtime()

    def _init_runtime(self) -> None:
        self._lock = threading.Lock()
        self._workers: list[str] | None = list(self._given) if self._given is not None else None
        self._worker_token: str | None = None
        self._token_read = False
        self._turn = 0
        self._failed_at: dict[str, float] = {}  # worker -> time of its last failed call

    def __getstate__(self) -> dict:
        return {
            "given": self._given,
            "coordinator": self.coordinator,
            "config": self._config,
            "timeout_s": self.timeout_s,
            "chunk_size": self.chunk_size,
            "wait_for_workers_s": self.wait_for_workers_s,
            "failure_cooldown_s": self.failure_cooldown_s,
        }

    def __setstate__(self, state: dict) -> None:
        self._given = state["given"]
        self.coordinator = state["coordinator"]
        self._config = state["config"]
        self.timeout_s = state["timeout_s"]
        self.chunk_size = state["chunk_size"]
        self.wait_for_workers_s = state["wait_for_workers_s"]
        self.failure_cooldown_s = state["failure_cooldown_s"]
        self._init_runtime()

    def __repr__(self) -> str:
        where = (
            f"workers={self._given}"
            if self._given is not None
            else f"coordinator={self.coordinator!r}"
        )
        return f"WorkerPool({where})"

    # -- workers ---------------------------------------------------------------------------

    def _stub(self, address: str) -> Any:
        if not self._token_read:
            c = self._config
            self._worker_token = _read_token(
                c["worker_token"],
                c["worker_token_file"],
                ("ASCENT_WORKER_TOKEN_FILE", "ASCENT_WORKER_TOKEN"),
            )
            self._token_read = True
        return _evaluator(address, self._worker_token, self._config["tls"])

    def _discover(self) -> list[str]:
        """The healthy workers the coordinator lists (waits up to ``wait_for_workers_s`` for
        one)."""
        c = self._config
        deadline = time.monotonic() + self.wait_for_workers_s
        with AscentClient(
            self.coordinator,
            token=c["token"],
            token_file=c["token_file"],
            tls_ca=c["tls"][0],
            tls_cert=c["tls"][1],
            tls_key=c["tls"][2],
        ) as client:
            while True:
                try:
                    ws = [_norm_address(w.address) for w in client.workers() if w.healthy]
                except grpc.RpcError as e:
                    raise WorkerError(
                        f"cannot list the workers of the coordinator at {self.coordinator}: "
                        f"{e.code().name}: {e.details()}"
                    ) from e
                if ws:
                    return ws
                if time.monotonic() > deadline:
                    raise WorkerError(
                        f"the coordinator at {self.coordinator} lists no healthy worker "
                        f"(waited {self.wait_for_workers_s:g} s); start ascent-worker "
                        "--coordinator URL, or pass workers=[...]"
                    )
                time.sleep(0.1)

    def workers(self, refresh: bool = False) -> list[str]:
        """The worker addresses in use (looked up from the coordinator if need be)."""
        with self._lock:
            if self._given is None and (self._workers is None or refresh):
                self._workers = self._discover()
            return list(self._workers)

    # -- description -----------------------------------------------------------------------

    def describe(self, problem: pb.ProblemSpec) -> pb.ProblemDescription:
        """The worker's ``DescribeProblem`` of ``problem``: bounds (the spec's override when it
        has one), raw names and default objectives. Tries the workers in turn until one
        answers (a worker that is down or fails is skipped, after a fresh ``ListWorkers`` when
        all have failed). Raises :class:`ProblemSpecError` when a worker refuses the spec
        (``INVALID_ARGUMENT``, naming the field), :class:`WorkerError` when none answers or a
        worker refuses the call for another reason (a worker older than ``DescribeProblem``:
        ``UNIMPLEMENTED``)."""
        req = pb.DescribeProblemRequest(problem=problem)
        attempts: list[tuple[str, str, str]] = []
        for refresh in (False, True):
            if refresh and self._given is not None:
                break
            for w in self.workers(refresh=refresh):
                if any(a[0] == w for a in attempts):
                    continue
                try:
                    return self._stub(w).DescribeProblem(req, timeout=min(self.timeout_s, 60.0))
                except grpc.RpcError as e:
                    code, details = e.code(), e.details() or ""
                    if code == grpc.StatusCode.INVALID_ARGUMENT:
                        raise _spec_error(details, w) from None
                    if code not in _RETRY_CODES:
                        raise WorkerError(
                            f"worker {w} refused DescribeProblem: {code.name}: {details}",
                            [(w, code.name, details)],
                        ) from None
                    attempts.append((w, code.name, details))
                    self._failed_at[w] = time.monotonic()
        tried = "; ".join(f"{w} {c}: {d}" for w, c, d in attempts) or "no worker"
        raise WorkerError(f"no worker could describe the problem ({tried})", attempts)

    # -- evaluation ------------------------------------------------------------------------

    def evaluate(
        self, problem: pb.ProblemSpec, xs: Sequence[Sequence[float]], tag: str = "pygmo"
    ) -> BatchResult:
        """Evaluates every vector of ``xs``; the result holds one :class:`Evaluation` per
        vector, in order. Chunks go to the workers concurrently; a chunk whose call fails
        (worker down, hung past ``timeout_s``, crashed, or a malformed answer) goes to another
        worker, each worker tried at most once per chunk (after a fresh ``ListWorkers`` when
        they are all used up); workers that failed recently get chunks last. Raises
        :class:`ProblemSpecError` when a worker refuses the spec, :class:`WorkerError` when a
        chunk failed on every worker or a call is refused for another reason; never returns a
        partial result."""
        n = len(xs)
        vecs = [pb.Vector(values=[float(v) for v in x]) for x in xs]
        if n == 0:
            return BatchResult(names=(), results=())
        workers = self.workers()
        per = math.ceil(n / len(workers))
        if self.chunk_size is not None:
            per = min(per, self.chunk_size)
        # Keep each request far below the servers' 64 MiB message limit (8 bytes a value in a
        # packed field, plus a few per vector; the answers are of the same order).
        width = max((len(v.values) for v in vecs), default=0)
        per = max(1, min(per, _CHUNK_BYTES // (9 * width + 16)))
        pending = [_Chunk(s, min(s + per, n)) for s in range(0, n, per)]
        pending.reverse()  # pop() from the end takes them in order
        out: list[Evaluation | None] = [None] * n
        names: tuple[str, ...] | None = None
        served: list[tuple[str, int, int]] = []
        retries = 0
        done: queue.Queue = queue.Queue()
        in_flight: dict[int, tuple[_Chunk, str, Any]] = {}
        load: dict[str, int] = {}
        rediscovered = False
        seq = 0
        with self._lock:
            self._turn += 1
            turn = self._turn

        def pick(chunk: _Chunk) -> str | None:
            nonlocal workers, rediscovered
            for _ in range(2):
                fresh = [w for w in workers if w not in chunk.tried]
                if fresh:
                    # Workers that failed a call in the last failure_cooldown_s last; then the
                    # least loaded; ties in a rotating order, so that single-vector calls
                    # (pygmo's fitness) spread over the workers.
                    now = time.monotonic()
                    k = len(workers)
                    order = {w: (i - turn) % k for i, w in enumerate(workers)}
                    return min(
                        fresh,
                        key=lambda w: (
                            now - self._failed_at.get(w, -math.inf) < self.failure_cooldown_s,
                            load.get(w, 0),
                            order[w],
                        ),
                    )
                if self._given is None and not rediscovered:
                    rediscovered = True
                    workers = self.workers(refresh=True)
                    continue
                return None
            return None

        def launch(chunk: _Chunk) -> None:
            nonlocal seq
            w = pick(chunk)
            if w is None:
                self._cancel(in_flight)
                tried = ", ".join(chunk.tried) or "none"
                last = chunk.attempts[-1] if chunk.attempts else ("", "", "no worker")
                raise WorkerError(
                    f"vectors {chunk.start}..{chunk.stop - 1} of the batch could not be "
                    f"evaluated: every worker failed them (tried {tried}; last: {last[0]} "
                    f"{last[1]}: {last[2]})",
                    chunk.attempts,
                )
            chunk.tried.append(w)
            req = pb.EvaluateBatchRequest(
                problem=problem, xs=vecs[chunk.start : chunk.stop], tag=f"{tag}/{chunk.start}"
            )
            fut = self._stub(w).EvaluateBatch.future(req, timeout=self.timeout_s)
            seq += 1
            key = seq
            in_flight[key] = (chunk, w, fut)
            load[w] = load.get(w, 0) + 1
            fut.add_done_callback(lambda f, key=key: done.put(key))

        while pending:
            launch(pending.pop())
        while in_flight:
            key = done.get()
            chunk, w, fut = in_flight.pop(key)
            load[w] -= 1
            try:
                resp = fut.result()
            except grpc.RpcError as e:
                code, details = e.code(), e.details() or ""
                if code == grpc.StatusCode.INVALID_ARGUMENT:
                    self._cancel(in_flight)
                    raise _spec_error(details, w) from None
                if code not in _RETRY_CODES:
                    self._cancel(in_flight)
                    raise WorkerError(
                        f"worker {w} refused EvaluateBatch: {code.name}: {details}",
                        [(w, code.name, details)],
                    ) from None
                chunk.attempts.append((w, code.name, details))
                self._failed_at[w] = time.monotonic()
                retries += 1
                launch(chunk)
                continue
            bad = self._check(resp, chunk.stop - chunk.start)
            if bad is not None:
                chunk.attempts.append((w, "BAD_ANSWER", bad))
                self._failed_at[w] = time.monotonic()
                retries += 1
                launch(chunk)
                continue
            if names is None:
                names = tuple(resp.raw_names)
            elif tuple(resp.raw_names) != names:
                self._cancel(in_flight)
                raise WorkerError(
                    f"worker {w} names the raw objectives {list(resp.raw_names)}, another "
                    f"worker {list(names)}: the workers run different versions"
                )
            for k, ev in enumerate(resp.results):
                if ev.WhichOneof("outcome") == "raw":
                    out[chunk.start + k] = Evaluation(tuple(ev.raw.values), ev.feasible)
                else:
                    out[chunk.start + k] = Evaluation(None, False, ev.error)
            served.append((w, chunk.start, chunk.stop))
            self._failed_at.pop(w, None)
        missing = [i for i, e in enumerate(out) if e is None]
        if missing:  # pragma: no cover - every chunk is answered or raised above
            raise WorkerError(f"internal error: vectors {missing} have no result")
        return BatchResult(
            names=names or (),
            results=tuple(out),  # type: ignore[arg-type]
            served_by=tuple(sorted(served, key=lambda s: s[1])),
            retries=retries,
        )

    @staticmethod
    def _check(resp: pb.EvaluateBatchResponse, n: int) -> str | None:
        """Why an answer is malformed (the coordinator's rules, coordinator/src/dispatch.rs
        ``check_answer``), or None."""
        if len(resp.results) != n:
            return f"{len(resp.results)} results for {n} vectors"
        n_raw = len(resp.raw_names)
        for k, ev in enumerate(resp.results):
            kind = ev.WhichOneof("outcome")
            if kind is None:
                return f"result {k} has no outcome"
            if kind == "raw":
                v = ev.raw.values
                if n_raw and len(v) != n_raw:
                    return f"result {k}: raw vector has {len(v)} entries, expected {n_raw}"
                for i, f in enumerate(v):
                    if not math.isfinite(f):
                        return f"result {k}: raw[{i}] = {f} is not finite"
        return None

    @staticmethod
    def _cancel(in_flight: dict) -> None:
        for _, _, fut in in_flight.values():
            fut.cancel()
        in_flight.clear()


# -- the problem -----------------------------------------------------------------------------

def _spec_and_objectives(problem: Any) -> tuple[pb.ProblemSpec, list[str] | None]:
    """A ``ProblemSpec`` from a ``ProblemSpec``, a ``[problem]`` table (dict), a whole job (a
    dict with ``problem``, or a TOML job file path); and the job's final-stage objectives, if
    it has stages."""
    if isinstance(problem, pb.ProblemSpec):
        spec = pb.ProblemSpec()
        spec.CopyFrom(problem)
        return spec, None
    if isinstance(problem, (str, os.PathLike)):
        with open(problem, "rb") as f:
            try:
                problem = _toml.load(f)
            except _toml.TOMLDecodeError as e:
                raise JobSpecError(str(problem), f"not valid TOML: {e}") from e
    if not isinstance(problem, Mapping):
        raise TypeError(
            "problem must be an ascent.v1.ProblemSpec, a [problem] table (dict), a job dict "
            f"or a TOML job file path; got {type(problem).__name__}"
        )
    objectives = None
    if "problem" in problem:  # a whole job
        stages = problem.get("stages") or []
        if isinstance(stages, list) and stages and isinstance(stages[-1], Mapping):
            objs = stages[-1].get("objectives")
            if isinstance(objs, list):
                objectives = list(objs)
        problem = problem["problem"]
    return _problem("problem", problem), objectives


class AscentProblem:
    """A pygmo UDP whose fitness is computed by Ascent workers.

    ``problem``: an ``ascent.v1.ProblemSpec``, the ``[problem]`` table of a job as a dict
    (``{"benchmark": {"name": "zdt1", "dim": 30}}``, ``{"ascent": {"phase": "acceleration",
    ...}, "bounds": {...}}``; docs/jobs.md), a whole job dict, or a TOML job file path (then
    its last stage's objectives are the default ``objectives``).

    ``objectives``: objective expressions over the raw names (``["c_E+p_Emon",
    "p_q+p_qdot+p_na+p_nf+p_trim"]``); default: a benchmark's raw objectives ``f1..fm``, an
    ascent problem's own (its ``objectives`` key, else the phase's), as the worker's
    ``DescribeProblem`` gives them. ``constraints``: expressions that are inequality
    constraints ``c(x) <= 0`` for pygmo (``get_nic``; e.g. ``["p_q", "p_qdot", "p_na"]``, the
    penalties are 0 when met); default none: Ascent states its constraints as penalty
    objectives.

    ``bounds``: ``(lower, upper)``, sent as ``problem.bounds`` (the worker checks them);
    default the spec's ``problem.bounds``, else the problem's own (``DescribeProblem``).
    ``on_error``: what a vector that a worker could not evaluate (a simulator failure) gives:
    ``"raise"`` (:class:`EvaluationError`, default) or ``"penalty"`` (every raw value
    ``FAILED_RAW_VALUE``, as the coordinator does).

    ``workers``, ``coordinator`` and the other keyword arguments: the :class:`WorkerPool`
    (or pass ``pool=WorkerPool(...)``). The spec is checked by a worker here, so a bad spec
    raises :class:`ProblemSpecError` (naming the field) at construction."""

    def __init__(
        self,
        problem: Any,
        *,
        objectives: Sequence[str] | None = None,
        constraints: Sequence[str] = (),
        bounds: tuple[Sequence[float], Sequence[float]] | None = None,
        on_error: str = "raise",
        workers: Iterable[str] | None = None,
        coordinator: str | None = None,
        pool: WorkerPool | None = None,
        name: str | None = None,
        **connection: Any,
    ):
        spec, job_objectives = _spec_and_objectives(problem)
        if bounds is not None:
            lower, upper = bounds
            spec.bounds.CopyFrom(
                pb.Bounds(lower=[float(v) for v in lower], upper=[float(v) for v in upper])
            )
        if on_error not in ("raise", "penalty"):
            raise ValueError(f"on_error must be 'raise' or 'penalty', got {on_error!r}")
        if pool is None:
            pool = WorkerPool(workers, coordinator, **connection)
        elif workers is not None or coordinator is not None or connection:
            raise ValueError("give pool or workers/coordinator/connection options, not both")
        self._spec = spec
        self._pool = pool
        self._on_error = on_error
        d = pool.describe(spec)
        self._names = tuple(d.raw_names)
        self._lower = tuple(d.lower)
        self._upper = tuple(d.upper)
        if objectives is None:
            objectives = job_objectives
        if objectives is None:
            objectives = list(d.default_objectives)
        if isinstance(objectives, str) or isinstance(constraints, str):
            raise TypeError("objectives and constraints are lists of expressions")
        self._objectives = tuple(objectives)
        self._constraints = tuple(constraints)
        if not self._objectives:
            raise JobSpecError("objectives", "needs at least one objective")
        self._terms = [self._parse(f"objectives[{i}]", e) for i, e in enumerate(self._objectives)]
        self._terms += [
            self._parse(f"constraints[{i}]", e) for i, e in enumerate(self._constraints)
        ]
        self._name = name or self._default_name()

    # -- construction helpers ----------------------------------------------------------------

    def _parse(self, field_: str, expr: str) -> list[tuple[float, int]]:
        try:
            return parse_objective(expr, self._names)
        except ValueError as e:
            raise JobSpecError(field_, str(e)) from None

    def _default_name(self) -> str:
        if self._spec.WhichOneof("kind") == "benchmark":
            b = self._spec.benchmark
            return f"Ascent {b.name.lower()} ({len(self._lower)} variables)"
        a = self._spec.ascent
        ps = a.parameter_set or "alpha-phi"
        return f"Ascent {a.phase} {ps} ({len(self._lower)} variables)"

    # -- pickling (pygmo copies and pickles problems) ----------------------------------------

    def __getstate__(self) -> dict:
        return {
            "spec": self._spec.SerializeToString(deterministic=True),
            "pool": self._pool,
            "on_error": self._on_error,
            "names": self._names,
            "lower": self._lower,
            "upper": self._upper,
            "objectives": self._objectives,
            "constraints": self._constraints,
            "name": self._name,
        }

    def __setstate__(self, state: dict) -> None:
        self._spec = pb.ProblemSpec.FromString(state["spec"])
        self._pool = state["pool"]
        self._on_error = state["on_error"]
        self._names = state["names"]
        self._lower = state["lower"]
        self._upper = state["upper"]
        self._objectives = state["objectives"]
        self._constraints = state["constraints"]
        self._name = state["name"]
        self._terms = [parse_objective(e, self._names) for e in self._objectives]
        self._terms += [parse_objective(e, self._names) for e in self._constraints]

    # -- what the bridge adds ------------------------------------------------------------------

    @property
    def spec(self) -> pb.ProblemSpec:
        """A copy of the problem spec sent to the workers."""
        s = pb.ProblemSpec()
        s.CopyFrom(self._spec)
        return s

    @property
    def pool(self) -> WorkerPool:
        return self._pool

    @property
    def raw_names(self) -> tuple[str, ...]:
        return self._names

    @property
    def objectives(self) -> tuple[str, ...]:
        return self._objectives

    @property
    def constraints(self) -> tuple[str, ...]:
        return self._constraints

    def evaluate(
        self, xs: Sequence[Sequence[float]], pool: WorkerPool | None = None
    ) -> BatchResult:
        """The workers' raw evaluations of ``xs`` (raw vectors by :attr:`raw_names`,
        feasibility, per-vector errors), in order."""
        return (pool or self._pool).evaluate(self._spec, xs)

    def fitness_many(
        self, xs: Sequence[Sequence[float]], pool: WorkerPool | None = None
    ) -> np.ndarray:
        """Fitness vectors (objectives, then constraints) of ``xs``, one row per vector."""
        xs = [list(map(float, x)) for x in xs]
        dim = len(self._lower)
        for i, x in enumerate(xs):
            if len(x) != dim:
                raise ValueError(f"vector {i} has {len(x)} values, the problem has {dim}")
        res = self.evaluate(xs, pool)
        nf = len(self._terms)
        out = np.empty((len(xs), nf))
        failed = [FAILED_RAW_VALUE] * len(self._names)
        for i, ev in enumerate(res.results):
            if ev.raw is None:
                if self._on_error == "raise":
                    raise EvaluationError(i, xs[i], ev.error or "no reason given")
                raw: Sequence[float] = failed
            else:
                raw = ev.raw
            for j, t in enumerate(self._terms):
                out[i, j] = compose(t, raw)
        return out

    # -- the pygmo UDP interface ---------------------------------------------------------------

    def fitness(self, x: Sequence[float]) -> np.ndarray:
        return self.fitness_many([x])[0]

    def batch_fitness(self, dvs: Sequence[float]) -> np.ndarray:
        dim = len(self._lower)
        a = np.asarray(dvs, dtype=float).reshape(-1, dim)
        return self.fitness_many(a.tolist()).reshape(-1)

    def has_batch_fitness(self) -> bool:
        return True

    def get_bounds(self) -> tuple[list[float], list[float]]:
        return list(self._lower), list(self._upper)

    def get_nobj(self) -> int:
        return len(self._objectives)

    def get_nic(self) -> int:
        return len(self._constraints)

    def get_nec(self) -> int:
        return 0

    def get_name(self) -> str:
        return self._name

    def get_extra_info(self) -> str:
        return (
            f"\tProblem spec: {_spec_text(self._spec)}\n"
            f"\tObjectives: {list(self._objectives)}\n"
            f"\tInequality constraints (<= 0): {list(self._constraints)}\n"
            f"\tEvaluated on: {self._pool!r}\n"
        )

    def __repr__(self) -> str:
        return f"AscentProblem({self._name}, objectives={list(self._objectives)}, {self._pool!r})"

    @classmethod
    def benchmark(cls, name: str, dim: int = 0, n_obj: int = 0, **kwargs: Any) -> "AscentProblem":
        """A ZDT/DTLZ benchmark (``dim``/``n_obj`` 0: the benchmark's conventional ones)."""
        return cls({"benchmark": {"name": name, "dim": dim, "n_obj": n_obj}}, **kwargs)


def _spec_text(spec: pb.ProblemSpec) -> str:
    from google.protobuf import text_format

    return text_format.MessageToString(spec, as_one_line=True)


# -- the batch evaluator ---------------------------------------------------------------------


class AscentBFE:
    """A pygmo UDBFE: ``pg.bfe(AscentBFE(...))`` evaluates a batch of an :class:`AscentProblem`
    on Ascent workers in one go (split over the workers, a failed chunk retried on another).
    Without ``workers``/``coordinator``/``pool`` it uses the problem's own workers; with them,
    those (e.g. more workers for the batch than for single evaluations)."""

    def __init__(
        self,
        workers: Iterable[str] | None = None,
        coordinator: str | None = None,
        *,
        pool: WorkerPool | None = None,
        **connection: Any,
    ):
        if pool is not None and (workers is not None or coordinator is not None or connection):
            raise ValueError("give pool or workers/coordinator/connection options, not both")
        if pool is None and (workers is not None or coordinator is not None or connection):
            pool = WorkerPool(workers, coordinator, **connection)
        self._pool = pool

    def __call__(self, prob: Any, dvs: Any) -> np.ndarray:
        """The fitness vectors of the decision vectors ``dvs`` (flattened, as pygmo passes
        them) of ``prob`` (a ``pg.problem`` holding an :class:`AscentProblem`, or one)."""
        udp = _extract_udp(prob)
        a = np.asarray(dvs, dtype=float).reshape(-1, len(udp.get_bounds()[0]))
        f = udp.fitness_many(a.tolist(), self._pool).reshape(-1)
        if hasattr(prob, "increment_fevals"):
            # pagmo's bfe leaves the count to the UDBFE (thread_bfe and member_bfe count).
            prob.increment_fevals(a.shape[0])
        return f

    def get_name(self) -> str:
        return "Ascent workers"

    def get_extra_info(self) -> str:
        return (
            f"\tEvaluates on: {self._pool!r}\n"
            if self._pool
            else "\tEvaluates on the problem's workers\n"
        )


def _extract_udp(prob: Any) -> AscentProblem:
    if isinstance(prob, AscentProblem):
        return prob
    udp = prob.extract(object) if hasattr(prob, "extract") else None
    if not isinstance(udp, AscentProblem):
        name = prob.get_name() if hasattr(prob, "get_name") else type(prob).__name__
        raise TypeError(
            f"AscentBFE evaluates AscentProblem problems on Ascent workers; got `{name}` "
            "(wrap the spec in ascent_client.pygmo_bridge.AscentProblem)"
        )
    return udp
