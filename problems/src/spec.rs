//! The problem part of a job spec: [`ProblemSpec`] (a benchmark or an ascent table, and optional
//! bounds) in its serde form (TOML job files, the run directory's `spec.json`) and its protobuf
//! form (`pb::ProblemSpec`). `TryFrom<pb::X>` destructures every field so that a new proto field
//! breaks the build here. Pure: no I/O.

use crate::SpecError;
use ascent_proto::pb;
use ascent_shared::Bounds;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

fn err(field: impl Into<String>, message: impl Into<String>) -> SpecError {
    SpecError::new(field, message)
}

/// The problem: exactly one of `benchmark` and `ascent`, and optional bounds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub benchmark: Option<BenchmarkSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ascent: Option<AscentSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bounds: Option<Bounds>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BenchmarkSpec {
    /// zdt1, zdt2, zdt3, zdt4, zdt6, dtlz1, dtlz2, and the constrained g06, rosen-suzuki,
    /// constr, tnk, srn (`ascent_shared::benchmarks::BenchmarkKind::KNOWN`).
    pub name: String,
    /// 0 or absent = conventional dimension.
    #[serde(default)]
    pub dim: u32,
    /// 0 or absent = conventional number of objectives.
    #[serde(default)]
    pub n_obj: u32,
}

/// An ascent problem: the simulator's `AscentConfig` as a table (`phase`, `parameter_set`,
/// `nodes`, `constraints`, `bounds`, `initial_controls`, `objectives`, ...; see docs/jobs.md).
/// Parsed (unknown settings refused) when the job is validated.
pub type AscentSpec = BTreeMap<String, serde_json::Value>;

impl ProblemSpec {
    /// Refuses a problem larger than `max_dim` (`--max-dimension` of the coordinator and of
    /// the worker) before anything of its size is allocated: the benchmark's dimension and
    /// number of objectives, an ascent problem's `nodes`, and the bounds' lengths. The error is
    /// (field path, message).
    pub fn check_dimension(&self, max_dim: u32) -> Result<(), (String, String)> {
        let too_big = |field: String, got: String| {
            Err((
                field,
                format!("must be <= {max_dim} (--max-dimension), got {got}"),
            ))
        };
        if let Some(b) = &self.benchmark {
            if b.dim > max_dim {
                return too_big("problem.benchmark.dim".into(), b.dim.to_string());
            }
            if b.n_obj > max_dim {
                return too_big("problem.benchmark.n_obj".into(), b.n_obj.to_string());
            }
        }
        if let Some(a) = &self.ascent {
            let mut stack: Vec<(String, &serde_json::Value)> = a
                .iter()
                .map(|(k, v)| (format!("problem.ascent.{k}"), v))
                .collect();
            while let Some((path, v)) = stack.pop() {
                match v {
                    serde_json::Value::Object(m) => {
                        stack.extend(m.iter().map(|(k, v)| (format!("{path}.{k}"), v)))
                    }
                    serde_json::Value::Array(xs) => stack.extend(
                        xs.iter()
                            .enumerate()
                            .map(|(i, v)| (format!("{path}[{i}]"), v)),
                    ),
                    serde_json::Value::Number(n)
                        if path.ends_with(".nodes")
                            && n.as_f64().is_some_and(|n| n > f64::from(max_dim)) =>
                    {
                        return too_big(path, n.to_string());
                    }
                    _ => {}
                }
            }
        }
        if let Some(b) = &self.bounds {
            for (name, v) in [("lower", &b.lower), ("upper", &b.upper)] {
                if v.len() > max_dim as usize {
                    return Err((
                        format!("problem.bounds.{name}"),
                        format!(
                            "has {} entries, must be <= {max_dim} (--max-dimension)",
                            v.len()
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    pub fn to_pb(&self) -> pb::ProblemSpec {
        let kind = if let Some(b) = &self.benchmark {
            Some(pb::problem_spec::Kind::Benchmark(pb::BenchmarkProblem {
                name: b.name.clone(),
                dim: u64::from(b.dim),
                n_obj: u64::from(b.n_obj),
            }))
        } else {
            self.ascent
                .as_ref()
                .map(|a| pb::problem_spec::Kind::Ascent(ascent_to_pb(a)))
        };
        pb::ProblemSpec {
            kind,
            bounds: self.bounds.as_ref().map(|b| pb::Bounds {
                lower: b.lower.clone(),
                upper: b.upper.clone(),
            }),
        }
    }
}

/// A count or index of the wire form (uint64 in the proto, issue #27 item 6) as the spec's
/// `u32`. A value that does not fit is refused naming `field`: with `cap` (the server's limit
/// and its flag, e.g. `(10000, "--max-dimension")`) in the words of that cap's own check,
/// `must be <= 10000 (--max-dimension), got 4294967301`; without, `must be <= 4294967295`.
/// (With uint32 fields prost kept the low 32 bits: 2^32 + 5 was accepted as 5.)
pub fn narrow(
    field: impl FnOnce() -> String,
    v: u64,
    cap: Option<(u32, &str)>,
) -> Result<u32, SpecError> {
    u32::try_from(v).map_err(|_| {
        let bound = match cap {
            Some((c, flag)) => format!("{c} ({flag})"),
            None => u32::MAX.to_string(),
        };
        err(field(), format!("must be <= {bound}, got {v}"))
    })
}

impl TryFrom<pb::ProblemSpec> for ProblemSpec {
    type Error = SpecError;
    fn try_from(p: pb::ProblemSpec) -> Result<Self, SpecError> {
        ProblemSpec::from_pb(p, None)
    }
}

impl ProblemSpec {
    /// The spec of a request's `pb::ProblemSpec`. `max_dim` is the server's `--max-dimension`:
    /// a benchmark dimension or objective count beyond `u32` is refused in its words
    /// ([`narrow`]); smaller values are checked by [`ProblemSpec::check_dimension`].
    pub fn from_pb(p: pb::ProblemSpec, max_dim: Option<u32>) -> Result<Self, SpecError> {
        let pb::ProblemSpec { kind, bounds } = p;
        let cap = max_dim.map(|m| (m, "--max-dimension"));
        let (benchmark, ascent) = match kind {
            None => return Err(err("problem", "needs a benchmark or an ascent problem")),
            Some(pb::problem_spec::Kind::Benchmark(pb::BenchmarkProblem { name, dim, n_obj })) => {
                let dim = narrow(|| "problem.benchmark.dim".into(), dim, cap)?;
                let n_obj = narrow(|| "problem.benchmark.n_obj".into(), n_obj, cap)?;
                (Some(BenchmarkSpec { name, dim, n_obj }), None)
            }
            Some(pb::problem_spec::Kind::Ascent(a)) => (None, Some(ascent_from_pb(a)?)),
        };
        let bounds = bounds.map(|pb::Bounds { lower, upper }| Bounds { lower, upper });
        Ok(ProblemSpec {
            benchmark,
            ascent,
            bounds,
        })
    }
}

fn ascent_to_pb(a: &AscentSpec) -> pb::AscentProblem {
    let mut rest = a.clone();
    let phase = match rest.remove("phase") {
        Some(serde_json::Value::String(s)) => s,
        Some(other) => other.to_string(),
        None => String::new(),
    };
    let parameter_set = match rest.remove("parameter_set") {
        Some(serde_json::Value::String(s)) => s,
        Some(other) => {
            rest.insert("parameter_set".into(), other);
            String::new()
        }
        None => String::new(),
    };
    let nodes = match rest.get("nodes").and_then(|v| v.as_u64()) {
        Some(n) if n > 0 => {
            rest.remove("nodes");
            n
        }
        _ => 0,
    };
    let mut constraints = BTreeMap::new();
    if let Some(serde_json::Value::Object(c)) = rest.get("constraints") {
        if c.values().all(|v| v.is_number()) {
            for (k, v) in c {
                constraints.insert(k.clone(), v.as_f64().unwrap_or(f64::NAN));
            }
            rest.remove("constraints");
        }
    }
    let config_json = if rest.is_empty() {
        String::new()
    } else {
        serde_json::to_string(&rest).unwrap_or_default()
    };
    pb::AscentProblem {
        phase,
        parameter_set,
        nodes,
        constraints,
        config_json,
    }
}

/// Largest `problem.ascent.config_json` accepted, bytes. A real configuration is a few KB. The
/// text is refused before it is parsed: a JSON value tree takes many times its text, and a
/// refused 59 MB string used to raise the coordinator's RSS to 1.9 GB (issue #27 item 3).
pub const MAX_CONFIG_JSON_BYTES: usize = 1 << 20;

fn ascent_from_pb(a: pb::AscentProblem) -> Result<AscentSpec, SpecError> {
    let pb::AscentProblem {
        phase,
        parameter_set,
        nodes,
        constraints,
        config_json,
    } = a;
    if config_json.len() > MAX_CONFIG_JSON_BYTES {
        return Err(err(
            "problem.ascent.config_json",
            format!(
                "has {} bytes, must be <= {MAX_CONFIG_JSON_BYTES}",
                config_json.len()
            ),
        ));
    }
    let mut t: AscentSpec = if config_json.trim().is_empty() {
        BTreeMap::new()
    } else {
        serde_json::from_str(&config_json).map_err(|e| {
            err(
                "problem.ascent.config_json",
                format!("not a JSON object: {e}"),
            )
        })?
    };
    if !phase.is_empty() {
        t.insert("phase".into(), serde_json::Value::String(phase));
    }
    if !parameter_set.is_empty() {
        t.insert(
            "parameter_set".into(),
            serde_json::Value::String(parameter_set),
        );
    }
    if nodes > 0 {
        t.insert("nodes".into(), serde_json::Value::from(nodes));
    }
    if !constraints.is_empty() {
        let obj: serde_json::Map<String, serde_json::Value> = constraints
            .into_iter()
            .map(|(k, v)| {
                (
                    k,
                    serde_json::Number::from_f64(v)
                        .map(serde_json::Value::Number)
                        .unwrap_or(serde_json::Value::Null),
                )
            })
            .collect();
        t.insert("constraints".into(), serde_json::Value::Object(obj));
    }
    Ok(t)
}
