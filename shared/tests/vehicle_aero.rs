//! Validation of the aerodynamic model (`AeroFits`, `AeroTables`).
//!
//! Oracle: `shared/data/aero_test_vectors_corrected.csv` (225 points computed from the
//! pre-reformatting source in exact rational arithmetic, independently of the JSON; data README).
use ascent_shared::vehicle::aero::{blend_weights, AeroComponents};
use ascent_shared::vehicle::{AeroFits, AeroOptions, AeroTables};

const VECTORS_CSV: &str = include_str!("../data/aero_test_vectors_corrected.csv");

struct Row {
    mach: f64,
    alpha: f64,
    elevon: f64,
    weights: [f64; 3],
    totals: [f64; 3],
    comps: AeroComponents,
}

fn rows() -> Vec<Row> {
    let mut lines = VECTORS_CSV.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect("column");
    let (cm, ca, ce) = (col("mach"), col("alpha_deg"), col("elevon_deg"));
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let v = |name: &str| -> f64 { f[col(name)].parse().expect("number") };
            assert_eq!(v("rudder_deg"), 0.0);
            assert_eq!(v("beta_rad"), 0.0);
            Row {
                mach: f[cm].parse().expect("mach"),
                alpha: f[ca].parse().expect("alpha"),
                elevon: f[ce].parse().expect("elevon"),
                weights: [v("w_low"), v("w_medium"), v("w_high")],
                totals: [v("CL_total"), v("CD_total"), v("Cm_total")],
                comps: AeroComponents {
                    cl_bv: v("CL_bv"),
                    cl_re: v("CL_RE"),
                    cl_le: v("CL_LE"),
                    cd_bv: v("CD_bv"),
                    cd_re: v("CD_RE"),
                    cd_le: v("CD_LE"),
                    cd_rud: v("CD_RUD"),
                    cm_bv: v("Cm_bv"),
                    cm_re: v("Cm_RE"),
                    cm_le: v("Cm_LE"),
                    cm_rud: v("Cm_RUD"),
                    cmq: v("Cmq"),
                },
            }
        })
        .collect()
}

fn close(got: f64, reference: f64) -> bool {
    (got - reference).abs() <= 1e-12 * reference.abs().max(1.0)
}

/// All 225 vectors: totals (with the rudder increments, as the source adds them) and all 12
/// components, |err| <= 1e-12 max(1, |ref|) (data README's suggested tolerance).
#[test]
fn val_aero_fits_corrected_vectors() {
    let fits = AeroFits::wcc();
    let with_rudder = AeroOptions {
        include_rudder_increments: true,
    };
    let rows = rows();
    assert_eq!(rows.len(), 225);
    let mut worst = 0.0f64;
    for r in &rows {
        let w = blend_weights(r.mach);
        for (wq, rq) in w.iter().zip(r.weights.iter()) {
            assert!((wq - rq).abs() < 1e-12, "weights at M {}", r.mach);
        }
        let c = fits.coeffs(r.mach, r.alpha, r.elevon, with_rudder);
        for (got, want) in [
            (c.cl, r.totals[0]),
            (c.cd, r.totals[1]),
            (c.cm_mrc, r.totals[2]),
        ] {
            worst = worst.max((got - want).abs() / want.abs().max(1.0));
            assert!(
                close(got, want),
                "total at M {} a {} d {}: {got} vs {want}",
                r.mach,
                r.alpha,
                r.elevon
            );
        }
        let g = fits.components(r.mach, r.alpha, r.elevon);
        let pairs = [
            (g.cl_bv, r.comps.cl_bv),
            (g.cl_re, r.comps.cl_re),
            (g.cl_le, r.comps.cl_le),
            (g.cd_bv, r.comps.cd_bv),
            (g.cd_re, r.comps.cd_re),
            (g.cd_le, r.comps.cd_le),
            (g.cd_rud, r.comps.cd_rud),
            (g.cm_bv, r.comps.cm_bv),
            (g.cm_re, r.comps.cm_re),
            (g.cm_le, r.comps.cm_le),
            (g.cm_rud, r.comps.cm_rud),
            (g.cmq, r.comps.cmq),
        ];
        for (i, (got, want)) in pairs.into_iter().enumerate() {
            assert!(
                close(got, want),
                "component {i} at M {} a {} d {}: {got} vs {want}",
                r.mach,
                r.alpha,
                r.elevon
            );
        }
    }
    println!("max |err| / max(1, |ref|) over the totals: {worst:.2e}");
}

/// Default options exclude the rudder's zero-deflection increments (MODEL.md, README I2):
/// default totals = CSV totals - CD_RUD / Cm_RUD (1e-12), and CL is unaffected.
#[test]
fn val_aero_fits_default_excludes_rudder() {
    let fits = AeroFits::wcc();
    for r in rows() {
        let c = fits.coeffs(r.mach, r.alpha, r.elevon, AeroOptions::default());
        assert!(close(c.cl, r.totals[0]));
        assert!(close(c.cd, r.totals[1] - r.comps.cd_rud));
        assert!(close(c.cm_mrc, r.totals[2] - r.comps.cm_rud));
    }
}

/// Elevon sign (README): positive deflection (trailing edge up) increases Cm in every regime.
#[test]
fn val_aero_fits_elevon_sign() {
    let fits = AeroFits::wcc();
    for mach in [0.5, 0.9, 2.0, 3.0, 6.0, 10.0, 15.0, 20.0] {
        for alpha in [0.0, 4.0, 8.0] {
            let up = fits
                .coeffs(mach, alpha, 10.0, AeroOptions::default())
                .cm_mrc;
            let dn = fits
                .coeffs(mach, alpha, -10.0, AeroOptions::default())
                .cm_mrc;
            assert!(up > dn, "M {mach} a {alpha}");
        }
    }
}

/// Deterministic quasi-random points (Halton bases 2, 3, 5) in the table domain.
fn halton(i: usize, base: usize) -> f64 {
    let (mut f, mut r, mut n) = (1.0, 0.0, i);
    while n > 0 {
        f /= base as f64;
        r += f * (n % base) as f64;
        n /= base;
    }
    r
}

/// Tables vs fits at 4,000 off-grid points (Halton) per Mach range, full domain (alpha 0-12 deg,
/// elevon -20..20 deg), both rudder options. The tables are exact in the elevon and bilinear in
/// (Mach, alpha) on the default grid (Mach step 0.00625 below M 4.1 and 0.1 above, alpha step
/// 0.125 deg). Tolerances (absolute) are about 1.5x the measured maxima, which are printed; the
/// large transonic values come from the fits themselves (steep, partly unphysical low-regime
/// polynomials near M 1.1 at high alpha and deflection, README I1/I7, and the steep blend band).
#[test]
fn val_aero_tables_vs_fits_off_grid() {
    let fits = AeroFits::wcc();
    // (Mach range, tolerance [CL, CD, Cm])
    let ranges = [
        ((0.3, 1.0), [1e-4, 1e-4, 5e-5]),
        ((1.0, 1.15), [2e-4, 6e-4, 3e-4]),
        ((1.15, 1.35), [1.5e-4, 2e-3, 6e-4]),
        ((1.35, 3.9), [5e-5, 2e-5, 1e-5]),
        ((3.9, 4.1), [4e-5, 1e-5, 3e-6]),
        ((4.1, 24.0), [1e-5, 1.2e-5, 3e-6]),
    ];
    for opts in [
        AeroOptions::default(),
        AeroOptions {
            include_rudder_increments: true,
        },
    ] {
        let tables = AeroTables::wcc(opts);
        for ((m_lo, m_hi), tol) in ranges {
            let mut err = [0.0f64; 3];
            for i in 1..=4000 {
                let m = m_lo + (m_hi - m_lo) * halton(i, 2);
                let a = 12.0 * halton(i, 3);
                let d = -20.0 + 40.0 * halton(i, 5);
                let t = tables.coeffs(m, a, d);
                let f = fits.coeffs(m, a, d, opts);
                err[0] = err[0].max((t.cl - f.cl).abs());
                err[1] = err[1].max((t.cd - f.cd).abs());
                err[2] = err[2].max((t.cm_mrc - f.cm_mrc).abs());
            }
            println!(
                "rudder {:5} M [{m_lo:5}, {m_hi:5}]: max |err| CL {:.1e} CD {:.1e} Cm {:.1e}",
                opts.include_rudder_increments, err[0], err[1], err[2]
            );
            let mut tol = tol;
            if opts.include_rudder_increments && m_lo >= 4.1 {
                tol[2] = 3e-5; // Cm_RUD's M^7 term is steep near M 24 (README I2)
            }
            for (q, (e, t)) in err.iter().zip(tol.iter()).enumerate() {
                assert!(e < t, "M [{m_lo}, {m_hi}] coefficient {q}: {err:?}");
            }
        }
    }
}

/// At grid nodes the tables equal the fits (1e-12), including the blend-band edges.
#[test]
fn val_aero_tables_at_nodes() {
    let fits = AeroFits::wcc();
    let tables = AeroTables::wcc(AeroOptions::default());
    for m in [
        0.3, 0.8, 1.15, 1.25, 1.35, 2.0, 3.9, 4.0, 4.1, 6.0, 15.0, 24.0,
    ] {
        for a in [0.0, 2.5, 12.0] {
            for d in [-20.0, -3.0, 0.0, 7.0, 20.0] {
                let t = tables.coeffs(m, a, d);
                let f = fits.coeffs(m, a, d, AeroOptions::default());
                assert!(close(t.cl, f.cl) && close(t.cd, f.cd), "M {m} a {a} d {d}");
                assert!((t.cm_mrc - f.cm_mrc).abs() < 1e-12, "M {m} a {a} d {d}");
            }
        }
    }
}

/// Clamping per Table 3.1 (no extrapolation) and finite output for NaN inputs.
#[test]
fn aero_tables_clamp_inputs() {
    let t = AeroTables::wcc(AeroOptions::default());
    assert_eq!(t.coeffs(6.0, -0.7, 0.0), t.coeffs(6.0, 0.0, 0.0)); // alpha [-1, 0) -> 0
    assert_eq!(t.coeffs(30.0, 4.0, 0.0), t.coeffs(24.0, 4.0, 0.0));
    assert_eq!(t.coeffs(0.0, 4.0, 0.0), t.coeffs(0.3, 4.0, 0.0));
    assert_eq!(t.coeffs(6.0, 20.0, 0.0), t.coeffs(6.0, 12.0, 0.0));
    assert_eq!(t.coeffs(6.0, 4.0, 35.0), t.coeffs(6.0, 4.0, 20.0));
    assert_eq!(t.coeffs(6.0, 4.0, -35.0), t.coeffs(6.0, 4.0, -20.0));
    for c in [
        t.coeffs(f64::NAN, 4.0, 0.0),
        t.coeffs(6.0, f64::NAN, 0.0),
        t.coeffs(6.0, 4.0, f64::NAN),
    ] {
        assert!(c.cl.is_finite() && c.cd.is_finite() && c.cm_mrc.is_finite());
    }
    assert!(AeroFits::from_json_str("{}").is_err());
}

/// The propagator's held lift/drag path (`hold_lift_drag` at one Mach, `held_lift_drag` at
/// other Machs, inside and outside the held cell) equals `coeffs` to rounding
/// (1e-13 absolute on CL and CD, which are O(0.01-1)), and `lift_drag` equals it exactly.
/// The lazy form the propagator uses (`hold_lift_drag_lazy` + `held_lift_drag_mut`, which
/// moves its cell along) gives exactly the bits of `held_lift_drag`.
#[test]
fn aero_held_lift_drag_matches_coeffs() {
    let t = AeroTables::wcc(AeroOptions::default());
    let mut worst = 0.0f64;
    for i in 0..300 {
        let m0 = 0.3 + 23.7 * (i as f64 / 299.0);
        for alpha in [-0.5, 0.0, 1.3, 3.5, 6.06, 12.0, 14.0] {
            for elevon in [-25.0, -20.0, -7.3, 0.0, 4.2, 20.0] {
                let held = t.hold_lift_drag(m0, alpha, elevon);
                let mut lazy = t.hold_lift_drag_lazy(alpha, elevon);
                for dm in [
                    -0.2, -0.01, -0.003, 0.0, 0.002, 0.006, 0.013, 0.05, 0.3, 1.0,
                ] {
                    let m = m0 + dm;
                    let c = t.coeffs(m, alpha, elevon);
                    let (cl, cd) = t.held_lift_drag(&held, m);
                    assert_eq!(t.held_lift_drag_mut(&mut lazy, m), (cl, cd));
                    worst = worst.max((cl - c.cl).abs()).max((cd - c.cd).abs());
                    assert_eq!(t.lift_drag(m, t.alpha_cell(alpha), elevon), (c.cl, c.cd));
                }
            }
        }
    }
    println!("held lift/drag vs coeffs: max abs difference {worst:.2e}");
    assert!(worst < 1e-13);
}
