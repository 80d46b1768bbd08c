"""Job files (TOML, docs/jobs.md) and plain dicts to ``ascent.v1.JobSpec`` messages.

The mapping is the same as the Rust CLI's (spec/src/lib.rs, ``From<&JobSpec> for
pb::JobSpec``): numeric island ``params`` go to ``AlgorithmSpec.params``, every other value
(strings, booleans as ``"true"``/``"false"``) to ``AlgorithmSpec.options``; the ascent problem's
``phase``, ``parameter_set``, ``nodes`` and numeric ``constraints`` have their own fields and
everything else travels as ``config_json``. The archipelago's ``topology``, ``migration``,
``edges``, ``mode`` and ``stage_migration`` get the coordinator's defaults (mode ``"sync"``;
migration selection ``"best"``, replacement ``"worst"``, type ``"p2p"``, handling ``"preserve"``;
edge weight 1), so a converted spec equals the coordinator's re-encoding. Unknown keys are refused here, naming the field, as
the coordinator would; every value is then checked again by the coordinator, which answers
``INVALID_ARGUMENT`` naming the field.
"""

from __future__ import annotations

import json
import math
import os
from typing import Any, Mapping

try:  # Python >= 3.11
    import tomllib as _toml
except ModuleNotFoundError:  # pragma: no cover - Python 3.9/3.10 with `pip install tomli`
    import tomli as _toml  # type: ignore[no-redef]

from ._generated.ascent.v1 import ascent_pb2 as pb


class JobSpecError(ValueError):
    """A bad field of a job spec; ``field`` is its dotted path (e.g. ``stop.generations``)."""

    def __init__(self, field: str, message: str):
        super().__init__(f"{field}: {message}")
        self.field = field
        self.message = message


_TOPOLOGIES = {
    "unconnected": pb.TOPOLOGY_UNCONNECTED,
    "ring": pb.TOPOLOGY_RING,
    "fully-connected": pb.TOPOLOGY_FULLY_CONNECTED,
    "ring-two-way": pb.TOPOLOGY_RING_TWO_WAY,
    "star": pb.TOPOLOGY_STAR,
    "free-form": pb.TOPOLOGY_FREE_FORM,
}

# spec/src/lib.rs `MigrationSpec` (serde defaults; the TOML key of `kind` is `type`).
_MIGRATION_KEYS = {
    "interval",
    "migrants",
    "fraction",
    "selection",
    "replacement",
    "type",
    "handling",
}


def _check_keys(field: str, table: Any, allowed: set[str]) -> Mapping[str, Any]:
    if not isinstance(table, Mapping):
        raise JobSpecError(field or "job", f"must be a table, got {type(table).__name__}")
    unknown = sorted(set(table) - allowed)
    if unknown:
        where = f"{field}." if field else ""
        raise JobSpecError(
            f"{where}{unknown[0]}", f"unknown key (expected one of {', '.join(sorted(allowed))})"
        )
    return table


def _uint(field: str, v: Any, bits: int = 32) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < 0 or v >= 1 << bits:
        raise JobSpecError(field, f"must be an integer in [0, 2^{bits}), got {v!r}")
    return v


def _float(field: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise JobSpecError(field, f"must be a number, got {v!r}")
    return float(v)


def _str(field: str, v: Any) -> str:
    if not isinstance(v, str):
        raise JobSpecError(field, f"must be a string, got {v!r}")
    return v


def _floats(field: str, v: Any) -> list[float]:
    if not isinstance(v, (list, tuple)):
        raise JobSpecError(field, f"must be an array of numbers, got {v!r}")
    return [_float(f"{field}[{i}]", x) for i, x in enumerate(v)]


def _json(v: Any) -> str:
    # serde_json's compact form, as the Rust side writes it.
    return json.dumps(v, separators=(",", ":"), sort_keys=True, allow_nan=False)


def _problem(field: str, t: Any) -> pb.ProblemSpec:
    t = _check_keys(field, t, {"benchmark", "ascent", "bounds"})
    out = pb.ProblemSpec()
    if "benchmark" in t:
        b = _check_keys(f"{field}.benchmark", t["benchmark"], {"name", "dim", "n_obj"})
        if "name" not in b:
            raise JobSpecError(f"{field}.benchmark.name", "is missing")
        out.benchmark.name = _str(f"{field}.benchmark.name", b["name"])
        out.benchmark.dim = _uint(f"{field}.benchmark.dim", b.get("dim", 0))
        out.benchmark.n_obj = _uint(f"{field}.benchmark.n_obj", b.get("n_obj", 0))
    elif "ascent" in t:
        a = t["ascent"]
        if not isinstance(a, Mapping):
            raise JobSpecError(f"{field}.ascent", "must be a table")
        rest = dict(a)
        asc = out.ascent
        phase = rest.pop("phase", None)
        if phase is not None:
            asc.phase = phase if isinstance(phase, str) else _json(phase)
        ps = rest.get("parameter_set")
        if isinstance(ps, str):
            asc.parameter_set = rest.pop("parameter_set")
        nodes = rest.get("nodes")
        if isinstance(nodes, int) and not isinstance(nodes, bool) and 0 < nodes < 1 << 32:
            asc.nodes = rest.pop("nodes")
        cons = rest.get("constraints")
        if isinstance(cons, Mapping) and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in cons.values()
        ):
            for k, v in cons.items():
                asc.constraints[k] = float(v)
            rest.pop("constraints")
        if rest:
            try:
                asc.config_json = _json(rest)
            except (TypeError, ValueError) as e:
                raise JobSpecError(f"{field}.ascent", f"not representable as JSON: {e}") from e
    else:
        raise JobSpecError(field, "needs [problem.benchmark] or [problem.ascent]")
    if "benchmark" in t and "ascent" in t:
        raise JobSpecError(field, "give exactly one of benchmark and ascent")
    if "bounds" in t:
        bd = _check_keys(f"{field}.bounds", t["bounds"], {"lower", "upper"})
        out.bounds.lower.extend(_floats(f"{field}.bounds.lower", bd.get("lower", [])))
        out.bounds.upper.extend(_floats(f"{field}.bounds.upper", bd.get("upper", [])))
    return out


def _island(field: str, t: Any, isl: pb.IslandSpec) -> None:
    t = _check_keys(field, t, {"algorithm", "population", "params"})
    if "algorithm" not in t:
        raise JobSpecError(f"{field}.algorithm", "is missing")
    if "population" not in t:
        raise JobSpecError(f"{field}.population", "is missing")
    isl.algorithm.name = _str(f"{field}.algorithm", t["algorithm"])
    isl.population = _uint(f"{field}.population", t["population"])
    params = t.get("params", {})
    if not isinstance(params, Mapping):
        raise JobSpecError(f"{field}.params", "must be a table")
    for k, v in params.items():
        if isinstance(v, bool):
            isl.algorithm.options[k] = "true" if v else "false"
        elif isinstance(v, (int, float)):
            if not math.isfinite(v):
                raise JobSpecError(f"{field}.params.{k}", f"is not finite ({v})")
            isl.algorithm.params[k] = float(v)
        elif isinstance(v, str):
            isl.algorithm.options[k] = v
        else:
            isl.algorithm.options[k] = _json(v)


def _migration(field: str, t: Any, m: pb.MigrationPolicy) -> None:
    """A migration table, with the coordinator's defaults filled in (as its re-encoding has
    them): selection "best", replacement "worst", type "p2p", handling "preserve"."""
    t = _check_keys(field, t, _MIGRATION_KEYS)
    m.interval = _uint(f"{field}.interval", t.get("interval", 0))
    m.migrants = _uint(f"{field}.migrants", t.get("migrants", 0))
    m.fraction = _float(f"{field}.fraction", t.get("fraction", 0.0))
    m.selection = _str(f"{field}.selection", t.get("selection", "best"))
    m.replacement = _str(f"{field}.replacement", t.get("replacement", "worst"))
    m.type = _str(f"{field}.type", t.get("type", "p2p"))
    m.handling = _str(f"{field}.handling", t.get("handling", "preserve"))


def _index_or_expr(field: str, v: Any) -> str:
    """``refine.objective`` / ``refine.constraint``: an index into the final stage's objectives
    (kept as its decimal string, as the coordinator does) or an expression over the raw names."""
    if isinstance(v, bool):
        raise JobSpecError(field, "must be an index (0, 1, ...) or an expression, not a boolean")
    if isinstance(v, int):
        if v < 0:
            raise JobSpecError(
                field, f"index {v} is negative; the final stage's objectives count from 0"
            )
        return str(v)
    return _str(field, v)


def _refine(field: str, t: Any, r: pb.RefineSpec) -> None:
    """The ``[refine]`` section (docs/jobs.md), with the defaults the coordinator fills in
    (``rotating-search``, 1 start) so that its re-encoding equals what is sent."""
    t = _check_keys(
        field,
        t,
        {
            "algorithm",
            "evaluations",
            "starts",
            "objective",
            "constraint",
            "initial_step",
            "min_step",
            "expansion",
            "contraction",
        },
    )
    for k in ("evaluations", "objective"):
        if k not in t:
            raise JobSpecError(f"{field}.{k}", "is missing")
    r.algorithm = _str(f"{field}.algorithm", t.get("algorithm", "rotating-search"))
    r.evaluations = _uint(f"{field}.evaluations", t["evaluations"], 64)
    r.starts = _uint(f"{field}.starts", t.get("starts", 1), 64)
    r.objective = _index_or_expr(f"{field}.objective", t["objective"])
    r.constraint = _index_or_expr(f"{field}.constraint", t.get("constraint", ""))
    for k in ("initial_step", "min_step", "expansion", "contraction"):
        setattr(r, k, _float(f"{field}.{k}", t.get(k, 0.0)))


def job_from_dict(
    job: Mapping[str, Any],
    *,
    generations: int | None = None,
    population: int | None = None,
    seed: int | None = None,
) -> pb.JobSpec:
    """Builds a ``JobSpec`` from the job-file structure (see docs/jobs.md), with the same
    optional overrides as ``ascent submit`` (``--generations``, ``--population``, ``--seed``)."""
    t = _check_keys(
        "",
        job,
        {
            "name",
            "seed",
            "reference_point",
            "problem",
            "archipelago",
            "stages",
            "stop",
            "on_poison",
            "refine",
        },
    )
    spec = pb.JobSpec()
    spec.name = _str("name", t.get("name", ""))
    spec.seed = _uint("seed", t.get("seed", 0), 64)
    spec.reference_point.extend(_floats("reference_point", t.get("reference_point", [])))
    on_poison = _str("on_poison", t.get("on_poison", "worst"))
    # The coordinator encodes its default ("worst") as the empty string.
    spec.on_poison = "" if on_poison == "worst" else on_poison
    if "problem" not in t:
        raise JobSpecError("problem", "is missing")
    spec.problem.CopyFrom(_problem("problem", t["problem"]))
    if "archipelago" not in t:
        raise JobSpecError("archipelago", "is missing")
    arch = _check_keys(
        "archipelago",
        t["archipelago"],
        {"islands", "topology", "migration", "edges", "mode", "stage_migration"},
    )
    islands = arch.get("islands")
    if not isinstance(islands, list) or not islands:
        raise JobSpecError("archipelago.islands", "needs at least one island")
    for i, isl in enumerate(islands):
        _island(f"archipelago.islands[{i}]", isl, spec.archipelago.islands.add())
    topo = _str("archipelago.topology", arch.get("topology", "unconnected"))
    if topo not in _TOPOLOGIES:
        raise JobSpecError(
            "archipelago.topology", f"unknown topology {topo!r} (one of {', '.join(_TOPOLOGIES)})"
        )
    spec.archipelago.topology = _TOPOLOGIES[topo]
    _migration("archipelago.migration", arch.get("migration", {}), spec.archipelago.migration)
    edges = arch.get("edges", [])
    if not isinstance(edges, list):
        raise JobSpecError("archipelago.edges", "must be an array of tables")
    for i, e in enumerate(edges):
        f = f"archipelago.edges[{i}]"
        e = _check_keys(f, e, {"source", "destination", "weight"})
        for k in ("source", "destination"):
            if k not in e:
                raise JobSpecError(f"{f}.{k}", "is missing")
        pe = spec.archipelago.edges.add()
        pe.source = _uint(f"{f}.source", e["source"])
        pe.destination = _uint(f"{f}.destination", e["destination"])
        pe.weight = _float(f"{f}.weight", e.get("weight", 1.0))
    spec.archipelago.mode = _str("archipelago.mode", arch.get("mode", "sync"))
    sms = arch.get("stage_migration", [])
    if not isinstance(sms, list):
        raise JobSpecError("archipelago.stage_migration", "must be an array of tables")
    for i, sm in enumerate(sms):
        f = f"archipelago.stage_migration[{i}]"
        sm = _check_keys(f, sm, {"stage", "migration"})
        for k in ("stage", "migration"):
            if k not in sm:
                raise JobSpecError(f"{f}.{k}", "is missing")
        psm = spec.archipelago.stage_migration.add()
        psm.stage = _uint(f"{f}.stage", sm["stage"])
        _migration(f"{f}.migration", sm["migration"], psm.migration)
    stages = t.get("stages", [])
    if not isinstance(stages, list):
        raise JobSpecError("stages", "must be an array of tables")
    for i, st in enumerate(stages):
        st = _check_keys(
            f"stages[{i}]",
            st,
            {"start_generation", "objectives", "shrink_bounds", "shrink_mode"},
        )
        s = spec.stages.add()
        s.start_generation = _uint(f"stages[{i}].start_generation", st.get("start_generation", 0))
        objs = st.get("objectives")
        if not isinstance(objs, list):
            raise JobSpecError(f"stages[{i}].objectives", "is missing or not an array")
        s.objectives.extend(_str(f"stages[{i}].objectives[{j}]", o) for j, o in enumerate(objs))
        s.shrink_bounds = _float(f"stages[{i}].shrink_bounds", st.get("shrink_bounds", 0.0))
        s.shrink_mode = _str(f"stages[{i}].shrink_mode", st.get("shrink_mode", ""))
    if "stop" not in t:
        raise JobSpecError("stop", "is missing (stop.generations is required)")
    stop = _check_keys("stop", t["stop"], {"generations", "max_evaluations", "max_wall_time_s"})
    if "generations" not in stop:
        raise JobSpecError("stop.generations", "is missing")
    spec.stop.generations = _uint("stop.generations", stop["generations"])
    spec.stop.max_evaluations = _uint("stop.max_evaluations", stop.get("max_evaluations", 0), 64)
    spec.stop.max_wall_time_s = _float("stop.max_wall_time_s", stop.get("max_wall_time_s", 0.0))
    if "refine" in t:
        _refine("refine", t["refine"], spec.refine)
    if generations is not None:
        spec.stop.generations = _uint("generations", generations)
    if population is not None:
        for isl in spec.archipelago.islands:
            isl.population = _uint("population", population)
    if seed is not None:
        spec.seed = _uint("seed", seed, 64)
    return spec


def load_job(path: str | os.PathLike[str], **overrides: Any) -> pb.JobSpec:
    """Reads a TOML job file (docs/jobs.md) into a ``JobSpec``; see :func:`job_from_dict`."""
    with open(path, "rb") as f:
        try:
            data = _toml.load(f)
        except _toml.TOMLDecodeError as e:
            raise JobSpecError(str(path), f"not valid TOML: {e}") from e
    return job_from_dict(data, **overrides)
