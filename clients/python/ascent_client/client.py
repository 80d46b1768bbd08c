"""A small synchronous client of the ``ascent.v1.Coordinator`` service."""

from __future__ import annotations

import os
import time
from typing import Any, Iterator, Mapping, Sequence

import grpc

from ._generated.ascent.v1 import ascent_pb2 as pb
from ._generated.ascent.v1 import ascent_pb2_grpc as pb_grpc
from .jobspec import job_from_dict, load_job

#: Message limit of the servers (ascent_proto::MAX_MESSAGE_BYTES, 64 MiB).
MAX_MESSAGE_BYTES = 64 * 1024 * 1024

_TERMINAL = {pb.JOB_STATE_SUCCEEDED, pb.JOB_STATE_FAILED, pb.JOB_STATE_CANCELLED}

DEFAULT_COORDINATOR = "http://127.0.0.1:50051"


def state_name(state: int) -> str:
    """``JOB_STATE_SUCCEEDED`` -> ``"succeeded"`` (the names ``ascent`` prints)."""
    return pb.JobState.Name(state).removeprefix("JOB_STATE_").lower().replace("_", "-")


def is_terminal(state: int) -> bool:
    return state in _TERMINAL


def _target(url: str) -> tuple[str, bool]:
    """``http://host:port`` (as the Rust CLI takes it), ``https://host:port`` or ``host:port``
    -> (``host:port``, TLS?)."""
    tls = url.startswith("https://")
    for prefix in ("http://", "https://", "grpc://"):
        if url.startswith(prefix):
            url = url[len(prefix) :]
    return url.rstrip("/"), tls


def _read_token(
    token: str | None,
    token_file: str | os.PathLike | None,
    env: tuple[str, str] = ("ASCENT_TOKEN_FILE", "ASCENT_TOKEN"),
) -> str | None:
    """The client token: ``token``, else the file ``token_file``, else the file named by the
    environment variable ``env[0]`` (``ASCENT_TOKEN_FILE``), else the token in ``env[1]``
    (``ASCENT_TOKEN``), as the ``ascent`` CLI reads it; surrounding whitespace removed. Workers
    take ``("ASCENT_WORKER_TOKEN_FILE", "ASCENT_WORKER_TOKEN")``, as ``ascent-worker`` does."""
    if token is None and token_file is None:
        token_file = os.environ.get(env[0]) or None
        if token_file is None:
            token = os.environ.get(env[1]) or None
    if token is None and token_file is not None:
        with open(token_file, encoding="utf-8") as f:
            token = f.read()
    if token is None:
        return None
    token = token.strip()
    if not token or any(c.isspace() or not c.isprintable() for c in token):
        raise ValueError("the token must be non-empty visible ASCII without spaces")
    return token


class _TokenInterceptor(
    grpc.UnaryUnaryClientInterceptor, grpc.UnaryStreamClientInterceptor
):
    """Adds ``authorization: Bearer <token>`` to every call."""

    def __init__(self, token: str):
        self._md = ("authorization", f"Bearer {token}")

    def _details(self, d):
        md = list(d.metadata or []) + [self._md]
        return d._replace(metadata=md) if hasattr(d, "_replace") else _Details(d, md)

    def intercept_unary_unary(self, continuation, client_call_details, request):
        return continuation(self._details(client_call_details), request)

    def intercept_unary_stream(self, continuation, client_call_details, request):
        return continuation(self._details(client_call_details), request)


class _Details(grpc.ClientCallDetails):
    def __init__(self, d, metadata):
        self.method = d.method
        self.timeout = d.timeout
        self.metadata = metadata
        self.credentials = d.credentials
        self.wait_for_ready = getattr(d, "wait_for_ready", None)
        self.compression = getattr(d, "compression", None)


class JobFailed(RuntimeError):
    """The job ended in a state other than succeeded."""

    def __init__(self, result: pb.JobResult):
        super().__init__(
            f"job {result.job_id} ended {state_name(result.state)}: {result.message}".rstrip(": ")
        )
        self.result = result


def make_channel(
    url: str,
    *,
    token: str | None = None,
    tls_ca: str | os.PathLike | None = None,
    tls_cert: str | os.PathLike | None = None,
    tls_key: str | os.PathLike | None = None,
) -> grpc.Channel:
    """A channel to ``url`` (``http://host:port``, ``https://host:port`` or ``host:port``) with
    the servers' message limit; ``token`` is sent as ``authorization: Bearer`` metadata on
    every call. ``https://`` uses TLS, verified with the PEM CA ``tls_ca`` (default: the system
    roots); ``tls_cert`` + ``tls_key`` are a client certificate for mutual TLS."""
    target, tls = _target(url)
    options = [
        ("grpc.max_receive_message_length", MAX_MESSAGE_BYTES),
        ("grpc.max_send_message_length", MAX_MESSAGE_BYTES),
    ]
    if tls or tls_ca is not None or tls_cert is not None:
        if not tls:
            raise ValueError(f"TLS options given but {url} is not an https:// URL")
        if (tls_cert is None) != (tls_key is None):
            raise ValueError("tls_cert and tls_key go together")

        def read(p):
            if p is None:
                return None
            with open(p, "rb") as f:
                return f.read()

        creds = grpc.ssl_channel_credentials(
            root_certificates=read(tls_ca),
            private_key=read(tls_key),
            certificate_chain=read(tls_cert),
        )
        channel = grpc.secure_channel(target, creds, options=options)
    else:
        channel = grpc.insecure_channel(target, options=options)
    if token is not None:
        channel = grpc.intercept_channel(channel, _TokenInterceptor(token))
    return channel


class AscentClient:
    """Connection to one coordinator.

    >>> c = AscentClient("http://127.0.0.1:50051")          # or ASCENT_COORDINATOR
    >>> job_id = c.submit("examples/jobs/zdt1-nsga2.toml", generations=10)
    >>> for ev in c.watch(job_id): print(ev.generation, ev.hypervolume)
    >>> result = c.result(job_id)
    """

    def __init__(
        self,
        coordinator: str | None = None,
        *,
        timeout_s: float = 10.0,
        token: str | None = None,
        token_file: str | os.PathLike | None = None,
        tls_ca: str | os.PathLike | None = None,
        tls_cert: str | os.PathLike | None = None,
        tls_key: str | os.PathLike | None = None,
    ):
        """``token`` / ``token_file``: the client token, sent as ``authorization: Bearer``
        metadata (default: ``ASCENT_TOKEN_FILE`` or ``ASCENT_TOKEN``, none if unset).
        ``https://`` URLs use TLS, verified with the PEM CA ``tls_ca`` (default: the system
        roots); ``tls_cert`` + ``tls_key`` are a client certificate for mutual TLS."""
        self.url = coordinator or os.environ.get("ASCENT_COORDINATOR", DEFAULT_COORDINATOR)
        self.timeout_s = timeout_s
        self.channel = make_channel(
            self.url,
            token=_read_token(token, token_file),
            tls_ca=tls_ca,
            tls_cert=tls_cert,
            tls_key=tls_key,
        )
        self.stub = pb_grpc.CoordinatorStub(self.channel)

    # -- lifecycle --------------------------------------------------------------------------

    def close(self) -> None:
        self.channel.close()

    def __enter__(self) -> "AscentClient":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def wait_ready(self, timeout_s: float | None = None) -> None:
        """Blocks until the channel is connected (raises ``grpc.FutureTimeoutError``)."""
        grpc.channel_ready_future(self.channel).result(timeout=timeout_s or self.timeout_s)

    # -- jobs -------------------------------------------------------------------------------

    def submit(
        self,
        job: str | os.PathLike[str] | Mapping[str, Any] | pb.JobSpec,
        **overrides: Any,
    ) -> str:
        """Submits a job given as a TOML file path, a job-file dict or a ``JobSpec``; returns
        its id. ``overrides``: ``generations``, ``population``, ``seed`` (as ``ascent submit``).
        A bad spec raises ``grpc.RpcError`` with code ``INVALID_ARGUMENT`` naming the field."""
        if isinstance(job, pb.JobSpec):
            spec = pb.JobSpec()
            spec.CopyFrom(job)
            if overrides:
                if overrides.get("generations") is not None:
                    spec.stop.generations = overrides["generations"]
                if overrides.get("population") is not None:
                    for isl in spec.archipelago.islands:
                        isl.population = overrides["population"]
                if overrides.get("seed") is not None:
                    spec.seed = overrides["seed"]
        elif isinstance(job, Mapping):
            spec = job_from_dict(job, **overrides)
        else:
            spec = load_job(job, **overrides)
        r = self.stub.SubmitJob(pb.SubmitJobRequest(spec=spec), timeout=self.timeout_s)
        return r.job_id

    def get(self, job_id: str) -> pb.GetJobResponse:
        return self.stub.GetJob(pb.JobId(job_id=job_id), timeout=self.timeout_s)

    def list_jobs(self) -> Sequence[pb.JobSummary]:
        return self.stub.ListJobs(pb.ListJobsRequest(), timeout=self.timeout_s).jobs

    def cancel(self, job_id: str) -> int:
        """Cancels a job; returns its state afterwards."""
        return self.stub.CancelJob(pb.JobId(job_id=job_id), timeout=self.timeout_s).state

    def watch(self, job_id: str, timeout_s: float | None = None) -> Iterator[pb.ProgressEvent]:
        """Yields the job's past events, then live ones, until the job ends (the stream
        closes after the terminal event). ``timeout_s`` bounds the whole stream."""
        yield from self.stub.WatchJob(pb.JobId(job_id=job_id), timeout=timeout_s)

    def result(self, job_id: str) -> pb.JobResult:
        """The result of a finished job (``FAILED_PRECONDITION`` while it runs)."""
        return self.stub.GetResult(pb.JobId(job_id=job_id), timeout=self.timeout_s)

    def wait(
        self, job_id: str, timeout_s: float | None = None, *, check: bool = True
    ) -> pb.JobResult:
        """Follows the job to its end and returns its result; with ``check`` a job that did not
        succeed raises :class:`JobFailed`."""
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        while True:
            left = None if deadline is None else max(deadline - time.monotonic(), 0.001)
            # The stream closes after the terminal event, whose result is stored before it.
            for _ in self.watch(job_id, left):
                pass
            try:
                res = self.result(job_id)
                break
            except grpc.RpcError as e:
                if e.code() != grpc.StatusCode.FAILED_PRECONDITION:
                    raise
                if deadline is not None and time.monotonic() > deadline:
                    raise TimeoutError(f"job {job_id} still running after {timeout_s} s") from e
                time.sleep(0.05)  # the stream ended early (e.g. a restart): watch again
        if check and res.state != pb.JOB_STATE_SUCCEEDED:
            raise JobFailed(res)
        return res

    # -- workers ----------------------------------------------------------------------------

    def workers(self) -> Sequence[pb.WorkerInfo]:
        return self.stub.ListWorkers(pb.ListWorkersRequest(), timeout=self.timeout_s).workers

    def wait_for_workers(self, n: int, timeout_s: float = 10.0) -> Sequence[pb.WorkerInfo]:
        """Blocks until at least ``n`` healthy workers are known to the coordinator."""
        deadline = time.monotonic() + timeout_s
        while True:
            ws = [w for w in self.workers() if w.healthy]
            if len(ws) >= n:
                return ws
            if time.monotonic() > deadline:
                raise TimeoutError(f"{len(ws)} healthy worker(s) after {timeout_s} s, wanted {n}")
            time.sleep(0.05)


def front(result: pb.JobResult) -> list[list[float]]:
    """The result's non-dominated set as a list of objective vectors (final-stage objectives)."""
    return [list(ind.f) for ind in result.front]


def verification(result: pb.JobResult) -> list[dict]:
    """The result's verification (ascent jobs): one dict per verified individual with its
    ``role`` (``best``, ``competitive`` or ``best, competitive``), ``x``, ``f``, ``verdict``,
    ``robust``, ``max_change`` and ``reflights``: a dict per re-flight (``half-step``,
    ``quarter-step``, ``density+1%``, ``thrust-point+1m``, ``thrust-point-1m``, ``mass+0.5%``)
    with ``feasible`` and ``changes`` (relative change per quantity name of
    ``result.verification_quantities``). Empty for benchmarks."""
    names = list(result.verification_quantities)
    out = []
    for v in result.verification:
        out.append(
            {
                "role": v.role,
                "x": list(v.individual.x),
                "f": list(v.individual.f),
                "nominal_feasible": v.nominal_feasible,
                "robust": v.robust,
                "verdict": v.verdict,
                "max_change": v.max_change,
                "reflights": {
                    r.name: {
                        "feasible": r.feasible,
                        "changes": dict(zip(names, r.changes, strict=True)),
                    }
                    for r in v.reflights
                },
            }
        )
    return out
