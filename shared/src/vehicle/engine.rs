//! Scramjet propulsion as tables over (Mach, dynamic pressure, equivalence ratio).
//!
//! TM-102610 gives C_T and Isp of the winged-cone scramjet as graphs of (M, q, phi) that have
//! never been published as data, so the project flies the documented **surrogate** of
//! `wcc-data/MODEL.md` (see [`surrogate`] for its closed form). The engine itself only knows
//! tables, loaded from a data file (`data/engine_surrogate_table.json`, format in
//! `data/README.md`), so digitised original tables can replace the surrogate without code
//! changes.
//!
//! # Table quantities
//! * thrust coefficient `K_T(M, q, phi)`: thrust is `T = q K_T V^n` with the file's
//!   `velocity_exponent` n. The surrogate's `T/q = 0.0292 * 2 A_eff g0 Isp / V * f(phi)` depends on
//!   the velocity as well as on Mach (the captured air flow is `rho V A_eff = 2 q A_eff / V`), so
//!   its file stores `K_T = T V / q` (m^3/s) with n = -1. A digitised `C_T S_ref = T / q` (m^2)
//!   table would use n = 0.
//! * specific impulse `Isp(M, q, phi)`, s (the effective value `T / (g0 mdot_f)`).
//!
//! # Evaluation
//! Bilinear in (Mach, q) and piecewise linear in phi, applied to **thrust and fuel flow** (the
//! fuel-flow coefficient `K_T / (g0 Isp)` is formed once at load): for the surrogate both are
//! exactly piecewise linear in phi (kink at phi = 1), so phi interpolation adds no error, and
//! `Isp_eff = T / (g0 mdot_f)` of the result is consistent by construction. Mach and q are
//! clamped to the table (Mach 0-24 for the surrogate, which also implements "Isp clamped at
//! M 24"; the surrogate is q-independent). Above the last phi node the last segment is
//! extrapolated linearly (for the surrogate that is exactly `T1 (1 + 0.3 (phi - 1))`); phi <= 0
//! gives no thrust and no fuel flow.
//!
//! For speed the Mach cell is found through a bucket table (4 buckets per node, no binary
//! search; the same cell as a search, tested), a table whose q planes are all equal (the
//! surrogate) skips the q interpolation, and the phi segment can be computed once per held
//! phi ([`Engine::phi_segment`], then [`Engine::thrust_and_fuel_flow`]: the thrust and fuel
//! flow of [`Engine::evaluate`] without the Isp).
//!
//! Degenerate inputs never panic: q <= 0, V <= 0 or any NaN input gives zero thrust and fuel
//! flow (Isp is still reported, from the table at the clamped point).
//!
//! Pure: no I/O (the table is embedded at compile time), no global state.

use super::error::VehicleError;
use crate::env::constants::G0_M_S2;
use serde::Deserialize;

/// The embedded surrogate table file.
pub const ENGINE_SURROGATE_JSON: &str = include_str!("../../data/engine_surrogate_table.json");

/// Engine output at one operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EngineOutput {
    /// Thrust along the engine axis, N.
    pub thrust_n: f64,
    /// Fuel mass flow, kg/s.
    pub fuel_flow_kg_s: f64,
    /// Effective specific impulse T / (g0 mdot_f), s.
    pub isp_s: f64,
}

#[derive(Debug, Deserialize)]
struct EngineFileJson {
    format: String,
    format_version: u32,
    velocity_exponent: i32,
    q_pa: Vec<f64>,
    mach: Vec<f64>,
    phi: Vec<f64>,
    thrust_coefficient: Vec<Vec<Vec<f64>>>,
    isp_s: Vec<Vec<Vec<f64>>>,
}

/// Scramjet engine held as tables (see the module docs).
#[derive(Debug, Clone)]
pub struct Engine {
    velocity_exponent: i32,
    q_pa: Vec<f64>,
    mach: Vec<f64>,
    phi: Vec<f64>,
    /// `[q][mach][phi]`
    thrust: Vec<f64>,
    /// Isp, `[q][mach][phi]` (reported where there is no fuel flow)
    isp: Vec<f64>,
    /// `[thrust, fuel-flow]` coefficient pairs, `[q][mach][phi]`: the thrust coefficient and
    /// the fuel-flow coefficient K_T / (g0 Isp), interleaved (one phi segment, one cache line).
    tf: Vec<[f64; 2]>,
    /// Every q plane equals the first: the (Mach, q) interpolation reduces to Mach only.
    q_independent: bool,
    /// Mach lookup: `mach_lut[b]` is a node index at or below the cell of any Mach in bucket
    /// `b` (buckets of width `1 / mach_lut_scale` from the first node).
    mach_lut: Vec<u32>,
    mach_lut_scale: f64,
    /// 1 / (width of Mach cell i).
    mach_inv_width: Vec<f64>,
}

/// Equivalence-ratio segment of the table for one phi (phi > 0): the segment index and the
/// fraction in it. Computed once per held phi by [`Engine::phi_segment`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhiSegment {
    k: usize,
    u: f64,
}

/// Buckets of the Mach lookup table per table node (about 4: at most a few nodes per bucket).
const MACH_LUT_PER_NODE: usize = 4;

/// Upper bound on the number of phi nodes (profiles are stack arrays).
pub const MAX_PHI_NODES: usize = 16;

/// Index of the lower node of the cell containing `x` (clamped) and the fraction in the cell.
#[inline]
fn locate(nodes: &[f64], x: f64) -> (usize, f64) {
    let n = nodes.len();
    if n < 2 {
        return (0, 0.0);
    }
    let x = if x.is_nan() {
        nodes[0]
    } else {
        x.clamp(nodes[0], nodes[n - 1])
    };
    let i = nodes
        .partition_point(|&v| v <= x)
        .saturating_sub(1)
        .min(n - 2);
    (i, (x - nodes[i]) / (nodes[i + 1] - nodes[i]))
}

/// Bucket table of [`Engine::locate_mach`]: `MACH_LUT_PER_NODE` buckets per node over the node
/// range; entry b is the last node at or below the bucket's start, less one (a margin for the
/// rounding of the bucket index), so that a forward scan from it finds the cell of [`locate`].
fn mach_lookup(nodes: &[f64]) -> (Vec<u32>, f64) {
    let n = nodes.len();
    let n_b = (MACH_LUT_PER_NODE * n).max(1);
    let scale = n_b as f64 / (nodes[n - 1] - nodes[0]);
    let lut = (0..n_b)
        .map(|b| {
            let start = nodes[0] + b as f64 / scale;
            let i = nodes.partition_point(|&v| v <= start).saturating_sub(2);
            i.min(n - 2) as u32
        })
        .collect();
    (lut, scale)
}

fn strictly_increasing(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite()) && v.windows(2).all(|w| w[1] > w[0])
}

impl Engine {
    /// The surrogate scramjet of MODEL.md (embedded table).
    pub fn wcc_surrogate() -> Self {
        // The embedded file is validated by the tests (val_engine_*); parsing cannot fail.
        Self::from_json_str(ENGINE_SURROGATE_JSON).expect("embedded engine table is valid")
    }

    /// Parse and validate an `ascent-engine-table` file (format_version 1, see data/README.md).
    pub fn from_json_str(s: &str) -> Result<Self, VehicleError> {
        let f: EngineFileJson = serde_json::from_str(s)?;
        let err = |m: &str| Err(VehicleError::EngineData(m.to_string()));
        if f.format != "ascent-engine-table" || f.format_version != 1 {
            return err("not an ascent-engine-table file of format_version 1");
        }
        if !(f.velocity_exponent == -1 || f.velocity_exponent == 0) {
            return err("velocity_exponent must be -1 or 0");
        }
        if f.q_pa.is_empty() || !strictly_increasing(&f.q_pa) {
            return err("q_pa must be a non-empty increasing list");
        }
        if f.mach.len() < 2 || !strictly_increasing(&f.mach) {
            return err("mach must have at least two increasing nodes");
        }
        if f.phi.len() < 2 || f.phi.len() > MAX_PHI_NODES || !strictly_increasing(&f.phi) {
            return err("phi must have 2..16 increasing nodes");
        }
        if f.phi[0] != 0.0 {
            return err("the first phi node must be 0");
        }
        let (nq, nm, np) = (f.q_pa.len(), f.mach.len(), f.phi.len());
        let shape_ok = |t: &Vec<Vec<Vec<f64>>>| {
            t.len() == nq
                && t.iter()
                    .all(|a| a.len() == nm && a.iter().all(|b| b.len() == np))
        };
        if !shape_ok(&f.thrust_coefficient) || !shape_ok(&f.isp_s) {
            return err("table shapes must be [q][mach][phi]");
        }
        let thrust: Vec<f64> = f
            .thrust_coefficient
            .iter()
            .flatten()
            .flatten()
            .copied()
            .collect();
        let isp: Vec<f64> = f.isp_s.iter().flatten().flatten().copied().collect();
        if thrust.iter().any(|v| !v.is_finite() || *v < 0.0) {
            return err("thrust coefficients must be finite and >= 0");
        }
        if isp.iter().any(|v| !v.is_finite() || *v <= 0.0) {
            return err("isp_s must be finite and > 0");
        }
        let fuel: Vec<f64> = thrust
            .iter()
            .zip(isp.iter())
            .map(|(t, i)| t / (G0_M_S2 * i))
            .collect();
        let tf = thrust
            .iter()
            .zip(fuel.iter())
            .map(|(t, f)| [*t, *f])
            .collect();
        let plane = nm * np;
        let q_independent = (1..nq).all(|iq| {
            thrust[iq * plane..(iq + 1) * plane] == thrust[..plane]
                && isp[iq * plane..(iq + 1) * plane] == isp[..plane]
        });
        let (mach_lut, mach_lut_scale) = mach_lookup(&f.mach);
        let mach_inv_width = f.mach.windows(2).map(|w| 1.0 / (w[1] - w[0])).collect();
        Ok(Self {
            velocity_exponent: f.velocity_exponent,
            q_pa: f.q_pa,
            mach: f.mach,
            phi: f.phi,
            thrust,
            isp,
            tf,
            q_independent,
            mach_lut,
            mach_lut_scale,
            mach_inv_width,
        })
    }

    /// Equivalence-ratio nodes of the table.
    pub fn phi_nodes(&self) -> &[f64] {
        &self.phi
    }

    /// Mach nodes of the table.
    pub fn mach_nodes(&self) -> &[f64] {
        &self.mach
    }

    /// Factor multiplying the coefficients: q V^n (0 for degenerate input).
    #[inline(always)]
    fn flow_factor(&self, vel_m_s: f64, q_pa: f64) -> f64 {
        // Finite and positive (NaN fails every comparison).
        if !(q_pa > 0.0 && vel_m_s > 0.0 && q_pa < f64::INFINITY && vel_m_s < f64::INFINITY) {
            return 0.0;
        }
        match self.velocity_exponent {
            -1 => q_pa / vel_m_s,
            _ => q_pa,
        }
    }

    /// Mach clamped to the node range (NaN -> the first node).
    #[inline(always)]
    fn clamp_mach(&self, mach: f64) -> f64 {
        let nodes = &self.mach;
        if mach.is_nan() {
            nodes[0]
        } else {
            mach.clamp(nodes[0], nodes[nodes.len() - 1])
        }
    }

    /// Mach cell: [`locate`] on the Mach nodes through the bucket table (same result, no
    /// binary search).
    #[inline(always)]
    fn locate_mach(&self, mach: f64) -> (usize, f64) {
        let nodes = &self.mach;
        let n = nodes.len();
        let x = self.clamp_mach(mach);
        // `as u32` saturates (cheaper than `as usize`, same index after the `min`); the bucket
        // start is at or above its lut node.
        let b =
            ((((x - nodes[0]) * self.mach_lut_scale) as u32) as usize).min(self.mach_lut.len() - 1);
        let mut i = self.mach_lut[b] as usize;
        while i + 2 < n && nodes[i + 1] <= x {
            i += 1;
        }
        (i, (x - nodes[i]) * self.mach_inv_width[i])
    }

    /// [`locate_mach`](Self::locate_mach) trying the cell `*hint` first (updated to the cell
    /// found; any value, e.g. `usize::MAX`, is a valid start): the same cell, so the same bits
    /// (the cell is unique: nodes[i] <= x < nodes[i + 1], or the last cell at the top node).
    #[inline(always)]
    fn locate_mach_from(&self, mach: f64, hint: &mut usize) -> (usize, f64) {
        let nodes = &self.mach;
        let n = nodes.len();
        let x = self.clamp_mach(mach);
        let h = *hint;
        if h < n - 1 && nodes[h] <= x && (x < nodes[h + 1] || h + 2 == n) {
            return (h, (x - nodes[h]) * self.mach_inv_width[h]);
        }
        let found = self.locate_mach(mach);
        *hint = found.0;
        found
    }

    /// Bilinear (Mach, q) corners: (offset of the phi row, weight).
    #[inline]
    fn corners(&self, mach: f64, q_pa: f64) -> [(usize, f64); 4] {
        let (nm, np) = (self.mach.len(), self.phi.len());
        let (im, fm) = self.locate_mach(mach);
        let (iq, fq) = if self.q_pa.len() >= 2 && !self.q_independent {
            locate(&self.q_pa, q_pa)
        } else {
            (0, 0.0)
        };
        let iq1 = (iq + 1).min(self.q_pa.len() - 1);
        [
            ((iq * nm + im) * np, (1.0 - fq) * (1.0 - fm)),
            ((iq * nm + im + 1) * np, (1.0 - fq) * fm),
            ((iq1 * nm + im) * np, fq * (1.0 - fm)),
            ((iq1 * nm + im + 1) * np, fq * fm),
        ]
    }

    /// The phi segment for `phi` (None for phi <= 0 or non-finite: no thrust, no fuel flow).
    /// The last segment is extrapolated beyond the last node.
    #[inline]
    pub fn phi_segment(&self, phi: f64) -> Option<PhiSegment> {
        if !(phi > 0.0 && phi.is_finite()) {
            return None;
        }
        let np = self.phi.len();
        let k = self
            .phi
            .partition_point(|&v| v <= phi)
            .saturating_sub(1)
            .min(np - 2);
        let u = (phi - self.phi[k]) / (self.phi[k + 1] - self.phi[k]);
        Some(PhiSegment { k, u })
    }

    /// Thrust and fuel-flow coefficients (before the q V^n factor) at (Mach, q) on segment `seg`.
    #[inline(always)]
    fn coefficients(&self, mach: f64, q_pa: f64, seg: PhiSegment) -> (f64, f64) {
        let mut no_hint = usize::MAX;
        self.coefficients_from(mach, q_pa, seg, &mut no_hint)
    }

    /// [`coefficients`](Self::coefficients) with the Mach cell searched from `*mach_hint`
    /// ([`locate_mach_from`](Self::locate_mach_from)).
    #[inline(always)]
    fn coefficients_from(
        &self,
        mach: f64,
        q_pa: f64,
        seg: PhiSegment,
        mach_hint: &mut usize,
    ) -> (f64, f64) {
        let PhiSegment { k, u } = seg;
        let (mut kt, mut kf) = (0.0, 0.0);
        let mut add = |base: usize, w: f64| {
            let ([t0, f0], [t1, f1]) = (self.tf[base + k], self.tf[base + k + 1]);
            kt += w * (t0 + u * (t1 - t0));
            kf += w * (f0 + u * (f1 - f0));
        };
        if self.q_independent || self.q_pa.len() < 2 {
            let np = self.phi.len();
            let (im, fm) = self.locate_mach_from(mach, mach_hint);
            add(im * np, 1.0 - fm);
            add((im + 1) * np, fm);
        } else {
            for (base, w) in self.corners(mach, q_pa) {
                add(base, w);
            }
        }
        (kt, kf)
    }

    /// [`thrust_and_fuel_flow`](Self::thrust_and_fuel_flow) with the Mach cell searched from
    /// `*mach_hint` (updated; start with any value, e.g. `usize::MAX`): the same bits, and no
    /// table lookup while the Mach number stays in one cell (the propagator's RK4 stages).
    #[inline(always)]
    pub fn thrust_and_fuel_flow_from(
        &self,
        mach: f64,
        vel_m_s: f64,
        q_pa: f64,
        seg: Option<PhiSegment>,
        mach_hint: &mut usize,
    ) -> (f64, f64) {
        let Some(seg) = seg else {
            return (0.0, 0.0);
        };
        let factor = self.flow_factor(vel_m_s, q_pa);
        let (kt, kf) = self.coefficients_from(mach, q_pa, seg, mach_hint);
        ((kt * factor).max(0.0), (kf * factor).max(0.0))
    }

    /// Thrust (N) and fuel flow (kg/s) at (Mach, airspeed m/s, q Pa) on a precomputed phi
    /// segment: the values of [`Engine::evaluate`] without the Isp (the propagator's hot path).
    #[inline(always)]
    pub fn thrust_and_fuel_flow(
        &self,
        mach: f64,
        vel_m_s: f64,
        q_pa: f64,
        seg: Option<PhiSegment>,
    ) -> (f64, f64) {
        let mut no_hint = usize::MAX;
        self.thrust_and_fuel_flow_from(mach, vel_m_s, q_pa, seg, &mut no_hint)
    }

    /// Thrust, fuel flow and effective Isp at (Mach, airspeed m/s, dynamic pressure Pa, phi).
    pub fn evaluate(&self, mach: f64, vel_m_s: f64, q_pa: f64, phi: f64) -> EngineOutput {
        let factor = self.flow_factor(vel_m_s, q_pa);
        let (kt, kf) = match self.phi_segment(phi) {
            Some(seg) => self.coefficients(mach, q_pa, seg),
            None => (0.0, 0.0),
        };
        let isp_s = if kf > 0.0 {
            kt / (G0_M_S2 * kf)
        } else {
            self.corners(mach, q_pa)
                .iter()
                .map(|(base, w)| w * self.isp[*base])
                .sum()
        };
        EngineOutput {
            thrust_n: (kt * factor).max(0.0),
            fuel_flow_kg_s: (kf * factor).max(0.0),
            isp_s,
        }
    }

    /// Equivalence ratio (>= 0, not clamped to any throttle range) that gives `thrust_n` at
    /// (Mach, airspeed, q); the inverse of [`Engine::evaluate`] in phi.
    ///
    /// Returns 0 for `thrust_n <= 0` (or NaN), and `f64::INFINITY` when the thrust cannot be
    /// produced at all (q <= 0, V <= 0, or a table whose thrust stops growing with phi).
    pub fn phi_for_thrust(&self, mach: f64, vel_m_s: f64, q_pa: f64, thrust_n: f64) -> f64 {
        if thrust_n.is_nan() || thrust_n <= 0.0 {
            return 0.0;
        }
        let factor = self.flow_factor(vel_m_s, q_pa);
        if factor <= 0.0 {
            return f64::INFINITY;
        }
        let target = thrust_n / factor;
        let np = self.phi.len();
        let mut t = [0.0; MAX_PHI_NODES];
        for (base, w) in self.corners(mach, q_pa) {
            for (tk, v) in t.iter_mut().zip(&self.thrust[base..base + np]) {
                *tk += w * v;
            }
        }
        for k in 0..np - 1 {
            let (t0, t1) = (t[k], t[k + 1]);
            let last = k == np - 2;
            if (target <= t1 || last) && t1 > t0 {
                if target < t0 {
                    continue;
                }
                return self.phi[k] + (target - t0) / (t1 - t0) * (self.phi[k + 1] - self.phi[k]);
            }
        }
        f64::INFINITY
    }
}

/// Closed form of the MODEL.md surrogate (what `data/gen_engine_surrogate.py` tabulates).
///
/// Used to check the table; the simulator itself evaluates [`Engine`].
pub mod surrogate {
    use crate::env::constants::G0_M_S2;

    /// Full capture area, m^2.
    pub const A_C_M2: f64 = 75.68;
    /// Mach of full capture.
    pub const M_D: f64 = 8.428;
    /// Capture-ratio exponent.
    pub const K: f64 = 1.0827;
    /// Capture-ratio floor.
    pub const ETA_MIN: f64 = 0.05;
    /// Stoichiometric hydrogen/air fuel-air ratio.
    pub const FUEL_AIR_STOICH: f64 = 0.0292;
    /// Isp(M) polynomial coefficients of isp_fit.json (power 0..6), s.
    pub const ISP_POLY: [f64; 7] = [1867.0, 1454.0, -406.2, 44.49, -2.453, 0.06806, -0.0007576];

    /// Effective capture area A_c clamp((M/M_d)^k, eta_min, 1), m^2.
    pub fn a_eff_m2(mach: f64) -> f64 {
        A_C_M2 * (mach.max(0.0) / M_D).powf(K).clamp(ETA_MIN, 1.0)
    }

    /// Nominal-phi Isp of isp_fit.json, Mach clamped to [0, 24], s.
    pub fn isp_nominal_s(mach: f64) -> f64 {
        let m = mach.clamp(0.0, 24.0);
        ISP_POLY.iter().rev().fold(0.0, |acc, c| acc * m + c)
    }

    /// Thrust, N: phi T1 (phi <= 1) or T1 (1 + 0.3 (phi - 1)), T1 = 0.0292 mdot_air g0 Isp.
    pub fn thrust_n(mach: f64, vel_m_s: f64, q_pa: f64, phi: f64) -> f64 {
        let mdot_air = 2.0 * q_pa / vel_m_s * a_eff_m2(mach);
        let t1 = FUEL_AIR_STOICH * mdot_air * G0_M_S2 * isp_nominal_s(mach);
        if phi <= 1.0 {
            phi * t1
        } else {
            t1 * (1.0 + 0.3 * (phi - 1.0))
        }
    }

    /// Fuel flow phi 0.0292 mdot_air, kg/s.
    pub fn fuel_flow_kg_s(mach: f64, vel_m_s: f64, q_pa: f64, phi: f64) -> f64 {
        phi * FUEL_AIR_STOICH * 2.0 * q_pa / vel_m_s * a_eff_m2(mach)
    }
}
