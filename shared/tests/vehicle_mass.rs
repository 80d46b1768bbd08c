//! Mass properties and heat rate.
//!
//! References: `shared/data/mass_properties.json` (x_cg quadratic and its check values) and
//! MODEL.md "Heat rate" (8,000 kW/m^2 at about 5,630 m/s along the 95 kPa line).
use ascent_shared::vehicle::mass::{MASS_FIT_EMPTY_KG, MASS_FIT_GROSS_KG, X_CG_POLY};
use ascent_shared::vehicle::{heat_rate_w_m2, x_cg_m};

const MASS_JSON: &str = include_str!("../data/mass_properties.json");

/// The quadratic is the file's, and reproduces its three check values to 1e-12 relative.
#[test]
fn val_mass_x_cg_check_values() {
    let v: serde_json::Value = serde_json::from_str(MASS_JSON).expect("json");
    for t in v["x_cg"]["terms"].as_array().expect("terms") {
        let p = t["mass"].as_u64().expect("power") as usize;
        assert_eq!(t["c"].as_f64().expect("c"), X_CG_POLY[p]);
    }
    assert_eq!(
        v["mass_range"]["empty_kg"].as_f64(),
        Some(MASS_FIT_EMPTY_KG)
    );
    assert_eq!(
        v["mass_range"]["gross_kg"].as_f64(),
        Some(MASS_FIT_GROSS_KG)
    );
    let checks = v["check_values"].as_array().expect("checks");
    assert_eq!(checks.len(), 3);
    for c in checks {
        let m = c["mass_kg"].as_f64().expect("m");
        let x = c["x_cg_m"].as_f64().expect("x");
        assert!(
            (x_cg_m(m) / x - 1.0).abs() < 1e-12,
            "{m}: {} vs {x}",
            x_cg_m(m)
        );
    }
}

/// Outside [empty, gross] the mass is clamped; NaN gives the gross value.
#[test]
fn mass_x_cg_clamps() {
    assert_eq!(x_cg_m(58_968.0), x_cg_m(MASS_FIT_EMPTY_KG));
    assert_eq!(x_cg_m(136_079.0), x_cg_m(MASS_FIT_GROSS_KG));
    assert_eq!(x_cg_m(f64::NAN), x_cg_m(MASS_FIT_GROSS_KG));
    assert_eq!(x_cg_m(-1.0), x_cg_m(MASS_FIT_EMPTY_KG));
    assert!(x_cg_m(70_000.0) > x_cg_m(130_000.0)); // the c.g. moves aft as fuel burns
}

/// MODEL.md: along q = 95 kPa (rho = 2 q / V^2) the heat rate reaches 8,000 kW/m^2 at ~5,630 m/s
/// (closed form 5,631.6 m/s; tolerance 1 m/s), and scales as sqrt(rho) V^3.
#[test]
fn val_heat_rate_model_md() {
    let q = 95_000.0;
    let qdot = |v: f64| heat_rate_w_m2(2.0 * q / (v * v), v);
    let (mut lo, mut hi) = (3_000.0, 8_000.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if qdot(mid) < 8.0e6 {
            lo = mid
        } else {
            hi = mid
        }
    }
    assert!((lo - 5_631.6).abs() < 1.0, "{lo}");
    let a = heat_rate_w_m2(1e-3, 3000.0);
    assert!((heat_rate_w_m2(4e-3, 6000.0) / a - 16.0).abs() < 1e-12);
    assert_eq!(heat_rate_w_m2(-1.0, 3000.0), 0.0);
}

/// The pitch inertia is the file's `inertia.Iyy` quadratic (same coefficients), clamped like
/// x_cg; it falls as fuel burns (1.33e7 kg m^2 at the gross mass, 9.0e6 at the empty mass,
/// evaluated from the file's terms to 1e-12 relative).
#[test]
fn val_mass_iyy_is_the_files_quadratic() {
    use ascent_shared::vehicle::mass::{iyy_kg_m2, IYY_POLY};
    let v: serde_json::Value = serde_json::from_str(MASS_JSON).expect("json");
    let terms = v["inertia"]["Iyy"]["terms"].as_array().expect("terms");
    assert_eq!(terms.len(), 3);
    for t in terms {
        let p = t["mass"].as_u64().expect("power") as usize;
        assert_eq!(t["c"].as_f64().expect("c"), IYY_POLY[p]);
    }
    for m in [MASS_FIT_EMPTY_KG, 100_000.0, MASS_FIT_GROSS_KG] {
        let want: f64 = terms
            .iter()
            .map(|t| t["c"].as_f64().unwrap() * m.powi(t["mass"].as_u64().unwrap() as i32))
            .sum();
        assert!((iyy_kg_m2(m) / want - 1.0).abs() < 1e-12, "{m}");
    }
    assert!((iyy_kg_m2(MASS_FIT_GROSS_KG) / 1.33e7 - 1.0).abs() < 0.01);
    assert!((iyy_kg_m2(MASS_FIT_EMPTY_KG) / 9.0e6 - 1.0).abs() < 0.01);
    assert_eq!(iyy_kg_m2(58_968.0), iyy_kg_m2(MASS_FIT_EMPTY_KG));
    assert_eq!(iyy_kg_m2(f64::NAN), iyy_kg_m2(MASS_FIT_GROSS_KG));
}
