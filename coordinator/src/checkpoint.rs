//! Job checkpoints (docs/jobs.md, "Checkpoints and restart"): everything a sync-mode job loop
//! needs to continue bit for bit from a generation boundary, written into the job's run
//! directory as `checkpoint.json` (temporary file, fsync, rename, fsync of the directory).
//!
//! A checkpoint starts with its [`FORMAT_VERSION`] and the [`spec_hash`] of the job's spec. On
//! load both are checked *before* the rest is parsed: a checkpoint of another format or of
//! another spec is refused with [`CheckpointError::Version`] or [`CheckpointError::SpecHash`],
//! never misread. Floats round-trip bit-exactly: serde_json is built with `float_roundtrip`
//! and writes shortest round-trip decimals; raw objective vectors (which may hold any finite
//! or non-finite value) are stored as IEEE-754 bit patterns.

use crate::archipelago::{
    IslandState, MigrationRecord, MigratorState, Plan, Run, RunState, ShrinkRecord,
};
use ascent_proto::pb;
use serde::{Deserialize, Serialize};

/// Format of [`Checkpoint`]; bump on any change of its fields or of an algorithm's state that an
/// older checkpoint cannot be read into (a field added with a serde default, like
/// [`Checkpoint::shrinks`], keeps the version: an older checkpoint reads as having none).
pub const FORMAT_VERSION: u32 = 1;

/// File name of a job's checkpoint in its run directory.
pub const FILE_NAME: &str = "checkpoint.json";

/// Why a checkpoint cannot be used.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum CheckpointError {
    #[error("checkpoint {path}: cannot read: {message}")]
    Io { path: String, message: String },
    #[error("checkpoint {path}: format version {found} is not this coordinator's version {expected}; refusing to resume from it")]
    Version {
        path: String,
        found: String,
        expected: u32,
    },
    #[error("checkpoint {path}: spec hash {found} does not match the job's spec (hash {expected}); refusing to resume from it")]
    SpecHash {
        path: String,
        found: String,
        expected: String,
    },
    #[error("checkpoint {path}: unreadable: {message}")]
    Parse { path: String, message: String },
    #[error("checkpoint {path}: inconsistent with the job: {message}")]
    Invalid { path: String, message: String },
}

/// The spec's identity in a checkpoint: the one spec hash of the workspace.
pub use crate::spec::spec_hash;

/// A hypervolume sample (pb::HypervolumeSample).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HvSample {
    pub generation: u32,
    pub stage: u32,
    pub union: f64,
    pub islands: Vec<f64>,
}

/// A quarantined vector (pb::QuarantinedVector).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Quarantined {
    pub island: u32,
    pub generation: u32,
    pub x: Vec<f64>,
    pub attempts: u32,
    pub reason: String,
}

/// The state of a sync-mode job at the boundary after generation `generation` (its stage
/// switch and migration barrier done, its progress event sent): the run's [`RunState`]
/// (`generation`, `stage`, `islands`, `migrator`, kept as top-level fields of the file) and what
/// the service keeps around it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    pub format_version: u32,
    pub spec_hash: String,
    pub job_id: String,
    /// Completed generations.
    pub generation: u64,
    pub stage: usize,
    pub evaluations: u64,
    pub failed_evaluations: u64,
    /// Wall time and dispatch time so far (s), so that time limits and figures continue.
    pub wall_time_s: f64,
    pub dispatch_time_s: f64,
    /// Restarts before this checkpoint was written.
    pub restarts: u32,
    pub reference: Vec<f64>,
    pub islands: Vec<IslandState>,
    pub migrator: MigratorState,
    pub migrations: Vec<MigrationRecord>,
    pub hypervolume_history: Vec<HvSample>,
    pub quarantined: Vec<Quarantined>,
    /// The bounds shrinks made so far (`JobResult.shrinks`).
    #[serde(default)]
    pub shrinks: Vec<ShrinkRecord>,
    /// Set when the checkpoint was taken during the refinement after the global stages
    /// (`generation` is then the last one): its state at an iteration boundary.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refine: Option<RefineCheckpoint>,
}

/// The refinement part of a checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RefineCheckpoint {
    /// Every search (starts, centres, steps, counters; raw vectors as IEEE-754 bits).
    pub state: ascent_moo::refine::RefineState,
    /// Why the global stages stopped (the start of the final message).
    pub global_stop: String,
}

/// A shrink record from its protobuf form (`JobResult.shrinks`).
pub fn shrink_from_pb(s: &pb::ShrinkRecord) -> ShrinkRecord {
    ShrinkRecord {
        stage: s.stage as usize,
        generation: u64::from(s.generation),
        island: s.island as usize,
        x: s.x.clone(),
        raw: s.raw.clone(),
        feasible: s.feasible,
        lower: s.lower.clone(),
        upper: s.upper.clone(),
    }
}

/// The protobuf form of a shrink record (`JobResult.shrinks`).
pub fn shrink_to_pb(r: &ShrinkRecord) -> pb::ShrinkRecord {
    pb::ShrinkRecord {
        stage: r.stage as u32,
        generation: r.generation as u32,
        island: r.island as u32,
        x: r.x.clone(),
        raw: r.raw.clone(),
        feasible: r.feasible,
        lower: r.lower.clone(),
        upper: r.upper.clone(),
    }
}

pub fn hv_to_pb(h: &HvSample) -> pb::HypervolumeSample {
    pb::HypervolumeSample {
        generation: h.generation,
        stage: h.stage,
        union: h.union,
        islands: h.islands.clone(),
    }
}

pub fn hv_from_pb(h: &pb::HypervolumeSample) -> HvSample {
    HvSample {
        generation: h.generation,
        stage: h.stage,
        union: h.union,
        islands: h.islands.clone(),
    }
}

pub fn quarantined_to_pb(q: &Quarantined) -> pb::QuarantinedVector {
    pb::QuarantinedVector {
        island: q.island,
        generation: q.generation,
        x: q.x.clone(),
        attempts: q.attempts,
        reason: q.reason.clone(),
    }
}

pub fn quarantined_from_pb(q: &pb::QuarantinedVector) -> Quarantined {
    Quarantined {
        island: q.island,
        generation: q.generation,
        x: q.x.clone(),
        attempts: q.attempts,
        reason: q.reason.clone(),
    }
}

impl Checkpoint {
    /// JSON bytes of the checkpoint.
    pub fn to_bytes(&self) -> Vec<u8> {
        serde_json::to_vec(self).unwrap_or_default()
    }

    /// Parses a checkpoint, checking the format version and the spec hash before anything
    /// else. `path` only names the file in errors.
    pub fn parse(bytes: &[u8], path: &str, expected_hash: &str) -> Result<Self, CheckpointError> {
        let v: serde_json::Value =
            serde_json::from_slice(bytes).map_err(|e| CheckpointError::Parse {
                path: path.into(),
                message: e.to_string(),
            })?;
        let version = v.get("format_version");
        if version.and_then(|x| x.as_u64()) != Some(u64::from(FORMAT_VERSION)) {
            return Err(CheckpointError::Version {
                path: path.into(),
                found: version
                    .map(|x| x.to_string())
                    .unwrap_or_else(|| "(none)".into()),
                expected: FORMAT_VERSION,
            });
        }
        let hash = v.get("spec_hash").and_then(|h| h.as_str()).unwrap_or("");
        if hash != expected_hash {
            return Err(CheckpointError::SpecHash {
                path: path.into(),
                found: hash.into(),
                expected: expected_hash.into(),
            });
        }
        serde_json::from_value(v).map_err(|e| CheckpointError::Parse {
            path: path.into(),
            message: e.to_string(),
        })
    }

    /// The run's part of the checkpoint.
    pub fn run_state(&self) -> RunState {
        RunState {
            generation: self.generation,
            stage: self.stage,
            islands: self.islands.clone(),
            migrator: self.migrator.clone(),
        }
    }

    /// The run of `plan` continued from the checkpoint ([`Run::restore`]; the island count, the
    /// stage and each island's objectives and dimension are checked against the plan).
    pub fn restore_run(&self, plan: Plan, path: &str) -> Result<Run, CheckpointError> {
        Run::restore(plan, self.run_state()).map_err(|message| CheckpointError::Invalid {
            path: path.into(),
            message,
        })
    }
}
