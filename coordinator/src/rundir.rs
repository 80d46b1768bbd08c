//! The run directory of a job: `spec.toml` and `spec.json` (the submitted spec),
//! `events.jsonl` (one progress event per line), `checkpoint.json` (sync mode, rewritten at
//! every generation boundary, [`crate::checkpoint`]), and at the end `result.json`, `result.pb`
//! (the protobuf result, served by GetResult after a restart), `front.csv` (the non-dominated
//! set) and `population-<island>.csv` (final populations).
//!
//! Write failures (disk full, an unwritable or vanished directory) are never fatal to the job:
//! the first failure of each file kind is logged as an error and reported once through
//! [`RunDir`]'s return values (the job loop puts it into a progress event, the job summary
//! and the result message); later failures of the same kind are counted.

use ascent_proto::pb;
use prost::Message;
use serde_json::json;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// A job's run directory.
#[derive(Debug, Clone)]
pub struct RunDir {
    path: PathBuf,
    /// Write failures by file kind: (count, first error).
    failures: Arc<Mutex<BTreeMap<&'static str, (u64, String)>>>,
}

/// Writes `bytes` to `dir/name` atomically: a temporary file in `dir`, fsync, rename over
/// `name`, fsync of the directory.
pub fn write_atomic(dir: &Path, name: &str, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = dir.join(format!(".{name}.tmp"));
    let r = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, dir.join(name))?;
        std::fs::File::open(dir)?.sync_all()
    })();
    if r.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    r
}

/// JSON form of a progress event (also printed by `ascent watch --json`).
pub fn event_json(e: &pb::ProgressEvent) -> serde_json::Value {
    json!({
        "job_id": e.job_id,
        "state": state_name(e.state),
        "stage": e.stage,
        "generation": e.generation,
        "evaluations": e.evaluations,
        "evaluations_per_second": e.evaluations_per_second,
        "hypervolume": e.hypervolume,
        "reference_point": e.reference_point,
        "objectives": e.objectives,
        "best": e.best,
        "feasible": e.feasible,
        "wall_time_s": e.wall_time_s,
        "message": e.message,
        "islands": e.islands.iter().map(|i| json!({
            "island": i.island, "generation": i.generation, "hypervolume": i.hypervolume,
            "best": i.best, "feasible": i.feasible, "population": i.population,
            "diversity": i.diversity,
        })).collect::<Vec<_>>(),
        "migrations": e.migrations.iter().map(migration_json).collect::<Vec<_>>(),
        "refinement": e.refinement.as_ref().map(|p| json!({
            "iteration": p.iteration, "evaluations": p.evaluations, "budget": p.budget,
            "best_objective": finite_or_null(p.best_objective),
            "best_constraint": finite_or_null(p.best_constraint),
            "best_feasible": p.best_feasible, "active": p.active, "starts": p.starts,
        })),
    })
}

/// A float as JSON, non-finite ones as null (JSON has no NaN or infinity).
fn finite_or_null(x: f64) -> serde_json::Value {
    if x.is_finite() {
        json!(x)
    } else {
        serde_json::Value::Null
    }
}

/// JSON form of a job's refinement (`result.json`'s `refinement`): the search settings and
/// totals, then per start the start point and the refined point (x, raw vector, objective and
/// constraint values), feasibility, the final stage's objectives, and why the search stopped.
pub fn refinement_json(r: &pb::Refinement) -> serde_json::Value {
    let num = finite_or_null;
    let nums = |xs: &[f64]| xs.iter().map(|&x| num(x)).collect::<Vec<_>>();
    json!({
        "algorithm": r.algorithm, "objective": r.objective, "constraint": r.constraint,
        "evaluations": r.evaluations, "budget": r.budget, "iterations": r.iterations,
        "best": r.best,
        "points": r.points.iter().map(|p| json!({
            "island": p.island,
            "start": { "x": p.start_x, "raw": nums(&p.start_raw),
                       "objective": num(p.start_objective), "constraint": num(p.start_constraint) },
            "refined": { "x": p.x, "raw": nums(&p.raw), "f": nums(&p.f),
                         "objective": num(p.objective), "constraint": num(p.constraint) },
            "feasible": p.feasible, "problem_feasible": p.problem_feasible,
            "evaluations": p.evaluations, "iterations": p.iterations,
            "improvements": p.improvements, "step": p.step, "stopped": p.stopped,
        })).collect::<Vec<_>>(),
    })
}

/// JSON form of a migration: generation, source and destination islands, migrants offered
/// and accepted.
pub fn migration_json(m: &pb::MigrationRecord) -> serde_json::Value {
    json!({
        "generation": m.generation, "source": m.source, "destination": m.destination,
        "offered": m.count, "accepted": m.accepted,
    })
}

/// Lower-case name of a job state (`running`, `succeeded`, ...).
pub fn state_name(s: i32) -> &'static str {
    match pb::JobState::try_from(s) {
        Ok(pb::JobState::Unspecified) | Err(_) => "unspecified",
        Ok(pb::JobState::Queued) => "queued",
        Ok(pb::JobState::Running) => "running",
        Ok(pb::JobState::WaitingForWorkers) => "waiting-for-workers",
        Ok(pb::JobState::Succeeded) => "succeeded",
        Ok(pb::JobState::Failed) => "failed",
        Ok(pb::JobState::Cancelled) => "cancelled",
    }
}

fn individual_json(i: &pb::Individual) -> serde_json::Value {
    json!({ "island": i.island, "x": i.x, "f": i.f, "raw": i.raw, "feasible": i.feasible })
}

/// JSON form of a result (written as `result.json`, printed by `ascent submit --wait --json`).
pub fn result_json(r: &pb::JobResult) -> serde_json::Value {
    json!({
        "job_id": r.job_id,
        "state": state_name(r.state),
        "wall_time_s": r.wall_time_s,
        "coordinator_time_s": r.coordinator_time_s,
        "evaluations": r.evaluations,
        "generations": r.generations,
        "hypervolume": r.hypervolume,
        "reference_point": r.reference_point,
        "objectives": r.objectives,
        "raw_names": r.raw_names,
        "message": r.message,
        "run_dir": r.run_dir,
        "reproducible": r.reproducible,
        "islands": r.populations.iter().map(|p| json!({
            "island": p.island, "hypervolume": p.hypervolume, "diversity": p.diversity,
            "population": p.individuals.len(),
            "feasible": p.individuals.iter().filter(|i| i.feasible).count(),
        })).collect::<Vec<_>>(),
        "migrations": r.migrations.iter().map(migration_json).collect::<Vec<_>>(),
        "hypervolume_history": r.hypervolume_history.iter().map(|h| json!({
            "generation": h.generation, "stage": h.stage, "union": h.union, "islands": h.islands,
        })).collect::<Vec<_>>(),
        "shrinks": r.shrinks.iter().map(|h| json!({
            "stage": h.stage, "generation": h.generation, "island": h.island, "x": h.x,
            "raw": h.raw, "feasible": h.feasible, "lower": h.lower, "upper": h.upper,
        })).collect::<Vec<_>>(),
        "front": r.front.iter().map(individual_json).collect::<Vec<_>>(),
        "fitness_version": r.fitness_version,
        "verification_quantities": r.verification_quantities,
        "verification": r.verification.iter().map(verification_json).collect::<Vec<_>>(),
        "refinement": r.refinement.as_ref().map(refinement_json),
    })
}

/// JSON form of one verified individual (non-finite numbers as null).
pub fn verification_json(v: &pb::Verification) -> serde_json::Value {
    let num = |x: f64| {
        if x.is_finite() {
            json!(x)
        } else {
            serde_json::Value::Null
        }
    };
    let nums = |xs: &[f64]| xs.iter().map(|&x| num(x)).collect::<Vec<_>>();
    json!({
        "role": v.role,
        "individual": v.individual.as_ref().map(individual_json),
        "nominal": nums(&v.nominal),
        "nominal_feasible": v.nominal_feasible,
        "reflights": v.reflights.iter().map(|r| json!({
            "name": r.name, "values": nums(&r.values), "feasible": r.feasible,
            "changes": nums(&r.changes), "max_change": num(r.max_change),
        })).collect::<Vec<_>>(),
        "max_change": num(v.max_change),
        "robust": v.robust,
        "verdict": v.verdict,
    })
}

/// CSV of individuals: island, feasible, x_0.., the objectives by name, the raw values by name.
pub fn individuals_csv(r: &pb::JobResult, inds: &[pb::Individual]) -> String {
    let dim = inds.first().map(|i| i.x.len()).unwrap_or(0);
    let mut s = String::from("island,feasible");
    for j in 0..dim {
        s.push_str(&format!(",x{j}"));
    }
    for o in &r.objectives {
        s.push_str(&format!(",\"obj:{o}\""));
    }
    for n in &r.raw_names {
        s.push_str(&format!(",\"raw:{n}\""));
    }
    s.push('\n');
    for i in inds {
        s.push_str(&format!("{},{}", i.island, i.feasible));
        for v in i.x.iter().chain(&i.f).chain(&i.raw) {
            s.push_str(&format!(",{v:e}"));
        }
        s.push('\n');
    }
    s
}

/// Writes `result.json`, `front.csv`, `populations.json` and `population-<i>.csv` into `dir`.
pub fn write_result_files(dir: &Path, r: &pb::JobResult) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let text = serde_json::to_string_pretty(&result_json(r)).map_err(std::io::Error::other)?;
    std::fs::write(dir.join("result.json"), text)?;
    std::fs::write(dir.join("front.csv"), individuals_csv(r, &r.front))?;
    let pops: Vec<serde_json::Value> = r
        .populations
        .iter()
        .map(|p| json!({"island": p.island, "individuals": p.individuals.iter().map(individual_json).collect::<Vec<_>>()}))
        .collect();
    let text = serde_json::to_string_pretty(&pops).map_err(std::io::Error::other)?;
    std::fs::write(dir.join("populations.json"), text)?;
    write_atomic(dir, RESULT_PB, &r.encode_to_vec())?;
    for p in &r.populations {
        std::fs::write(
            dir.join(format!("population-{}.csv", p.island)),
            individuals_csv(r, &p.individuals),
        )?;
    }
    Ok(())
}

/// File name of the protobuf result.
pub const RESULT_PB: &str = "result.pb";

/// Reads `dir/result.pb` (a finished job's result), if it is there and decodes.
pub fn load_result(dir: &Path) -> Option<pb::JobResult> {
    let bytes = std::fs::read(dir.join(RESULT_PB)).ok()?;
    pb::JobResult::decode(bytes.as_slice()).ok()
}

impl RunDir {
    /// Creates `root/id` and writes the spec (`spec.toml`, `spec.json`). A failure does not
    /// stop the job (it runs in memory): the directory is returned with the failure recorded
    /// and its message.
    pub fn create(root: &Path, id: &str, spec: &crate::spec::JobSpec) -> (Self, Option<String>) {
        let dir = Self::open(root.join(id));
        let r = (|| -> std::io::Result<()> {
            std::fs::create_dir_all(&dir.path)?;
            // spec.json first: a restart resumes the job from it.
            let json = serde_json::to_string_pretty(spec).map_err(std::io::Error::other)?;
            std::fs::write(dir.path.join("spec.json"), json)?;
            let toml = toml::to_string_pretty(spec).map_err(std::io::Error::other)?;
            std::fs::write(dir.path.join("spec.toml"), toml)
        })();
        let warning = r.err().and_then(|e| dir.note("spec", e.to_string()));
        (dir, warning)
    }

    /// An existing run directory (a job resumed after a restart).
    pub fn open(path: PathBuf) -> Self {
        Self {
            path,
            failures: Arc::new(Mutex::new(BTreeMap::new())),
        }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Records a failed write of `what`; returns the report message the first time `what`
    /// fails (logged as an error), `None` after (logged at debug level).
    pub(crate) fn note(&self, what: &'static str, err: String) -> Option<String> {
        let mut f = self.failures.lock().unwrap_or_else(|p| p.into_inner());
        let e = f.entry(what).or_insert((0, err.clone()));
        e.0 += 1;
        if e.0 == 1 {
            tracing::error!(dir = %self.path.display(), "run directory write failed ({what}): {err}; the job continues in memory");
            Some(format!(
                "run directory write failed ({what} in {}): {err}; the job continues in memory",
                self.path.display()
            ))
        } else {
            tracing::debug!(dir = %self.path.display(), "run directory write failed again ({what}): {err}");
            None
        }
    }

    /// Summary of every write failure so far (`None` if there was none).
    pub fn failure_summary(&self) -> Option<String> {
        let f = self.failures.lock().unwrap_or_else(|p| p.into_inner());
        if f.is_empty() {
            return None;
        }
        let parts: Vec<String> = f
            .iter()
            .map(|(what, (n, first))| format!("{what}: {n} failed (first: {first})"))
            .collect();
        Some(format!(
            "run directory {} write failures: {}",
            self.path.display(),
            parts.join("; ")
        ))
    }

    /// Appends an event to `events.jsonl`; returns the report message of a first failure.
    pub fn append_event(&self, e: &pb::ProgressEvent) -> Option<String> {
        let line = event_json(e).to_string();
        let r = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(self.path.join("events.jsonl"))
            .and_then(|mut f| writeln!(f, "{line}"));
        r.err()
            .and_then(|err| self.note("events.jsonl", err.to_string()))
    }

    /// Writes the checkpoint atomically. `Err` carries the report message of a first failure
    /// (or `None` for a repeated one).
    pub fn write_checkpoint(&self, bytes: &[u8]) -> Result<(), Option<String>> {
        write_atomic(&self.path, crate::checkpoint::FILE_NAME, bytes)
            .map_err(|err| self.note("checkpoint", err.to_string()))
    }

    /// Writes the result files; returns the report message of a first failure.
    pub fn write_result(&self, r: &pb::JobResult) -> Option<String> {
        write_result_files(&self.path, r)
            .err()
            .and_then(|err| self.note("result", err.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ind(island: u32, feasible: bool) -> pb::Individual {
        pb::Individual {
            x: vec![0.5],
            f: vec![1.0, 2.0],
            raw: vec![1.0, 2.0],
            feasible,
            island,
        }
    }

    /// The archipelago fields of a result (docs/jobs.md, "Results") reach `result.json`.
    #[test]
    fn result_json_carries_archipelago_fields() {
        let r = pb::JobResult {
            job_id: "job-0001".into(),
            reproducible: true,
            populations: vec![
                pb::IslandPopulation {
                    island: 0,
                    individuals: vec![ind(0, true), ind(0, false)],
                    hypervolume: 3.5,
                    diversity: 0.25,
                },
                pb::IslandPopulation {
                    island: 1,
                    individuals: vec![ind(1, true)],
                    hypervolume: 4.5,
                    diversity: 0.75,
                },
            ],
            migrations: vec![pb::MigrationRecord {
                generation: 5,
                source: 0,
                destination: 1,
                count: 2,
                accepted: 1,
            }],
            hypervolume_history: vec![pb::HypervolumeSample {
                generation: 1,
                stage: 0,
                union: 6.0,
                islands: vec![3.0, 4.0],
            }],
            ..Default::default()
        };
        let dir = std::env::temp_dir().join(format!("ascent-rundir-test-{}", std::process::id()));
        write_result_files(&dir, &r).expect("write result files");
        let text = std::fs::read_to_string(dir.join("result.json")).expect("read result.json");
        let _ = std::fs::remove_dir_all(&dir);
        let v: serde_json::Value = serde_json::from_str(&text).expect("result.json parses");
        assert_eq!(v["reproducible"], json!(true));
        assert_eq!(
            v["migrations"],
            json!([{"generation": 5, "source": 0, "destination": 1, "offered": 2, "accepted": 1}])
        );
        assert_eq!(
            v["hypervolume_history"],
            json!([{"generation": 1, "stage": 0, "union": 6.0, "islands": [3.0, 4.0]}])
        );
        assert_eq!(v["islands"][0]["hypervolume"], json!(3.5));
        assert_eq!(v["islands"][0]["diversity"], json!(0.25));
        assert_eq!(v["islands"][0]["feasible"], json!(1));
        assert_eq!(v["islands"][0]["population"], json!(2));
        assert_eq!(v["islands"][1]["diversity"], json!(0.75));
    }

    /// Progress events carry the migrations of their barrier and each island's diversity.
    #[test]
    fn event_json_carries_migrations_and_diversity() {
        let e = pb::ProgressEvent {
            islands: vec![pb::IslandProgress {
                island: 0,
                diversity: 0.125,
                ..Default::default()
            }],
            migrations: vec![pb::MigrationRecord {
                generation: 10,
                source: 1,
                destination: 0,
                count: 3,
                accepted: 0,
            }],
            ..Default::default()
        };
        let v = event_json(&e);
        assert_eq!(v["islands"][0]["diversity"], json!(0.125));
        assert_eq!(
            v["migrations"],
            json!([{"generation": 10, "source": 1, "destination": 0, "offered": 3, "accepted": 0}])
        );
    }

    /// Disk full (events.jsonl a symlink to /dev/full: ENOSPC) and a run directory replaced by
    /// a regular file (ENOTDIR; chmod does not stop root): each kind of write failure is
    /// reported once (first failure), counted after, summarised, and never panics.
    ///
    /// Needs /dev/full: ignored (visibly) off Linux, and fails on a Linux system without it
    /// rather than passing with the disk-full half untested.
    #[test]
    #[cfg_attr(not(target_os = "linux"), ignore = "needs /dev/full (Linux)")]
    fn write_failures_are_reported_once_and_summarised() {
        let root = std::env::temp_dir().join(format!("ascent-rundir-full-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(&root).expect("root");
        let spec = crate::spec::from_toml(
            "[problem.benchmark]\nname = \"zdt1\"\n[[archipelago.islands]]\nalgorithm = \"nsga2\"\npopulation = 8\n[stop]\ngenerations = 1\n",
        )
        .expect("spec");
        let (dir, warning) = RunDir::create(&root, "job-0001", &spec);
        assert_eq!(warning, None);
        assert_eq!(dir.append_event(&pb::ProgressEvent::default()), None);
        assert!(
            std::path::Path::new("/dev/full").exists(),
            "this test needs /dev/full (ENOSPC on every write); it is missing"
        );
        std::fs::remove_file(dir.path().join("events.jsonl")).expect("rm");
        std::os::unix::fs::symlink("/dev/full", dir.path().join("events.jsonl")).expect("symlink");
        let first = dir.append_event(&pb::ProgressEvent::default());
        let first = first.expect("first failure reported");
        assert!(first.contains("events.jsonl"), "{first}");
        assert!(first.contains("continues in memory"), "{first}");
        assert_eq!(dir.append_event(&pb::ProgressEvent::default()), None);
        let sum = dir.failure_summary().expect("summary");
        assert!(sum.contains("events.jsonl: 2 failed"), "{sum}");
        // The directory replaced by a file: checkpoint and result fail (ENOTDIR).
        std::fs::remove_dir_all(dir.path()).expect("rm dir");
        std::fs::write(dir.path(), b"not a directory").expect("file");
        let e = dir.write_checkpoint(b"{}").unwrap_err();
        assert!(e.expect("first").contains("checkpoint"));
        let w = dir
            .write_result(&pb::JobResult::default())
            .expect("first result failure");
        assert!(w.contains("result"), "{w}");
        // Submission into an unwritable root: the job still gets its (in-memory) directory.
        let (_, w) = RunDir::create(&dir.path().join("sub"), "job-0002", &spec);
        assert!(w.expect("reported").contains("spec"));
        let _ = std::fs::remove_dir_all(&root);
    }
}
