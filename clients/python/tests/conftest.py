"""Fixtures: a real ``ascent-coordinator`` and two ``ascent-worker`` processes on free loopback
ports (``--listen 127.0.0.1:0 --print-address``), binaries from ``ASCENT_BIN_DIR`` (default
``<repo>/target/release``, or ``$CARGO_TARGET_DIR/release``)."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
CLIENT_DIR = HERE.parent
REPO = CLIENT_DIR.parent.parent
sys.path.insert(0, str(CLIENT_DIR))


def bin_dir() -> Path:
    if os.environ.get("ASCENT_BIN_DIR"):
        return Path(os.environ["ASCENT_BIN_DIR"])
    target = os.environ.get("CARGO_TARGET_DIR") or str(REPO / "target")
    return Path(target) / "release"


class Proc:
    """A server process started with ``--print-address``; ``addr`` is the bound host:port."""

    def __init__(
        self,
        name: str,
        args: list[str],
        log_dir: Path,
        timeout_s: float = 30.0,
        env: dict[str, str] | None = None,
    ):
        exe = bin_dir() / name
        if not exe.is_file():
            raise FileNotFoundError(
                f"{exe} not found: build it (cargo build --release -p ascent-coordinator "
                "-p ascent-worker) or set ASCENT_BIN_DIR"
            )
        self.name = name
        self.log = log_dir / f"{name}-{time.monotonic_ns()}.log"
        env = {**os.environ, "RUST_LOG": os.environ.get("RUST_LOG", "warn"), **(env or {})}
        with open(self.log, "wb") as log:
            self.p = subprocess.Popen(
                [str(exe), *args, "--print-address"],
                stdout=subprocess.PIPE,
                stderr=log,
                stdin=subprocess.DEVNULL,
                env=env,
            )
        # A hung start must not hang the test run: kill the process if no line comes.
        timer = threading.Timer(timeout_s, self.p.kill)
        timer.start()
        try:
            line = self.p.stdout.readline().decode().strip()
        finally:
            timer.cancel()
        if not line.startswith("listening on "):
            self.stop()
            raise RuntimeError(f"{name} printed {line!r}; log:\n{self.log.read_text()[-2000:]}")
        self.addr = line.removeprefix("listening on ")

    @property
    def url(self) -> str:
        return f"http://{self.addr}"

    def stop(self) -> None:
        """SIGTERM (graceful: workers deregister), then SIGKILL after 10 s."""
        if self.p.poll() is None:
            self.p.terminate()
            try:
                self.p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.p.kill()
                self.p.wait()
        if self.p.stdout:
            self.p.stdout.close()


class Cluster:
    def __init__(self, tmp: Path, n_workers: int = 2):
        self.run_dir = tmp / "runs"
        self.procs: list[Proc] = []
        try:
            self._start_all(tmp, n_workers)
        except BaseException:
            self.stop()
            raise

    def _start_all(self, tmp: Path, n_workers: int) -> None:
        self.coordinator = self._start(
            "ascent-coordinator", ["--listen", "127.0.0.1:0", "--run-dir", str(self.run_dir)], tmp
        )
        self.workers = [
            self._start(
                "ascent-worker",
                [
                    "--listen",
                    "127.0.0.1:0",
                    "--coordinator",
                    self.coordinator.url,
                    "--threads",
                    "1",
                ],
                tmp,
            )
            for _ in range(n_workers)
        ]

    def _start(self, name: str, args: list[str], tmp: Path) -> Proc:
        p = Proc(name, args, tmp)
        self.procs.append(p)
        return p

    def stop(self) -> None:
        for p in reversed(self.procs):
            p.stop()


@pytest.fixture(scope="session")
def cluster(tmp_path_factory: pytest.TempPathFactory):
    c = Cluster(tmp_path_factory.mktemp("ascent"))
    try:
        # Wait until both workers have registered (they renew a lease; see docs/scale-out.md).
        from ascent_client import AscentClient

        with AscentClient(c.coordinator.url) as client:
            client.wait_ready(10)
            client.wait_for_workers(len(c.workers), timeout_s=20)
        yield c
    finally:
        c.stop()


@pytest.fixture(scope="module")
def start_worker(tmp_path_factory: pytest.TempPathFactory):
    """Starts static ``ascent-worker`` processes (no coordinator; ``env`` adds variables, e.g.
    ``ASCENT_WORKER_FAULTS``); all are stopped at the end of the module."""
    log_dir = tmp_path_factory.mktemp("workers")
    procs: list[Proc] = []

    def start(env: dict[str, str] | None = None, threads: int = 1) -> Proc:
        p = Proc(
            "ascent-worker",
            ["--listen", "127.0.0.1:0", "--threads", str(threads)],
            log_dir,
            env=env,
        )
        procs.append(p)
        return p

    try:
        yield start
    finally:
        for p in reversed(procs):
            p.stop()
