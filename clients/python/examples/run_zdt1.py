#!/usr/bin/env python3
"""Submits ZDT1 (NSGA-II) to a running coordinator, follows its events, fetches the result and
plots the front (if matplotlib is installed).

    deploy/local/start.sh                                  # a coordinator and two workers
    .venv/bin/python clients/python/examples/run_zdt1.py --generations 50 --plot front.png

Notebook-style: each block below can be pasted into a Jupyter cell.
"""

# %% Setup: the client package lives next to this script's directory.
import argparse
import math
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
REPO = HERE.parent.parent.parent

from ascent_client import AscentClient, front, state_name  # noqa: E402

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument(
    "--coordinator",
    default=None,
    help="URL (default $ASCENT_COORDINATOR or http://127.0.0.1:50051)",
)
ap.add_argument("--job", default=str(REPO / "examples" / "jobs" / "zdt1-nsga2.toml"))
ap.add_argument("--generations", type=int, default=50)
ap.add_argument("--population", type=int, default=None)
ap.add_argument("--seed", type=int, default=None)
ap.add_argument("--plot", default="zdt1-front.png", help="image file for the front ('' = no plot)")
args = ap.parse_args()

# %% Connect and submit the job file (overrides as `ascent submit --generations N`).
client = AscentClient(args.coordinator)
client.wait_ready(10)
print(f"coordinator {client.url}: {len(client.workers())} worker(s)")
job_id = client.submit(
    args.job, generations=args.generations, population=args.population, seed=args.seed
)
print(f"submitted {job_id}")

# %% Follow the progress events until the job ends.
for ev in client.watch(job_id):
    best = ", ".join(f"{b:.4f}" for b in ev.best)
    note = f"  ({ev.message})" if ev.message else ""
    print(
        f"[{state_name(ev.state)}] gen {ev.generation:4d}  evals {ev.evaluations:7d}  "
        f"HV {ev.hypervolume:.6f}  best [{best}]{note}"
    )

# %% Fetch the result.
res = client.wait(job_id)
pts = sorted(front(res))
print(
    f"{job_id} {state_name(res.state)}: {res.generations} generations, {res.evaluations} "
    f"evaluations in {res.wall_time_s:.2f} s; front of {len(pts)} points, hypervolume "
    f"{res.hypervolume:.6f} against {list(res.reference_point)} "
    f"(true ZDT1 front: {120 + 2 / 3:.6f})"
)
print(f"run directory on the coordinator: {res.run_dir}")

# %% Plot the front against the true ZDT1 front f2 = 1 - sqrt(f1), if matplotlib is there.
if args.plot:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot (pip install matplotlib)")
    else:
        fig, ax = plt.subplots(figsize=(5, 4))
        xs = [i / 200 for i in range(201)]
        ax.plot(xs, [1 - math.sqrt(x) for x in xs], "k-", lw=1, label="true front")
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o", ms=3, label=f"{job_id} front")
        ax.set_xlabel(res.objectives[0])
        ax.set_ylabel(res.objectives[1])
        ax.set_title(f"ZDT1, {res.generations} generations")
        ax.legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print(f"front plotted to {args.plot}")
client.close()
