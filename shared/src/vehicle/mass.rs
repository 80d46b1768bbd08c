//! Mass properties: centre-of-gravity position as a function of the current mass.
//!
//! `x_cg(m) = 1.65e-10 m^2 - 5.57e-5 m + 7.37` (m, positive **aft** of the moment reference
//! centre at 37.80 m from the nose), the quadratic of `data/mass_properties.json` (the data
//! package's fit to TM-102610 Fig. 33). The quadratic is only valid between the file's empty
//! (63,502.9 kg) and gross (136,077 kg) masses, so the mass is clamped to that range: note that
//! the project's dry mass (58,968 kg) lies below it, so the c.g. stays at its empty-mass value
//! (4.498 m) there. NaN mass gives the gross-mass value.
//!
//! Pure: no I/O, no state.

/// Empty mass of the mass-property fit, kg.
pub const MASS_FIT_EMPTY_KG: f64 = 63_502.9;
/// Gross mass of the mass-property fit, kg.
pub const MASS_FIT_GROSS_KG: f64 = 136_077.0;
/// x_cg quadratic coefficients (power 0, 1, 2) of mass_properties.json.
pub const X_CG_POLY: [f64; 3] = [7.37, -5.57e-05, 1.65e-10];

/// Pitch moment of inertia I_yy quadratic coefficients (power 0, 1, 2) of mass_properties.json
/// (`inertia.Iyy`), kg m^2: 9.0e6 at the fit's empty mass, 1.33e7 at its gross mass.
pub const IYY_POLY: [f64; 3] = [-1.69e6, 219.74, -8.03e-4];

/// Pitch moment of inertia, kg m^2; mass clamped to the fit's range (as [`x_cg_m`]).
pub fn iyy_kg_m2(mass_kg: f64) -> f64 {
    let m = fit_mass(mass_kg);
    IYY_POLY[0] + m * (IYY_POLY[1] + m * IYY_POLY[2])
}

/// The mass a fit is evaluated at: clamped to [empty, gross]; NaN gives the gross mass.
fn fit_mass(mass_kg: f64) -> f64 {
    if mass_kg.is_nan() {
        MASS_FIT_GROSS_KG
    } else {
        mass_kg.clamp(MASS_FIT_EMPTY_KG, MASS_FIT_GROSS_KG)
    }
}

/// c.g. position aft of the moment reference centre, m; mass clamped to the fit's range.
pub fn x_cg_m(mass_kg: f64) -> f64 {
    let m = fit_mass(mass_kg);
    X_CG_POLY[0] + m * (X_CG_POLY[1] + m * X_CG_POLY[2])
}
