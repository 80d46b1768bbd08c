//! Bounds-shrinking stages (thesis approach 4, Eq 5.49 and Tables 7.9-7.10) and job checkpoints
//! (issue 7, "Coordinator restart"), in process: the shrunk box, the centre rule, the restart of
//! every island inside the box, determinism; a checkpoint written mid-run and restored continues
//! bit for bit; checkpoints of another format version or spec are refused; the size and write
//! time of an ascent-job checkpoint (population 100) are printed.

#[path = "../../tests/src/specs.rs"]
mod specs;

use ascent_coordinator::algo::Individual;
use ascent_coordinator::archipelago::{
    apply_shrink, key, run_in_process, shrink_centre, shrunk_bounds, switch_stage, tell_raw,
    IslandRun, Migrator, Run,
};
use ascent_coordinator::archipelago::{IslandState, ShrinkRecord};
use ascent_coordinator::checkpoint::{self, Checkpoint, CheckpointError};
use ascent_coordinator::objective::compose_all;
use ascent_coordinator::problem::build_problem;
use ascent_coordinator::spec::{from_toml, JobSpec, Shrink, ShrinkMode, ValidJob};
use ascent_shared::Bounds;

/// ZDT1 (30 variables in [0, 1]) on a ring of an NSGA-II, an NSGA-II-tabu and a MOEA/D island
/// with best-kill migration (so that refills are pending at barriers), and optionally a second
/// stage at generation 4 with a bounds shrink.
fn zdt1_job(shrink: &str, generations: u32) -> JobSpec {
    from_toml(&specs::zdt1_toml(
        "seed = 77",
        0,
        &[("nsga2", 20), ("nsga2-tabu", 16), ("moead", 21)],
        &format!(
            r#"
            [archipelago]
            topology = "ring"
            migration = {{ interval = 2, migrants = 2, selection = "best-kill", replacement = "fair" }}
            [[stages]]
            start_generation = 0
            objectives = ["f1", "f2"]
            [[stages]]
            start_generation = 4
            objectives = ["f2", "f1"]
            {shrink}
            "#
        ),
        generations,
    ))
    .expect("test spec")
}

type Eval = Box<dyn FnMut(&[Vec<f64>]) -> Vec<(Vec<f64>, bool)>>;

fn evaluator(spec: &JobSpec) -> Eval {
    let problem = build_problem(&spec.problem).expect("problem");
    Box::new(move |xs: &[Vec<f64>]| {
        xs.iter()
            .map(|x| {
                let e = problem.evaluate(x).expect("evaluation");
                (e.raw, e.feasible)
            })
            .collect()
    })
}

/// The run state the job loop keeps between generations.
struct State {
    islands: Vec<IslandRun>,
    migrator: Migrator,
    stage: usize,
    migrations: Vec<ascent_coordinator::archipelago::MigrationRecord>,
}

fn step(isl: &mut IslandRun, valid: &ValidJob, stage: usize, eval: &mut Eval) {
    let xs = isl.algo.ask();
    let out = eval(&xs);
    tell_raw(isl, xs, out, &valid.stages[stage].exprs).expect("tell");
}

/// Drives `run` (the job loop's [`Run`]) to the boundary after generation `to`.
fn drive(
    run: &mut Run,
    to: u64,
    eval: &mut Eval,
    migrations: &mut Vec<ascent_coordinator::archipelago::MigrationRecord>,
) {
    while !run.started() || run.completed() < to {
        let asks = run.ask().expect("a round");
        let xs: Vec<Vec<f64>> = asks.vectors().cloned().collect();
        let out = eval(&xs);
        if let Some(b) = run.tell(asks, out).expect("tell") {
            migrations.extend(b.migrations);
        }
    }
}

/// The initial populations, through the job loop's [`Run`].
fn start(valid: &ValidJob, eval: &mut Eval) -> State {
    let mut run = Run::new(valid.plan()).expect("run");
    let mut migrations = vec![];
    drive(&mut run, 0, eval, &mut migrations);
    let (islands, migrator, stage) = run.into_parts();
    State {
        islands,
        migrator,
        stage,
        migrations,
    }
}

/// Generations `from + 1 ..= to`, through the job loop's [`Run`] resumed at `from`.
fn advance(st: &mut State, valid: &ValidJob, from: u64, to: u64, eval: &mut Eval) {
    let islands = std::mem::take(&mut st.islands);
    let migrator = Migrator::new(valid.archipelago.clone(), valid.spec.seed);
    let migrator = std::mem::replace(&mut st.migrator, migrator);
    let mut run = Run::resume(valid.plan(), islands, migrator, st.stage, from);
    drive(&mut run, to, eval, &mut st.migrations);
    let (islands, migrator, stage) = run.into_parts();
    st.islands = islands;
    st.migrator = migrator;
    st.stage = stage;
}

/// Every island's population, archive and raw map as bits.
fn bits(islands: &[IslandRun]) -> Vec<Vec<u64>> {
    islands
        .iter()
        .map(|isl| {
            let mut v: Vec<u64> = isl
                .algo
                .population()
                .iter()
                .chain(isl.algo.archive())
                .flat_map(|i| i.x.iter().chain(&i.f).map(|x| x.to_bits()))
                .collect();
            let mut raw: Vec<(Vec<u64>, Vec<u64>, bool)> = isl
                .raw
                .iter()
                .map(|(k, (r, f))| (k.clone(), r.iter().map(|x| x.to_bits()).collect(), *f))
                .collect();
            raw.sort();
            for (k, r, f) in raw {
                v.extend(k);
                v.extend(r);
                v.push(u64::from(f));
            }
            v
        })
        .collect()
}

fn inside(b: &Bounds, x: &[f64]) -> bool {
    x.iter()
        .zip(b.lower.iter().zip(&b.upper))
        .all(|(v, (lo, hi))| lo <= v && v <= hi)
}

/// Eq 5.49 (lb/ub = x -/+ C x, C|x| for negative x) with the documented fallback for x = 0, and
/// Table 7.10's domain as a fraction of the initial range; both clipped to the problem bounds.
/// Hand-computed values, tolerance 1e-15.
#[test]
fn shrunk_bounds_follow_eq_5_49_and_table_7_10() {
    let b0 = Bounds {
        lower: vec![-2.0, 0.0, 0.0],
        upper: vec![2.0, 1.0, 1.0],
    };
    let x = [-1.0, 0.0, 0.995];
    let v = shrunk_bounds(
        &x,
        &b0,
        Shrink {
            c: 0.01,
            mode: ShrinkMode::Value,
        },
    );
    let want_lo = [-1.01, 0.0, 0.995 - 0.00995];
    let want_hi = [-0.99, 0.01, 1.0];
    for j in 0..3 {
        assert!((v.lower[j] - want_lo[j]).abs() < 1e-15, "{v:?}");
        assert!((v.upper[j] - want_hi[j]).abs() < 1e-15, "{v:?}");
    }
    // Table 7.10, domain +-1 % of the initial range.
    let r = shrunk_bounds(
        &x,
        &b0,
        Shrink {
            c: 0.01,
            mode: ShrinkMode::Range,
        },
    );
    let want_lo = [-1.04, 0.0, 0.985];
    let want_hi = [-0.96, 0.01, 1.0];
    for j in 0..3 {
        assert!((r.lower[j] - want_lo[j]).abs() < 1e-15, "{r:?}");
        assert!((r.upper[j] - want_hi[j]).abs() < 1e-15, "{r:?}");
    }
}

/// The stage-1 shrink of the ZDT1 ring: the centre is the documented member (feasible first,
/// then lexicographic on the previous stage's objectives, first met on ties), every island
/// restarts inside the shrunk box with the centre in its population, and every vector asked
/// from then on lies in the box.
#[test]
fn shrink_stage_restarts_every_island_inside_the_box_around_the_centre() {
    let spec = zdt1_job("shrink_bounds = 0.05", 8);
    let valid = spec.validate().expect("valid");
    let mut eval = evaluator(&spec);
    let mut st = start(&valid, &mut eval);
    advance(&mut st, &valid, 0, 3, &mut eval);
    // The centre by brute force over population and archive of every island.
    let mut best: Option<(Vec<f64>, bool, Vec<f64>)> = None;
    for isl in &st.islands {
        for ind in isl.algo.population().iter().chain(isl.algo.archive()) {
            let (raw, feas) = isl.lookup(&ind.x).expect("raw").clone();
            let f = compose_all(&valid.stages[0].exprs, &raw);
            let better = match &best {
                None => true,
                Some((_, bf, bfit)) => (feas && !bf) || (feas == *bf && f < *bfit),
            };
            if better {
                best = Some((ind.x.clone(), feas, f));
            }
        }
    }
    let (want_x, _, _) = best.expect("members");
    let (_, cx, _, _) = shrink_centre(&st.islands, &valid.stages[0].exprs).expect("centre");
    assert_eq!(cx, want_x, "centre rule");

    // Generation 4 starts stage 1 with the shrink.
    for isl in st.islands.iter_mut() {
        while isl.algo.generation() < 4 {
            step(isl, &valid, 0, &mut eval);
        }
    }
    let (ci, cx, craw2, cfeas) =
        shrink_centre(&st.islands, &valid.stages[0].exprs).expect("centre");
    switch_stage(&mut st.islands, &valid.stages[1].exprs).expect("switch");
    let sh = apply_shrink(&mut st.islands, &valid.stages, &valid.info.bounds, 0, 1, 4)
        .expect("shrink")
        .expect("stage 1 shrinks");
    let msg = &sh.message;
    assert!(msg.contains("centre x = "), "{msg}");
    let b = shrunk_bounds(
        &cx,
        &valid.info.bounds,
        Shrink {
            c: 0.05,
            mode: ShrinkMode::Value,
        },
    );
    // The record (JobResult.shrinks) names the same centre, its raw vector and the box.
    assert_eq!(sh.record.stage, 1);
    assert_eq!(sh.record.generation, 4);
    assert_eq!(sh.record.island, ci);
    assert_eq!(sh.record.x, cx);
    assert_eq!(sh.record.raw, craw2);
    assert_eq!(sh.record.feasible, cfeas);
    assert_eq!(sh.record.lower, b.lower);
    assert_eq!(sh.record.upper, b.upper);
    let centre = Individual {
        x: cx.clone(),
        f: compose_all(&valid.stages[1].exprs, &craw2),
    };
    for (i, isl) in st.islands.iter_mut().enumerate() {
        assert_eq!(isl.algo.bounds(), &b, "island {i} bounds");
        assert_eq!(
            isl.algo.population()[0],
            centre,
            "island {i} keeps the centre"
        );
        assert!(
            isl.algo.archive().len() <= 1,
            "island {i}: archive restarted"
        );
        let xs = isl.algo.ask();
        assert_eq!(xs.len(), isl.algo.population().len() - 1, "island {i}");
        assert!(
            xs.iter().all(|x| inside(&b, x)),
            "island {i}: refill outside"
        );
        let out = eval(&xs);
        tell_raw(isl, xs, out, &valid.stages[1].exprs).expect("tell");
        assert!(
            isl.algo.population().iter().any(|m| m.x == cx),
            "island {i}: centre kept"
        );
        assert!(isl.lookup(&cx).is_some(), "island {i}: centre's raw vector");
    }
    // Later generations (with migration) stay inside the box: the job loop's Run, resumed in
    // stage 1 at the boundary after generation 4, to the end (generation 8).
    let islands = std::mem::take(&mut st.islands);
    let mut run = Run::resume(valid.plan(), islands, st.migrator.clone(), 1, 4);
    let mut migrations = 0;
    while let Some(asks) = run.ask() {
        let g = asks.generation;
        assert!(asks.vectors().all(|x| inside(&b, x)), "generation {g}");
        let xs: Vec<Vec<f64>> = asks.vectors().cloned().collect();
        let out = eval(&xs);
        if let Some(bd) = run.tell(asks, out).expect("tell") {
            migrations += bd.migrations.len();
        }
    }
    assert_eq!(run.completed(), 8);
    assert!(migrations > 0, "the barrier at generation 6 migrated");
    for isl in run.islands() {
        assert!(isl.algo.population().iter().all(|m| inside(&b, &m.x)));
    }
}

/// With no feasible member the centre is the least-violating one: the smallest sum of the
/// positive parts of the previous stage's objectives, not the lexicographic minimum. The
/// situation of thesis approach 4 on our CN3.6 seed-1 stage 0 (`docs/results/standard/runs/
/// CN3.6-3176319168`, no feasible member): the member with the lowest f[1] (-0.0167, an energy
/// overshoot) violates the constraints by f[2] = 9.78, the least-violating one has f[1] =
/// -0.0032 and f[2] = 0.235; the thesis centres on a feasible solution (Sol1, Table 7.9:
/// f[1] = -0.00007, f[2] = 0).
#[test]
fn shrink_centre_without_a_feasible_member_is_the_least_violating() {
    let spec = zdt1_job("shrink_bounds = 0.05", 8);
    let valid = spec.validate().expect("valid");
    let mut eval = evaluator(&spec);
    let mut st = start(&valid, &mut eval);
    // Every member's raw vector replaced: all infeasible, objectives [f1, f2] = raw.
    let members = |islands: &[IslandRun]| -> Vec<(usize, Vec<f64>)> {
        let mut v = Vec::new();
        for (i, isl) in islands.iter().enumerate() {
            for ind in isl.algo.population().iter().chain(isl.algo.archive()) {
                v.push((i, ind.x.clone()));
            }
        }
        v
    };
    let all = members(&st.islands);
    assert!(all.len() >= 5, "{} members", all.len());
    let planted = [
        (0, vec![-0.016744771545901226, 9.776758853557617]), // lowest f1, large violation
        (3, vec![0.0005, 0.3]),                              // sum 0.3005
        (2, vec![-0.003239833436206191, 0.23546387374201985]), // sum 0.235: the centre
        (4, vec![f64::NAN, 0.0]),                            // NaN counts as infinite
    ];
    let set = |st: &mut State, k: usize, raw: Vec<f64>, feasible: bool| {
        let (i, x) = &all[k];
        st.islands[*i].raw.insert(key(x), (raw, feasible));
    };
    for k in 0..all.len() {
        set(&mut st, k, vec![0.5, 5.0], false);
    }
    for (k, raw) in &planted {
        set(&mut st, *k, raw.clone(), false);
    }
    let (_, cx, craw, feasible) =
        shrink_centre(&st.islands, &valid.stages[0].exprs).expect("centre");
    assert!(!feasible);
    assert_eq!(cx, all[2].1, "least-violating member, raw {craw:?}");
    assert_eq!(craw, planted[2].1);
    // A tie on the violation goes to the lexicographic order: [-0.1, 0.235] beats [-0.0032, 0.235].
    set(&mut st, 1, vec![-0.1, 0.23546387374201985], false);
    let (_, cx, _, _) = shrink_centre(&st.islands, &valid.stages[0].exprs).expect("centre");
    assert_eq!(cx, all[1].1, "tie broken by the lowest f1");
    // Any feasible member wins, however large its objectives.
    set(&mut st, 5 % all.len(), vec![0.9, 0.9], true);
    let (_, cx, _, feasible) = shrink_centre(&st.islands, &valid.stages[0].exprs).expect("centre");
    assert!(feasible);
    assert_eq!(cx, all[5 % all.len()].1, "feasible first");
    let sh = apply_shrink(&mut st.islands, &valid.stages, &valid.info.bounds, 0, 1, 4)
        .expect("shrink")
        .expect("stage 1 shrinks");
    assert!(
        sh.message.contains("best feasible member"),
        "{}",
        sh.message
    );
    assert!(sh.record.feasible);
    assert_eq!(sh.record.x, cx);
}

/// `run_in_process` with a shrink stage: the same seed gives the same bits; every final member
/// lies in the shrunk box; a different C gives another box.
#[test]
fn shrink_runs_are_reproducible() {
    let run = |c: &str| {
        let spec = zdt1_job(c, 8);
        let valid = spec.validate().expect("valid");
        let mut eval = evaluator(&spec);
        run_in_process(valid.plan(), &mut |xs| eval(xs)).expect("run")
    };
    let a = run("shrink_bounds = 0.05");
    let b = run("shrink_bounds = 0.05");
    assert_eq!(bits(&a.islands), bits(&b.islands));
    assert_eq!(a.migrations, b.migrations);
    let bx = a.islands[0].algo.bounds().clone();
    assert_ne!(bx.lower, vec![0.0; 30], "the bounds shrank");
    for isl in &a.islands {
        assert_eq!(isl.algo.bounds(), &bx, "one box for every island");
        assert!(isl.algo.population().iter().all(|m| inside(&bx, &m.x)));
    }
    let c = run("shrink_bounds = 0.01\nshrink_mode = \"range\"");
    let w = |b: &Bounds| b.upper[0] - b.lower[0];
    assert!(w(c.islands[0].algo.bounds()) <= 0.02 + 1e-15);
}

fn checkpoint_of(st: &State, spec: &JobSpec, generation: u64) -> Checkpoint {
    Checkpoint {
        format_version: checkpoint::FORMAT_VERSION,
        spec_hash: checkpoint::spec_hash(spec),
        job_id: "job-test".into(),
        generation,
        stage: st.stage,
        evaluations: 0,
        failed_evaluations: 0,
        wall_time_s: 0.0,
        dispatch_time_s: 0.0,
        restarts: 0,
        reference: vec![1.5, 2.5],
        islands: st.islands.iter().map(IslandState::of).collect(),
        migrator: st.migrator.state(),
        migrations: st.migrations.clone(),
        hypervolume_history: vec![],
        quarantined: vec![],
        shrinks: vec![],
        refine: None,
    }
}

fn restore(bytes: &[u8], spec: &JobSpec, valid: &ValidJob) -> State {
    let ck = Checkpoint::parse(bytes, "test", &checkpoint::spec_hash(spec)).expect("parse");
    let run = ck.restore_run(valid.plan(), "test").expect("restore");
    assert_eq!((run.completed(), run.stage()), (ck.generation, ck.stage));
    let (islands, migrator, _) = run.into_parts();
    State {
        islands,
        migrator,
        stage: ck.stage,
        migrations: ck.migrations,
    }
}

/// A checkpoint written after generation 2 (before the shrink stage), one after generation 4
/// (the shrink done, best-kill refills pending) and one after generation 7 (inside the shrunk
/// box), serialised to bytes and restored,
/// continue to generation 10 with the same bits as the uninterrupted run: populations, archives,
/// raw vectors, migration log.
#[test]
fn restored_checkpoint_continues_bit_for_bit() {
    let spec = zdt1_job("shrink_bounds = 0.05", 10);
    let valid = spec.validate().expect("valid");
    let mut eval = evaluator(&spec);
    let mut clean = start(&valid, &mut eval);
    advance(&mut clean, &valid, 0, 10, &mut eval);
    for at in [2u64, 4, 7] {
        let mut run = start(&valid, &mut eval);
        advance(&mut run, &valid, 0, at, &mut eval);
        let bytes = checkpoint_of(&run, &spec, at).to_bytes();
        drop(run);
        let mut resumed = restore(&bytes, &spec, &valid);
        advance(&mut resumed, &valid, at, 10, &mut eval);
        assert_eq!(
            bits(&resumed.islands),
            bits(&clean.islands),
            "resumed at {at}"
        );
        assert_eq!(resumed.migrations, clean.migrations, "resumed at {at}");
        for (a, b) in resumed.islands.iter().zip(&clean.islands) {
            assert_eq!(
                a.algo.state(),
                b.algo.state(),
                "full state, resumed at {at}"
            );
        }
    }
}

/// A checkpoint of another format version, of another spec, or truncated is refused with a
/// message naming the reason; a missing version counts as another version.
#[test]
fn foreign_checkpoints_are_refused() {
    let spec = zdt1_job("", 4);
    let valid = spec.validate().expect("valid");
    let mut eval = evaluator(&spec);
    let mut st = start(&valid, &mut eval);
    advance(&mut st, &valid, 0, 1, &mut eval);
    let ck = checkpoint_of(&st, &spec, 1);
    let hash = checkpoint::spec_hash(&spec);
    let mut v: serde_json::Value = serde_json::from_slice(&ck.to_bytes()).expect("json");
    v["format_version"] = serde_json::json!(checkpoint::FORMAT_VERSION + 1);
    let e = Checkpoint::parse(&serde_json::to_vec(&v).expect("bytes"), "ck", &hash).unwrap_err();
    assert!(matches!(e, CheckpointError::Version { .. }), "{e}");
    assert!(
        e.to_string().contains(&format!(
            "format version {} is not this coordinator's version {}",
            checkpoint::FORMAT_VERSION + 1,
            checkpoint::FORMAT_VERSION
        )),
        "{e}"
    );
    v.as_object_mut().expect("object").remove("format_version");
    let e = Checkpoint::parse(&serde_json::to_vec(&v).expect("bytes"), "ck", &hash).unwrap_err();
    assert!(matches!(e, CheckpointError::Version { .. }), "{e}");
    let mut other = spec.clone();
    other.seed += 1;
    let e = Checkpoint::parse(&ck.to_bytes(), "ck", &checkpoint::spec_hash(&other)).unwrap_err();
    assert!(matches!(e, CheckpointError::SpecHash { .. }), "{e}");
    let bytes = ck.to_bytes();
    let e = Checkpoint::parse(&bytes[..bytes.len() / 2], "ck", &hash).unwrap_err();
    assert!(matches!(e, CheckpointError::Parse { .. }), "{e}");
    // A checkpoint of a spec with a different island layout does not fit.
    let two = from_toml(&specs::zdt1_toml("seed = 77", 0, &[("nsga2", 20)], "", 4)).expect("spec");
    let e = match ck.restore_run(two.validate().expect("valid").plan(), "ck") {
        Err(e) => e,
        Ok(_) => panic!("a checkpoint of another island layout was accepted"),
    };
    assert!(matches!(e, CheckpointError::Invalid { .. }), "{e}");
    // The hash is a function of the spec.
    assert_eq!(hash, checkpoint::spec_hash(&spec.clone()));
    assert_eq!(hash.len(), 64);
}

/// Raw vectors are stored as bits: any value, including non-finite ones, round-trips.
#[test]
fn raw_vectors_round_trip_as_bits() {
    let spec = zdt1_job("", 4);
    let valid = spec.validate().expect("valid");
    let mut eval = evaluator(&spec);
    let mut st = start(&valid, &mut eval);
    let x = st.islands[0].algo.population()[0].x.clone();
    st.islands[0]
        .raw
        .insert(key(&x), (vec![f64::INFINITY, -0.0, 1e-310], false));
    let bytes = checkpoint_of(&st, &spec, 0).to_bytes();
    let back = restore(&bytes, &spec, &valid);
    let (r, f) = back.islands[0].lookup(&x).expect("raw").clone();
    assert!(!f);
    assert_eq!(
        r.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        [f64::INFINITY, -0.0, 1e-310]
            .iter()
            .map(|v| v.to_bits())
            .collect::<Vec<_>>()
    );
}

/// The shrink records of a checkpoint (JobResult.shrinks after a resume) round-trip: the
/// centre's raw vector as bits (NaN and infinities included); a checkpoint written before the
/// field existed (no `shrinks` key) reads as having none instead of being refused.
#[test]
fn shrink_records_round_trip_through_a_checkpoint() {
    let spec = zdt1_job("shrink_bounds = 0.05", 4);
    let valid = spec.validate().expect("valid");
    let mut eval = evaluator(&spec);
    let st = start(&valid, &mut eval);
    let rec = ShrinkRecord {
        stage: 1,
        generation: 4,
        island: 2,
        x: vec![0.25; 30],
        raw: vec![f64::NAN, f64::NEG_INFINITY, -0.0032398334362061914],
        feasible: false,
        lower: vec![0.2375; 30],
        upper: vec![0.2625; 30],
    };
    let mut ck = checkpoint_of(&st, &spec, 0);
    ck.shrinks = vec![rec.clone()];
    let hash = checkpoint::spec_hash(&spec);
    let back = Checkpoint::parse(&ck.to_bytes(), "ck", &hash).expect("parse");
    assert_eq!(back.shrinks.len(), 1);
    let got = checkpoint::shrink_to_pb(&back.shrinks[0]);
    // The protobuf form converts back to the same record (raw as bits).
    let again = checkpoint::shrink_from_pb(&got);
    assert_eq!(
        (again.stage, again.generation, again.island, again.feasible),
        (1, 4, 2, false)
    );
    assert_eq!(
        again.raw.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        rec.raw.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
    let b = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(b(&got.raw), b(&rec.raw));
    assert_eq!(
        (got.stage, got.generation, got.island, got.feasible),
        (1, 4, 2, false)
    );
    assert_eq!(
        (&got.x, &got.lower, &got.upper),
        (&rec.x, &rec.lower, &rec.upper)
    );
    let mut v: serde_json::Value = serde_json::from_slice(&ck.to_bytes()).expect("json");
    v.as_object_mut().expect("object").remove("shrinks");
    let old = Checkpoint::parse(&serde_json::to_vec(&v).expect("bytes"), "ck", &hash)
        .expect("a checkpoint without shrinks parses");
    assert!(old.shrinks.is_empty());
}

/// The ascent job of the checkpoint tests below: one NSGA-II island of population 100 on the
/// standard acceleration problem, 2 generations.
fn ascent_job() -> JobSpec {
    from_toml(
        r#"
        seed = 3176319168
        [problem.ascent]
        phase = "acceleration"
        parameter_set = "alpha-phi"
        nodes = 4
        [[archipelago.islands]]
        algorithm = "nsga2"
        population = 100
        [[stages]]
        start_generation = 0
        objectives = ["c_E+p_Emon", "p_q+p_qdot+p_na+p_nf"]
        [stop]
        generations = 2
        "#,
    )
    .expect("spec")
}

/// The checkpoint of an ascent job after its initial population and one generation (200
/// trajectories), written atomically and read back, restores bit for bit.
#[test]
fn ascent_checkpoint_round_trips() {
    let spec = ascent_job();
    let valid = spec.validate().expect("valid");
    let mut eval = evaluator(&spec);
    let mut st = start(&valid, &mut eval);
    advance(&mut st, &valid, 0, 1, &mut eval);
    let dir = std::env::temp_dir().join(format!("ascent-ck-round-trip-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let bytes = checkpoint_of(&st, &spec, 1).to_bytes();
    ascent_coordinator::rundir::write_atomic(&dir, checkpoint::FILE_NAME, &bytes).expect("write");
    let read = std::fs::read(dir.join(checkpoint::FILE_NAME)).expect("read");
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(read, bytes);
    let back = restore(&read, &spec, &valid);
    assert_eq!(bits(&back.islands), bits(&st.islands));
}

/// A timing benchmark, not a test (run it with `cargo test --release -p ascent-coordinator
/// --test shrink_checkpoint -- --ignored --nocapture bench_`): size and write time (serialise +
/// temp file + fsync + rename + directory fsync) of the checkpoint of [`ascent_job`] after its
/// initial population and one generation. Prints the figures; asserts only that the last
/// checkpoint written round-trips.
#[test]
#[ignore = "timing benchmark: prints checkpoint size and write time; run with --ignored --nocapture"]
fn bench_ascent_checkpoint_size_and_time() {
    let spec = ascent_job();
    let valid = spec.validate().expect("valid");
    let mut eval = evaluator(&spec);
    let mut st = start(&valid, &mut eval);
    advance(&mut st, &valid, 0, 1, &mut eval);
    let dir = std::env::temp_dir().join(format!("ascent-ck-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let n = 20;
    let t0 = std::time::Instant::now();
    let mut size = 0;
    for _ in 0..n {
        let bytes = checkpoint_of(&st, &spec, 1).to_bytes();
        size = bytes.len();
        ascent_coordinator::rundir::write_atomic(&dir, checkpoint::FILE_NAME, &bytes)
            .expect("write");
    }
    let per = t0.elapsed().as_secs_f64() / f64::from(n);
    let t1 = std::time::Instant::now();
    for _ in 0..n {
        size = checkpoint_of(&st, &spec, 1).to_bytes().len();
    }
    let ser = t1.elapsed().as_secs_f64() / f64::from(n);
    let bytes = std::fs::read(dir.join(checkpoint::FILE_NAME)).expect("read");
    let _ = std::fs::remove_dir_all(&dir);
    println!(
        "ascent checkpoint (1 island, population 100, {} raw values per vector): {:.1} kB, {:.2} ms per checkpoint (serialise + write + fsync + rename), of which {:.2} ms serialising; mean of {n}",
        valid.info.raw_names.len(),
        size as f64 / 1e3,
        per * 1e3,
        ser * 1e3
    );
    let back = restore(&bytes, &spec, &valid);
    assert_eq!(bits(&back.islands), bits(&st.islands));
}
