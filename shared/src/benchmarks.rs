//! Benchmark problems behind the [`Problem`] trait: ZDT1–4, ZDT6 (Zitzler, Deb and Thiele 2000) and
//! DTLZ1, DTLZ2 (Deb, Thiele, Laumanns and Zitzler 2002), with their analytic Pareto fronts for IGD.
//! Definitions follow PaGMO 2 (`zdt`, `dtlz`) so that results are comparable with it.
//!
//! Constrained benchmarks, whose raw vectors carry the objective(s), the total constraint
//! violation `v` = sum of max(g_i, 0) and every constraint value g_i (feasible iff `v` = 0):
//!
//! - `g06` (Floudas and Pardalos 1987; problem g06 of the CEC 2006 suite, Liang et al. 2006):
//!   two variables, f* = -6961.81387558015 at x* = (14.095, 0.84296078921547957);
//!   raw `f, v, g1, g2`;
//! - `rosen-suzuki` (Rosen and Suzuki 1965; Hock and Schittkowski problem 43): four variables
//!   in [-10, 10] (the original is unbounded), f* = -44 at x* = (0, 1, 2, -1); raw
//!   `f, v, g1, g2, g3`;
//! - `constr` (Deb 2001, Deb, Pratap, Agarwal and Meyarivan 2002): bi-objective, two variables,
//!   raw `f1, f2, v, g1, g2`; Pareto front f2 = (7 - 9 f1) / f1 for f1 in [7/18, 2/3] and
//!   f2 = 1 / f1 for f1 in [2/3, 1];
//! - `tnk` (Tanaka et al. 1995; Deb 2001): bi-objective, x in [0, pi]^2, f = x, raw
//!   `f1, f2, v, g1, g2`; g1 = 1 + 0.1 cos(16 atan(x1 / x2)) - x1^2 - x2^2 (written with
//!   `atan2(x1, x2)`, equal for x2 > 0 and defined at the origin), g2 = (x1 - 0.5)^2 +
//!   (x2 - 0.5)^2 - 0.5; the front is the part of g1 = 0 inside g2 <= 0 that is non-dominated
//!   (disconnected), sampled by [`Benchmark::pareto_front`];
//! - `srn` (Srinivas and Deb 1994): bi-objective, x in [-20, 20]^2, raw `f1, f2, v, g1, g2`;
//!   Pareto set x1 = -2.5, x2 in [2.5, sqrt(218.75)], front f1 = 22.25 + t, f2 = -22.5 - t with
//!   t = (x2 - 1)^2.
//!
//! Pure: no I/O.

use crate::problem::{Bounds, EvalError, Problem};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Which benchmark.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BenchmarkKind {
    Zdt1,
    Zdt2,
    Zdt3,
    Zdt4,
    Zdt6,
    Dtlz1,
    Dtlz2,
    /// CEC 2006 g06 (single objective, two inequality constraints).
    G06,
    /// Rosen-Suzuki (Hock-Schittkowski 43: single objective, three inequality constraints).
    RosenSuzuki,
    /// CONSTR of Deb 2001 (two objectives, two inequality constraints).
    Constr,
    /// TNK (Tanaka et al. 1995; two objectives, two inequality constraints).
    Tnk,
    /// SRN (Srinivas and Deb 1994; two objectives, two inequality constraints).
    Srn,
}

impl BenchmarkKind {
    /// Parses `zdt1`, `ZDT1`, `dtlz2`, ...
    pub fn parse(name: &str) -> Option<Self> {
        Some(match name.to_ascii_lowercase().as_str() {
            "zdt1" => Self::Zdt1,
            "zdt2" => Self::Zdt2,
            "zdt3" => Self::Zdt3,
            "zdt4" => Self::Zdt4,
            "zdt6" => Self::Zdt6,
            "dtlz1" => Self::Dtlz1,
            "dtlz2" => Self::Dtlz2,
            "g06" => Self::G06,
            "rosen-suzuki" => Self::RosenSuzuki,
            "constr" => Self::Constr,
            "tnk" => Self::Tnk,
            "srn" => Self::Srn,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Zdt1 => "zdt1",
            Self::Zdt2 => "zdt2",
            Self::Zdt3 => "zdt3",
            Self::Zdt4 => "zdt4",
            Self::Zdt6 => "zdt6",
            Self::Dtlz1 => "dtlz1",
            Self::Dtlz2 => "dtlz2",
            Self::G06 => "g06",
            Self::RosenSuzuki => "rosen-suzuki",
            Self::Constr => "constr",
            Self::Tnk => "tnk",
            Self::Srn => "srn",
        }
    }

    /// Every benchmark name [`BenchmarkKind::parse`] knows, comma-separated (for messages).
    pub const KNOWN: &'static str =
        "zdt1, zdt2, zdt3, zdt4, zdt6, dtlz1, dtlz2, g06, rosen-suzuki, constr, tnk, srn";

    /// The constrained benchmarks (raw vector: objectives, `v`, then each g_i).
    pub fn is_constrained(self) -> bool {
        matches!(
            self,
            Self::G06 | Self::RosenSuzuki | Self::Constr | Self::Tnk | Self::Srn
        )
    }

    /// The conventional number of objectives: 2 for ZDT, 3 for DTLZ; for the constrained
    /// benchmarks the length of the raw vector (objectives, `v`, constraints).
    pub fn default_n_obj(self) -> usize {
        match self {
            Self::Dtlz1 | Self::Dtlz2 => 3,
            Self::G06 => 4,
            Self::RosenSuzuki => 5,
            Self::Constr | Self::Tnk | Self::Srn => 5,
            _ => 2,
        }
    }

    /// Names of the raw vector's components: `f1`, `f2`, ... for ZDT and DTLZ; `f, v, g1, g2`
    /// (g06), `f, v, g1, g2, g3` (rosen-suzuki), `f1, f2, v, g1, g2` (constr).
    pub fn raw_names(self, n_obj: usize) -> Vec<String> {
        let names: &[&str] = match self {
            Self::G06 => &["f", "v", "g1", "g2"],
            Self::RosenSuzuki => &["f", "v", "g1", "g2", "g3"],
            Self::Constr | Self::Tnk | Self::Srn => &["f1", "f2", "v", "g1", "g2"],
            _ => return (1..=n_obj).map(|i| format!("f{i}")).collect(),
        };
        names.iter().map(|s| s.to_string()).collect()
    }

    /// The objectives a job optimises when it gives no stages: every raw name for ZDT and
    /// DTLZ; `f` and `v` (objective and total violation) for g06 and rosen-suzuki; `f1`, `f2`
    /// for constr.
    pub fn default_objectives(self, n_obj: usize) -> Vec<String> {
        match self {
            Self::G06 | Self::RosenSuzuki => vec!["f".into(), "v".into()],
            Self::Constr | Self::Tnk | Self::Srn => vec!["f1".into(), "f2".into()],
            _ => self.raw_names(n_obj),
        }
    }

    /// Index of `v` (the total constraint violation) in the raw vector of a constrained
    /// benchmark.
    pub fn violation_index(self) -> Option<usize> {
        match self {
            Self::G06 | Self::RosenSuzuki => Some(1),
            Self::Constr | Self::Tnk | Self::Srn => Some(2),
            _ => None,
        }
    }

    /// The conventional dimension: 30 for ZDT1–3, 10 for ZDT4 and ZDT6, M + k − 1 for DTLZ
    /// (k = 5 for DTLZ1, 10 for DTLZ2).
    pub fn default_dim(self, n_obj: usize) -> usize {
        match self {
            Self::Zdt1 | Self::Zdt2 | Self::Zdt3 => 30,
            Self::Zdt4 | Self::Zdt6 => 10,
            Self::Dtlz1 => n_obj + 4,
            Self::Dtlz2 => n_obj + 9,
            Self::G06 | Self::Constr | Self::Tnk | Self::Srn => 2,
            Self::RosenSuzuki => 4,
        }
    }

    /// ZDT1-4 and ZDT6 (two objectives).
    pub fn is_zdt(self) -> bool {
        matches!(
            self,
            Self::Zdt1 | Self::Zdt2 | Self::Zdt3 | Self::Zdt4 | Self::Zdt6
        )
    }
}

/// A configured benchmark problem.
#[derive(Debug, Clone)]
pub struct Benchmark {
    kind: BenchmarkKind,
    n_obj: usize,
    bounds: Bounds,
}

impl Benchmark {
    /// A benchmark with its conventional dimension (and 3 objectives for DTLZ).
    pub fn new(kind: BenchmarkKind) -> Self {
        let n_obj = kind.default_n_obj();
        Self::with_dims(kind, kind.default_dim(n_obj), n_obj).expect("default dimensions are valid")
    }

    /// A benchmark with an explicit dimension and (for DTLZ) number of objectives.
    pub fn with_dims(kind: BenchmarkKind, dim: usize, n_obj: usize) -> Result<Self, EvalError> {
        if kind.is_constrained() {
            let (d, m) = (kind.default_dim(0), kind.default_n_obj());
            if dim != d || n_obj != m {
                return Err(EvalError::InvalidConfig(format!(
                    "{} has dimension {d} and a raw vector of {m} components, not dimension {dim} with {n_obj}",
                    kind.name()
                )));
            }
            let bounds = match kind {
                BenchmarkKind::G06 => Bounds {
                    lower: vec![13.0, 0.0],
                    upper: vec![100.0, 100.0],
                },
                BenchmarkKind::RosenSuzuki => Bounds::uniform(4, -10.0, 10.0),
                BenchmarkKind::Tnk => Bounds::uniform(2, 0.0, std::f64::consts::PI),
                BenchmarkKind::Srn => Bounds::uniform(2, -20.0, 20.0),
                _ => Bounds {
                    lower: vec![0.1, 0.0],
                    upper: vec![1.0, 5.0],
                },
            };
            return Ok(Self {
                kind,
                n_obj,
                bounds,
            });
        }
        if kind.is_zdt() {
            if n_obj != 2 {
                return Err(EvalError::InvalidConfig(format!(
                    "{} has 2 objectives, not {n_obj}",
                    kind.name()
                )));
            }
            if dim < 2 {
                return Err(EvalError::InvalidConfig(format!(
                    "{} needs dimension >= 2, got {dim}",
                    kind.name()
                )));
            }
        } else {
            if n_obj < 2 {
                return Err(EvalError::InvalidConfig(format!(
                    "{} needs at least 2 objectives, got {n_obj}",
                    kind.name()
                )));
            }
            if dim < n_obj {
                return Err(EvalError::InvalidConfig(format!(
                    "{} with {n_obj} objectives needs dimension >= {n_obj}, got {dim}",
                    kind.name()
                )));
            }
        }
        let mut bounds = Bounds::uniform(dim, 0.0, 1.0);
        if kind == BenchmarkKind::Zdt4 {
            for i in 1..dim {
                bounds.lower[i] = -5.0;
                bounds.upper[i] = 5.0;
            }
        }
        Ok(Self {
            kind,
            n_obj,
            bounds,
        })
    }

    pub fn kind(&self) -> BenchmarkKind {
        self.kind
    }

    /// Whether a raw vector of this benchmark is feasible: `v` = 0 for the constrained ones;
    /// always for ZDT and DTLZ.
    pub fn feasible(&self, raw: &[f64]) -> bool {
        match self.kind.violation_index() {
            Some(k) => raw.get(k).is_some_and(|v| *v == 0.0),
            None => true,
        }
    }

    /// Evaluates without bound checks (the caller has checked).
    fn eval_unchecked(&self, x: &[f64]) -> Vec<f64> {
        let n = x.len() as f64;
        // Objectives and constraints g_i <= 0 of a constrained benchmark as its raw vector:
        // objectives, v = sum of max(g_i, 0), the g_i.
        let constrained = |f: &[f64], g: &[f64]| {
            let v: f64 = g.iter().map(|gi| gi.max(0.0)).sum();
            let mut raw = f.to_vec();
            raw.push(v);
            raw.extend_from_slice(g);
            raw
        };
        match self.kind {
            BenchmarkKind::G06 => {
                let (x1, x2) = (x[0], x[1]);
                let f = (x1 - 10.0).powi(3) + (x2 - 20.0).powi(3);
                let g1 = -(x1 - 5.0).powi(2) - (x2 - 5.0).powi(2) + 100.0;
                let g2 = (x1 - 6.0).powi(2) + (x2 - 5.0).powi(2) - 82.81;
                constrained(&[f], &[g1, g2])
            }
            BenchmarkKind::RosenSuzuki => {
                let (x1, x2, x3, x4) = (x[0], x[1], x[2], x[3]);
                let f =
                    x1 * x1 + x2 * x2 + 2.0 * x3 * x3 + x4 * x4 - 5.0 * x1 - 5.0 * x2 - 21.0 * x3
                        + 7.0 * x4;
                let g1 = x1 * x1 + x2 * x2 + x3 * x3 + x4 * x4 + x1 - x2 + x3 - x4 - 8.0;
                let g2 = x1 * x1 + 2.0 * x2 * x2 + x3 * x3 + 2.0 * x4 * x4 - x1 - x4 - 10.0;
                let g3 = 2.0 * x1 * x1 + x2 * x2 + x3 * x3 + 2.0 * x1 - x2 - x4 - 5.0;
                constrained(&[f], &[g1, g2, g3])
            }
            BenchmarkKind::Constr => {
                let (x1, x2) = (x[0], x[1]);
                let g1 = 6.0 - x2 - 9.0 * x1;
                let g2 = 1.0 + x2 - 9.0 * x1;
                constrained(&[x1, (1.0 + x2) / x1], &[g1, g2])
            }
            BenchmarkKind::Tnk => {
                let (x1, x2) = (x[0], x[1]);
                let g1 = 1.0 + 0.1 * (16.0 * x1.atan2(x2)).cos() - x1 * x1 - x2 * x2;
                let g2 = (x1 - 0.5).powi(2) + (x2 - 0.5).powi(2) - 0.5;
                constrained(&[x1, x2], &[g1, g2])
            }
            BenchmarkKind::Srn => {
                let (x1, x2) = (x[0], x[1]);
                let f1 = 2.0 + (x1 - 2.0).powi(2) + (x2 - 1.0).powi(2);
                let f2 = 9.0 * x1 - (x2 - 1.0).powi(2);
                let g1 = x1 * x1 + x2 * x2 - 225.0;
                let g2 = x1 - 3.0 * x2 + 10.0;
                constrained(&[f1, f2], &[g1, g2])
            }
            BenchmarkKind::Zdt1 | BenchmarkKind::Zdt2 | BenchmarkKind::Zdt3 => {
                let f1 = x[0];
                let g = 1.0 + 9.0 * x[1..].iter().sum::<f64>() / (n - 1.0);
                let r = f1 / g;
                let h = match self.kind {
                    BenchmarkKind::Zdt1 => 1.0 - r.sqrt(),
                    BenchmarkKind::Zdt2 => 1.0 - r * r,
                    _ => 1.0 - r.sqrt() - r * (10.0 * PI * f1).sin(),
                };
                vec![f1, g * h]
            }
            BenchmarkKind::Zdt4 => {
                let f1 = x[0];
                let g = 1.0
                    + 10.0 * (n - 1.0)
                    + x[1..]
                        .iter()
                        .map(|&v| v * v - 10.0 * (4.0 * PI * v).cos())
                        .sum::<f64>();
                vec![f1, g * (1.0 - (f1 / g).sqrt())]
            }
            BenchmarkKind::Zdt6 => {
                let f1 = 1.0 - (-4.0 * x[0]).exp() * (6.0 * PI * x[0]).sin().powi(6);
                let g = 1.0 + 9.0 * (x[1..].iter().sum::<f64>() / (n - 1.0)).powf(0.25);
                vec![f1, g * (1.0 - (f1 / g).powi(2))]
            }
            BenchmarkKind::Dtlz1 => {
                let m = self.n_obj;
                let xm = &x[m - 1..];
                let k = xm.len() as f64;
                let g = 100.0
                    * (k + xm
                        .iter()
                        .map(|&v| (v - 0.5).powi(2) - (20.0 * PI * (v - 0.5)).cos())
                        .sum::<f64>());
                (0..m)
                    .map(|i| {
                        let mut f = 0.5 * (1.0 + g);
                        for &xj in &x[..m - 1 - i] {
                            f *= xj;
                        }
                        if i > 0 {
                            f *= 1.0 - x[m - 1 - i];
                        }
                        f
                    })
                    .collect()
            }
            BenchmarkKind::Dtlz2 => {
                let m = self.n_obj;
                let g: f64 = x[m - 1..].iter().map(|&v| (v - 0.5).powi(2)).sum();
                (0..m)
                    .map(|i| {
                        let mut f = 1.0 + g;
                        for &xj in &x[..m - 1 - i] {
                            f *= (xj * PI / 2.0).cos();
                        }
                        if i > 0 {
                            f *= (x[m - 1 - i] * PI / 2.0).sin();
                        }
                        f
                    })
                    .collect()
            }
        }
    }

    /// Points on the analytic Pareto front, for IGD. For 2 objectives `n` points evenly spaced in
    /// f1; for DTLZ with 3 or more objectives a simplex-lattice of about `n` points.
    pub fn pareto_front(&self, n: usize) -> Vec<Vec<f64>> {
        let n = n.max(2);
        match self.kind {
            // The single-objective ones: their optimum (objective, v = 0).
            BenchmarkKind::G06 => vec![vec![G06_F_STAR, 0.0]],
            BenchmarkKind::RosenSuzuki => vec![vec![-44.0, 0.0]],
            // CONSTR: f1 in [7/18, 1] evenly; f2 = (7 - 9 f1) / f1 up to 2/3, then 1 / f1.
            BenchmarkKind::Constr => (0..n)
                .map(|i| {
                    let f1 = 7.0 / 18.0 + (1.0 - 7.0 / 18.0) * i as f64 / (n - 1) as f64;
                    let f2 = if f1 <= 2.0 / 3.0 {
                        (7.0 - 9.0 * f1) / f1
                    } else {
                        1.0 / f1
                    };
                    vec![f1, f2]
                })
                .collect(),
            // TNK: g1 = 0 is r(phi)^2 = 1 + 0.1 cos(16 phi) with x = r (sin phi, cos phi);
            // 20 n angles in [0, pi/2], kept where g2 <= 0, then the non-dominated ones.
            BenchmarkKind::Tnk => {
                let m = 20 * n;
                let pts: Vec<Vec<f64>> = (0..=m)
                    .map(|i| {
                        let phi = std::f64::consts::FRAC_PI_2 * i as f64 / m as f64;
                        let r = (1.0 + 0.1 * (16.0 * phi).cos()).sqrt();
                        vec![r * phi.sin(), r * phi.cos()]
                    })
                    .filter(|p| (p[0] - 0.5).powi(2) + (p[1] - 0.5).powi(2) <= 0.5)
                    .collect();
                pts.iter()
                    .filter(|p| {
                        !pts.iter()
                            .any(|q| q[0] <= p[0] && q[1] <= p[1] && (q[0] < p[0] || q[1] < p[1]))
                    })
                    .cloned()
                    .collect()
            }
            // SRN: x1 = -2.5, x2 in [2.5, sqrt(218.75)] evenly.
            BenchmarkKind::Srn => (0..n)
                .map(|i| {
                    let x2 = 2.5 + (218.75f64.sqrt() - 2.5) * i as f64 / (n - 1) as f64;
                    let t = (x2 - 1.0).powi(2);
                    vec![22.25 + t, -22.5 - t]
                })
                .collect(),
            BenchmarkKind::Zdt1 | BenchmarkKind::Zdt4 => (0..n)
                .map(|i| {
                    let f1 = i as f64 / (n - 1) as f64;
                    vec![f1, 1.0 - f1.sqrt()]
                })
                .collect(),
            BenchmarkKind::Zdt2 => (0..n)
                .map(|i| {
                    let f1 = i as f64 / (n - 1) as f64;
                    vec![f1, 1.0 - f1 * f1]
                })
                .collect(),
            BenchmarkKind::Zdt6 => {
                // f1 ranges over [min f1, 1]; min of 1 - exp(-4x) sin^6(6 pi x) on [0, 1].
                let f1_min = 0.280_775_319_1;
                (0..n)
                    .map(|i| {
                        let f1 = f1_min + (1.0 - f1_min) * i as f64 / (n - 1) as f64;
                        vec![f1, 1.0 - f1 * f1]
                    })
                    .collect()
            }
            BenchmarkKind::Zdt3 => {
                // Sample the curve densely and keep its non-dominated part.
                let dense = 20 * n;
                let pts: Vec<[f64; 2]> = (0..dense)
                    .map(|i| {
                        let f1 = i as f64 / (dense - 1) as f64;
                        [f1, 1.0 - f1.sqrt() - f1 * (10.0 * PI * f1).sin()]
                    })
                    .collect();
                let mut front = Vec::new();
                let mut best_f2 = f64::INFINITY;
                // Sorted by f1 ascending: a point is non-dominated iff its f2 is below all earlier.
                for p in &pts {
                    if p[1] < best_f2 {
                        best_f2 = p[1];
                        front.push(vec![p[0], p[1]]);
                    }
                }
                front
            }
            BenchmarkKind::Dtlz1 | BenchmarkKind::Dtlz2 => {
                let m = self.n_obj;
                // Smallest H with C(H+m-1, m-1) >= n.
                let mut h = 1;
                while binomial(h + m - 1, m - 1) < n {
                    h += 1;
                }
                let mut out = Vec::new();
                let mut cur = vec![0usize; m];
                simplex_lattice(m, 0, h, &mut cur, &mut out);
                out.into_iter()
                    .map(|w| {
                        let w: Vec<f64> = w.iter().map(|&k| k as f64 / h as f64).collect();
                        if self.kind == BenchmarkKind::Dtlz1 {
                            w.iter().map(|v| 0.5 * v).collect()
                        } else {
                            let norm = w.iter().map(|v| v * v).sum::<f64>().sqrt();
                            w.iter().map(|v| v / norm).collect()
                        }
                    })
                    .collect()
            }
        }
    }
}

/// The optimum of g06 (Liang et al. 2006, the CEC 2006 technical report, Table 2).
pub const G06_F_STAR: f64 = -6_961.813_875_580_15;
/// Where g06 reaches [`G06_F_STAR`] (Liang et al. 2006).
pub const G06_X_STAR: [f64; 2] = [14.095, 0.842_960_789_215_479_6];

fn binomial(n: usize, k: usize) -> usize {
    let mut r: usize = 1;
    for i in 0..k {
        r = r * (n - i) / (i + 1);
    }
    r
}

fn simplex_lattice(
    m: usize,
    idx: usize,
    left: usize,
    cur: &mut Vec<usize>,
    out: &mut Vec<Vec<usize>>,
) {
    if idx == m - 1 {
        cur[idx] = left;
        out.push(cur.clone());
        return;
    }
    for k in 0..=left {
        cur[idx] = k;
        simplex_lattice(m, idx + 1, left - k, cur, out);
    }
}

impl Problem for Benchmark {
    fn name(&self) -> String {
        self.kind.name().to_string()
    }
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }
    fn n_obj(&self) -> usize {
        self.n_obj
    }
    fn fitness(&self, x: &[f64]) -> Result<Vec<f64>, EvalError> {
        self.bounds.check(x)?;
        Ok(self.eval_unchecked(x))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ZDT1 at x = (f1, 0, ..., 0) lies on the front f2 = 1 − sqrt(f1) (Zitzler et al. 2000).
    /// Tolerance 1e-15: the expression is evaluated exactly as the definition.
    #[test]
    fn val_zdt_fronts_at_optimal_g() {
        for kind in [
            BenchmarkKind::Zdt1,
            BenchmarkKind::Zdt2,
            BenchmarkKind::Zdt3,
        ] {
            let p = Benchmark::new(kind);
            let mut x = vec![0.0; 30];
            x[0] = 0.25;
            let f = p.fitness(&x).unwrap();
            let expect = match kind {
                BenchmarkKind::Zdt1 => 0.5,
                BenchmarkKind::Zdt2 => 1.0 - 0.0625,
                _ => 0.5 - 0.25 * (2.5 * PI).sin(),
            };
            assert!((f[1] - expect).abs() < 1e-15, "{kind:?}: {f:?}");
        }
        // ZDT4: g = 1 at x_i = 0.
        let p = Benchmark::new(BenchmarkKind::Zdt4);
        let mut x = vec![0.0; 10];
        x[0] = 0.36;
        assert!((p.fitness(&x).unwrap()[1] - 0.4).abs() < 1e-12);
        // ZDT6 at x1 = 0: f1 = 1, f2 = 0.
        let p = Benchmark::new(BenchmarkKind::Zdt6);
        let f = p.fitness(&[0.0; 10]).unwrap();
        assert!((f[0] - 1.0).abs() < 1e-15 && f[1].abs() < 1e-15);
    }

    /// DTLZ1 optimal points (x_M = 0.5) lie on sum f = 0.5; DTLZ2 on the unit sphere
    /// (Deb et al. 2002). Tolerance 1e-12.
    #[test]
    fn val_dtlz_fronts_at_optimal_g() {
        let p = Benchmark::new(BenchmarkKind::Dtlz1);
        let mut x = vec![0.5; p.dim()];
        x[0] = 0.3;
        x[1] = 0.8;
        let f = p.fitness(&x).unwrap();
        assert!((f.iter().sum::<f64>() - 0.5).abs() < 1e-12, "{f:?}");
        let p = Benchmark::new(BenchmarkKind::Dtlz2);
        let mut y = vec![0.5; p.dim()];
        y[0] = 0.3;
        y[1] = 0.8;
        let f = p.fitness(&y).unwrap();
        assert!((f.iter().map(|v| v * v).sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn fronts_are_on_the_analytic_curves() {
        let p = Benchmark::new(BenchmarkKind::Dtlz2);
        let front = p.pareto_front(100);
        assert!(front.len() >= 100);
        for f in &front {
            assert!((f.iter().map(|v| v * v).sum::<f64>() - 1.0).abs() < 1e-12);
        }
        let z3 = Benchmark::new(BenchmarkKind::Zdt3).pareto_front(100);
        // The ZDT3 front is disconnected: f2 ranges down to about -0.7733.
        let min_f2 = z3.iter().map(|f| f[1]).fold(f64::INFINITY, f64::min);
        assert!((min_f2 + 0.7733).abs() < 2e-3, "{min_f2}");
    }

    /// The constrained benchmarks at their published optima: g06 (Liang et al. 2006) f* =
    /// -6961.81387558015 within 1e-6 and every constraint within 1e-9 of active; Rosen-Suzuki
    /// (Hock and Schittkowski 43) f* = -44 exactly at (0, 1, 2, -1), feasible (g1 = g3 = 0
    /// active, g2 = -1); CONSTR's front points are on the two constraint-bounded branches.
    #[test]
    fn val_constrained_benchmarks_at_their_optima() {
        let p = Benchmark::new(BenchmarkKind::G06);
        let r = p.fitness(&G06_X_STAR).unwrap();
        assert_eq!(r.len(), 4);
        assert!((r[0] - G06_F_STAR).abs() < 1e-6, "{r:?}");
        assert!(
            r[1] < 1e-9 && r[2].abs() < 1e-9 && r[3].abs() < 1e-9,
            "{r:?}"
        );
        let p = Benchmark::new(BenchmarkKind::RosenSuzuki);
        let r = p.fitness(&[0.0, 1.0, 2.0, -1.0]).unwrap();
        assert_eq!(r, vec![-44.0, 0.0, 0.0, -1.0, 0.0]);
        assert!(p.feasible(&r));
        assert!(!p.feasible(&p.fitness(&[0.0, 0.0, 3.0, 0.0]).unwrap()));
        let p = Benchmark::new(BenchmarkKind::Constr);
        assert_eq!(p.dim(), 2);
        let front = p.pareto_front(12);
        assert_eq!(front[0], vec![7.0 / 18.0, 9.0]);
        assert!((front[11][1] - 1.0).abs() < 1e-15);
        // A point of each branch is feasible: (0.7, 0) on f2 = 1 / f1, (0.5, 1.5) on g1 = 0.
        let r = p.fitness(&[0.7, 0.0]).unwrap();
        assert!(p.feasible(&r) && (r[1] - 1.0 / 0.7).abs() < 1e-15, "{r:?}");
        let r = p.fitness(&[0.5, 6.0 - 4.5]).unwrap();
        assert!(p.feasible(&r) && (r[1] - 5.0).abs() < 1e-12, "{r:?}");
        assert!(!p.feasible(&p.fitness(&[0.2, 0.0]).unwrap()));
        // TNK: front points lie on g1 = 0 with g2 <= 0; SRN: front points are feasible and
        // have x1 = -2.5.
        let p = Benchmark::new(BenchmarkKind::Tnk);
        let front = p.pareto_front(100);
        assert!(front.len() > 500, "{}", front.len());
        for f in &front {
            let r = p.fitness(f).unwrap();
            assert!(r[3].abs() < 1e-12 && r[4] <= 0.0, "{r:?}");
        }
        let p = Benchmark::new(BenchmarkKind::Srn);
        let front = p.pareto_front(50);
        for (i, f) in front.iter().enumerate() {
            let x2 = 2.5 + (218.75f64.sqrt() - 2.5) * i as f64 / 49.0;
            let r = p.fitness(&[-2.5, x2]).unwrap();
            assert!(
                (r[0] - f[0]).abs() < 1e-9 && (r[1] - f[1]).abs() < 1e-9,
                "{r:?} {f:?}"
            );
            assert!(r[2] < 1e-9, "{r:?}");
        }
        assert!(Benchmark::with_dims(BenchmarkKind::G06, 3, 4).is_err());
        assert_eq!(
            BenchmarkKind::Constr.raw_names(0),
            vec!["f1", "f2", "v", "g1", "g2"]
        );
    }

    #[test]
    fn bad_input_is_a_typed_error() {
        let p = Benchmark::new(BenchmarkKind::Zdt1);
        assert!(matches!(
            p.fitness(&[0.5; 3]),
            Err(EvalError::WrongLength { .. })
        ));
        let mut x = vec![0.5; 30];
        x[4] = f64::NAN;
        assert!(matches!(
            p.fitness(&x),
            Err(EvalError::NonFinite { index: 4, .. })
        ));
        assert!(Benchmark::with_dims(BenchmarkKind::Zdt1, 30, 3).is_err());
        assert!(Benchmark::with_dims(BenchmarkKind::Dtlz2, 2, 3).is_err());
    }
}
