#!/usr/bin/env python3
"""The dispatch ceiling of one coordinator (issue #25, "Scale past two workers").

For each worker count N (default 2, 8, 32, 64), on loopback: starts one `ascent-coordinator`
and N `ascent-worker --threads 1` processes that register with it, waits until all N are
healthy, runs one ZDT1 job whose evaluation is nearly free (NSGA-II islands, ZDT1 with 30
variables), and prints

  workers | evaluations | wall [s] | evaluations/s | coordinator CPU [s] | coordinator CPU share
  | coordinator us/evaluation | workers' CPU [s]

CPU is read from /proc/<pid>/stat (utime + stime) before and after the job, so process start
and registration are left out. The coordinator's share is its CPU time over the job's wall time
(1.0 = one core busy). From the highest rate R measured, one coordinator keeps at most
R x t_eval workers busy whose evaluations take t_eval seconds each (for 1 ms trajectories:
R / 1000 workers), ignoring the network.

Oversubscribed cores are fine for this measure (the workers mostly wait); the figures are of
the machine it runs on and are not a test. Run from the repository root with the venv of
.ci/extras and release binaries:

  cargo build --release -p ascent-coordinator -p ascent-worker
  .venv/bin/python deploy/bench/dispatch_ceiling.py [--workers 2,8,32,64] [--islands 4]
      [--population 256] [--generations 40] [--bin-dir target/release] [--chunk-size N]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "clients" / "python"))

from ascent_client import AscentClient  # noqa: E402

TICK = os.sysconf("SC_CLK_TCK")


def cpu_s(pid: int) -> float:
    """utime + stime of a process, s."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK


def start(exe: Path, args: list[str], log: Path) -> tuple[subprocess.Popen, str]:
    p = subprocess.Popen(
        [str(exe), *args, "--print-address"],
        stdout=subprocess.PIPE,
        stderr=open(log, "wb"),
        stdin=subprocess.DEVNULL,
        env=dict(os.environ, RUST_LOG="warn"),
    )
    line = p.stdout.readline().decode().strip()
    if not line.startswith("listening on "):
        p.kill()
        sys.exit(f"{exe.name} printed {line!r}; see {log}")
    return p, line.removeprefix("listening on ")


def measure(n: int, a: argparse.Namespace, tmp: Path) -> dict:
    bins = Path(a.bin_dir)
    cargs = ["--listen", "127.0.0.1:0", "--run-dir", str(tmp / f"runs-{n}")]
    if a.chunk_size:
        cargs += ["--chunk-size", str(a.chunk_size)]
    coord, addr = start(bins / "ascent-coordinator", cargs, tmp / f"coordinator-{n}.log")
    url = f"http://{addr}"
    workers = []
    try:
        for i in range(n):
            w, _ = start(
                bins / "ascent-worker",
                ["--listen", "127.0.0.1:0", "--threads", "1", "--coordinator", url],
                tmp / f"worker-{n}-{i}.log",
            )
            workers.append(w)
        with AscentClient(url) as c:
            deadline = time.monotonic() + 60
            while sum(1 for w in c.workers() if w.healthy) < n:
                if time.monotonic() > deadline:
                    sys.exit(f"only some of {n} workers registered within 60 s")
                time.sleep(0.2)
            job = {
                "name": f"dispatch-{n}",
                "seed": 1,
                "reference_point": [11.0, 11.0],
                "problem": {"benchmark": {"name": "zdt1", "dim": 30}},
                "archipelago": {
                    "islands": [
                        {"algorithm": "nsga2", "population": a.population}
                        for _ in range(a.islands)
                    ]
                },
                "stop": {"generations": a.generations},
            }
            c0 = cpu_s(coord.pid)
            w0 = sum(cpu_s(w.pid) for w in workers)
            t0 = time.monotonic()
            job_id = c.submit(job)
            r = c.wait(job_id, timeout_s=3600)
            wall = time.monotonic() - t0
            c1 = cpu_s(coord.pid)
            w1 = sum(cpu_s(w.pid) for w in workers)
        evals = r.evaluations
        return {
            "workers": n,
            "evaluations": evals,
            "wall_s": wall,
            "rate": evals / wall,
            "coord_cpu_s": c1 - c0,
            "coord_share": (c1 - c0) / wall,
            "coord_us_per_eval": (c1 - c0) / evals * 1e6,
            "workers_cpu_s": w1 - w0,
        }
    finally:
        for p in [*workers, coord]:
            p.terminate()
        for p in [*workers, coord]:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--workers", default="2,8,32,64")
    ap.add_argument("--islands", type=int, default=4)
    ap.add_argument("--population", type=int, default=256)
    ap.add_argument("--generations", type=int, default=40)
    ap.add_argument("--chunk-size", type=int, default=0)
    ap.add_argument("--bin-dir", default=str(REPO / "target" / "release"))
    a = ap.parse_args()
    counts = [int(s) for s in a.workers.split(",") if s.strip()]
    print(
        f"ZDT1 (30 variables), {a.islands} NSGA-II islands of {a.population}, "
        f"{a.generations} generations; {os.cpu_count()} cores; chunk size "
        f"{a.chunk_size or 'default'}"
    )
    print(
        "| workers | evaluations | wall [s] | evaluations/s | coordinator CPU [s] "
        "| coordinator CPU share | coordinator us/evaluation | workers' CPU [s] |"
    )
    print("|---|---|---|---|---|---|---|---|")
    best = 0.0
    with tempfile.TemporaryDirectory(prefix="ascent-dispatch-") as tmp:
        for n in counts:
            m = measure(n, a, Path(tmp))
            best = max(best, m["rate"])
            print(
                f"| {m['workers']} | {m['evaluations']} | {m['wall_s']:.2f} | {m['rate']:,.0f} "
                f"| {m['coord_cpu_s']:.2f} | {m['coord_share']:.2f} "
                f"| {m['coord_us_per_eval']:.1f} | {m['workers_cpu_s']:.2f} |",
                flush=True,
            )
    print(
        f"highest rate {best:,.0f} evaluations/s: one coordinator keeps about "
        f"{best / 1000:,.0f} workers of 1 ms evaluations busy"
    )


if __name__ == "__main__":
    main()
