"""End to end: the Python client against a real coordinator and two real workers.

References:
* ZDT1 (Zitzler, Deb & Thiele 2000, "Comparison of multiobjective evolutionary algorithms:
  empirical results", Evol. Comput. 8(2)): f1 = x1, g = 1 + 9/(n-1) sum_{i>=2} x_i,
  f2 = g (1 - sqrt(f1/g)); recomputed here from every returned x (tolerance 1e-12 relative:
  the same double-precision formula, evaluated in a different order at most).
* Hypervolume of a 2-objective set: the area dominated by the set and bounded by the
  reference point, computed here independently by sorting on f1 (tolerance 1e-9 relative
  against the coordinator's figure). Upper bound: the true ZDT1 front (f2 = 1 - sqrt(f1)) with
  reference point (11, 11) dominates 11*11 - 1*11 + integral_0^1 sqrt(f1) = 120 + 2/3 (the
  figure quoted in examples/jobs/zdt1-nsga2.toml).
"""

from __future__ import annotations

import math
from pathlib import Path

import grpc
import pytest

from conftest import REPO

from ascent_client import (
    AscentClient,
    JobFailed,
    JobSpecError,
    front,
    job_from_dict,
    load_job,
    pb,
    state_name,
    verification,
)

ZDT1_TRUE_HV = 120.0 + 2.0 / 3.0
POP = 24
GENS = 8


def small_zdt1() -> dict:
    """examples/jobs/zdt1-nsga2.toml, shortened: population 24 (NSGA-II: a multiple of 4)."""
    return {
        "name": "py-zdt1",
        "seed": 42,
        "reference_point": [11.0, 11.0],
        "problem": {"benchmark": {"name": "zdt1", "dim": 30}},
        "archipelago": {
            "topology": "unconnected",
            "islands": [
                {
                    "algorithm": "nsga2",
                    "population": POP,
                    "params": {"cr": 0.95, "eta_c": 10.0, "m": 0.01, "eta_m": 50.0},
                }
            ],
        },
        "stages": [{"start_generation": 0, "objectives": ["f1", "f2"]}],
        "stop": {"generations": GENS},
    }


def zdt1(x: list[float]) -> tuple[float, float]:
    f1 = x[0]
    g = 1.0 + 9.0 * sum(x[1:]) / (len(x) - 1)
    return f1, g * (1.0 - math.sqrt(f1 / g))


def dominates(a: list[float], b: list[float]) -> bool:
    pairs = list(zip(a, b, strict=True))
    return all(x <= y for x, y in pairs) and any(x < y for x, y in pairs)


def hypervolume_2d(points: list[list[float]], ref: list[float]) -> float:
    pts = sorted(p for p in points if p[0] < ref[0] and p[1] < ref[1])
    hv, best_f2 = 0.0, ref[1]
    for f1, f2 in pts:
        if f2 < best_f2:
            hv += (ref[0] - f1) * (best_f2 - f2)
            best_f2 = f2
    return hv


@pytest.fixture(scope="module")
def client(cluster):
    with AscentClient(cluster.coordinator.url) as c:
        yield c


def test_workers_registered(client, cluster):
    ws = client.workers()
    assert sorted(w.address for w in ws) == sorted(w.url for w in cluster.workers)
    assert all(w.origin == "registered" and w.healthy and w.threads == 1 for w in ws)


def test_zdt1_end_to_end(client):
    job_id = client.submit(small_zdt1())
    events = list(client.watch(job_id, timeout_s=120))
    res = client.wait(job_id, timeout_s=120)

    # Job state and counts.
    assert res.state == pb.JOB_STATE_SUCCEEDED, res.message
    assert state_name(res.state) == "succeeded"
    assert res.generations == GENS
    # NSGA-II makes one child per parent each generation: POP initial + POP per generation.
    assert res.evaluations == POP * (GENS + 1)
    assert list(res.objectives) == ["f1", "f2"]
    assert list(res.raw_names) == ["f1", "f2"]
    assert list(res.reference_point) == [11.0, 11.0]

    # Events: in order, ending with the terminal one, which agrees with the result.
    assert events, "WatchJob gave no event"
    gens = [e.generation for e in events]
    assert gens == sorted(gens) and gens[-1] == GENS
    assert events[-1].state == pb.JOB_STATE_SUCCEEDED
    assert all(e.job_id == job_id for e in events)
    assert events[-1].hypervolume == pytest.approx(res.hypervolume, rel=1e-12)

    # The front: ZDT1 objectives of its own x, mutually non-dominated, inside the bounds.
    fr = front(res)
    assert len(fr) >= 2
    for ind in res.front:
        assert len(ind.x) == 30 and all(0.0 <= v <= 1.0 for v in ind.x)
        f1, f2 = zdt1(list(ind.x))
        assert ind.f[0] == pytest.approx(f1, rel=1e-12, abs=1e-15)
        assert ind.f[1] == pytest.approx(f2, rel=1e-12, abs=1e-15)
        assert ind.feasible
    for i, a in enumerate(fr):
        for j, b in enumerate(fr):
            assert i == j or not dominates(a, b), f"front member {i} dominates {j}"

    # Hypervolume: positive, as computed independently, below the true front's.
    assert res.hypervolume > 0.0
    assert res.hypervolume == pytest.approx(hypervolume_2d(fr, [11.0, 11.0]), rel=1e-9)
    assert res.hypervolume < ZDT1_TRUE_HV

    # Population files in the run directory (docs/jobs.md: Results).
    assert len(res.populations) == 1 and len(res.populations[0].individuals) == POP
    run_dir = Path(res.run_dir)
    assert (run_dir / "result.json").is_file() and (run_dir / "front.csv").is_file()


def test_ascent_result_carries_its_verification(client):
    """An ascent job's result carries the verification of its best individual: the six
    re-flights of docs/jobs.md ("Verification"), each with the relative change of every
    compared quantity, and a verdict that follows the 1 % rule. A benchmark has none."""
    job = {
        "name": "py-ascent-verification",
        "seed": 3176319168,
        "problem": {
            "ascent": {"phase": "acceleration", "parameter_set": "gamma-law", "nodes": 3}
        },
        "archipelago": {"islands": [{"algorithm": "nsga2", "population": 8}]},
        "stages": [
            {"start_generation": 0, "objectives": ["c_E+p_Emon", "p_q+p_qdot+p_na+p_nf+p_trim"]}
        ],
        "stop": {"generations": 1},
    }
    res = client.wait(client.submit(job), timeout_s=300)
    assert res.state == pb.JOB_STATE_SUCCEEDED, res.message
    ver = verification(res)
    assert ver and ver[0]["role"].startswith("best")
    names = list(res.verification_quantities)
    assert names == [
        "fuel_kg", "max_q_pa", "max_qdot_w_m2", "h_f_m", "v_f_m_s", "gamma_f_deg", "f1", "f2",
    ]
    for v in ver:
        assert list(v["reflights"]) == [
            "half-step", "quarter-step", "density+1%",
            "thrust-point+1m", "thrust-point-1m", "mass+0.5%",
        ]
        worst = max(
            (c if c == c else math.inf)
            for r in v["reflights"].values()
            for c in r["changes"].values()
        )
        same = all(r["feasible"] == v["nominal_feasible"] for r in v["reflights"].values())
        assert v["robust"] == (worst <= 0.01 and same), v["verdict"]
    assert verification(client.wait(client.submit(small_zdt1()), timeout_s=120)) == []


def test_toml_file_and_dict_give_the_same_result(client, tmp_path):
    """The same spec and seed give the same result bit for bit (docs/jobs.md, Determinism),
    whether it comes from the example TOML file (shortened by overrides) or from a dict."""
    path = REPO / "examples" / "jobs" / "zdt1-nsga2.toml"
    from_file = load_job(path, generations=GENS, population=POP)
    as_dict = small_zdt1()
    assert from_file.problem == job_from_dict(as_dict).problem
    a = client.wait(client.submit(path, generations=GENS, population=POP), timeout_s=120)
    b = client.wait(client.submit(as_dict), timeout_s=120)
    assert [list(i.x) for i in a.front] == [list(i.x) for i in b.front]
    assert a.hypervolume == b.hypervolume
    assert {j.job_id for j in client.list_jobs()} >= {a.job_id, b.job_id}


def test_bad_spec_is_refused_naming_the_field(client):
    bad = small_zdt1()
    bad["archipelago"]["islands"][0]["population"] = 2
    with pytest.raises(grpc.RpcError) as e:
        client.submit(bad)
    assert e.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "archipelago.islands[0].population" in e.value.details()

    typo = small_zdt1()
    typo["stop"]["generation"] = 3
    with pytest.raises(JobSpecError) as e2:
        job_from_dict(typo)
    assert e2.value.field == "stop.generation"


def test_counts_beyond_32_bits_are_refused_not_truncated(client):
    """The request-side counts are uint64 (issue #27 item 6): the stubs accept 2^32 + 5 (with
    uint32 fields protobuf refused it here, and a client that sent it anyway had it read as 5),
    and the coordinator refuses it naming the field and the cap."""
    spec = job_from_dict(small_zdt1())
    spec.stop.generations = 2**32 + 5
    with pytest.raises(grpc.RpcError) as e:
        client.submit(spec)
    assert e.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert e.value.details().startswith(
        "stop.generations: must be <= 1000000 (--max-generations), got 4294967301"
    ), e.value.details()


def test_unknown_job_is_not_found(client):
    with pytest.raises(grpc.RpcError) as e:
        client.result("job-9999")
    assert e.value.code() == grpc.StatusCode.NOT_FOUND


def test_cancel_ends_the_job_cancelled(client):
    long_job = small_zdt1()
    long_job["stop"]["generations"] = 1_000_000
    job_id = client.submit(long_job)
    # Cancel once every island has completed two generations, then follow it to its end.
    seen = next(e for e in client.watch(job_id, timeout_s=60) if e.generation >= 2)
    assert seen.job_id == job_id
    client.cancel(job_id)
    res = client.wait(job_id, timeout_s=60, check=False)
    assert res.state == pb.JOB_STATE_CANCELLED, state_name(res.state)
    # The result counts the generations already run. (That it stopped short of the spec's
    # 1,000,000 is what CANCELLED says; a bound `< 1_000_000` could not fail within 60 s.)
    assert res.generations >= seen.generation
    with pytest.raises(JobFailed):
        client.wait(job_id, timeout_s=60)


@pytest.mark.parametrize(
    "job_file",
    sorted(
        p.relative_to(REPO / "examples" / "jobs").as_posix()
        for p in (REPO / "examples" / "jobs").rglob("*.toml")
        if p.name != "catalogue.toml"  # the thesis catalogue's index, not a job
    ),
)
def test_example_job_files_convert_as_the_coordinator_reads_them(client, job_file):
    """Every example job file, converted here, is accepted, and the coordinator's own
    re-encoding of what it parsed (GetJob.spec, spec/src/lib.rs) equals what was sent:
    params/options split, booleans, integers, ascent config_json all round-trip."""
    spec = load_job(REPO / "examples" / "jobs" / job_file, generations=1)
    job_id = client.submit(spec)
    client.cancel(job_id)  # only the conversion matters here
    assert client.get(job_id).spec == spec
    client.wait(job_id, timeout_s=120, check=False)
