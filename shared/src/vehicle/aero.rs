//! Aerodynamics of the winged-cone configuration for pitch-plane flight.
//!
//! Two representations of the same model:
//! * [`AeroFits`]: exact evaluation of the published polynomial fits of `data/aero_fits.json`
//!   (the `terms_corrected` of defects D1 and D2 replace the as-is terms), with the source's Mach
//!   blending bands (low below M 1.15, linear cross-fade to medium over 1.15-1.35, medium, cross-fade
//!   to high over 3.9-4.1, high from 4.1). Slow (~500 monomials); used to build the tables and as the
//!   test oracle. It evaluates the polynomials wherever asked (no clamping).
//! * [`AeroTables`]: built once from the fits (10-50 ms, 11.3 MB) on a Mach x alpha grid (Mach
//!   steps 0.00625 below M 4.1 and 0.1 above, alpha steps 0.125 deg). Every elevon fit is a
//!   polynomial of degree <= 5 in the deflection, so each node stores CL, CD and Cm as exact
//!   polynomials in the elevon deflection ([`ElevonPoly`]); between nodes the coefficients are
//!   interpolated bilinearly in (Mach, alpha). This is the limit of trilinear interpolation on a
//!   Mach x alpha x elevon grid (thesis L2317 interpolated tables linearly) with no error in the
//!   elevon direction, and Cm stays smooth in the deflection for the trim solver. Inputs are
//!   clamped to Table 3.1 (no extrapolation): Mach to [0.3, 24], alpha to [0, 12] deg (the fits
//!   have no data below 0 deg, README I4, so alpha in [-1, 0) deg, which Table 3.1 allows, uses
//!   the alpha = 0 coefficients), elevon to [-20, 20] deg. A NaN input is replaced by Mach 0.3,
//!   alpha 0 or elevon 0, so the tables always return finite numbers.
//!
//! The propagator holds alpha and the elevon over a guidance step, so it uses
//! [`AeroTables::hold_lift_drag_lazy`] once per step and [`AeroTables::held_lift_drag_mut`] at
//! each RK4 stage (CL and CD at the two Mach nodes of the stage's cell, Cm not needed,
//! computed when the stage enters a cell and kept; linear in Mach between them): the same
//! bilinear interpolation as [`AeroTables::coeffs`] evaluated in another order (equal to
//! 1e-13, tested).
//!
//! The grid has nodes at the blend-band edges (M 1.15, 1.35, 3.9, 4.1), where the blended
//! coefficients have kinks, so the only interpolation error is the fits' curvature inside a
//! cell. Measured maximum |table - fit| (test `val_aero_tables_vs_fits_off_grid`): CL 6e-6,
//! CD 8e-6, Cm 1.7e-6 above M 4.1 (Cm 2.1e-5 with the rudder increments, whose M^7 term is steep
//! near M 24); CL 3e-5, CD 1.1e-5, Cm 5.5e-6 for M 1.35-4.1; up to CL 1.4e-4, CD 1.3e-3,
//! Cm 4.3e-4 in the transonic range M 1.0-1.35, where the low-regime fits are steep (and partly
//! unphysical, README I1/I7) and the blend band adds a dCD/dM of about -0.66.
//!
//! # Combination (pitch plane; README "Combination rule")
//! Both elevons at the same deflection `delta_e` (right = left), rudder 0, beta 0:
//! `CL = CL_bv + CL_RE + CL_LE`, `CD = CD_bv + CD_RE + CD_LE [+ CD_RUD]`,
//! `Cm = Cm_bv + Cm_RE + Cm_LE [+ Cm_RUD]` about the moment reference centre, no pitch-rate term
//! (the trim is instantaneous and the vehicle does not rotate: thesis Eq 3.21 note). The rudder's
//! zero-deflection increments (README I2, a fitting artefact that dominates Cm above M 20) are
//! excluded by default and included with [`AeroOptions::include_rudder_increments`] (the data
//! source always adds them; the test vectors include them).
//!
//! Sign conventions: CL positive up, CD positive against the velocity, Cm positive nose-up,
//! elevon deflection positive trailing edge up (TM-102610; +delta gives dCm > 0, dCL < 0).
//!
//! Pure: no I/O (the JSON is embedded at compile time), no global state.

use super::constants::{ALPHA_MAX_DEG, ELEVON_MAX_DEG, MACH_MAX, MACH_MIN};
use super::error::VehicleError;
use serde::Deserialize;
use std::collections::HashMap;

/// The embedded aerodynamic data package file.
pub const AERO_FITS_JSON: &str = include_str!("../../data/aero_fits.json");

/// Aerodynamic model options.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AeroOptions {
    /// Add the rudder's zero-deflection increments CD_RUD and Cm_RUD (README I2). Default false.
    pub include_rudder_increments: bool,
}

/// Pitch-plane coefficients: both elevons at the same deflection, rudder 0, beta 0, no q-rate term.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AeroCoeffs {
    /// Lift coefficient (positive up).
    pub cl: f64,
    /// Drag coefficient (positive against the velocity).
    pub cd: f64,
    /// Pitching-moment coefficient about the moment reference centre (positive nose-up).
    pub cm_mrc: f64,
}

/// The blended component fits at one point (the columns of `aero_test_vectors_corrected.csv`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AeroComponents {
    pub cl_bv: f64,
    pub cl_re: f64,
    pub cl_le: f64,
    pub cd_bv: f64,
    pub cd_re: f64,
    pub cd_le: f64,
    pub cd_rud: f64,
    pub cm_bv: f64,
    pub cm_re: f64,
    pub cm_le: f64,
    pub cm_rud: f64,
    /// Pitch-damping derivative (multiplies q c / (2 V); not used by the trimmed 3-DOF model).
    pub cmq: f64,
}

impl AeroComponents {
    /// Sum the components per the combination rule (both elevons, rudder increments per `opts`).
    pub fn totals(&self, opts: AeroOptions) -> AeroCoeffs {
        let rud = if opts.include_rudder_increments {
            1.0
        } else {
            0.0
        };
        AeroCoeffs {
            cl: self.cl_bv + self.cl_re + self.cl_le,
            cd: self.cd_bv + self.cd_re + self.cd_le + rud * self.cd_rud,
            cm_mrc: self.cm_bv + self.cm_re + self.cm_le + rud * self.cm_rud,
        }
    }
}

/// Mach blending weights (low, medium, high) of the source's if/elseif chain.
pub fn blend_weights(mach: f64) -> [f64; 3] {
    if mach < 1.15 {
        [1.0, 0.0, 0.0]
    } else if mach < 1.35 {
        [(1.35 - mach) / 0.2, (mach - 1.15) / 0.2, 0.0]
    } else if mach < 3.9 {
        [0.0, 1.0, 0.0]
    } else if mach < 4.1 {
        [0.0, (4.1 - mach) / 0.2, (mach - 3.9) / 0.2]
    } else {
        [0.0, 0.0, 1.0]
    }
}

// ---------------------------------------------------------------------------------------------
// JSON model.
// ---------------------------------------------------------------------------------------------

#[derive(Debug, Deserialize)]
struct TermJson {
    c: f64,
    alpha: u32,
    mach: u32,
    delta: u32,
    beta: u32,
    clbv: u32,
}

#[derive(Debug, Deserialize)]
struct DefectJson {
    terms_corrected: Option<Vec<TermJson>>,
}

#[derive(Debug, Deserialize)]
struct FitJson {
    terms: Vec<TermJson>,
    defect: Option<DefectJson>,
}

#[derive(Debug, Deserialize)]
struct FitsFileJson {
    format: String,
    fits: HashMap<String, HashMap<String, FitJson>>,
    rate_derivatives: HashMap<String, HashMap<String, FitJson>>,
}

/// One monomial c * alpha^a * M^m * delta^d * clbv^b (beta = 0 terms only).
#[derive(Debug, Clone, Copy)]
struct Mono {
    c: f64,
    a: i32,
    m: i32,
    d: i32,
    b: i32,
}

/// A polynomial fit.
#[derive(Debug, Clone, Default)]
struct Poly {
    terms: Vec<Mono>,
}

impl Poly {
    fn from_json(fit: &FitJson) -> Self {
        let terms = fit
            .defect
            .as_ref()
            .and_then(|d| d.terms_corrected.as_ref())
            .unwrap_or(&fit.terms);
        Poly {
            terms: terms
                .iter()
                .filter(|t| t.beta == 0) // beta = 0 in the pitch plane
                .map(|t| Mono {
                    c: t.c,
                    a: t.alpha as i32,
                    m: t.mach as i32,
                    d: t.delta as i32,
                    b: t.clbv as i32,
                })
                .collect(),
        }
    }

    /// Value at the given power tables (index = exponent).
    #[inline]
    fn eval_pw(&self, ap: &Powers, mp: &Powers, dp: &Powers, cp: &Powers) -> f64 {
        self.terms
            .iter()
            .map(|t| {
                t.c * ap[t.a as usize] * mp[t.m as usize] * dp[t.d as usize] * cp[t.b as usize]
            })
            .sum()
    }

    /// Coefficients of the polynomial in delta at fixed alpha, Mach (clbv unused: elevon fits),
    /// accumulated into `out` with weight `w`.
    fn add_delta_coeffs(&self, ap: &Powers, mp: &Powers, w: f64, out: &mut [f64; ELEVON_POLY_LEN]) {
        for t in &self.terms {
            out[t.d as usize] += w * t.c * ap[t.a as usize] * mp[t.m as usize];
        }
    }

    /// The polynomial at a fixed Mach number: terms merged over equal (alpha, delta, clbv) powers.
    fn at_mach(&self, mp: &Powers, w: f64) -> Vec<Mono> {
        let mut out: Vec<Mono> = Vec::with_capacity(self.terms.len());
        for t in &self.terms {
            let c = w * t.c * mp[t.m as usize];
            match out
                .iter_mut()
                .find(|o| o.a == t.a && o.d == t.d && o.b == t.b)
            {
                Some(o) => o.c += c,
                None => out.push(Mono {
                    c,
                    a: t.a,
                    m: 0,
                    d: t.d,
                    b: t.b,
                }),
            }
        }
        out
    }

    fn max_exponent(&self) -> u32 {
        self.terms
            .iter()
            .map(|t| t.a.max(t.m).max(t.d).max(t.b))
            .max()
            .unwrap_or(0) as u32
    }

    fn max_delta_degree(&self) -> usize {
        self.terms.iter().map(|t| t.d as usize).max().unwrap_or(0)
    }
}

/// Highest exponent of any variable in a fit (checked at load).
const MAX_EXPONENT: usize = 7;
/// Power table x^0 ..= x^MAX_EXPONENT.
type Powers = [f64; MAX_EXPONENT + 1];

fn powers(x: f64) -> Powers {
    let mut p = [1.0; MAX_EXPONENT + 1];
    for k in 1..=MAX_EXPONENT {
        p[k] = p[k - 1] * x;
    }
    p
}

/// Highest elevon-deflection power of the elevon increments (checked at load).
pub const ELEVON_POLY_DEGREE: usize = 5;
const ELEVON_POLY_LEN: usize = ELEVON_POLY_DEGREE + 1;

/// The longitudinal fits of one Mach regime.
#[derive(Debug, Clone, Default)]
struct RegimeFits {
    cl_bv: Poly,
    cl_re: Poly,
    cl_le: Poly,
    cd_bv: Poly,
    cd_re: Poly,
    cd_le: Poly,
    cd_rud: Poly,
    cm_bv: Poly,
    cm_re: Poly,
    cm_le: Poly,
    cm_rud: Poly,
    cmq: Poly,
}

impl RegimeFits {
    fn components(&self, mach: f64, alpha: f64, elevon: f64) -> AeroComponents {
        let (ap, mp, dp, one) = (powers(alpha), powers(mach), powers(elevon), powers(0.0));
        let clbv = self.cl_bv.eval_pw(&ap, &mp, &one, &one);
        let cp = powers(clbv);
        AeroComponents {
            cl_bv: clbv,
            cl_re: self.cl_re.eval_pw(&ap, &mp, &dp, &one),
            cl_le: self.cl_le.eval_pw(&ap, &mp, &dp, &one),
            cd_bv: self.cd_bv.eval_pw(&ap, &mp, &one, &cp),
            cd_re: self.cd_re.eval_pw(&ap, &mp, &dp, &one),
            cd_le: self.cd_le.eval_pw(&ap, &mp, &dp, &one),
            cd_rud: self.cd_rud.eval_pw(&ap, &mp, &one, &one), // rudder 0
            cm_bv: self.cm_bv.eval_pw(&ap, &mp, &one, &cp),
            cm_re: self.cm_re.eval_pw(&ap, &mp, &dp, &one),
            cm_le: self.cm_le.eval_pw(&ap, &mp, &dp, &one),
            cm_rud: self.cm_rud.eval_pw(&ap, &mp, &one, &one), // rudder 0
            cmq: self.cmq.eval_pw(&ap, &mp, &one, &one),
        }
    }

    /// Basic vehicle (+ rudder increments) in the constant term, plus both elevon increments,
    /// as polynomials in delta: `[CL, CD, Cm][power]`, accumulated with weight `w`.
    fn add_delta_polys(
        &self,
        mach: f64,
        alpha: f64,
        rud: f64,
        w: f64,
        out: &mut [[f64; ELEVON_POLY_LEN]; 3],
    ) {
        let (ap, mp, one) = (powers(alpha), powers(mach), powers(0.0));
        let clbv = self.cl_bv.eval_pw(&ap, &mp, &one, &one);
        let cp = powers(clbv);
        out[0][0] += w * clbv;
        out[1][0] += w
            * (self.cd_bv.eval_pw(&ap, &mp, &one, &cp)
                + rud * self.cd_rud.eval_pw(&ap, &mp, &one, &one));
        out[2][0] += w
            * (self.cm_bv.eval_pw(&ap, &mp, &one, &cp)
                + rud * self.cm_rud.eval_pw(&ap, &mp, &one, &one));
        self.cl_re.add_delta_coeffs(&ap, &mp, w, &mut out[0]);
        self.cl_le.add_delta_coeffs(&ap, &mp, w, &mut out[0]);
        self.cd_re.add_delta_coeffs(&ap, &mp, w, &mut out[1]);
        self.cd_le.add_delta_coeffs(&ap, &mp, w, &mut out[1]);
        self.cm_re.add_delta_coeffs(&ap, &mp, w, &mut out[2]);
        self.cm_le.add_delta_coeffs(&ap, &mp, w, &mut out[2]);
    }
}

/// Exact monomial evaluation of `aero_fits.json` (corrected terms) with the Mach blending bands.
#[derive(Debug, Clone)]
pub struct AeroFits {
    /// low, medium, high
    regimes: [RegimeFits; 3],
}

const REGIME_NAMES: [&str; 3] = ["low", "medium", "high"];

impl AeroFits {
    /// The embedded winged-cone fits.
    pub fn wcc() -> Self {
        // The embedded file is validated by the tests (val_aero_fits_*); parsing cannot fail.
        Self::from_json_str(AERO_FITS_JSON).expect("embedded aero_fits.json is valid")
    }

    /// Parse a `wcc-aero-fits` file (format_version 1).
    pub fn from_json_str(s: &str) -> Result<Self, VehicleError> {
        let file: FitsFileJson = serde_json::from_str(s)?;
        if file.format != "wcc-aero-fits" {
            return Err(VehicleError::AeroData(format!(
                "unexpected format {:?}",
                file.format
            )));
        }
        let mut regimes: [RegimeFits; 3] = Default::default();
        for (r, name) in REGIME_NAMES.iter().enumerate() {
            let fits = file
                .fits
                .get(*name)
                .ok_or_else(|| VehicleError::AeroData(format!("missing regime {name}")))?;
            let get = |n: &str| -> Result<Poly, VehicleError> {
                fits.get(n)
                    .map(Poly::from_json)
                    .ok_or_else(|| VehicleError::AeroData(format!("missing fit {name}.{n}")))
            };
            let rates = file
                .rate_derivatives
                .get(*name)
                .ok_or_else(|| VehicleError::AeroData(format!("missing rates {name}")))?;
            let cmq = rates
                .get("Cmq")
                .map(Poly::from_json)
                .ok_or_else(|| VehicleError::AeroData(format!("missing {name}.Cmq")))?;
            let rf = RegimeFits {
                cl_bv: get("CL_bv")?,
                cl_re: get("CL_RE")?,
                cl_le: get("CL_LE")?,
                cd_bv: get("CD_bv")?,
                cd_re: get("CD_RE")?,
                cd_le: get("CD_LE")?,
                cd_rud: get("CD_RUD")?,
                cm_bv: get("Cm_bv")?,
                cm_re: get("Cm_RE")?,
                cm_le: get("Cm_LE")?,
                cm_rud: get("Cm_RUD")?,
                cmq,
            };
            for p in [
                &rf.cl_re, &rf.cl_le, &rf.cd_re, &rf.cd_le, &rf.cm_re, &rf.cm_le,
            ] {
                if p.max_delta_degree() > ELEVON_POLY_DEGREE {
                    return Err(VehicleError::AeroData(format!(
                        "elevon degree above {ELEVON_POLY_DEGREE} in regime {name}"
                    )));
                }
            }
            let all = [
                &rf.cl_bv, &rf.cl_re, &rf.cl_le, &rf.cd_bv, &rf.cd_re, &rf.cd_le, &rf.cd_rud,
                &rf.cm_bv, &rf.cm_re, &rf.cm_le, &rf.cm_rud, &rf.cmq,
            ];
            if all.iter().any(|p| p.max_exponent() as usize > MAX_EXPONENT) {
                return Err(VehicleError::AeroData(format!(
                    "exponent above {MAX_EXPONENT} in regime {name}"
                )));
            }
            regimes[r] = rf;
        }
        Ok(Self { regimes })
    }

    /// Blended component fits at (Mach, alpha deg, both elevons deg), rudder 0, beta 0.
    pub fn components(&self, mach: f64, alpha_deg: f64, elevon_deg: f64) -> AeroComponents {
        let w = blend_weights(mach);
        let mut out = AeroComponents::default();
        for (r, &wr) in w.iter().enumerate() {
            if wr == 0.0 {
                continue;
            }
            let c = self.regimes[r].components(mach, alpha_deg, elevon_deg);
            out.cl_bv += wr * c.cl_bv;
            out.cl_re += wr * c.cl_re;
            out.cl_le += wr * c.cl_le;
            out.cd_bv += wr * c.cd_bv;
            out.cd_re += wr * c.cd_re;
            out.cd_le += wr * c.cd_le;
            out.cd_rud += wr * c.cd_rud;
            out.cm_bv += wr * c.cm_bv;
            out.cm_re += wr * c.cm_re;
            out.cm_le += wr * c.cm_le;
            out.cm_rud += wr * c.cm_rud;
            out.cmq += wr * c.cmq;
        }
        out
    }

    /// Pitch-plane totals at (Mach, alpha deg, both elevons deg); no clamping.
    pub fn coeffs(
        &self,
        mach: f64,
        alpha_deg: f64,
        elevon_deg: f64,
        opts: AeroOptions,
    ) -> AeroCoeffs {
        self.components(mach, alpha_deg, elevon_deg).totals(opts)
    }

    /// Blended polynomials in the elevon deflection at (Mach, alpha): `[CL, CD, Cm][power]` (the
    /// constant term holds the basic vehicle and, per `opts`, the rudder increments).
    pub fn elevon_polynomials(&self, mach: f64, alpha_deg: f64, opts: AeroOptions) -> ElevonPoly {
        let w = blend_weights(mach);
        let rud = if opts.include_rudder_increments {
            1.0
        } else {
            0.0
        };
        let mut c = [[0.0; ELEVON_POLY_LEN]; 3];
        for (r, &wr) in w.iter().enumerate() {
            if wr != 0.0 {
                self.regimes[r].add_delta_polys(mach, alpha_deg, rud, wr, &mut c);
            }
        }
        ElevonPoly { c }
    }
}

/// CL, CD and Cm at fixed Mach and alpha as polynomials in the (common) elevon deflection, deg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElevonPoly {
    /// `[CL, CD, Cm][power of delta]`
    pub c: [[f64; ELEVON_POLY_LEN]; 3],
}

impl ElevonPoly {
    /// Coefficients at deflection `elevon_deg` (not clamped).
    #[inline]
    pub fn eval(&self, elevon_deg: f64) -> AeroCoeffs {
        let mut v = [0.0; 3];
        for (vq, cq) in v.iter_mut().zip(self.c.iter()) {
            *vq = cq.iter().rev().fold(0.0, |acc, c| acc * elevon_deg + c);
        }
        AeroCoeffs {
            cl: v[0],
            cd: v[1],
            cm_mrc: v[2],
        }
    }

    /// Derivatives d/d(delta) per degree at `elevon_deg`.
    #[inline]
    pub fn eval_derivative(&self, elevon_deg: f64) -> AeroCoeffs {
        let mut v = [0.0; 3];
        for (vq, cq) in v.iter_mut().zip(self.c.iter()) {
            *vq = cq
                .iter()
                .enumerate()
                .skip(1)
                .rev()
                .fold(0.0, |acc, (p, c)| acc * elevon_deg + p as f64 * c);
        }
        AeroCoeffs {
            cl: v[0],
            cd: v[1],
            cm_mrc: v[2],
        }
    }
}

/// One regime's fits at a fixed Mach number (weights folded in), for fast table construction.
#[derive(Debug, Clone, Default)]
struct RegimeSlice {
    cl_bv: Vec<Mono>,
    cl_bv_w: f64,
    cd_base: Vec<Mono>,
    cm_base: Vec<Mono>,
    cl_el: Vec<Mono>,
    cd_el: Vec<Mono>,
    cm_el: Vec<Mono>,
}

impl RegimeSlice {
    fn new(f: &RegimeFits, mach: f64, w: f64, opts: AeroOptions) -> Self {
        let mp = powers(mach);
        let mut cd_base = f.cd_bv.at_mach(&mp, w);
        let mut cm_base = f.cm_bv.at_mach(&mp, w);
        if opts.include_rudder_increments {
            // Rudder 0: only the delta-free terms of the rudder fits remain.
            cd_base.extend(f.cd_rud.at_mach(&mp, w).into_iter().filter(|t| t.d == 0));
            cm_base.extend(f.cm_rud.at_mach(&mp, w).into_iter().filter(|t| t.d == 0));
        }
        let mut cl_el = f.cl_re.at_mach(&mp, w);
        cl_el.extend(f.cl_le.at_mach(&mp, w));
        let mut cd_el = f.cd_re.at_mach(&mp, w);
        cd_el.extend(f.cd_le.at_mach(&mp, w));
        let mut cm_el = f.cm_re.at_mach(&mp, w);
        cm_el.extend(f.cm_le.at_mach(&mp, w));
        Self {
            cl_bv: f.cl_bv.at_mach(&mp, 1.0),
            cl_bv_w: w,
            cd_base,
            cm_base,
            cl_el,
            cd_el,
            cm_el,
        }
    }

    fn add_at_alpha(&self, alpha: f64, out: &mut [[f64; ELEVON_POLY_LEN]; 3]) {
        let ap = powers(alpha);
        let clbv: f64 = self.cl_bv.iter().map(|t| t.c * ap[t.a as usize]).sum();
        let cp = powers(clbv);
        out[0][0] += self.cl_bv_w * clbv;
        for t in &self.cd_base {
            out[1][0] += t.c * ap[t.a as usize] * cp[t.b as usize];
        }
        for t in &self.cm_base {
            out[2][0] += t.c * ap[t.a as usize] * cp[t.b as usize];
        }
        for (q, list) in [&self.cl_el, &self.cd_el, &self.cm_el]
            .into_iter()
            .enumerate()
        {
            for t in list {
                out[q][t.d as usize] += t.c * ap[t.a as usize];
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Tables.
// ---------------------------------------------------------------------------------------------

/// Mach at which the table's Mach step changes (a blend-band edge).
pub const TABLE_MACH_SPLIT: f64 = 4.1;

/// Grid of [`AeroTables`]: Mach steps below and above M 4.1 and the alpha step.
///
/// Every step must divide its range into a whole number of cells (Mach 0.3-4.1 and 4.1-24,
/// alpha 0-12 deg); the low Mach step must also put nodes on the blend-band edges 1.15, 1.35
/// and 3.9.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableGrid {
    pub mach_step_low: f64,
    pub mach_step_high: f64,
    pub alpha_step_deg: f64,
}

impl Default for TableGrid {
    /// The grid of [`AeroTables::wcc`].
    fn default() -> Self {
        Self {
            mach_step_low: 0.00625,
            mach_step_high: 0.1,
            alpha_step_deg: 0.125,
        }
    }
}

/// Whole number of cells of `step` in `range`, if it is one.
fn cells(range: f64, step: f64) -> Option<usize> {
    if !(step > 0.0 && step.is_finite()) {
        return None;
    }
    let n = (range / step).round();
    ((n * step - range).abs() < 1e-9 * range.max(1.0) && n >= 1.0).then_some(n as usize)
}

/// Aerodynamic tables built once from [`AeroFits`].
///
/// Representation: at every node of a Mach x alpha grid the exact polynomials in the elevon
/// deflection ([`ElevonPoly`], degree <= 5, basic vehicle in the constant term); between nodes
/// the polynomial coefficients are interpolated bilinearly in (Mach, alpha). This equals
/// trilinear interpolation on a Mach x alpha x elevon grid in the limit of a fine elevon step:
/// no interpolation error in the elevon direction, and Cm is smooth (C-infinity) in the elevon,
/// which the trim solver uses.
#[derive(Debug, Clone)]
pub struct AeroTables {
    opts: AeroOptions,
    grid: TableGrid,
    n_mach_low: usize,
    n_mach_high: usize,
    n_alpha: usize,
    inv_mach_low: f64,
    inv_mach_high: f64,
    inv_alpha: f64,
    /// `[mach][alpha]` -> polynomial coefficients
    /// Shared, so that cloning the tables (and a `Vehicle`) is cheap.
    nodes: std::sync::Arc<[[f64; NODE_LEN]]>,
}

#[inline(always)]
fn sanitize(x: f64, lo: f64, hi: f64, nan_value: f64) -> f64 {
    if x.is_nan() {
        nan_value
    } else {
        x.clamp(lo, hi)
    }
}

/// Angle-of-attack cell of [`AeroTables`] (see [`AeroTables::alpha_cell`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlphaCell {
    j: usize,
    fa: f64,
}

/// CL and CD at the two Mach nodes of one table cell for one angle of attack and elevon
/// deflection (see [`AeroTables::hold_lift_drag`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeldLiftDrag {
    alpha: AlphaCell,
    elevon_deg: f64,
    /// Mach cell whose nodes `values` holds (`usize::MAX`: none yet).
    cell: usize,
    values: [[f64; 2]; 2],
}

impl HeldLiftDrag {
    /// The (clamped) elevon deflection the values are for, deg.
    #[inline]
    pub fn elevon_deg(&self) -> f64 {
        self.elevon_deg
    }
}

/// Values per table node: [CL, CD, Cm] x (delta^0 ..= delta^5), flat.
const NODE_LEN: usize = 3 * ELEVON_POLY_LEN;

fn flatten(c: &[[f64; ELEVON_POLY_LEN]; 3]) -> [f64; NODE_LEN] {
    let mut out = [0.0; NODE_LEN];
    for (o, v) in out.iter_mut().zip(c.iter().flatten()) {
        *o = *v;
    }
    out
}

/// Clamp an elevon deflection to the table range (NaN -> 0).
#[inline]
pub fn clamp_elevon_deg(elevon_deg: f64) -> f64 {
    sanitize(elevon_deg, -ELEVON_MAX_DEG, ELEVON_MAX_DEG, 0.0)
}

impl AeroTables {
    /// Build the tables of the embedded winged-cone fits on the default grid.
    pub fn wcc(opts: AeroOptions) -> Self {
        Self::from_fits(&AeroFits::wcc(), opts, TableGrid::default())
            .expect("the default grid is valid")
    }

    /// Build the tables from `fits` on `grid`.
    pub fn from_fits(
        fits: &AeroFits,
        opts: AeroOptions,
        grid: TableGrid,
    ) -> Result<Self, VehicleError> {
        let bad = |what: &str| VehicleError::AeroData(format!("table grid: bad {what} step"));
        let n_mach_low = cells(TABLE_MACH_SPLIT - MACH_MIN, grid.mach_step_low)
            .ok_or_else(|| bad("low Mach"))?;
        for edge in [1.15, 1.35, 3.9] {
            cells(edge - MACH_MIN, grid.mach_step_low)
                .ok_or_else(|| bad("low Mach (blend edge)"))?;
        }
        let n_mach_high = cells(MACH_MAX - TABLE_MACH_SPLIT, grid.mach_step_high)
            .ok_or_else(|| bad("high Mach"))?;
        let n_alpha = cells(ALPHA_MAX_DEG, grid.alpha_step_deg).ok_or_else(|| bad("alpha"))? + 1;
        let n_mach = n_mach_low + n_mach_high + 1;
        let mut nodes = Vec::with_capacity(n_mach * n_alpha);
        for i in 0..n_mach {
            let mach = if i <= n_mach_low {
                MACH_MIN + i as f64 * grid.mach_step_low
            } else {
                TABLE_MACH_SPLIT + (i - n_mach_low) as f64 * grid.mach_step_high
            };
            let w = blend_weights(mach);
            let slices: Vec<RegimeSlice> = (0..3)
                .filter(|&r| w[r] != 0.0)
                .map(|r| RegimeSlice::new(&fits.regimes[r], mach, w[r], opts))
                .collect();
            for j in 0..n_alpha {
                let alpha = j as f64 * grid.alpha_step_deg;
                let mut c = [[0.0; ELEVON_POLY_LEN]; 3];
                for sl in &slices {
                    sl.add_at_alpha(alpha, &mut c);
                }
                nodes.push(flatten(&c));
            }
        }
        Ok(Self {
            opts,
            grid,
            n_mach_low,
            n_mach_high,
            n_alpha,
            inv_mach_low: 1.0 / grid.mach_step_low,
            inv_mach_high: 1.0 / grid.mach_step_high,
            inv_alpha: 1.0 / grid.alpha_step_deg,
            nodes: nodes.into(),
        })
    }

    /// The options the tables were built with.
    pub fn options(&self) -> AeroOptions {
        self.opts
    }

    /// The grid of the tables.
    pub fn grid(&self) -> TableGrid {
        self.grid
    }

    /// Memory held by the table nodes, bytes.
    pub fn table_bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<[f64; NODE_LEN]>()
    }

    /// Mach cell of the table (Mach clamped to [0.3, 24], NaN -> 0.3): node index and fraction.
    #[inline(always)]
    fn mach_cell(&self, mach: f64) -> (usize, f64) {
        let m = sanitize(mach, MACH_MIN, MACH_MAX, MACH_MIN);
        if m < TABLE_MACH_SPLIT {
            let u = (m - MACH_MIN) * self.inv_mach_low;
            let i = ((u as u32) as usize).min(self.n_mach_low - 1);
            (i, u - i as f64)
        } else {
            let u = (m - TABLE_MACH_SPLIT) * self.inv_mach_high;
            let i = ((u as u32) as usize).min(self.n_mach_high - 1);
            (self.n_mach_low + i, u - i as f64)
        }
    }

    /// Alpha cell of the table for `alpha_deg` (clamped to [0, 12] deg, NaN -> 0): computed
    /// once per held angle of attack for [`AeroTables::lift_drag`].
    #[inline]
    pub fn alpha_cell(&self, alpha_deg: f64) -> AlphaCell {
        let a = sanitize(alpha_deg, 0.0, ALPHA_MAX_DEG, 0.0);
        let ua = a * self.inv_alpha;
        let j = ((ua as u32) as usize).min(self.n_alpha - 2);
        AlphaCell {
            j,
            fa: ua - j as f64,
        }
    }

    /// CL and CD at (Mach, alpha cell, elevon deg): exactly the `cl` and `cd` of
    /// [`AeroTables::coeffs`] (same interpolation and evaluation order) without the pitching
    /// moment, which only the trim needs. The elevon is clamped like in `coeffs`.
    #[inline]
    pub fn lift_drag(&self, mach: f64, alpha: AlphaCell, elevon_deg: f64) -> (f64, f64) {
        let (i, fm) = self.mach_cell(mach);
        let AlphaCell { j, fa } = alpha;
        let na = self.n_alpha;
        let p00 = &self.nodes[i * na + j];
        let p01 = &self.nodes[i * na + j + 1];
        let p10 = &self.nodes[(i + 1) * na + j];
        let p11 = &self.nodes[(i + 1) * na + j + 1];
        let (w00, w01, w10, w11) = (
            (1.0 - fm) * (1.0 - fa),
            (1.0 - fm) * fa,
            fm * (1.0 - fa),
            fm * fa,
        );
        let d = clamp_elevon_deg(elevon_deg);
        let mut v = [0.0; 2];
        for (q, vq) in v.iter_mut().enumerate() {
            // Horner from the highest power, as `ElevonPoly::eval` (the first step is exact).
            let o = q * ELEVON_POLY_LEN;
            let mut acc = 0.0;
            for k in (o..o + ELEVON_POLY_LEN).rev() {
                let c = w00 * p00[k] + w01 * p01[k] + w10 * p10[k] + w11 * p11[k];
                acc = acc * d + c;
            }
            *vq = acc;
        }
        (v[0], v[1])
    }

    /// CL and CD of Mach node `i` at an alpha cell and a (clamped) elevon: the node
    /// polynomials evaluated at the deflection, then interpolated in alpha.
    #[inline(always)]
    fn node_lift_drag(&self, i: usize, alpha: AlphaCell, d: f64) -> [f64; 2] {
        let AlphaCell { j, fa } = alpha;
        let na = self.n_alpha;
        let (p0, p1) = (&self.nodes[i * na + j], &self.nodes[i * na + j + 1]);
        let mut out = [0.0; 2];
        for (q, o) in out.iter_mut().enumerate() {
            let r = q * ELEVON_POLY_LEN;
            let (mut v0, mut v1) = (0.0, 0.0);
            for k in (r..r + ELEVON_POLY_LEN).rev() {
                v0 = v0 * d + p0[k];
                v1 = v1 * d + p1[k];
            }
            *o = (1.0 - fa) * v0 + fa * v1;
        }
        out
    }

    /// Prepares [`AeroTables::held_lift_drag`] for a held angle of attack and elevon
    /// deflection: CL and CD at the two Mach nodes of the cell of `mach`, so that the RK4
    /// stages of a guidance step only interpolate in Mach.
    pub fn hold_lift_drag(&self, mach: f64, alpha_deg: f64, elevon_deg: f64) -> HeldLiftDrag {
        let mut held = self.hold_lift_drag_lazy(alpha_deg, elevon_deg);
        let (i, _) = self.mach_cell(mach);
        self.move_held(&mut held, i);
        held
    }

    /// [`AeroTables::hold_lift_drag`] without evaluating any node: the nodes of a cell are
    /// computed when [`AeroTables::held_lift_drag_mut`] first needs them and kept while the
    /// Mach number stays in that cell (the same node values, so the same bits; the RK4 stages
    /// of one guidance step touch one cell, sometimes two).
    #[inline]
    pub fn hold_lift_drag_lazy(&self, alpha_deg: f64, elevon_deg: f64) -> HeldLiftDrag {
        HeldLiftDrag {
            alpha: self.alpha_cell(alpha_deg),
            elevon_deg: clamp_elevon_deg(elevon_deg),
            cell: usize::MAX,
            values: [[0.0; 2]; 2],
        }
    }

    /// Makes `held` hold the nodes of Mach cell `i` (`i` and `i + 1`), reusing a node it
    /// already holds.
    #[inline(never)]
    fn move_held(&self, held: &mut HeldLiftDrag, i: usize) {
        let (alpha, d) = (held.alpha, held.elevon_deg);
        held.values = if held.cell != usize::MAX && held.cell + 1 == i {
            [held.values[1], self.node_lift_drag(i + 1, alpha, d)]
        } else if held.cell != usize::MAX && i + 1 == held.cell {
            [self.node_lift_drag(i, alpha, d), held.values[0]]
        } else {
            [
                self.node_lift_drag(i, alpha, d),
                self.node_lift_drag(i + 1, alpha, d),
            ]
        };
        held.cell = i;
    }

    /// [`AeroTables::held_lift_drag`] that moves the held cell to the cell of `mach` when it
    /// is another one (computing only the new node values): the same bits.
    #[inline(always)]
    pub fn held_lift_drag_mut(&self, held: &mut HeldLiftDrag, mach: f64) -> (f64, f64) {
        let (i, fm) = self.mach_cell(mach);
        if i != held.cell {
            self.move_held(held, i);
        }
        let [g0, g1] = held.values;
        (
            (1.0 - fm) * g0[0] + fm * g1[0],
            (1.0 - fm) * g0[1] + fm * g1[1],
        )
    }

    /// CL and CD at `mach` for the alpha and elevon of `held`: linear in Mach between the
    /// held node values (the nodes of another cell are evaluated on the fly). The same
    /// bilinear interpolation of the tables as [`AeroTables::coeffs`], evaluated in another
    /// order (values differ by rounding only, ~1e-16 relative; tested).
    #[inline(always)]
    pub fn held_lift_drag(&self, held: &HeldLiftDrag, mach: f64) -> (f64, f64) {
        let (i, fm) = self.mach_cell(mach);
        let [g0, g1] = if i == held.cell {
            held.values
        } else {
            [
                self.node_lift_drag(i, held.alpha, held.elevon_deg),
                self.node_lift_drag(i + 1, held.alpha, held.elevon_deg),
            ]
        };
        (
            (1.0 - fm) * g0[0] + fm * g1[0],
            (1.0 - fm) * g0[1] + fm * g1[1],
        )
    }

    /// The elevon polynomials at (Mach, alpha deg), interpolated bilinearly; Mach clamped to
    /// [0.3, 24] and alpha to [0, 12] deg (NaN -> 0.3 / 0).
    #[inline]
    pub fn elevon_poly(&self, mach: f64, alpha_deg: f64) -> ElevonPoly {
        let (i, fm) = self.mach_cell(mach);
        let AlphaCell { j, fa } = self.alpha_cell(alpha_deg);
        let na = self.n_alpha;
        let p00 = &self.nodes[i * na + j];
        let p01 = &self.nodes[i * na + j + 1];
        let p10 = &self.nodes[(i + 1) * na + j];
        let p11 = &self.nodes[(i + 1) * na + j + 1];
        let (w00, w01, w10, w11) = (
            (1.0 - fm) * (1.0 - fa),
            (1.0 - fm) * fa,
            fm * (1.0 - fa),
            fm * fa,
        );
        // Written straight into the result (no flat copy), coefficient k of quantity q from
        // node entry q * ELEVON_POLY_LEN + k.
        let mut c = [[0.0; ELEVON_POLY_LEN]; 3];
        for (q, cq) in c.iter_mut().enumerate() {
            let o = q * ELEVON_POLY_LEN;
            for (k, ck) in cq.iter_mut().enumerate() {
                let n = o + k;
                *ck = w00 * p00[n] + w01 * p01[n] + w10 * p10[n] + w11 * p11[n];
            }
        }
        ElevonPoly { c }
    }

    /// Interpolated coefficients at (Mach, alpha deg, both elevons deg), inputs clamped to
    /// Mach [0.3, 24], alpha [0, 12] deg, elevon [-20, 20] deg (see the module docs).
    #[inline]
    pub fn coeffs(&self, mach: f64, alpha_deg: f64, elevon_deg: f64) -> AeroCoeffs {
        self.elevon_poly(mach, alpha_deg)
            .eval(clamp_elevon_deg(elevon_deg))
    }
}
