from google.protobuf.internal import containers as _containers
from google.protobuf.internal import enum_type_wrapper as _enum_type_wrapper
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from collections.abc import Iterable as _Iterable, Mapping as _Mapping
from typing import ClassVar as _ClassVar, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class Topology(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = ()
    TOPOLOGY_UNSPECIFIED: _ClassVar[Topology]
    TOPOLOGY_UNCONNECTED: _ClassVar[Topology]
    TOPOLOGY_RING: _ClassVar[Topology]
    TOPOLOGY_FULLY_CONNECTED: _ClassVar[Topology]
    TOPOLOGY_RING_TWO_WAY: _ClassVar[Topology]
    TOPOLOGY_STAR: _ClassVar[Topology]
    TOPOLOGY_FREE_FORM: _ClassVar[Topology]

class JobState(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = ()
    JOB_STATE_UNSPECIFIED: _ClassVar[JobState]
    JOB_STATE_QUEUED: _ClassVar[JobState]
    JOB_STATE_RUNNING: _ClassVar[JobState]
    JOB_STATE_WAITING_FOR_WORKERS: _ClassVar[JobState]
    JOB_STATE_SUCCEEDED: _ClassVar[JobState]
    JOB_STATE_FAILED: _ClassVar[JobState]
    JOB_STATE_CANCELLED: _ClassVar[JobState]
TOPOLOGY_UNSPECIFIED: Topology
TOPOLOGY_UNCONNECTED: Topology
TOPOLOGY_RING: Topology
TOPOLOGY_FULLY_CONNECTED: Topology
TOPOLOGY_RING_TWO_WAY: Topology
TOPOLOGY_STAR: Topology
TOPOLOGY_FREE_FORM: Topology
JOB_STATE_UNSPECIFIED: JobState
JOB_STATE_QUEUED: JobState
JOB_STATE_RUNNING: JobState
JOB_STATE_WAITING_FOR_WORKERS: JobState
JOB_STATE_SUCCEEDED: JobState
JOB_STATE_FAILED: JobState
JOB_STATE_CANCELLED: JobState

class Vector(_message.Message):
    __slots__ = ("values",)
    VALUES_FIELD_NUMBER: _ClassVar[int]
    values: _containers.RepeatedScalarFieldContainer[float]
    def __init__(self, values: _Optional[_Iterable[float]] = ...) -> None: ...

class Bounds(_message.Message):
    __slots__ = ("lower", "upper")
    LOWER_FIELD_NUMBER: _ClassVar[int]
    UPPER_FIELD_NUMBER: _ClassVar[int]
    lower: _containers.RepeatedScalarFieldContainer[float]
    upper: _containers.RepeatedScalarFieldContainer[float]
    def __init__(self, lower: _Optional[_Iterable[float]] = ..., upper: _Optional[_Iterable[float]] = ...) -> None: ...

class BenchmarkProblem(_message.Message):
    __slots__ = ("name", "dim", "n_obj")
    NAME_FIELD_NUMBER: _ClassVar[int]
    DIM_FIELD_NUMBER: _ClassVar[int]
    N_OBJ_FIELD_NUMBER: _ClassVar[int]
    name: str
    dim: int
    n_obj: int
    def __init__(self, name: _Optional[str] = ..., dim: _Optional[int] = ..., n_obj: _Optional[int] = ...) -> None: ...

class AscentProblem(_message.Message):
    __slots__ = ("phase", "parameter_set", "nodes", "constraints", "config_json")
    class ConstraintsEntry(_message.Message):
        __slots__ = ("key", "value")
        KEY_FIELD_NUMBER: _ClassVar[int]
        VALUE_FIELD_NUMBER: _ClassVar[int]
        key: str
        value: float
        def __init__(self, key: _Optional[str] = ..., value: _Optional[float] = ...) -> None: ...
    PHASE_FIELD_NUMBER: _ClassVar[int]
    PARAMETER_SET_FIELD_NUMBER: _ClassVar[int]
    NODES_FIELD_NUMBER: _ClassVar[int]
    CONSTRAINTS_FIELD_NUMBER: _ClassVar[int]
    CONFIG_JSON_FIELD_NUMBER: _ClassVar[int]
    phase: str
    parameter_set: str
    nodes: int
    constraints: _containers.ScalarMap[str, float]
    config_json: str
    def __init__(self, phase: _Optional[str] = ..., parameter_set: _Optional[str] = ..., nodes: _Optional[int] = ..., constraints: _Optional[_Mapping[str, float]] = ..., config_json: _Optional[str] = ...) -> None: ...

class ProblemSpec(_message.Message):
    __slots__ = ("benchmark", "ascent", "bounds")
    BENCHMARK_FIELD_NUMBER: _ClassVar[int]
    ASCENT_FIELD_NUMBER: _ClassVar[int]
    BOUNDS_FIELD_NUMBER: _ClassVar[int]
    benchmark: BenchmarkProblem
    ascent: AscentProblem
    bounds: Bounds
    def __init__(self, benchmark: _Optional[_Union[BenchmarkProblem, _Mapping]] = ..., ascent: _Optional[_Union[AscentProblem, _Mapping]] = ..., bounds: _Optional[_Union[Bounds, _Mapping]] = ...) -> None: ...

class DescribeProblemRequest(_message.Message):
    __slots__ = ("problem",)
    PROBLEM_FIELD_NUMBER: _ClassVar[int]
    problem: ProblemSpec
    def __init__(self, problem: _Optional[_Union[ProblemSpec, _Mapping]] = ...) -> None: ...

class ProblemDescription(_message.Message):
    __slots__ = ("lower", "upper", "raw_names", "default_objectives")
    LOWER_FIELD_NUMBER: _ClassVar[int]
    UPPER_FIELD_NUMBER: _ClassVar[int]
    RAW_NAMES_FIELD_NUMBER: _ClassVar[int]
    DEFAULT_OBJECTIVES_FIELD_NUMBER: _ClassVar[int]
    lower: _containers.RepeatedScalarFieldContainer[float]
    upper: _containers.RepeatedScalarFieldContainer[float]
    raw_names: _containers.RepeatedScalarFieldContainer[str]
    default_objectives: _containers.RepeatedScalarFieldContainer[str]
    def __init__(self, lower: _Optional[_Iterable[float]] = ..., upper: _Optional[_Iterable[float]] = ..., raw_names: _Optional[_Iterable[str]] = ..., default_objectives: _Optional[_Iterable[str]] = ...) -> None: ...

class EvaluateBatchRequest(_message.Message):
    __slots__ = ("problem", "xs", "tag")
    PROBLEM_FIELD_NUMBER: _ClassVar[int]
    XS_FIELD_NUMBER: _ClassVar[int]
    TAG_FIELD_NUMBER: _ClassVar[int]
    problem: ProblemSpec
    xs: _containers.RepeatedCompositeFieldContainer[Vector]
    tag: str
    def __init__(self, problem: _Optional[_Union[ProblemSpec, _Mapping]] = ..., xs: _Optional[_Iterable[_Union[Vector, _Mapping]]] = ..., tag: _Optional[str] = ...) -> None: ...

class Evaluation(_message.Message):
    __slots__ = ("raw", "error", "feasible")
    RAW_FIELD_NUMBER: _ClassVar[int]
    ERROR_FIELD_NUMBER: _ClassVar[int]
    FEASIBLE_FIELD_NUMBER: _ClassVar[int]
    raw: Vector
    error: str
    feasible: bool
    def __init__(self, raw: _Optional[_Union[Vector, _Mapping]] = ..., error: _Optional[str] = ..., feasible: _Optional[bool] = ...) -> None: ...

class EvaluateBatchResponse(_message.Message):
    __slots__ = ("results", "raw_names", "eval_time_s")
    RESULTS_FIELD_NUMBER: _ClassVar[int]
    RAW_NAMES_FIELD_NUMBER: _ClassVar[int]
    EVAL_TIME_S_FIELD_NUMBER: _ClassVar[int]
    results: _containers.RepeatedCompositeFieldContainer[Evaluation]
    raw_names: _containers.RepeatedScalarFieldContainer[str]
    eval_time_s: float
    def __init__(self, results: _Optional[_Iterable[_Union[Evaluation, _Mapping]]] = ..., raw_names: _Optional[_Iterable[str]] = ..., eval_time_s: _Optional[float] = ...) -> None: ...

class AlgorithmSpec(_message.Message):
    __slots__ = ("name", "params", "options")
    class ParamsEntry(_message.Message):
        __slots__ = ("key", "value")
        KEY_FIELD_NUMBER: _ClassVar[int]
        VALUE_FIELD_NUMBER: _ClassVar[int]
        key: str
        value: float
        def __init__(self, key: _Optional[str] = ..., value: _Optional[float] = ...) -> None: ...
    class OptionsEntry(_message.Message):
        __slots__ = ("key", "value")
        KEY_FIELD_NUMBER: _ClassVar[int]
        VALUE_FIELD_NUMBER: _ClassVar[int]
        key: str
        value: str
        def __init__(self, key: _Optional[str] = ..., value: _Optional[str] = ...) -> None: ...
    NAME_FIELD_NUMBER: _ClassVar[int]
    PARAMS_FIELD_NUMBER: _ClassVar[int]
    OPTIONS_FIELD_NUMBER: _ClassVar[int]
    name: str
    params: _containers.ScalarMap[str, float]
    options: _containers.ScalarMap[str, str]
    def __init__(self, name: _Optional[str] = ..., params: _Optional[_Mapping[str, float]] = ..., options: _Optional[_Mapping[str, str]] = ...) -> None: ...

class IslandSpec(_message.Message):
    __slots__ = ("algorithm", "population")
    ALGORITHM_FIELD_NUMBER: _ClassVar[int]
    POPULATION_FIELD_NUMBER: _ClassVar[int]
    algorithm: AlgorithmSpec
    population: int
    def __init__(self, algorithm: _Optional[_Union[AlgorithmSpec, _Mapping]] = ..., population: _Optional[int] = ...) -> None: ...

class Edge(_message.Message):
    __slots__ = ("source", "destination", "weight")
    SOURCE_FIELD_NUMBER: _ClassVar[int]
    DESTINATION_FIELD_NUMBER: _ClassVar[int]
    WEIGHT_FIELD_NUMBER: _ClassVar[int]
    source: int
    destination: int
    weight: float
    def __init__(self, source: _Optional[int] = ..., destination: _Optional[int] = ..., weight: _Optional[float] = ...) -> None: ...

class MigrationPolicy(_message.Message):
    __slots__ = ("interval", "migrants", "selection", "replacement", "fraction", "type", "handling")
    INTERVAL_FIELD_NUMBER: _ClassVar[int]
    MIGRANTS_FIELD_NUMBER: _ClassVar[int]
    SELECTION_FIELD_NUMBER: _ClassVar[int]
    REPLACEMENT_FIELD_NUMBER: _ClassVar[int]
    FRACTION_FIELD_NUMBER: _ClassVar[int]
    TYPE_FIELD_NUMBER: _ClassVar[int]
    HANDLING_FIELD_NUMBER: _ClassVar[int]
    interval: int
    migrants: int
    selection: str
    replacement: str
    fraction: float
    type: str
    handling: str
    def __init__(self, interval: _Optional[int] = ..., migrants: _Optional[int] = ..., selection: _Optional[str] = ..., replacement: _Optional[str] = ..., fraction: _Optional[float] = ..., type: _Optional[str] = ..., handling: _Optional[str] = ...) -> None: ...

class Archipelago(_message.Message):
    __slots__ = ("islands", "topology", "migration", "edges", "mode", "stage_migration")
    ISLANDS_FIELD_NUMBER: _ClassVar[int]
    TOPOLOGY_FIELD_NUMBER: _ClassVar[int]
    MIGRATION_FIELD_NUMBER: _ClassVar[int]
    EDGES_FIELD_NUMBER: _ClassVar[int]
    MODE_FIELD_NUMBER: _ClassVar[int]
    STAGE_MIGRATION_FIELD_NUMBER: _ClassVar[int]
    islands: _containers.RepeatedCompositeFieldContainer[IslandSpec]
    topology: Topology
    migration: MigrationPolicy
    edges: _containers.RepeatedCompositeFieldContainer[Edge]
    mode: str
    stage_migration: _containers.RepeatedCompositeFieldContainer[StageMigration]
    def __init__(self, islands: _Optional[_Iterable[_Union[IslandSpec, _Mapping]]] = ..., topology: _Optional[_Union[Topology, str]] = ..., migration: _Optional[_Union[MigrationPolicy, _Mapping]] = ..., edges: _Optional[_Iterable[_Union[Edge, _Mapping]]] = ..., mode: _Optional[str] = ..., stage_migration: _Optional[_Iterable[_Union[StageMigration, _Mapping]]] = ...) -> None: ...

class StageMigration(_message.Message):
    __slots__ = ("stage", "migration")
    STAGE_FIELD_NUMBER: _ClassVar[int]
    MIGRATION_FIELD_NUMBER: _ClassVar[int]
    stage: int
    migration: MigrationPolicy
    def __init__(self, stage: _Optional[int] = ..., migration: _Optional[_Union[MigrationPolicy, _Mapping]] = ...) -> None: ...

class MigrationRecord(_message.Message):
    __slots__ = ("generation", "source", "destination", "count", "accepted")
    GENERATION_FIELD_NUMBER: _ClassVar[int]
    SOURCE_FIELD_NUMBER: _ClassVar[int]
    DESTINATION_FIELD_NUMBER: _ClassVar[int]
    COUNT_FIELD_NUMBER: _ClassVar[int]
    ACCEPTED_FIELD_NUMBER: _ClassVar[int]
    generation: int
    source: int
    destination: int
    count: int
    accepted: int
    def __init__(self, generation: _Optional[int] = ..., source: _Optional[int] = ..., destination: _Optional[int] = ..., count: _Optional[int] = ..., accepted: _Optional[int] = ...) -> None: ...

class HypervolumeSample(_message.Message):
    __slots__ = ("generation", "stage", "union", "islands")
    GENERATION_FIELD_NUMBER: _ClassVar[int]
    STAGE_FIELD_NUMBER: _ClassVar[int]
    UNION_FIELD_NUMBER: _ClassVar[int]
    ISLANDS_FIELD_NUMBER: _ClassVar[int]
    generation: int
    stage: int
    union: float
    islands: _containers.RepeatedScalarFieldContainer[float]
    def __init__(self, generation: _Optional[int] = ..., stage: _Optional[int] = ..., union: _Optional[float] = ..., islands: _Optional[_Iterable[float]] = ...) -> None: ...

class Stage(_message.Message):
    __slots__ = ("start_generation", "objectives", "shrink_bounds", "shrink_mode")
    START_GENERATION_FIELD_NUMBER: _ClassVar[int]
    OBJECTIVES_FIELD_NUMBER: _ClassVar[int]
    SHRINK_BOUNDS_FIELD_NUMBER: _ClassVar[int]
    SHRINK_MODE_FIELD_NUMBER: _ClassVar[int]
    start_generation: int
    objectives: _containers.RepeatedScalarFieldContainer[str]
    shrink_bounds: float
    shrink_mode: str
    def __init__(self, start_generation: _Optional[int] = ..., objectives: _Optional[_Iterable[str]] = ..., shrink_bounds: _Optional[float] = ..., shrink_mode: _Optional[str] = ...) -> None: ...

class StoppingRules(_message.Message):
    __slots__ = ("generations", "max_evaluations", "max_wall_time_s")
    GENERATIONS_FIELD_NUMBER: _ClassVar[int]
    MAX_EVALUATIONS_FIELD_NUMBER: _ClassVar[int]
    MAX_WALL_TIME_S_FIELD_NUMBER: _ClassVar[int]
    generations: int
    max_evaluations: int
    max_wall_time_s: float
    def __init__(self, generations: _Optional[int] = ..., max_evaluations: _Optional[int] = ..., max_wall_time_s: _Optional[float] = ...) -> None: ...

class JobSpec(_message.Message):
    __slots__ = ("name", "problem", "archipelago", "stages", "stop", "seed", "reference_point", "on_poison", "refine")
    NAME_FIELD_NUMBER: _ClassVar[int]
    PROBLEM_FIELD_NUMBER: _ClassVar[int]
    ARCHIPELAGO_FIELD_NUMBER: _ClassVar[int]
    STAGES_FIELD_NUMBER: _ClassVar[int]
    STOP_FIELD_NUMBER: _ClassVar[int]
    SEED_FIELD_NUMBER: _ClassVar[int]
    REFERENCE_POINT_FIELD_NUMBER: _ClassVar[int]
    ON_POISON_FIELD_NUMBER: _ClassVar[int]
    REFINE_FIELD_NUMBER: _ClassVar[int]
    name: str
    problem: ProblemSpec
    archipelago: Archipelago
    stages: _containers.RepeatedCompositeFieldContainer[Stage]
    stop: StoppingRules
    seed: int
    reference_point: _containers.RepeatedScalarFieldContainer[float]
    on_poison: str
    refine: RefineSpec
    def __init__(self, name: _Optional[str] = ..., problem: _Optional[_Union[ProblemSpec, _Mapping]] = ..., archipelago: _Optional[_Union[Archipelago, _Mapping]] = ..., stages: _Optional[_Iterable[_Union[Stage, _Mapping]]] = ..., stop: _Optional[_Union[StoppingRules, _Mapping]] = ..., seed: _Optional[int] = ..., reference_point: _Optional[_Iterable[float]] = ..., on_poison: _Optional[str] = ..., refine: _Optional[_Union[RefineSpec, _Mapping]] = ...) -> None: ...

class RefineSpec(_message.Message):
    __slots__ = ("algorithm", "evaluations", "starts", "objective", "constraint", "initial_step", "min_step", "expansion", "contraction")
    ALGORITHM_FIELD_NUMBER: _ClassVar[int]
    EVALUATIONS_FIELD_NUMBER: _ClassVar[int]
    STARTS_FIELD_NUMBER: _ClassVar[int]
    OBJECTIVE_FIELD_NUMBER: _ClassVar[int]
    CONSTRAINT_FIELD_NUMBER: _ClassVar[int]
    INITIAL_STEP_FIELD_NUMBER: _ClassVar[int]
    MIN_STEP_FIELD_NUMBER: _ClassVar[int]
    EXPANSION_FIELD_NUMBER: _ClassVar[int]
    CONTRACTION_FIELD_NUMBER: _ClassVar[int]
    algorithm: str
    evaluations: int
    starts: int
    objective: str
    constraint: str
    initial_step: float
    min_step: float
    expansion: float
    contraction: float
    def __init__(self, algorithm: _Optional[str] = ..., evaluations: _Optional[int] = ..., starts: _Optional[int] = ..., objective: _Optional[str] = ..., constraint: _Optional[str] = ..., initial_step: _Optional[float] = ..., min_step: _Optional[float] = ..., expansion: _Optional[float] = ..., contraction: _Optional[float] = ...) -> None: ...

class IslandProgress(_message.Message):
    __slots__ = ("island", "generation", "hypervolume", "best", "feasible", "population", "diversity")
    ISLAND_FIELD_NUMBER: _ClassVar[int]
    GENERATION_FIELD_NUMBER: _ClassVar[int]
    HYPERVOLUME_FIELD_NUMBER: _ClassVar[int]
    BEST_FIELD_NUMBER: _ClassVar[int]
    FEASIBLE_FIELD_NUMBER: _ClassVar[int]
    POPULATION_FIELD_NUMBER: _ClassVar[int]
    DIVERSITY_FIELD_NUMBER: _ClassVar[int]
    island: int
    generation: int
    hypervolume: float
    best: _containers.RepeatedScalarFieldContainer[float]
    feasible: int
    population: int
    diversity: float
    def __init__(self, island: _Optional[int] = ..., generation: _Optional[int] = ..., hypervolume: _Optional[float] = ..., best: _Optional[_Iterable[float]] = ..., feasible: _Optional[int] = ..., population: _Optional[int] = ..., diversity: _Optional[float] = ...) -> None: ...

class ProgressEvent(_message.Message):
    __slots__ = ("job_id", "state", "generation", "evaluations", "evaluations_per_second", "hypervolume", "reference_point", "best", "objectives", "feasible", "islands", "wall_time_s", "message", "stage", "migrations", "refinement")
    JOB_ID_FIELD_NUMBER: _ClassVar[int]
    STATE_FIELD_NUMBER: _ClassVar[int]
    GENERATION_FIELD_NUMBER: _ClassVar[int]
    EVALUATIONS_FIELD_NUMBER: _ClassVar[int]
    EVALUATIONS_PER_SECOND_FIELD_NUMBER: _ClassVar[int]
    HYPERVOLUME_FIELD_NUMBER: _ClassVar[int]
    REFERENCE_POINT_FIELD_NUMBER: _ClassVar[int]
    BEST_FIELD_NUMBER: _ClassVar[int]
    OBJECTIVES_FIELD_NUMBER: _ClassVar[int]
    FEASIBLE_FIELD_NUMBER: _ClassVar[int]
    ISLANDS_FIELD_NUMBER: _ClassVar[int]
    WALL_TIME_S_FIELD_NUMBER: _ClassVar[int]
    MESSAGE_FIELD_NUMBER: _ClassVar[int]
    STAGE_FIELD_NUMBER: _ClassVar[int]
    MIGRATIONS_FIELD_NUMBER: _ClassVar[int]
    REFINEMENT_FIELD_NUMBER: _ClassVar[int]
    job_id: str
    state: JobState
    generation: int
    evaluations: int
    evaluations_per_second: float
    hypervolume: float
    reference_point: _containers.RepeatedScalarFieldContainer[float]
    best: _containers.RepeatedScalarFieldContainer[float]
    objectives: _containers.RepeatedScalarFieldContainer[str]
    feasible: int
    islands: _containers.RepeatedCompositeFieldContainer[IslandProgress]
    wall_time_s: float
    message: str
    stage: int
    migrations: _containers.RepeatedCompositeFieldContainer[MigrationRecord]
    refinement: RefinementProgress
    def __init__(self, job_id: _Optional[str] = ..., state: _Optional[_Union[JobState, str]] = ..., generation: _Optional[int] = ..., evaluations: _Optional[int] = ..., evaluations_per_second: _Optional[float] = ..., hypervolume: _Optional[float] = ..., reference_point: _Optional[_Iterable[float]] = ..., best: _Optional[_Iterable[float]] = ..., objectives: _Optional[_Iterable[str]] = ..., feasible: _Optional[int] = ..., islands: _Optional[_Iterable[_Union[IslandProgress, _Mapping]]] = ..., wall_time_s: _Optional[float] = ..., message: _Optional[str] = ..., stage: _Optional[int] = ..., migrations: _Optional[_Iterable[_Union[MigrationRecord, _Mapping]]] = ..., refinement: _Optional[_Union[RefinementProgress, _Mapping]] = ...) -> None: ...

class RefinementProgress(_message.Message):
    __slots__ = ("iteration", "evaluations", "budget", "best_objective", "best_constraint", "best_feasible", "active", "starts")
    ITERATION_FIELD_NUMBER: _ClassVar[int]
    EVALUATIONS_FIELD_NUMBER: _ClassVar[int]
    BUDGET_FIELD_NUMBER: _ClassVar[int]
    BEST_OBJECTIVE_FIELD_NUMBER: _ClassVar[int]
    BEST_CONSTRAINT_FIELD_NUMBER: _ClassVar[int]
    BEST_FEASIBLE_FIELD_NUMBER: _ClassVar[int]
    ACTIVE_FIELD_NUMBER: _ClassVar[int]
    STARTS_FIELD_NUMBER: _ClassVar[int]
    iteration: int
    evaluations: int
    budget: int
    best_objective: float
    best_constraint: float
    best_feasible: bool
    active: int
    starts: int
    def __init__(self, iteration: _Optional[int] = ..., evaluations: _Optional[int] = ..., budget: _Optional[int] = ..., best_objective: _Optional[float] = ..., best_constraint: _Optional[float] = ..., best_feasible: _Optional[bool] = ..., active: _Optional[int] = ..., starts: _Optional[int] = ...) -> None: ...

class JobSummary(_message.Message):
    __slots__ = ("job_id", "name", "state", "generation", "evaluations", "hypervolume", "wall_time_s", "message")
    JOB_ID_FIELD_NUMBER: _ClassVar[int]
    NAME_FIELD_NUMBER: _ClassVar[int]
    STATE_FIELD_NUMBER: _ClassVar[int]
    GENERATION_FIELD_NUMBER: _ClassVar[int]
    EVALUATIONS_FIELD_NUMBER: _ClassVar[int]
    HYPERVOLUME_FIELD_NUMBER: _ClassVar[int]
    WALL_TIME_S_FIELD_NUMBER: _ClassVar[int]
    MESSAGE_FIELD_NUMBER: _ClassVar[int]
    job_id: str
    name: str
    state: JobState
    generation: int
    evaluations: int
    hypervolume: float
    wall_time_s: float
    message: str
    def __init__(self, job_id: _Optional[str] = ..., name: _Optional[str] = ..., state: _Optional[_Union[JobState, str]] = ..., generation: _Optional[int] = ..., evaluations: _Optional[int] = ..., hypervolume: _Optional[float] = ..., wall_time_s: _Optional[float] = ..., message: _Optional[str] = ...) -> None: ...

class Individual(_message.Message):
    __slots__ = ("x", "f", "raw", "feasible", "island")
    X_FIELD_NUMBER: _ClassVar[int]
    F_FIELD_NUMBER: _ClassVar[int]
    RAW_FIELD_NUMBER: _ClassVar[int]
    FEASIBLE_FIELD_NUMBER: _ClassVar[int]
    ISLAND_FIELD_NUMBER: _ClassVar[int]
    x: _containers.RepeatedScalarFieldContainer[float]
    f: _containers.RepeatedScalarFieldContainer[float]
    raw: _containers.RepeatedScalarFieldContainer[float]
    feasible: bool
    island: int
    def __init__(self, x: _Optional[_Iterable[float]] = ..., f: _Optional[_Iterable[float]] = ..., raw: _Optional[_Iterable[float]] = ..., feasible: _Optional[bool] = ..., island: _Optional[int] = ...) -> None: ...

class QuarantinedVector(_message.Message):
    __slots__ = ("island", "generation", "x", "attempts", "reason")
    ISLAND_FIELD_NUMBER: _ClassVar[int]
    GENERATION_FIELD_NUMBER: _ClassVar[int]
    X_FIELD_NUMBER: _ClassVar[int]
    ATTEMPTS_FIELD_NUMBER: _ClassVar[int]
    REASON_FIELD_NUMBER: _ClassVar[int]
    island: int
    generation: int
    x: _containers.RepeatedScalarFieldContainer[float]
    attempts: int
    reason: str
    def __init__(self, island: _Optional[int] = ..., generation: _Optional[int] = ..., x: _Optional[_Iterable[float]] = ..., attempts: _Optional[int] = ..., reason: _Optional[str] = ...) -> None: ...

class DispatchStats(_message.Message):
    __slots__ = ("chunks", "retries", "timeouts", "late_results_discarded", "bad_answers", "quarantined")
    CHUNKS_FIELD_NUMBER: _ClassVar[int]
    RETRIES_FIELD_NUMBER: _ClassVar[int]
    TIMEOUTS_FIELD_NUMBER: _ClassVar[int]
    LATE_RESULTS_DISCARDED_FIELD_NUMBER: _ClassVar[int]
    BAD_ANSWERS_FIELD_NUMBER: _ClassVar[int]
    QUARANTINED_FIELD_NUMBER: _ClassVar[int]
    chunks: int
    retries: int
    timeouts: int
    late_results_discarded: int
    bad_answers: int
    quarantined: int
    def __init__(self, chunks: _Optional[int] = ..., retries: _Optional[int] = ..., timeouts: _Optional[int] = ..., late_results_discarded: _Optional[int] = ..., bad_answers: _Optional[int] = ..., quarantined: _Optional[int] = ...) -> None: ...

class ShrinkRecord(_message.Message):
    __slots__ = ("stage", "generation", "island", "x", "raw", "feasible", "lower", "upper")
    STAGE_FIELD_NUMBER: _ClassVar[int]
    GENERATION_FIELD_NUMBER: _ClassVar[int]
    ISLAND_FIELD_NUMBER: _ClassVar[int]
    X_FIELD_NUMBER: _ClassVar[int]
    RAW_FIELD_NUMBER: _ClassVar[int]
    FEASIBLE_FIELD_NUMBER: _ClassVar[int]
    LOWER_FIELD_NUMBER: _ClassVar[int]
    UPPER_FIELD_NUMBER: _ClassVar[int]
    stage: int
    generation: int
    island: int
    x: _containers.RepeatedScalarFieldContainer[float]
    raw: _containers.RepeatedScalarFieldContainer[float]
    feasible: bool
    lower: _containers.RepeatedScalarFieldContainer[float]
    upper: _containers.RepeatedScalarFieldContainer[float]
    def __init__(self, stage: _Optional[int] = ..., generation: _Optional[int] = ..., island: _Optional[int] = ..., x: _Optional[_Iterable[float]] = ..., raw: _Optional[_Iterable[float]] = ..., feasible: _Optional[bool] = ..., lower: _Optional[_Iterable[float]] = ..., upper: _Optional[_Iterable[float]] = ...) -> None: ...

class IslandPopulation(_message.Message):
    __slots__ = ("island", "individuals", "hypervolume", "diversity")
    ISLAND_FIELD_NUMBER: _ClassVar[int]
    INDIVIDUALS_FIELD_NUMBER: _ClassVar[int]
    HYPERVOLUME_FIELD_NUMBER: _ClassVar[int]
    DIVERSITY_FIELD_NUMBER: _ClassVar[int]
    island: int
    individuals: _containers.RepeatedCompositeFieldContainer[Individual]
    hypervolume: float
    diversity: float
    def __init__(self, island: _Optional[int] = ..., individuals: _Optional[_Iterable[_Union[Individual, _Mapping]]] = ..., hypervolume: _Optional[float] = ..., diversity: _Optional[float] = ...) -> None: ...

class JobResult(_message.Message):
    __slots__ = ("job_id", "state", "wall_time_s", "evaluations", "generations", "hypervolume", "reference_point", "objectives", "raw_names", "front", "populations", "spec", "run_dir", "message", "coordinator_time_s", "migrations", "hypervolume_history", "reproducible", "quarantined", "dispatch", "restarts", "resumed_from_generation", "shrinks", "verification", "verification_quantities", "fitness_version", "refinement")
    JOB_ID_FIELD_NUMBER: _ClassVar[int]
    STATE_FIELD_NUMBER: _ClassVar[int]
    WALL_TIME_S_FIELD_NUMBER: _ClassVar[int]
    EVALUATIONS_FIELD_NUMBER: _ClassVar[int]
    GENERATIONS_FIELD_NUMBER: _ClassVar[int]
    HYPERVOLUME_FIELD_NUMBER: _ClassVar[int]
    REFERENCE_POINT_FIELD_NUMBER: _ClassVar[int]
    OBJECTIVES_FIELD_NUMBER: _ClassVar[int]
    RAW_NAMES_FIELD_NUMBER: _ClassVar[int]
    FRONT_FIELD_NUMBER: _ClassVar[int]
    POPULATIONS_FIELD_NUMBER: _ClassVar[int]
    SPEC_FIELD_NUMBER: _ClassVar[int]
    RUN_DIR_FIELD_NUMBER: _ClassVar[int]
    MESSAGE_FIELD_NUMBER: _ClassVar[int]
    COORDINATOR_TIME_S_FIELD_NUMBER: _ClassVar[int]
    MIGRATIONS_FIELD_NUMBER: _ClassVar[int]
    HYPERVOLUME_HISTORY_FIELD_NUMBER: _ClassVar[int]
    REPRODUCIBLE_FIELD_NUMBER: _ClassVar[int]
    QUARANTINED_FIELD_NUMBER: _ClassVar[int]
    DISPATCH_FIELD_NUMBER: _ClassVar[int]
    RESTARTS_FIELD_NUMBER: _ClassVar[int]
    RESUMED_FROM_GENERATION_FIELD_NUMBER: _ClassVar[int]
    SHRINKS_FIELD_NUMBER: _ClassVar[int]
    VERIFICATION_FIELD_NUMBER: _ClassVar[int]
    VERIFICATION_QUANTITIES_FIELD_NUMBER: _ClassVar[int]
    FITNESS_VERSION_FIELD_NUMBER: _ClassVar[int]
    REFINEMENT_FIELD_NUMBER: _ClassVar[int]
    job_id: str
    state: JobState
    wall_time_s: float
    evaluations: int
    generations: int
    hypervolume: float
    reference_point: _containers.RepeatedScalarFieldContainer[float]
    objectives: _containers.RepeatedScalarFieldContainer[str]
    raw_names: _containers.RepeatedScalarFieldContainer[str]
    front: _containers.RepeatedCompositeFieldContainer[Individual]
    populations: _containers.RepeatedCompositeFieldContainer[IslandPopulation]
    spec: JobSpec
    run_dir: str
    message: str
    coordinator_time_s: float
    migrations: _containers.RepeatedCompositeFieldContainer[MigrationRecord]
    hypervolume_history: _containers.RepeatedCompositeFieldContainer[HypervolumeSample]
    reproducible: bool
    quarantined: _containers.RepeatedCompositeFieldContainer[QuarantinedVector]
    dispatch: DispatchStats
    restarts: int
    resumed_from_generation: int
    shrinks: _containers.RepeatedCompositeFieldContainer[ShrinkRecord]
    verification: _containers.RepeatedCompositeFieldContainer[Verification]
    verification_quantities: _containers.RepeatedScalarFieldContainer[str]
    fitness_version: int
    refinement: Refinement
    def __init__(self, job_id: _Optional[str] = ..., state: _Optional[_Union[JobState, str]] = ..., wall_time_s: _Optional[float] = ..., evaluations: _Optional[int] = ..., generations: _Optional[int] = ..., hypervolume: _Optional[float] = ..., reference_point: _Optional[_Iterable[float]] = ..., objectives: _Optional[_Iterable[str]] = ..., raw_names: _Optional[_Iterable[str]] = ..., front: _Optional[_Iterable[_Union[Individual, _Mapping]]] = ..., populations: _Optional[_Iterable[_Union[IslandPopulation, _Mapping]]] = ..., spec: _Optional[_Union[JobSpec, _Mapping]] = ..., run_dir: _Optional[str] = ..., message: _Optional[str] = ..., coordinator_time_s: _Optional[float] = ..., migrations: _Optional[_Iterable[_Union[MigrationRecord, _Mapping]]] = ..., hypervolume_history: _Optional[_Iterable[_Union[HypervolumeSample, _Mapping]]] = ..., reproducible: _Optional[bool] = ..., quarantined: _Optional[_Iterable[_Union[QuarantinedVector, _Mapping]]] = ..., dispatch: _Optional[_Union[DispatchStats, _Mapping]] = ..., restarts: _Optional[int] = ..., resumed_from_generation: _Optional[int] = ..., shrinks: _Optional[_Iterable[_Union[ShrinkRecord, _Mapping]]] = ..., verification: _Optional[_Iterable[_Union[Verification, _Mapping]]] = ..., verification_quantities: _Optional[_Iterable[str]] = ..., fitness_version: _Optional[int] = ..., refinement: _Optional[_Union[Refinement, _Mapping]] = ...) -> None: ...

class Reflight(_message.Message):
    __slots__ = ("name", "values", "feasible", "changes", "max_change")
    NAME_FIELD_NUMBER: _ClassVar[int]
    VALUES_FIELD_NUMBER: _ClassVar[int]
    FEASIBLE_FIELD_NUMBER: _ClassVar[int]
    CHANGES_FIELD_NUMBER: _ClassVar[int]
    MAX_CHANGE_FIELD_NUMBER: _ClassVar[int]
    name: str
    values: _containers.RepeatedScalarFieldContainer[float]
    feasible: bool
    changes: _containers.RepeatedScalarFieldContainer[float]
    max_change: float
    def __init__(self, name: _Optional[str] = ..., values: _Optional[_Iterable[float]] = ..., feasible: _Optional[bool] = ..., changes: _Optional[_Iterable[float]] = ..., max_change: _Optional[float] = ...) -> None: ...

class Refinement(_message.Message):
    __slots__ = ("algorithm", "objective", "constraint", "evaluations", "budget", "iterations", "points", "best")
    ALGORITHM_FIELD_NUMBER: _ClassVar[int]
    OBJECTIVE_FIELD_NUMBER: _ClassVar[int]
    CONSTRAINT_FIELD_NUMBER: _ClassVar[int]
    EVALUATIONS_FIELD_NUMBER: _ClassVar[int]
    BUDGET_FIELD_NUMBER: _ClassVar[int]
    ITERATIONS_FIELD_NUMBER: _ClassVar[int]
    POINTS_FIELD_NUMBER: _ClassVar[int]
    BEST_FIELD_NUMBER: _ClassVar[int]
    algorithm: str
    objective: str
    constraint: str
    evaluations: int
    budget: int
    iterations: int
    points: _containers.RepeatedCompositeFieldContainer[RefinedPoint]
    best: int
    def __init__(self, algorithm: _Optional[str] = ..., objective: _Optional[str] = ..., constraint: _Optional[str] = ..., evaluations: _Optional[int] = ..., budget: _Optional[int] = ..., iterations: _Optional[int] = ..., points: _Optional[_Iterable[_Union[RefinedPoint, _Mapping]]] = ..., best: _Optional[int] = ...) -> None: ...

class RefinedPoint(_message.Message):
    __slots__ = ("island", "start_x", "start_raw", "start_objective", "start_constraint", "x", "raw", "objective", "constraint", "feasible", "problem_feasible", "f", "evaluations", "iterations", "improvements", "step", "stopped")
    ISLAND_FIELD_NUMBER: _ClassVar[int]
    START_X_FIELD_NUMBER: _ClassVar[int]
    START_RAW_FIELD_NUMBER: _ClassVar[int]
    START_OBJECTIVE_FIELD_NUMBER: _ClassVar[int]
    START_CONSTRAINT_FIELD_NUMBER: _ClassVar[int]
    X_FIELD_NUMBER: _ClassVar[int]
    RAW_FIELD_NUMBER: _ClassVar[int]
    OBJECTIVE_FIELD_NUMBER: _ClassVar[int]
    CONSTRAINT_FIELD_NUMBER: _ClassVar[int]
    FEASIBLE_FIELD_NUMBER: _ClassVar[int]
    PROBLEM_FEASIBLE_FIELD_NUMBER: _ClassVar[int]
    F_FIELD_NUMBER: _ClassVar[int]
    EVALUATIONS_FIELD_NUMBER: _ClassVar[int]
    ITERATIONS_FIELD_NUMBER: _ClassVar[int]
    IMPROVEMENTS_FIELD_NUMBER: _ClassVar[int]
    STEP_FIELD_NUMBER: _ClassVar[int]
    STOPPED_FIELD_NUMBER: _ClassVar[int]
    island: int
    start_x: _containers.RepeatedScalarFieldContainer[float]
    start_raw: _containers.RepeatedScalarFieldContainer[float]
    start_objective: float
    start_constraint: float
    x: _containers.RepeatedScalarFieldContainer[float]
    raw: _containers.RepeatedScalarFieldContainer[float]
    objective: float
    constraint: float
    feasible: bool
    problem_feasible: bool
    f: _containers.RepeatedScalarFieldContainer[float]
    evaluations: int
    iterations: int
    improvements: int
    step: float
    stopped: str
    def __init__(self, island: _Optional[int] = ..., start_x: _Optional[_Iterable[float]] = ..., start_raw: _Optional[_Iterable[float]] = ..., start_objective: _Optional[float] = ..., start_constraint: _Optional[float] = ..., x: _Optional[_Iterable[float]] = ..., raw: _Optional[_Iterable[float]] = ..., objective: _Optional[float] = ..., constraint: _Optional[float] = ..., feasible: _Optional[bool] = ..., problem_feasible: _Optional[bool] = ..., f: _Optional[_Iterable[float]] = ..., evaluations: _Optional[int] = ..., iterations: _Optional[int] = ..., improvements: _Optional[int] = ..., step: _Optional[float] = ..., stopped: _Optional[str] = ...) -> None: ...

class Verification(_message.Message):
    __slots__ = ("role", "individual", "nominal", "nominal_feasible", "reflights", "max_change", "robust", "verdict")
    ROLE_FIELD_NUMBER: _ClassVar[int]
    INDIVIDUAL_FIELD_NUMBER: _ClassVar[int]
    NOMINAL_FIELD_NUMBER: _ClassVar[int]
    NOMINAL_FEASIBLE_FIELD_NUMBER: _ClassVar[int]
    REFLIGHTS_FIELD_NUMBER: _ClassVar[int]
    MAX_CHANGE_FIELD_NUMBER: _ClassVar[int]
    ROBUST_FIELD_NUMBER: _ClassVar[int]
    VERDICT_FIELD_NUMBER: _ClassVar[int]
    role: str
    individual: Individual
    nominal: _containers.RepeatedScalarFieldContainer[float]
    nominal_feasible: bool
    reflights: _containers.RepeatedCompositeFieldContainer[Reflight]
    max_change: float
    robust: bool
    verdict: str
    def __init__(self, role: _Optional[str] = ..., individual: _Optional[_Union[Individual, _Mapping]] = ..., nominal: _Optional[_Iterable[float]] = ..., nominal_feasible: _Optional[bool] = ..., reflights: _Optional[_Iterable[_Union[Reflight, _Mapping]]] = ..., max_change: _Optional[float] = ..., robust: _Optional[bool] = ..., verdict: _Optional[str] = ...) -> None: ...

class SubmitJobRequest(_message.Message):
    __slots__ = ("spec", "client_job_id")
    SPEC_FIELD_NUMBER: _ClassVar[int]
    CLIENT_JOB_ID_FIELD_NUMBER: _ClassVar[int]
    spec: JobSpec
    client_job_id: str
    def __init__(self, spec: _Optional[_Union[JobSpec, _Mapping]] = ..., client_job_id: _Optional[str] = ...) -> None: ...

class SubmitJobResponse(_message.Message):
    __slots__ = ("job_id",)
    JOB_ID_FIELD_NUMBER: _ClassVar[int]
    job_id: str
    def __init__(self, job_id: _Optional[str] = ...) -> None: ...

class JobId(_message.Message):
    __slots__ = ("job_id",)
    JOB_ID_FIELD_NUMBER: _ClassVar[int]
    job_id: str
    def __init__(self, job_id: _Optional[str] = ...) -> None: ...

class GetJobResponse(_message.Message):
    __slots__ = ("summary", "spec", "last_event")
    SUMMARY_FIELD_NUMBER: _ClassVar[int]
    SPEC_FIELD_NUMBER: _ClassVar[int]
    LAST_EVENT_FIELD_NUMBER: _ClassVar[int]
    summary: JobSummary
    spec: JobSpec
    last_event: ProgressEvent
    def __init__(self, summary: _Optional[_Union[JobSummary, _Mapping]] = ..., spec: _Optional[_Union[JobSpec, _Mapping]] = ..., last_event: _Optional[_Union[ProgressEvent, _Mapping]] = ...) -> None: ...

class ListJobsRequest(_message.Message):
    __slots__ = ()
    def __init__(self) -> None: ...

class ListJobsResponse(_message.Message):
    __slots__ = ("jobs",)
    JOBS_FIELD_NUMBER: _ClassVar[int]
    jobs: _containers.RepeatedCompositeFieldContainer[JobSummary]
    def __init__(self, jobs: _Optional[_Iterable[_Union[JobSummary, _Mapping]]] = ...) -> None: ...

class CancelJobResponse(_message.Message):
    __slots__ = ("state",)
    STATE_FIELD_NUMBER: _ClassVar[int]
    state: JobState
    def __init__(self, state: _Optional[_Union[JobState, str]] = ...) -> None: ...

class RegisterWorkerRequest(_message.Message):
    __slots__ = ("address", "threads")
    ADDRESS_FIELD_NUMBER: _ClassVar[int]
    THREADS_FIELD_NUMBER: _ClassVar[int]
    address: str
    threads: int
    def __init__(self, address: _Optional[str] = ..., threads: _Optional[int] = ...) -> None: ...

class RegisterWorkerResponse(_message.Message):
    __slots__ = ("lease_s",)
    LEASE_S_FIELD_NUMBER: _ClassVar[int]
    lease_s: float
    def __init__(self, lease_s: _Optional[float] = ...) -> None: ...

class RenewLeaseRequest(_message.Message):
    __slots__ = ("address",)
    ADDRESS_FIELD_NUMBER: _ClassVar[int]
    address: str
    def __init__(self, address: _Optional[str] = ...) -> None: ...

class RenewLeaseResponse(_message.Message):
    __slots__ = ("lease_s", "known")
    LEASE_S_FIELD_NUMBER: _ClassVar[int]
    KNOWN_FIELD_NUMBER: _ClassVar[int]
    lease_s: float
    known: bool
    def __init__(self, lease_s: _Optional[float] = ..., known: _Optional[bool] = ...) -> None: ...

class DeregisterWorkerRequest(_message.Message):
    __slots__ = ("address",)
    ADDRESS_FIELD_NUMBER: _ClassVar[int]
    address: str
    def __init__(self, address: _Optional[str] = ...) -> None: ...

class DeregisterWorkerResponse(_message.Message):
    __slots__ = ()
    def __init__(self) -> None: ...

class ListWorkersRequest(_message.Message):
    __slots__ = ()
    def __init__(self) -> None: ...

class WorkerInfo(_message.Message):
    __slots__ = ("address", "threads", "origin", "healthy", "evaluations", "failures", "rejected", "in_flight")
    ADDRESS_FIELD_NUMBER: _ClassVar[int]
    THREADS_FIELD_NUMBER: _ClassVar[int]
    ORIGIN_FIELD_NUMBER: _ClassVar[int]
    HEALTHY_FIELD_NUMBER: _ClassVar[int]
    EVALUATIONS_FIELD_NUMBER: _ClassVar[int]
    FAILURES_FIELD_NUMBER: _ClassVar[int]
    REJECTED_FIELD_NUMBER: _ClassVar[int]
    IN_FLIGHT_FIELD_NUMBER: _ClassVar[int]
    address: str
    threads: int
    origin: str
    healthy: bool
    evaluations: int
    failures: int
    rejected: int
    in_flight: int
    def __init__(self, address: _Optional[str] = ..., threads: _Optional[int] = ..., origin: _Optional[str] = ..., healthy: _Optional[bool] = ..., evaluations: _Optional[int] = ..., failures: _Optional[int] = ..., rejected: _Optional[int] = ..., in_flight: _Optional[int] = ...) -> None: ...

class ListWorkersResponse(_message.Message):
    __slots__ = ("workers",)
    WORKERS_FIELD_NUMBER: _ClassVar[int]
    workers: _containers.RepeatedCompositeFieldContainer[WorkerInfo]
    def __init__(self, workers: _Optional[_Iterable[_Union[WorkerInfo, _Mapping]]] = ...) -> None: ...
