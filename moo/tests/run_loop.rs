//! The archipelago's one generation loop, `Run` (issue #26): its ask/tell protocol and the order
//! of a boundary, on ZDT1 (Zitzler, Deb and Thiele 2000) with two NSGA-II islands on a ring,
//! migration every 2 generations, and a second stage with a bounds shrink at generation 3.

use ascent_moo::algo::{AlgorithmSpec, MigrationRate, ReplacementPolicy, SelectionPolicy};
use ascent_moo::archipelago::{
    island_seed, topology_edges, ArchConfig, IslandPlan, MigrantHandling, MigrationConfig,
    MigrationType, Shrink, ShrinkMode, Stage, Topology,
};
use ascent_moo::objective::ObjectiveExpr;
use ascent_moo::run::{run_in_process, Plan, Run, RunError};
use ascent_shared::benchmarks::{Benchmark, BenchmarkKind};
use ascent_shared::Problem;

fn plan(generations: u64) -> Plan {
    let zdt1 = Benchmark::new(BenchmarkKind::Zdt1);
    let spec: AlgorithmSpec = serde_json::from_str(r#"{"algorithm": "nsga2"}"#).unwrap();
    let seed = 11;
    let names: Vec<String> = vec!["f1".into(), "f2".into()];
    let expr = |k: usize| -> ObjectiveExpr {
        ascent_moo::objective::parse(&names[k], &names).expect("objective")
    };
    Plan {
        islands: (0..2)
            .map(|i| IslandPlan {
                algorithm: spec.clone(),
                population: 8,
                seed: island_seed(seed, i),
            })
            .collect(),
        bounds: zdt1.bounds().clone(),
        stages: vec![
            Stage {
                start_generation: 0,
                names: vec!["f1".into(), "f2".into()],
                exprs: vec![expr(0), expr(1)],
                migration: None,
                shrink: None,
            },
            Stage {
                start_generation: 3,
                names: vec!["f2".into(), "f1".into()],
                exprs: vec![expr(1), expr(0)],
                migration: None,
                shrink: Some(Shrink {
                    c: 0.1,
                    mode: ShrinkMode::Range,
                }),
            },
        ],
        archipelago: ArchConfig {
            n_islands: 2,
            edges: topology_edges(Topology::Ring, 2, &[]),
            migration: Some(MigrationConfig {
                interval: 2,
                rate: MigrationRate::Count(2),
                selection: SelectionPolicy::Best,
                replacement: ReplacementPolicy::Worst,
                kind: MigrationType::P2p,
                handling: MigrantHandling::Preserve,
            }),
            asynchronous: false,
        },
        seed,
        generations,
    }
}

fn evaluate(xs: &[Vec<f64>]) -> Vec<(Vec<f64>, bool)> {
    let zdt1 = Benchmark::new(BenchmarkKind::Zdt1);
    xs.iter()
        .map(|x| (zdt1.fitness(x).expect("in bounds"), true))
        .collect()
}

fn bits(islands: &[ascent_moo::archipelago::IslandRun]) -> Vec<u64> {
    islands
        .iter()
        .flat_map(|i| i.algo.population().to_vec())
        .flat_map(|ind| ind.x.into_iter().chain(ind.f))
        .map(f64::to_bits)
        .collect()
}

/// Asking twice before telling gives the same round; a tell with the wrong number of outcomes,
/// or with no round asked, is refused with a message and leaves the run usable.
#[test]
fn ask_is_idempotent_and_a_wrong_tell_is_refused() {
    let mut run = Run::new(plan(2)).unwrap();
    assert!(!run.started());
    let a = run.ask().unwrap();
    let b = run.ask().unwrap();
    assert_eq!(a, b);
    assert_eq!(a.generation, 0);
    assert_eq!(a.batches.len(), 2);
    assert_eq!(a.len(), 16, "two populations of 8");
    let mut out = evaluate(&a.vectors().cloned().collect::<Vec<_>>());
    out.pop();
    let e = run.tell(a.clone(), out).unwrap_err();
    assert!(
        matches!(&e, RunError::Protocol(m) if m.contains("15 outcomes for 16")),
        "{e}"
    );
    let out = evaluate(&a.vectors().cloned().collect::<Vec<_>>());
    let boundary = run
        .tell(a, out)
        .unwrap()
        .expect("the initial populations end a boundary");
    assert_eq!(boundary.generation, 0);
    let e = run
        .tell(
            ascent_moo::Asks {
                generation: 1,
                batches: vec![],
            },
            vec![],
        )
        .unwrap_err();
    assert!(matches!(e, RunError::Protocol(_)), "{e}");
}

/// One boundary per generation, in order; the stage starting at generation 3 re-scores, shrinks
/// (one more round of the same generation, every island, inside the shrunk box) and reports its
/// shrink and front; the barriers come at 2 and 4 (multiples of the interval, before the last
/// generation); after the last boundary the run asks nothing more. Driving the Run by hand gives
/// the same bits as run_in_process.
#[test]
fn boundaries_come_in_order_with_the_stage_start_and_the_barriers() {
    let mut run = Run::new(plan(5)).unwrap();
    let mut boundaries = Vec::new();
    let mut rounds_at_3 = 0;
    while let Some(asks) = run.ask() {
        if asks.generation == 3 {
            rounds_at_3 += 1;
        }
        let xs: Vec<Vec<f64>> = asks.vectors().cloned().collect();
        if let Some(b) = run.tell(asks, evaluate(&xs)).unwrap() {
            boundaries.push(b);
        }
    }
    assert!(run.finished());
    assert_eq!(run.completed(), 5);
    assert_eq!(run.stage(), 1);
    let gens: Vec<u64> = boundaries.iter().map(|b| b.generation).collect();
    assert_eq!(gens, [0, 1, 2, 3, 4, 5]);
    assert_eq!(rounds_at_3, 2, "generation 3 and its shrink round");
    for b in &boundaries {
        assert_eq!(
            b.stage_start.is_some(),
            b.generation == 3,
            "{}",
            b.generation
        );
        let migrated = !b.migrations.is_empty();
        assert_eq!(
            migrated,
            b.generation == 2 || b.generation == 4,
            "{}",
            b.generation
        );
        assert!(b.migrations.iter().all(|m| m.generation == b.generation));
    }
    let start = boundaries[3].stage_start.as_ref().unwrap();
    assert_eq!((start.previous, start.stage), (0, 1));
    assert!(!start.front.is_empty());
    let shrunk = start.shrunk.as_ref().expect("stage 1 shrinks");
    for isl in run.islands() {
        let b = isl.algo.bounds();
        assert_eq!(b.lower, shrunk.record.lower);
        assert!(isl.algo.population().iter().all(|m| m
            .x
            .iter()
            .zip(&b.lower)
            .zip(&b.upper)
            .all(|((v, lo), hi)| lo <= v && v <= hi)));
    }
    let reference = run_in_process(plan(5), &mut |xs| evaluate(xs)).unwrap();
    assert_eq!(bits(run.islands()), bits(&reference.islands));
    let all: Vec<_> = boundaries.into_iter().flat_map(|b| b.migrations).collect();
    assert_eq!(all, reference.migrations);
    assert_eq!(reference.shrinks.len(), 1);
    assert_eq!(run.evaluations(), reference.evaluations);
}

/// `Run::state` is refused while a round is out (and before the initial populations are told);
/// at each boundary of a 5-generation run (before the shrink stage, at it, after it) the state,
/// written as JSON bytes and read back, restores a run that continues with the same bits as the
/// uninterrupted one (populations, objectives, migrations, shrinks), and a state that does not
/// fit the plan (another island count) is refused with a message naming it.
#[test]
fn state_and_restore_continue_bit_for_bit() {
    let drive = |mut run: Run| {
        let mut migrations = Vec::new();
        let mut shrinks = Vec::new();
        while let Some(asks) = run.ask() {
            let out = evaluate(&asks.vectors().cloned().collect::<Vec<_>>());
            if let Some(b) = run.tell(asks, out).unwrap() {
                if let Some(sh) = b.stage_start.and_then(|s| s.shrunk) {
                    shrinks.push(sh.record);
                }
                migrations.extend(b.migrations);
            }
        }
        (bits(run.islands()), migrations, shrinks, run.stage())
    };
    let clean = drive(Run::new(plan(5)).unwrap());
    assert_eq!(clean.2.len(), 1, "one shrink");
    assert_eq!(
        clean.2[0].generation, 3,
        "the stage starts after generation 3"
    );

    let fresh = Run::new(plan(5)).unwrap();
    let e = fresh.state().unwrap_err();
    assert!(
        matches!(&e, RunError::Protocol(m) if m.contains("not at a generation boundary")),
        "{e}"
    );
    for at in [1u64, 3, 4] {
        let mut run = Run::new(plan(5)).unwrap();
        let mut migrations = Vec::new();
        let mut shrinks = Vec::new();
        while !run.started() || run.completed() < at {
            let asks = run.ask().unwrap();
            assert!(run.state().is_err(), "a round is out");
            let out = evaluate(&asks.vectors().cloned().collect::<Vec<_>>());
            if let Some(b) = run.tell(asks, out).unwrap() {
                if let Some(sh) = b.stage_start.and_then(|s| s.shrunk) {
                    shrinks.push(sh.record);
                }
                migrations.extend(b.migrations);
            }
        }
        let bytes = serde_json::to_vec(&run.state().unwrap()).unwrap();
        drop(run);
        let state: ascent_moo::RunState = serde_json::from_slice(&bytes).unwrap();
        assert_eq!(state.generation, at);
        let resumed = Run::restore(plan(5), state.clone()).unwrap();
        assert_eq!((resumed.completed(), resumed.started()), (at, true));
        let (b, m, s, stage) = drive(resumed);
        migrations.extend(m);
        shrinks.extend(s);
        assert_eq!(b, clean.0, "populations, resumed at {at}");
        assert_eq!(migrations, clean.1, "migrations, resumed at {at}");
        assert_eq!(shrinks, clean.2, "shrinks, resumed at {at}");
        assert_eq!(stage, clean.3);

        let mut one = plan(5);
        one.islands.truncate(1);
        one.archipelago.n_islands = 1;
        let e = Run::restore(one, state).err().expect("refused");
        assert!(e.contains("2 islands, the spec has 1"), "{e}");
    }
}
