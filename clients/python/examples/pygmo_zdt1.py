#!/usr/bin/env python3
"""pygmo's NSGA-II on ZDT1, every evaluation done by Ascent workers through the pygmo bridge,
checked against pygmo's own ZDT1 with the same seeds.

    pip install 'clients/python[pygmo]'                    # the client with pygmo and numpy
    deploy/local/start.sh                                  # a coordinator and two workers
    python clients/python/examples/pygmo_zdt1.py --generations 100 --plot front.png
    python clients/python/examples/pygmo_zdt1.py --workers http://127.0.0.1:50061

Notebook-style: each block below can be pasted into a Jupyter cell. Any Ascent problem works
the same way: ``AscentProblem("examples/jobs/acceleration-moead.toml")`` is the thesis's
standard acceleration problem with that job's objectives.
"""

# %% Setup: use the installed package, else the one next to this script's directory.
import argparse
import sys
import time
from pathlib import Path

try:
    import ascent_client  # noqa: F401
except ImportError:
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np
import pygmo as pg

from ascent_client.pygmo_bridge import AscentBFE, AscentProblem

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument(
    "--coordinator",
    default=None,
    help="find the workers through this coordinator (default $ASCENT_COORDINATOR or "
    "http://127.0.0.1:50051)",
)
ap.add_argument("--workers", default=None, help="comma-separated worker URLs instead")
ap.add_argument("--generations", type=int, default=100)
ap.add_argument("--population", type=int, default=64, help="a multiple of 4 (NSGA-II)")
ap.add_argument("--seed", type=int, default=1)
ap.add_argument("--plot", default="pygmo-zdt1-front.png", help="image file ('' = no plot)")
args = ap.parse_args()
workers = args.workers.split(",") if args.workers else None

# %% The problem: ZDT1 with 30 variables, evaluated by the workers.
# Bounds and raw objective names come from a worker; a bad spec raises here, naming the field.
udp = AscentProblem(
    {"benchmark": {"name": "zdt1", "dim": 30}}, workers=workers, coordinator=args.coordinator
)
prob = pg.problem(udp)
print(prob.get_name(), "on", udp.pool.workers())

# %% NSGA-II; the initial population and every generation go to the workers as one batch each.
algo = pg.nsga2(gen=args.generations, seed=args.seed)
algo.set_bfe(pg.bfe(AscentBFE()))
t0 = time.perf_counter()
pop = pg.population(prob, size=args.population, b=pg.bfe(AscentBFE()), seed=args.seed + 1)
pop = pg.algorithm(algo).evolve(pop)
dt = time.perf_counter() - t0
print(f"{pop.problem.get_fevals()} evaluations on the workers in {dt:.2f} s")

# %% The same run with pygmo's own ZDT1 (C++, in this process): the populations are identical.
ref = pg.algorithm(pg.nsga2(gen=args.generations, seed=args.seed)).evolve(
    pg.population(pg.problem(pg.zdt(prob_id=1, param=30)), size=args.population, seed=args.seed + 1)
)
same = np.array_equal(pop.get_x(), ref.get_x()) and np.array_equal(pop.get_f(), ref.get_f())
print(f"final population identical to pygmo's own ZDT1: {same}")

# %% The front and its hypervolume against (11, 11) (the true front's is 120 + 2/3).
front = pop.get_f()[pg.non_dominated_front_2d(pop.get_f())]
hv = pg.hypervolume(front).compute([11.0, 11.0])
print(f"front of {len(front)} points, hypervolume {hv:.6f} (true front {120 + 2 / 3:.6f})")

# %% Plot the front against the true ZDT1 front f2 = 1 - sqrt(f1), if matplotlib is there.
if args.plot:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot (pip install 'clients/python[plot]')")
    else:
        fig, ax = plt.subplots(figsize=(5, 4))
        f1 = np.linspace(0, 1, 201)
        ax.plot(f1, 1 - np.sqrt(f1), "k-", lw=1, label="true front")
        ax.plot(front[:, 0], front[:, 1], "o", ms=3, label="NSGA-II on Ascent workers")
        ax.set_xlabel("f1")
        ax.set_ylabel("f2")
        ax.set_title(f"ZDT1, {args.generations} generations")
        ax.legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print(f"front plotted to {args.plot}")
sys.exit(0 if same else 1)
