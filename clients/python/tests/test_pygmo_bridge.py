"""The pygmo bridge (ascent_client.pygmo_bridge) against real ``ascent-worker`` processes.

References:
* pygmo 2 (PyPI ``pygmo``, the pagmo 2 C++ library): ``pg.zdt(prob_id, param)`` and
  ``pg.dtlz(prob_id, dim, fdim)`` for bounds and fitness, and ``pg.nsga2`` evolving
  ``pg.problem(pg.zdt(prob_id=1, param=30))`` for the optimisation. Ascent's benchmarks follow
  pagmo's definitions (shared/src/benchmarks.rs). Tolerances: bounds exact; fitness exact for
  ZDT1-3 and DTLZ1-2; ZDT4 and ZDT6 within 1e-14 relative (their sums and powers are
  evaluated in another order than pagmo's: measured at most 5.4e-16 and 7.4e-16 relative over
  2,000 points each); NSGA-II on ZDT1 exact (every x and f of the final population bit for
  bit, since every fitness is).
* The coordinator (``ascent-coordinator``): an ascent job's populations carry each member's
  raw vector and final-stage objectives as the coordinator composed them; the bridge's worker
  evaluation of the same x gives the same raw vector and objectives, exactly.
* The coordinator's first progress event of a job without stages names the problem's default
  objectives; they are the phase defaults of shared/src/ascent.rs (``phase_defaults``,
  ``PHASE_DEFAULTS`` here) and what the worker's ``DescribeProblem`` gives the bridge.

Randomness: numpy generators and pygmo seeds, all explicit.
"""

from __future__ import annotations

import math
import os
import pickle
import socket

import pytest

from conftest import REPO

if os.environ.get("CI"):
    import numpy as np
    import pygmo as pg
else:  # a developer's venv without the extra skips (CI installs it: .ci/extras)
    np = pytest.importorskip("numpy")
    pg = pytest.importorskip("pygmo")

from ascent_client import AscentClient, JobSpecError, pb
from ascent_client.pygmo_bridge import (
    FAILED_RAW_VALUE,
    AscentBFE,
    AscentProblem,
    EvaluationError,
    ProblemSpecError,
    WorkerError,
    WorkerPool,
)

#: The default objectives of an ascent problem without ``objectives``, by phase
#: (shared/src/ascent.rs, ``phase_defaults``).
PHASE_DEFAULTS: dict[str, list[str]] = {
    "take-off": ["f1", "f2", "f4", "f6"],
    "acceleration": ["f1", "f2", "f4"],
    "pull-up": ["f2", "f4", "f7"],
    "mission": ["f2", "f4", "f7"],
}

POP = 32  # NSGA-II: a multiple of 4
GENS = 40


@pytest.fixture(scope="module")
def workers(start_worker):
    """Two plain static workers."""
    return [start_worker().url, start_worker().url]


def closed_port_url() -> str:
    """The URL of a loopback port nothing listens on (bound, then closed)."""
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return f"http://127.0.0.1:{port}"


def reference_zdt1():
    return pg.problem(pg.zdt(prob_id=1, param=30))


# -- the problem: bounds, fitness -----------------------------------------------------------

BENCHMARKS = [
    ("zdt1", {}, lambda: pg.zdt(prob_id=1, param=30), 0.0),
    ("zdt2", {}, lambda: pg.zdt(prob_id=2, param=30), 0.0),
    ("zdt3", {}, lambda: pg.zdt(prob_id=3, param=30), 0.0),
    ("zdt4", {}, lambda: pg.zdt(prob_id=4, param=10), 1e-14),
    ("zdt6", {}, lambda: pg.zdt(prob_id=6, param=10), 1e-14),
    ("dtlz1", {"dim": 7, "n_obj": 3}, lambda: pg.dtlz(prob_id=1, dim=7, fdim=3), 0.0),
    ("dtlz2", {"dim": 12, "n_obj": 3}, lambda: pg.dtlz(prob_id=2, dim=12, fdim=3), 0.0),
]


@pytest.mark.parametrize("name,dims,ref,rtol", BENCHMARKS, ids=[b[0] for b in BENCHMARKS])
def test_benchmark_bounds_and_fitness_equal_pygmo(workers, name, dims, ref, rtol):
    """Bounds read from a worker equal pygmo's exactly; fitness and batch_fitness of 500
    seeded random points (and both corners of the box) equal pygmo's fitness within
    ``rtol`` relative (0 = exactly)."""
    udp = AscentProblem.benchmark(name, workers=workers, **dims)
    mine, theirs = pg.problem(udp), pg.problem(ref())
    assert udp.get_bounds() == tuple(list(b) for b in theirs.get_bounds())
    assert mine.get_nobj() == theirs.get_nobj() and mine.get_nx() == theirs.get_nx()
    assert mine.get_nic() == 0 and mine.get_nec() == 0
    lo, hi = (np.array(b) for b in theirs.get_bounds())
    rng = np.random.default_rng(20261225)
    xs = lo + (hi - lo) * rng.random((500, len(lo)))
    xs[0], xs[1] = lo, hi
    want = np.array([theirs.fitness(x) for x in xs])
    got = mine.batch_fitness(xs.reshape(-1)).reshape(want.shape)
    one = np.array([mine.fitness(x) for x in xs[:20]])
    if rtol == 0.0:
        assert np.array_equal(got, want)
        assert np.array_equal(one, want[:20])
    else:
        np.testing.assert_allclose(got, want, rtol=rtol, atol=0)
        np.testing.assert_allclose(one, want[:20], rtol=rtol, atol=0)
    assert mine.get_fevals() == 500 + 20


def _assert_same_population(a, b):
    assert np.array_equal(a.get_x(), b.get_x())
    assert np.array_equal(a.get_f(), b.get_f())
    assert list(a.get_ID()) == list(b.get_ID())


def test_nsga2_on_zdt1_through_the_bridge_equals_pygmo(workers):
    """pygmo's NSGA-II on ZDT1 (30 variables, population 32, 40 generations, seeds 11 and 12)
    evaluated on a worker through fitness() gives the final population of pygmo's own ZDT1,
    exactly (source: pg.zdt(prob_id=1, param=30); tolerance 0: every x and f bit for bit)."""
    ref = pg.algorithm(pg.nsga2(gen=GENS, seed=11)).evolve(
        pg.population(reference_zdt1(), size=POP, seed=12)
    )
    prob = pg.problem(AscentProblem.benchmark("zdt1", dim=30, workers=workers[:1]))
    got = pg.algorithm(pg.nsga2(gen=GENS, seed=11)).evolve(pg.population(prob, size=POP, seed=12))
    _assert_same_population(got, ref)
    assert got.problem.get_fevals() == ref.problem.get_fevals() == POP * (GENS + 1)
    # The front too (it is a function of the population, so this restates the above for pygmo).
    nd_got = pg.non_dominated_front_2d(got.get_f())
    nd_ref = pg.non_dominated_front_2d(ref.get_f())
    assert list(nd_got) == list(nd_ref)


def test_nsga2_with_the_batch_evaluator_equals_pygmo(workers):
    """The same run with every batch on the workers: the initial population through
    ``pg.population(..., b=pg.bfe(AscentBFE()))`` and each generation through
    ``nsga2.set_bfe(pg.bfe(AscentBFE(workers)))`` (two workers, split), and again with pygmo's
    default bfe (the UDP's batch_fitness): the same final population as pygmo's ZDT1, exactly,
    and the same evaluation count."""
    ref = pg.algorithm(pg.nsga2(gen=GENS, seed=21)).evolve(
        pg.population(reference_zdt1(), size=POP, seed=22)
    )
    prob = pg.problem(AscentProblem.benchmark("zdt1", dim=30, workers=workers[:1]))
    for bfe in (pg.bfe(AscentBFE(workers)), pg.bfe()):
        algo = pg.nsga2(gen=GENS, seed=21)
        algo.set_bfe(bfe)
        pop = pg.population(prob, size=POP, b=pg.bfe(AscentBFE()), seed=22)
        got = pg.algorithm(algo).evolve(pop)
        _assert_same_population(got, ref)
        assert got.problem.get_fevals() == POP * (GENS + 1)
    assert pg.bfe(AscentBFE(workers)).get_name() == "Ascent workers"


def test_a_batch_is_split_over_the_workers_in_order(workers):
    pool = WorkerPool(workers)
    udp = AscentProblem.benchmark("zdt1", pool=pool)
    xs = np.random.default_rng(5).random((50, 30)).tolist()
    res = pool.evaluate(udp.spec, xs)
    assert sorted(s[0] for s in res.served_by) == sorted(workers)
    assert [(s[1], s[2]) for s in res.served_by] == [(0, 25), (25, 50)]
    assert res.retries == 0 and res.names == ("f1", "f2")
    ref = reference_zdt1()
    assert [list(e.raw) for e in res.results] == [list(ref.fitness(x)) for x in xs]
    assert all(e.feasible and e.error is None for e in res.results)


def test_the_problem_pickles_and_reconnects_lazily(workers):
    """pygmo pickles problems (mp_island, mp_bfe): the pickle holds the spec, bounds and worker
    addresses, no connection; the copy connects when it first evaluates."""
    udp = AscentProblem.benchmark("zdt1", workers=workers)
    blob = pickle.dumps(pg.problem(udp))
    back = pickle.loads(blob)
    x = [0.25] * 30
    assert list(back.fitness(x)) == list(reference_zdt1().fitness(x))
    assert back.get_bounds()[0].tolist() == [0.0] * 30
    copy = pickle.loads(pickle.dumps(udp))
    assert copy.objectives == ("f1", "f2") and copy.pool.workers() == workers


def test_an_archipelago_of_process_islands_equals_pygmo(workers):
    """A pygmo archipelago of 2 islands; a Python UDP (thread safety none) runs in
    ``mp_island`` processes, which unpickle the problem and connect to the worker themselves.
    Same seeds as an archipelago of pygmo's own ZDT1 (unconnected islands): the same final
    populations, exactly."""
    try:
        kw = dict(n=2, pop_size=16, seed=31)
        ref = pg.archipelago(
            algo=pg.nsga2(gen=10, seed=3), prob=reference_zdt1(), udi=pg.thread_island(), **kw
        )
        ref.evolve()
        ref.wait_check()
        udp = AscentProblem.benchmark("zdt1", workers=workers)
        archi = pg.archipelago(algo=pg.nsga2(gen=10, seed=3), prob=udp, udi=pg.mp_island(), **kw)
        archi.evolve()
        archi.wait_check()
        for a, b in zip(archi, ref):
            _assert_same_population(a.get_population(), b.get_population())
    finally:
        pg.mp_island.shutdown_pool()


# -- failures: retried, never dropped, or a clear error -------------------------------------


def test_a_dead_worker_address_is_skipped(workers):
    """A worker that is not there (connection refused): its chunk goes to the live worker and
    every vector is answered, in order."""
    pool = WorkerPool([closed_port_url(), workers[0]], timeout_s=10)
    udp = AscentProblem.benchmark("zdt1", pool=pool)
    xs = np.random.default_rng(6).random((40, 30))
    f = udp.fitness_many(xs.tolist())
    ref = reference_zdt1()
    assert np.array_equal(f, np.array([ref.fitness(x) for x in xs]))


def test_failed_crashed_and_hung_chunks_are_retried_on_another_worker(start_worker, workers):
    """Real fault injection (ASCENT_WORKER_FAULTS, worker/src/faults.rs): one worker fails every
    call holding a vector with x0 < 0.5, one aborts (the process dies) on x0 < 0.1, one hangs
    on x0 < 0.3. Each batch is split over them and a healthy worker; every failed chunk is
    retried elsewhere and every vector's fitness equals pygmo's ZDT1 (exactly). A batch of 40
    is two chunks of 20, one per worker, and both hold a poison vector, so the faulty worker
    fails exactly one chunk of the first batch; the second batch goes to the healthy worker
    alone (the faulty one failed within failure_cooldown_s), without a retry."""
    erring = start_worker({"ASCENT_WORKER_FAULTS": "error-if-x0-below=0.5"}).url
    crashing = start_worker({"ASCENT_WORKER_FAULTS": "abort-if-x0-below=0.1"})
    hanging_proc = start_worker({"ASCENT_WORKER_FAULTS": "hang-if-x0-below=0.3"})
    hanging = hanging_proc.url
    ref = reference_zdt1()
    rng = np.random.default_rng(7)
    fleets = [(erring, 30.0), (crashing.url, 30.0), (hanging, 1.5)]
    for faulty, timeout in fleets:
        pool = WorkerPool([faulty, workers[0]], timeout_s=timeout)
        udp = AscentProblem.benchmark("zdt1", pool=pool)  # the probes have x0 >= 0.5
        xs = rng.random((40, 30))
        xs[0, 0] = xs[20, 0] = 0.05
        for retries in (1, 0):
            res = pool.evaluate(udp.spec, xs.tolist())
            assert res.retries == retries, faulty
            assert [s[0] for s in res.served_by] == [workers[0]] * 2, faulty
            assert [list(e.raw) for e in res.results] == [list(ref.fitness(x)) for x in xs]
    # With no cooldown, the crashed worker is tried again in the next batch: it is gone, and
    # its chunk is retried on the healthy one.
    pool = WorkerPool([crashing.url, workers[0]], failure_cooldown_s=0.0)
    res = pool.evaluate(udp.spec, xs.tolist())
    assert res.retries == 1 and [s[0] for s in res.served_by] == [workers[0]] * 2
    assert crashing.p.poll() is not None, "the aborting worker should have died"
    hanging_proc.p.kill()  # its parked calls would hold up a graceful stop for 10 s
    hanging_proc.p.wait()


def test_a_chunk_that_fails_everywhere_raises_and_returns_nothing(start_worker):
    """Every worker fails the chunk holding x0 < 0.5: WorkerError naming the vectors, the
    workers tried and their status; no partial result."""
    erring = [start_worker({"ASCENT_WORKER_FAULTS": "error-if-x0-below=0.5"}).url for _ in range(2)]
    pool = WorkerPool(erring)
    udp = AscentProblem({"benchmark": {"name": "zdt1"}}, pool=pool)  # the probes use x0 >= 0.5
    xs = np.full((10, 30), 0.75)
    xs[7, 0] = 0.1
    with pytest.raises(WorkerError) as e:
        udp.fitness_many(xs.tolist())
    msg = str(e.value)
    assert "could not be evaluated: every worker failed them" in msg, msg
    assert len(e.value.attempts) == 2
    assert {a[0] for a in e.value.attempts} == set(erring)
    with pytest.raises(WorkerError) as e2:
        AscentProblem.benchmark("zdt1", workers=[closed_port_url()], timeout_s=5)
    assert "UNAVAILABLE" in str(e2.value), str(e2.value)


def test_a_worker_token_is_sent_and_a_missing_one_is_a_clear_error(start_worker, tmp_path):
    token = "bridge-test-token-0123456789abcdef"
    w = start_worker({"ASCENT_WORKER_TOKEN": token}).url
    tok = tmp_path / "worker.token"
    tok.write_text(token + "\n")
    udp = AscentProblem.benchmark("zdt1", workers=[w], worker_token_file=tok)
    assert list(udp.fitness([0.5] * 30)) == list(reference_zdt1().fitness([0.5] * 30))
    with pytest.raises(WorkerError) as e:
        AscentProblem.benchmark("zdt1", workers=[w], worker_token="wrong-token-value")
    assert "UNAUTHENTICATED" in str(e.value), str(e.value)


# -- bad specs: the worker's message, naming the field --------------------------------------


def test_a_bad_spec_raises_the_workers_message_naming_the_field(workers):
    with pytest.raises(ProblemSpecError) as e:
        pg.problem(AscentProblem({"benchmark": {"name": "zdt9"}}, workers=workers))
    assert e.value.field == "problem.benchmark.name"
    assert "unknown benchmark `zdt9`" in e.value.message
    assert e.value.worker in workers
    assert str(e.value).startswith("problem.benchmark.name: unknown benchmark `zdt9`")

    with pytest.raises(ProblemSpecError) as e:
        AscentProblem({"ascent": {"phase": "orbit"}}, workers=workers)
    assert e.value.field == "problem.ascent" and "unknown phase `orbit`" in e.value.message

    with pytest.raises(ProblemSpecError) as e:
        AscentProblem.benchmark("zdt1", workers=workers, bounds=([0.0] * 3, [1.0] * 3))
    assert e.value.field == "problem.bounds", str(e.value)
    assert "dimension 3 but the problem has 30" in e.value.message

    with pytest.raises(ProblemSpecError) as e:
        AscentProblem.benchmark("zdt1", dim=1, workers=workers)
    assert e.value.field == "problem.benchmark" and "dimension >= 2" in e.value.message

    # Checked here before anything is sent, by the job-file rules (jobspec.py).
    with pytest.raises(JobSpecError) as e:
        AscentProblem({"benchmark": {"nme": "zdt1"}}, workers=workers)
    assert e.value.field == "problem.benchmark.nme"
    # Objective expressions are checked against the raw names the worker gives.
    with pytest.raises(JobSpecError) as e:
        AscentProblem.benchmark("zdt1", workers=workers, objectives=["f1", "f3"])
    assert e.value.field == "objectives[1]" and "unknown raw objective `f3`" in str(e.value)
    with pytest.raises(JobSpecError) as e:
        AscentProblem.benchmark("zdt1", workers=workers, objectives=["f1", "x*f2"])
    assert e.value.field == "objectives[1]" and "bad coefficient `x`" in str(e.value)


def test_a_vector_the_worker_cannot_evaluate_raises_or_gets_the_penalty(workers):
    udp = AscentProblem.benchmark("zdt1", workers=workers)
    x = [0.5] * 30
    x[4] = 2.0
    with pytest.raises(EvaluationError) as e:
        udp.fitness(x)
    assert e.value.reason == "decision variable x[4] = 2 is outside its bounds [0, 1]"
    pen = AscentProblem.benchmark(
        "zdt1", workers=workers, on_error="penalty", objectives=["f1", "2*f2 - f1"]
    )
    assert list(pen.fitness(x)) == [FAILED_RAW_VALUE, 2 * FAILED_RAW_VALUE - FAILED_RAW_VALUE]
    with pytest.raises(ValueError, match="vector 0 has 29 values, the problem has 30"):
        udp.fitness([0.5] * 29)


def test_objective_expressions_and_constraints(workers):
    """Objectives are composed from the raw vector as the coordinator does (a plain sum of
    coef x raw in term order); constraints add pygmo inequality constraints (<= 0)."""
    udp = AscentProblem.benchmark(
        "zdt1", workers=workers, objectives=["f2", "f1 + 0.5*f2"], constraints=["-1*f1"]
    )
    prob = pg.problem(udp)
    assert prob.get_nobj() == 2 and prob.get_nic() == 1 and prob.get_nf() == 3
    x = np.random.default_rng(8).random(30)
    f1, f2 = reference_zdt1().fitness(x)
    assert list(prob.fitness(x)) == [f2, f1 + 0.5 * f2, -f1]
    assert prob.feasibility_x(x)  # -f1 <= 0


# -- ascent problems -------------------------------------------------------------------------


ACC = {"ascent": {"phase": "acceleration", "parameter_set": "gamma-law", "nodes": 3}}
ACC_OBJECTIVES = ["c_E+p_Emon", "p_q+p_qdot+p_na+p_nf+p_trim"]


def test_an_ascent_problem_agrees_with_the_coordinator(cluster):
    """An ascent job run by the coordinator (acceleration, gamma-law, 3 nodes, NSGA-II 8, one
    generation): the bridge, finding the workers through the coordinator's ListWorkers,
    evaluates every final population member's x to the raw vector and the objectives the
    coordinator stored for it, exactly; and every x lies inside the bounds read from a worker."""
    job = {
        "name": "bridge-ascent",
        "seed": 99,
        "problem": ACC,
        "archipelago": {"islands": [{"algorithm": "nsga2", "population": 8}]},
        "stages": [{"start_generation": 0, "objectives": ACC_OBJECTIVES}],
        "stop": {"generations": 1},
    }
    with AscentClient(cluster.coordinator.url) as c:
        res = c.wait(c.submit(job), timeout_s=300)
    assert res.state == pb.JOB_STATE_SUCCEEDED, res.message
    udp = AscentProblem(job, coordinator=cluster.coordinator.url)
    assert udp.objectives == tuple(ACC_OBJECTIVES)  # the job's last stage
    assert udp.raw_names == tuple(res.raw_names)
    assert sorted(udp.pool.workers()) == sorted(w.url for w in cluster.workers)
    members = list(res.populations[0].individuals)
    xs = [list(m.x) for m in members]
    lo, hi = udp.get_bounds()
    assert all(len(x) == len(lo) for x in xs)
    assert all(lo[i] <= v <= hi[i] for x in xs for i, v in enumerate(x))
    got = udp.evaluate(xs)
    for m, ev in zip(members, got.results):
        assert ev.raw is not None, ev.error
        assert list(ev.raw) == list(m.raw)
        assert ev.feasible == m.feasible
    f = pg.problem(udp).batch_fitness(np.array(xs).reshape(-1)).reshape(len(xs), 2)
    assert f.tolist() == [list(m.f) for m in members]


def test_ascent_bounds_are_the_phase_defaults(workers):
    """The acceleration phase's alpha-phi bounds from a worker's DescribeProblem: alpha in [0, 3.5] deg and
    phi in [0.4, 1.0] (docs/jobs.md, shared/src/ascent.rs phase_defaults: section 7.1), on
    7 free nodes each, with the E-hat node positions in between; and a bounds override is
    used as given."""
    udp = AscentProblem({"ascent": {"phase": "acceleration"}}, workers=workers)
    lo, hi = udp.get_bounds()
    assert len(lo) == 21
    pairs = list(zip(lo, hi))
    assert pairs[7:14] == [(0.0, math.radians(3.5))] * 7
    assert pairs[14:21] == [(0.4, 1.0)] * 7
    assert all(0.0 < a <= b == 1.0 for a, b in pairs[:7])
    assert udp.objectives == tuple(PHASE_DEFAULTS["acceleration"])
    half = [a + 0.5 * (h - a) for a, h in zip(lo, hi)]
    narrow = AscentProblem(
        {"ascent": {"phase": "acceleration"}}, workers=workers, bounds=(lo, half)
    )
    assert narrow.get_bounds() == (lo, half)
    # The job file of the thesis's standard problem: the same problem, that job's objectives.
    std = AscentProblem(REPO / "examples" / "jobs" / "acceleration-moead.toml", workers=workers)
    assert std.get_bounds() == (lo, hi)
    assert std.objectives == ("c_E+p_Emon", "p_q+p_qdot+p_na+p_nf+p_trim")
    x = list(hi)
    with pytest.raises(EvaluationError, match=r"x\[0\] = 1 is outside its bounds"):
        narrow.fitness(x)


def test_default_ascent_objectives_match_the_coordinator(cluster):
    """For each phase, a job without stages: the coordinator's first progress event names
    the problem's default objectives, which are the simulator's phase defaults and what an
    AscentProblem of that phase optimises (from the worker's DescribeProblem)."""
    with AscentClient(cluster.coordinator.url) as c:
        for phase, want in PHASE_DEFAULTS.items():
            job = {
                "seed": 1,
                "problem": {"ascent": {"phase": phase}},
                "archipelago": {"islands": [{"algorithm": "nsga2", "population": 8}]},
                "stop": {"generations": 1000},
            }
            job_id = c.submit(job)
            first = next(e for e in c.watch(job_id, timeout_s=120) if e.objectives)
            c.cancel(job_id)
            c.wait(job_id, timeout_s=120, check=False)
            assert list(first.objectives) == want, phase
            udp = AscentProblem({"ascent": {"phase": phase}}, coordinator=cluster.coordinator.url)
            assert udp.objectives == tuple(want)
            assert udp.get_nobj() == len(want)


def test_the_example_runs(workers, tmp_path):
    """clients/python/examples/pygmo_zdt1.py with a worker address, few generations."""
    import subprocess
    import sys

    r = subprocess.run(
        [
            sys.executable,
            str(REPO / "clients" / "python" / "examples" / "pygmo_zdt1.py"),
            "--workers",
            ",".join(workers),
            "--generations",
            "5",
            "--plot",
            "",
        ],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    assert "identical to pygmo's own ZDT1: True" in r.stdout, r.stdout
