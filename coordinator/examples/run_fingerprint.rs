//! Bit-identity fingerprint of the archipelago run (issue #26): for every job spec given (TOML
//! job files, or JSON files holding a `spec` key such as stored result.json files), a shortened
//! copy (GENS generations, stage k starting at generation k, migration interval 1, at most POP
//! per island) runs in process; one line per distinct spec with a hash of every island's
//! population, archive and generation bits, the migrations, the shrinks and the evaluations.
//! Compare the output before and after a change.
use ascent_coordinator::archipelago::run_spec_in_process;
use ascent_coordinator::spec::{from_toml, JobSpec};
use std::collections::BTreeSet;

fn fnv(h: &mut u64, bytes: &[u8]) {
    for b in bytes {
        *h ^= u64::from(*b);
        *h = h.wrapping_mul(0x100000001b3);
    }
}

fn main() {
    let gens: u32 = std::env::var("GENS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(6);
    let pop: u32 = std::env::var("POP")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(24);
    let mut seen = BTreeSet::new();
    for path in std::env::args().skip(1) {
        let text = std::fs::read_to_string(&path).expect("read");
        let spec: Option<JobSpec> = if path.ends_with(".toml") {
            from_toml(&text).ok()
        } else {
            serde_json::from_str::<serde_json::Value>(&text)
                .ok()
                .and_then(|v| v.get("spec").cloned())
                .and_then(|s| serde_json::from_value(s).ok())
        };
        let Some(mut spec) = spec else {
            println!("{path}: not a spec");
            continue;
        };
        if spec.archipelago.mode == "async" {
            println!("{path}: async, skipped");
            continue;
        }
        spec.name.clear();
        spec.stop.generations = spec.stop.generations.min(gens);
        spec.stop.max_evaluations = 0;
        spec.stop.max_wall_time_s = 0.0;
        for (k, st) in spec.stages.iter_mut().enumerate() {
            st.start_generation = k as u32;
        }
        if spec.archipelago.migration.interval > 0 {
            spec.archipelago.migration.interval = 1;
        }
        for sm in spec.archipelago.stage_migration.iter_mut() {
            if sm.migration.interval > 0 {
                sm.migration.interval = 1;
            }
        }
        let full = spec.clone();
        for isl in spec.archipelago.islands.iter_mut() {
            isl.population = isl.population.min(pop).max(8);
        }
        if spec.validate().is_err() {
            // A capped population the algorithm cannot make (MOEA/D's grid): keep the spec's.
            spec.archipelago.islands = full.archipelago.islands.clone();
        }
        let key = serde_json::to_string(&spec).unwrap();
        if !seen.insert(key) {
            continue;
        }
        let mut h: u64 = 0xcbf29ce484222325;
        let line = match run_spec_in_process(&spec) {
            Ok(r) => {
                for isl in &r.islands {
                    fnv(&mut h, &isl.algo.generation().to_le_bytes());
                    for ind in isl.algo.population().iter().chain(isl.algo.archive()) {
                        for v in ind.x.iter().chain(&ind.f) {
                            fnv(&mut h, &v.to_bits().to_le_bytes());
                        }
                    }
                    let mut raw: Vec<_> = isl.raw.iter().collect();
                    raw.sort_by(|a, b| a.0.cmp(b.0));
                    for (k, (v, f)) in raw {
                        for b in k {
                            fnv(&mut h, &b.to_le_bytes());
                        }
                        for x in v {
                            fnv(&mut h, &x.to_bits().to_le_bytes());
                        }
                        fnv(&mut h, &[u8::from(*f)]);
                    }
                }
                fnv(&mut h, format!("{:?}", r.migrations).as_bytes());
                // Field by field (not the record's Debug form), so that a record gaining a
                // field keeps the fingerprints comparable.
                for s in &r.shrinks {
                    fnv(&mut h, &(s.stage as u64).to_le_bytes());
                    fnv(&mut h, &(s.island as u64).to_le_bytes());
                    for v in s.x.iter().chain(&s.raw).chain(&s.lower).chain(&s.upper) {
                        fnv(&mut h, &v.to_bits().to_le_bytes());
                    }
                    fnv(&mut h, &[u8::from(s.feasible)]);
                }
                for (i, ind) in r.front() {
                    fnv(&mut h, &i.to_le_bytes());
                    for v in ind.x.iter().chain(&ind.f) {
                        fnv(&mut h, &v.to_bits().to_le_bytes());
                    }
                }
                format!(
                    "{h:016x} evals {} stage {} migrations {} shrinks {}",
                    r.evaluations,
                    r.stage,
                    r.migrations.len(),
                    r.shrinks.len()
                )
            }
            Err(e) => format!("error: {e}"),
        };
        println!("{path}: {line}");
    }
}
