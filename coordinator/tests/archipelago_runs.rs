//! The archipelago: topologies, spec validation (INVALID_ARGUMENT naming the field), barriers
//! (p2p/broadcast, preserve/evict, edge probabilities, best-kill) and whole in-process runs
//! (`run_spec_in_process`, the e2e tests' reference), which must be reproducible for a seed.

#[path = "../../tests/src/specs.rs"]
mod specs;

use ascent_coordinator::algo::{
    build, Algorithm, AlgorithmSpec, MigrationRate, Nsga2Params, ReplacementPolicy, SelectionPolicy,
};
use ascent_coordinator::archipelago::{
    run_spec_in_process, topology_edges, ArchConfig, Edge, MigrantHandling, MigrationConfig,
    MigrationType, Migrator,
};
use ascent_coordinator::spec::{from_toml, JobSpec, Topology};
use ascent_shared::benchmarks::{Benchmark, BenchmarkKind};
use ascent_shared::Problem;

fn pairs(e: &[Edge]) -> Vec<(usize, usize)> {
    let mut v: Vec<(usize, usize)> = e.iter().map(|e| (e.source, e.destination)).collect();
    v.sort_unstable();
    v
}

#[test]
fn topologies_have_the_documented_edges() {
    assert!(topology_edges(Topology::Unconnected, 4, &[]).is_empty());
    assert_eq!(
        pairs(&topology_edges(Topology::Ring, 3, &[])),
        vec![(0, 1), (1, 2), (2, 0)]
    );
    assert_eq!(
        pairs(&topology_edges(Topology::RingTwoWay, 3, &[])),
        vec![(0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1)]
    );
    assert_eq!(
        pairs(&topology_edges(Topology::RingTwoWay, 2, &[])),
        vec![(0, 1), (1, 0)],
        "a two-island two-way ring has each edge once"
    );
    assert_eq!(topology_edges(Topology::FullyConnected, 4, &[]).len(), 12);
    assert_eq!(
        pairs(&topology_edges(Topology::Star, 3, &[])),
        vec![(0, 1), (0, 2), (1, 0), (2, 0)]
    );
    assert!(topology_edges(Topology::Ring, 1, &[]).is_empty());
    let free = [Edge {
        source: 1,
        destination: 0,
        weight: 0.5,
    }];
    assert_eq!(topology_edges(Topology::FreeForm, 2, &free), free.to_vec());
}

/// Ring of three ZDT1 islands of different algorithms (the base of the validation cases).
fn ring3(extra: &str, generations: u32) -> JobSpec {
    from_toml(&specs::zdt1_toml(
        "seed = 11\nreference_point = [11.0, 11.0]",
        0,
        &[("nsga2", 20), ("moead", 21), ("nsga2-tabu", 16)],
        &format!("[archipelago]\ntopology = \"ring\"\n{extra}"),
        generations,
    ))
    .unwrap_or_else(|e| panic!("{e}"))
}

const MIG: &str =
    r#"migration = { interval = 2, migrants = 2, selection = "best", replacement = "fair" }"#;

#[test]
fn rejected_configurations_name_the_field() {
    ring3(MIG, 4).validate().expect("the base case is valid");
    let cases: Vec<(String, &str)> = vec![
        (
            r#"migration = { interval = 0, migrants = 2 }"#.into(),
            "archipelago.migration.interval",
        ),
        (
            r#"migration = { interval = 2, migrants = 0 }"#.into(),
            "archipelago.migration.migrants",
        ),
        (
            r#"migration = { interval = 2, migrants = 17 }"#.into(),
            "archipelago.migration.migrants",
        ),
        (
            r#"migration = { interval = 2, fraction = 1.5 }"#.into(),
            "archipelago.migration.fraction",
        ),
        (
            r#"migration = { interval = 2, fraction = 0.01 }"#.into(),
            "archipelago.migration.fraction",
        ),
        (
            r#"migration = { interval = 2, migrants = 2, selection = "worst" }"#.into(),
            "archipelago.migration.selection",
        ),
        (
            r#"migration = { interval = 2, migrants = 2, replacement = "best" }"#.into(),
            "archipelago.migration.replacement",
        ),
        (
            r#"migration = { interval = 2, migrants = 2, type = "multicast" }"#.into(),
            "archipelago.migration.type",
        ),
        (
            r#"migration = { interval = 2, migrants = 2, handling = "keep" }"#.into(),
            "archipelago.migration.handling",
        ),
        (format!("{MIG}\nmode = \"fast\""), "archipelago.mode"),
        (
            format!("{MIG}\nedges = [{{ source = 0, destination = 1 }}]"),
            "archipelago.edges",
        ),
    ];
    for (extra, field) in cases {
        let e = ring3(&extra, 4).validate().unwrap_err();
        assert_eq!(e.field, field, "{extra}: {e}");
    }
    // Free-form: weights in [0, 1], islands that exist.
    let free = |edges: &str| {
        let s = ring3(MIG, 4);
        let mut t = toml::Value::try_from(&s).unwrap();
        let arch = t["archipelago"].as_table_mut().unwrap();
        arch.insert("topology".into(), "free-form".into());
        arch.insert(
            "edges".into(),
            toml::from_str::<toml::Table>(&format!("e = {edges}")).unwrap()["e"].clone(),
        );
        toml::to_string(&t).unwrap()
    };
    let ok = from_toml(&free("[{ source = 0, destination = 1, weight = 0.5 }]")).unwrap();
    let v = ok.validate().unwrap();
    assert_eq!(v.archipelago.edges.len(), 1);
    for (edges, field) in [
        (
            "[{ source = 0, destination = 1, weight = 1.5 }]",
            "archipelago.edges[0].weight",
        ),
        (
            "[{ source = 0, destination = 1 }, { source = 2, destination = 0, weight = -0.1 }]",
            "archipelago.edges[1].weight",
        ),
        (
            "[{ source = 0, destination = 3 }]",
            "archipelago.edges[0].destination",
        ),
        (
            "[{ source = 5, destination = 0 }]",
            "archipelago.edges[0].source",
        ),
        (
            "[{ source = 1, destination = 1 }]",
            "archipelago.edges[0].destination",
        ),
        (
            "[{ source = 0, destination = 1 }, { source = 0, destination = 1 }]",
            "archipelago.edges[1]",
        ),
    ] {
        let e = from_toml(&free(edges)).unwrap().validate().unwrap_err();
        assert_eq!(e.field, field, "{edges}: {e}");
    }
    // A MOEA/D population that grid weights cannot make for 3 objectives.
    let mut s = ring3(MIG, 4);
    s.problem.benchmark.as_mut().unwrap().name = "dtlz2".into();
    s.reference_point = vec![];
    s.archipelago.islands[1].population = 20;
    let e = s.validate().unwrap_err();
    assert_eq!(e.field, "archipelago.islands[1].population", "{e}");
    assert!(e.message.contains("15 or 21"), "{e}");
    // No migration: topology unconnected ignores the migration table (interval 0 allowed).
    let mut s = ring3("migration = { interval = 0 }", 4);
    s.archipelago.topology = Topology::Unconnected;
    assert!(s.validate().unwrap().archipelago.migration.is_none());
}

fn zdt1_islands(specs: &[AlgorithmSpec], pops: &[usize], gens: u64) -> Vec<Box<dyn Algorithm>> {
    let p = Benchmark::new(BenchmarkKind::Zdt1);
    specs
        .iter()
        .zip(pops)
        .enumerate()
        .map(|(i, (s, &n))| {
            let mut a = build(s, p.bounds(), 2, n, 100 + i as u64).unwrap();
            while a.evaluations() == 0 || a.generation() < gens {
                let xs = a.ask();
                let f = xs.iter().map(|x| p.fitness(x).unwrap()).collect();
                a.tell(f).unwrap();
            }
            a
        })
        .collect()
}

fn config(edges: Vec<Edge>, n: usize, m: MigrationConfig) -> ArchConfig {
    ArchConfig {
        n_islands: n,
        edges,
        migration: Some(m),
        asynchronous: false,
    }
}

fn policy(kind: MigrationType, handling: MigrantHandling) -> MigrationConfig {
    MigrationConfig {
        interval: 1,
        rate: MigrationRate::Count(2),
        selection: SelectionPolicy::Best,
        replacement: ReplacementPolicy::Worst,
        kind,
        handling,
    }
}

fn nsga2() -> AlgorithmSpec {
    AlgorithmSpec::Nsga2(Nsga2Params::default())
}

#[test]
fn broadcast_preserve_and_evict() {
    let specs = [nsga2(), nsga2(), nsga2()];
    let edges = topology_edges(Topology::FullyConnected, 3, &[]);
    // Broadcast + preserve: every destination takes from both sources.
    let mut algos = zdt1_islands(&specs, &[12, 12, 12], 3);
    let mut mg = Migrator::new(
        config(
            edges.clone(),
            3,
            policy(MigrationType::Broadcast, MigrantHandling::Preserve),
        ),
        5,
    );
    let best1: Vec<_> = {
        let o = algos[1].best_order();
        o[..2]
            .iter()
            .map(|&i| algos[1].population()[i].clone())
            .collect()
    };
    let mut refs: Vec<&mut dyn Algorithm> = algos.iter_mut().map(|a| a.as_mut() as _).collect();
    let moves = mg.migrate(&mut refs, 3).unwrap();
    let got: Vec<(usize, usize)> = moves
        .iter()
        .map(|m| (m.record.source, m.record.destination))
        .collect();
    assert_eq!(got, vec![(1, 0), (2, 0), (0, 1), (2, 1), (0, 2), (1, 2)]);
    assert!(moves
        .iter()
        .all(|m| m.record.count == 2 && m.record.accepted == 2));
    assert!(moves.iter().all(|m| m.record.generation == 3));
    // The first move carries island 1's two best.
    assert_eq!(moves[0].migrants, best1);
    // Broadcast + evict: each outbox is taken once, by the first destination in island order.
    let mut algos = zdt1_islands(&specs, &[12, 12, 12], 3);
    let mut mg = Migrator::new(
        config(
            edges.clone(),
            3,
            policy(MigrationType::Broadcast, MigrantHandling::Evict),
        ),
        5,
    );
    let mut refs: Vec<&mut dyn Algorithm> = algos.iter_mut().map(|a| a.as_mut() as _).collect();
    let moves = mg.migrate(&mut refs, 3).unwrap();
    let got: Vec<(usize, usize)> = moves
        .iter()
        .map(|m| (m.record.source, m.record.destination))
        .collect();
    assert_eq!(got, vec![(1, 0), (2, 0), (0, 1)]);
    // P2p: one incoming edge per destination.
    let mut algos = zdt1_islands(&specs, &[12, 12, 12], 3);
    let mut mg = Migrator::new(
        config(
            edges,
            3,
            policy(MigrationType::P2p, MigrantHandling::Preserve),
        ),
        5,
    );
    let mut refs: Vec<&mut dyn Algorithm> = algos.iter_mut().map(|a| a.as_mut() as _).collect();
    let moves = mg.migrate(&mut refs, 3).unwrap();
    let dests: Vec<usize> = moves.iter().map(|m| m.record.destination).collect();
    assert_eq!(dests, vec![0, 1, 2]);
    assert!(moves
        .iter()
        .all(|m| m.record.source != m.record.destination));
}

#[test]
fn edge_probabilities_and_best_kill() {
    let specs = [nsga2(), nsga2()];
    let e = |s, d, w| Edge {
        source: s,
        destination: d,
        weight: w,
    };
    let mut algos = zdt1_islands(&specs, &[12, 12], 2);
    let mut m = policy(MigrationType::Broadcast, MigrantHandling::Preserve);
    m.selection = SelectionPolicy::BestKill;
    let mut mg = Migrator::new(config(vec![e(0, 1, 0.0), e(1, 0, 1.0)], 2, m), 1);
    let best0: Vec<_> = {
        let o = algos[0].best_order();
        o[..2]
            .iter()
            .map(|&i| algos[0].population()[i].clone())
            .collect()
    };
    let best1: Vec<_> = {
        let o = algos[1].best_order();
        o[..2]
            .iter()
            .map(|&i| algos[1].population()[i].clone())
            .collect()
    };
    // Weight 0 never fires, weight 1 always: at this one barrier, only 1 -> 0.
    let mut refs: Vec<&mut dyn Algorithm> = algos.iter_mut().map(|a| a.as_mut() as _).collect();
    let moves = mg.migrate(&mut refs, 2).unwrap();
    assert_eq!(moves.len(), 1);
    assert_eq!(
        (moves[0].record.source, moves[0].record.destination),
        (1, 0)
    );
    assert_eq!(moves[0].migrants, best1);
    // Best-kill: both islands lost their emigrants (island 0's even though its edge did not
    // fire: they left the island when selected); the refills are pending.
    for (a, best) in algos.iter_mut().zip([&best0, &best1]) {
        let xs = a.ask();
        assert_eq!(xs.len(), 2);
        let p = Benchmark::new(BenchmarkKind::Zdt1);
        a.tell(xs.iter().map(|x| p.fitness(x).unwrap()).collect())
            .unwrap();
        for b in best {
            assert!(!contains_x(a.as_ref(), b), "an emigrant stayed");
        }
    }
    // Island 0 holds island 1's migrants (worst replacement).
    for b in &best1 {
        assert!(algos[0].population().contains(b));
    }
    let mut mg2 = Migrator::new(
        config(
            vec![e(0, 1, 0.5), e(1, 0, 0.5)],
            2,
            policy(MigrationType::Broadcast, MigrantHandling::Preserve),
        ),
        3,
    );
    let mut fired = 0;
    for g in 0..200 {
        let mut refs: Vec<&mut dyn Algorithm> = algos.iter_mut().map(|a| a.as_mut() as _).collect();
        fired += mg2.migrate(&mut refs, g).unwrap().len();
    }
    // 400 Bernoulli(0.5) draws: mean 200, sd 10; 6 sd either way.
    assert!((140..=260).contains(&fired), "{fired}");
}

fn contains_x(a: &dyn Algorithm, m: &ascent_coordinator::algo::Individual) -> bool {
    a.population().iter().any(|p| p.x == m.x)
}

fn fingerprint(r: &ascent_coordinator::archipelago::InProcessRun) -> Vec<u64> {
    let mut v = Vec::new();
    for isl in &r.islands {
        for i in isl.algo.population() {
            v.extend(i.x.iter().chain(&i.f).map(|x| x.to_bits()));
        }
    }
    v
}

#[test]
fn in_process_runs_are_reproducible_and_migration_matters() {
    let spec = ring3(MIG, 6);
    let a = run_spec_in_process(&spec).unwrap();
    let b = run_spec_in_process(&spec).unwrap();
    assert_eq!(fingerprint(&a), fingerprint(&b));
    assert_eq!(a.migrations, b.migrations);
    // Barriers after generations 2 and 4 (not 6, the last); one record per ring edge.
    let gens: Vec<u64> = a.migrations.iter().map(|m| m.generation).collect();
    assert_eq!(gens, vec![2, 2, 2, 4, 4, 4]);
    let edges: Vec<(usize, usize)> = a
        .migrations
        .iter()
        .map(|m| (m.source, m.destination))
        .collect();
    assert_eq!(edges[..3], [(2, 0), (0, 1), (1, 2)]);
    assert!(a.migrations.iter().all(|m| m.count == 2 && m.accepted <= 2));
    // Evaluations: 57 initial + 57 per generation.
    assert_eq!(a.evaluations, 57 * 7);
    let mut other = spec.clone();
    other.seed = 12;
    assert_ne!(
        fingerprint(&run_spec_in_process(&other).unwrap()),
        fingerprint(&a)
    );
    let mut none = spec.clone();
    none.archipelago.topology = Topology::Unconnected;
    let c = run_spec_in_process(&none).unwrap();
    assert!(c.migrations.is_empty());
    assert_ne!(fingerprint(&c), fingerprint(&a));
    // Every member's raw evaluation travelled with it.
    for isl in &a.islands {
        for i in isl.algo.population().iter().chain(isl.algo.archive()) {
            assert!(isl.lookup(&i.x).is_some());
        }
    }
}

/// Best-kill emigrants are re-evaluated: the evaluation count grows by the number killed, and
/// every island still completes every generation.
#[test]
fn best_kill_costs_evaluations() {
    let spec = ring3(
        r#"migration = { interval = 2, migrants = 3, selection = "best-kill", replacement = "worst" }"#,
        5,
    );
    let r = run_spec_in_process(&spec).unwrap();
    assert_eq!(r.migrations.len(), 6);
    // 3 emigrants per island and barrier, less those an immigrant replaced before the kill.
    assert!(
        r.evaluations > 57 * 6 && r.evaluations <= 57 * 6 + 2 * 3 * 3,
        "{}",
        r.evaluations
    );
    let again = run_spec_in_process(&spec).unwrap();
    assert_eq!(again.evaluations, r.evaluations);
    assert_eq!(fingerprint(&again), fingerprint(&r));
    for isl in &r.islands {
        assert_eq!(isl.algo.generation(), 5);
    }
}

/// The example job files parse and validate.
#[test]
fn archipelago_examples_validate() {
    for f in [
        "archipelago-zdt1-moead-tabu.toml",
        "archipelago-zdt1-ring3.toml",
    ] {
        let path = format!("{}/../examples/jobs/{f}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        let spec = from_toml(&text).unwrap_or_else(|e| panic!("{f}: {e}"));
        let v = spec.validate().unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(v.archipelago.migration.is_some(), "{f}");
    }
}

/// Thesis section 6.4.1 (Figures 6.14/6.15): the parallel set-up (one MOEA/D and one
/// NSGA-II-tabu island of 100, the 2 best every 5 generations, fair replacement) converges to
/// the ZDT1 front by 500 generations. A regression check: the threshold is this implementation's
/// own measured output, not an independent reference. Source of the threshold: the coordinator
/// README's table (parallel, n = 100, IGD 0.0027 at 500 generations, measured with the algo
/// helper's driver);
/// tolerance: IGD < 0.004 (about 1.5 times that figure; measured here 0.0021-0.0023) against
/// 1000 points of the analytic front f2 = 1 - sqrt(f1), for seeds 1-3 (the example job).
#[test]
fn regress_thesis_6_4_1_parallel_setup_converges_on_zdt1() {
    let path = format!(
        "{}/../examples/jobs/archipelago-zdt1-moead-tabu.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut spec = from_toml(&std::fs::read_to_string(path).unwrap()).unwrap();
    let reference: Vec<Vec<f64>> = (0..1000)
        .map(|i| {
            let f1 = i as f64 / 999.0;
            vec![f1, 1.0 - f1.sqrt()]
        })
        .collect();
    for seed in 1..=3 {
        spec.seed = seed;
        let r = run_spec_in_process(&spec).unwrap();
        let front: Vec<Vec<f64>> = r.front().into_iter().map(|(_, i)| i.f).collect();
        let igd = ascent_coordinator::algo::indicators::igd(&front, &reference);
        println!(
            "seed {seed}: IGD {igd:.5}, {} migrations accepted of {}",
            r.migrations.iter().map(|m| m.accepted).sum::<usize>(),
            r.migrations.iter().map(|m| m.count).sum::<usize>()
        );
        assert!(igd < 0.004, "seed {seed}: IGD {igd}");
    }
}

/// A stage can change the migration policy: from stage 1 (generation 3) on, 1 migrant every
/// generation instead of 2 every 2; bad stage policies name their field.
#[test]
fn a_stage_changes_the_migration_policy() {
    let stages = r#"
        [[stages]]
        start_generation = 0
        objectives = ["f1", "f2"]
        [[stages]]
        start_generation = 3
        objectives = ["f2", "f1"]
        "#;
    let with = |sm: &str| {
        let mut s = ring3(&format!("{MIG}\n{sm}"), 6);
        let st: JobSpec =
            from_toml(&format!("{}\n{stages}", toml::to_string(&s).unwrap())).unwrap();
        s.stages = st.stages;
        s.reference_point = vec![];
        s
    };
    let spec = with(
        r#"stage_migration = [{ stage = 1, migration = { interval = 1, migrants = 1, selection = "random", replacement = "worst" } }]"#,
    );
    let back = JobSpec::try_from(ascent_proto::pb::JobSpec::from(&spec)).unwrap();
    assert_eq!(back, spec, "protobuf round trip");
    let r = run_spec_in_process(&spec).unwrap();
    let got: Vec<(u64, usize)> = r
        .migrations
        .iter()
        .map(|m| (m.generation, m.count))
        .collect();
    let mut want = vec![(2, 2); 3];
    for g in 3..=5 {
        want.extend(vec![(g, 1); 3]);
    }
    assert_eq!(got, want);
    assert_eq!(r.stage, 1);
    for (sm, field) in [
        (
            r#"stage_migration = [{ stage = 0, migration = { interval = 1, migrants = 1 } }]"#,
            "archipelago.stage_migration[0].stage",
        ),
        (
            r#"stage_migration = [{ stage = 2, migration = { interval = 1, migrants = 1 } }]"#,
            "archipelago.stage_migration[0].stage",
        ),
        (
            r#"stage_migration = [{ stage = 1, migration = { interval = 0, migrants = 1 } }]"#,
            "archipelago.stage_migration[0].migration.interval",
        ),
        (
            r#"stage_migration = [{ stage = 1, migration = { interval = 1, migrants = 99 } }]"#,
            "archipelago.stage_migration[0].migration.migrants",
        ),
    ] {
        let e = with(sm).validate().unwrap_err();
        assert_eq!(e.field, field, "{sm}: {e}");
    }
}

/// Async mode's per-island barrier (PaGMO's database): an island takes only what its sources
/// have deposited so far, and evict empties a deposit once taken.
#[test]
fn async_barrier_uses_the_deposits() {
    let specs = [nsga2(), nsga2()];
    let mut algos = zdt1_islands(&specs, &[12, 12], 2);
    let mut mg = Migrator::new(
        config(
            topology_edges(Topology::RingTwoWay, 2, &[]),
            2,
            policy(MigrationType::P2p, MigrantHandling::Evict),
        ),
        9,
    );
    let mut refs: Vec<&mut dyn Algorithm> = algos.iter_mut().map(|a| a.as_mut() as _).collect();
    // Island 0 first: island 1 has deposited nothing yet.
    assert!(mg.migrate_one(&mut refs, 0, 3).unwrap().is_empty());
    // Island 1 then takes island 0's deposit (its 2 best), which is evicted.
    let best0: Vec<_> = {
        let o = refs[0].best_order();
        o[..2]
            .iter()
            .map(|&i| refs[0].population()[i].clone())
            .collect()
    };
    let moves = mg.migrate_one(&mut refs, 1, 3).unwrap();
    assert_eq!(moves.len(), 1);
    assert_eq!(
        (moves[0].record.source, moves[0].record.destination),
        (0, 1)
    );
    assert_eq!(moves[0].migrants, best0);
    // Island 0 again: island 1's deposit is there now.
    let moves = mg.migrate_one(&mut refs, 0, 6).unwrap();
    assert_eq!(moves.len(), 1);
    assert_eq!(moves[0].record.source, 1);
    // Island 1 again: island 0's new deposit (made just now) is available once.
    assert_eq!(mg.migrate_one(&mut refs, 1, 6).unwrap().len(), 1);
}

/// A CONSTR job (Deb 2001) through the spec: objectives (f1, f2, v) and NSGA-II islands with
/// `params = { constraint = 2 }` on two islands of 48 on a ring, 100 generations. Every final
/// population member is feasible and their (f1, f2) lie within IGD 0.05 of the true front (500
/// points; measured 0.0313); without the option (same seed) 20 of 96 are feasible.
/// Reproducible for the seed.
#[test]
fn constr_job_with_constrained_domination() {
    let toml = |params: &str| {
        format!(
            r#"
            name = "constr"
            seed = 11
            [problem.benchmark]
            name = "constr"
            [[stages]]
            start_generation = 0
            objectives = ["f1", "f2", "v"]
            [[archipelago.islands]]
            algorithm = "nsga2"
            population = 48
            {params}
            [[archipelago.islands]]
            algorithm = "nsga2"
            population = 48
            {params}
            [archipelago]
            topology = "ring"
            migration = {{ interval = 5, migrants = 2 }}
            [stop]
            generations = 100
            "#
        )
    };
    let feasible = |spec: &JobSpec| {
        let run = run_spec_in_process(spec).expect("run");
        let pts: Vec<Vec<f64>> = run
            .islands
            .iter()
            .flat_map(|i| i.algo.population().iter())
            .filter(|m| m.f[2] == 0.0)
            .map(|m| m.f[..2].to_vec())
            .collect();
        let front = run.front();
        (pts, front)
    };
    let spec = from_toml(&toml("params = { constraint = 2 }")).unwrap();
    let (with, front_a) = feasible(&spec);
    let (_, front_b) = feasible(&spec);
    assert_eq!(front_a, front_b, "reproducible");
    let truth = Benchmark::new(BenchmarkKind::Constr).pareto_front(500);
    let igd = ascent_coordinator::algo::indicators::igd(&with, &truth);
    let (without, _) = feasible(&from_toml(&toml("")).unwrap());
    println!(
        "constr job: {} of 96 feasible, IGD {igd:.4}; without the option {} feasible",
        with.len(),
        without.len()
    );
    assert_eq!(with.len(), 96);
    assert!(igd < 0.05, "IGD {igd}");
    assert!(without.len() < with.len());
}
