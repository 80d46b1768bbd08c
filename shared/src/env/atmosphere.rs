//! US Standard Atmosphere 1976 (NOAA/NASA/USAF 1976), -5 km to 1000 km geometric altitude.
//!
//! # What it computes
//! * **Below 86 km** the standard's seven layers of linear molecular-scale temperature `T_M` in
//!   geopotential altitude (r0 = 6356.766 km, g0 = 9.80665 m/s^2, M0 = 28.9644 kg/kmol,
//!   R* = 8314.32 J/(kmol K)), the hydrostatic pressure formulas and `rho = p M0 / (R* T_M)`. The
//!   kinetic temperature is `T = T_M (M/M0)` with the standard's Table 8 ratio between 80 and
//!   86 km (linear interpolation between its 0.5 km entries). The first layer is extended down
//!   to -5 km.
//! * **Above 86 km** the kinetic temperature of thesis Eq 3.4-3.7 (isothermal, elliptical,
//!   linear and exponential segments), and the number densities of N2, O, O2, Ar, He (86 km
//!   upwards) and H (150 km upwards) from the standard's diffusion equations (molecular and eddy
//!   diffusion, thermal diffusion with alpha = -0.40 for He and -0.25 for H, the vertical-transport
//!   terms of O, O2, Ar, He and the hydrogen flux) with the standard's boundary number densities.
//!   The mean molecular weight M of the eddy-mixing term is M0 up to 100 km and, above, that of
//!   the gas each species diffuses through (the same background as in its molecular-diffusion
//!   coefficient: N2 for O and O2, N2 + O + O2 for Ar and He). With M(N2) instead for Ar and He
//!   the helium above 500 km comes out 0.08 % lower and the 1000 km density 0.105 % below the
//!   standard's table; with the background mean it is within 0.035 % from 86 to 1000 km. They are integrated once, at
//!   construction, with RK4 on a 50 m (86-150 km) / 250 m (150-1000 km) grid. Pressure is
//!   Eq 3.8, `p = N k T`, and density `rho = sum(n_i m_i) / N_A`.
//! * **Speed of sound** `a = sqrt(gamma p / rho)`, gamma = 1.4, i.e. `sqrt(gamma R* T / M)` with
//!   the gas's own mean molecular weight `M`. Below 80 km this is exactly
//!   `sqrt(1.4 * 287.05287 * T)`; between 80 and 86 km it is the standard's own definition
//!   `sqrt(gamma R* T_M / M0)` (it differs from `sqrt(1.4 * 287.05287 * T_kinetic)` by at most
//!   0.021 %); above 86 km it uses the standard's mean molecular weight (the standard itself
//!   tabulates no speed of sound there; gamma = 1.4 is kept although the gas becomes atomic).
//!
//! # How it is evaluated (speed and smoothness)
//! At construction the exact model is sampled on knots every 100 m from -5 to 150 km and every
//! 1 km from 150 to 1000 km, and natural cubic splines are fitted to `ln rho`, `ln p` and `T`.
//! [`Us76::sample`] evaluates the splines: O(1) knot lookup, no allocation, no branches beyond
//! the clamp, three `exp` and one `sqrt` ([`Us76::density_and_speed_of_sound`]: the same two
//! values with two `exp`, for the equations of motion). The splines are C2, so the density is smooth for RK4
//! even across the layer corners of the standard (where the exact `d rho/dh` jumps by up to
//! ~20 %) and across the 86 km model change (where the standard has a 1.2e-5 step); the
//! knot values are the exact model, and between knots the spline differs from it by less than
//! the tolerance stated in the tests (`val_us76_*`). The density scale height
//! `H_s = -rho / (d rho / dh)` is the spline's own derivative, so it is consistent with the
//! density that is integrated.
//!
//! # Input range
//! Altitudes below -5 km are clamped to -5 km and altitudes above 1000 km to 1000 km. A finite
//! input never gives a NaN; a NaN input gives NaN fields. Nothing panics.
//!
//! Pure: no I/O, no global state; the table is immutable after construction (Send + Sync).

/// Atmospheric state at one altitude.
#[derive(Debug, Clone, Copy)]
pub struct AtmosphereSample {
    /// Kinetic temperature, K.
    pub temperature_k: f64,
    /// Pressure, Pa.
    pub pressure_pa: f64,
    /// Density, kg/m^3.
    pub density_kg_m3: f64,
    /// Speed of sound, m/s.
    pub speed_of_sound_m_s: f64,
    /// Density scale height H_s = -rho / (d rho / dh), m.
    pub density_scale_height_m: f64,
}

// ---------------------------------------------------------------------------------------------
// Constants of the standard (Category I/II constants of US76, SI unless stated).
// ---------------------------------------------------------------------------------------------

/// Standard gravity of the standard, m/s^2.
const G0: f64 = 9.80665;
/// Effective Earth radius for geopotential, m.
const R0_M: f64 = 6_356_766.0;
/// Universal gas constant, J/(kmol K).
const R_STAR: f64 = 8314.32;
/// Sea-level mean molecular weight, kg/kmol.
const M0: f64 = 28.9644;
/// Avogadro constant, 1/kmol.
const N_A: f64 = 6.022169e26;
/// Boltzmann constant, J/K.
const K_BOLTZMANN: f64 = 1.380622e-23;
/// Ratio of specific heats.
const GAMMA: f64 = 1.4;

/// Lowest altitude of the model (the first layer extended downwards), m.
pub const US76_MIN_ALT_M: f64 = -5_000.0;
/// Highest altitude of the model, m.
pub const US76_MAX_ALT_M: f64 = 1_000_000.0;
/// Altitude where the standard changes from the layer model to the diffusion model, m.
pub const US76_ALT_86KM_M: f64 = 86_000.0;

/// Geopotential altitudes of the layer bases below 86 km, m'.
const H_B: [f64; 8] = [
    0.0, 11_000.0, 20_000.0, 32_000.0, 47_000.0, 51_000.0, 71_000.0, 84_852.0,
];
/// Molecular-scale temperature gradients of the layers, K/m'.
const L_B: [f64; 7] = [-0.0065, 0.0, 0.001, 0.0028, 0.0, -0.0028, -0.002];
/// Sea-level temperature, K, and pressure, Pa.
const T0: f64 = 288.15;
const P0: f64 = 101_325.0;

/// Table 8 of the standard: M/M0 from 80 to 86 km geometric altitude in 0.5 km steps.
const MOL_WEIGHT_RATIO_80_86: [f64; 13] = [
    1.0, 0.999996, 0.999989, 0.999971, 0.999941, 0.999909, 0.999870, 0.999829, 0.999786, 0.999741,
    0.999694, 0.999641, 0.999579,
];

// Upper atmosphere (altitudes in km as in the standard).
const Z7: f64 = 86.0;
const Z8: f64 = 91.0;
const Z9: f64 = 110.0;
const Z10: f64 = 120.0;
const Z11: f64 = 500.0;
const Z12: f64 = 1000.0;
const T7: f64 = 186.8673;
const T9: f64 = 240.0;
const T10: f64 = 360.0;
const T_INF: f64 = 1000.0;
const LK9_K_KM: f64 = 12.0;
const LAMBDA_KM: f64 = 0.01875;
const TC: f64 = 263.1905;
const A_ELL: f64 = -76.3232;
const B_ELL_KM: f64 = -19.9429;
const R0_KM: f64 = 6356.766;

/// Species above 86 km, in this order.
const SPECIES: [&str; 6] = ["N2", "O", "O2", "Ar", "He", "H"];
/// Molecular weights, kg/kmol.
const M_I: [f64; 6] = [28.0134, 15.9994, 31.9988, 39.948, 4.0026, 1.00797];
/// Number densities at 86 km (N2, O, O2, Ar, He), 1/m^3.
const N_86: [f64; 5] = [1.129794e20, 8.6e16, 3.030898e19, 1.3514e18, 7.5817e14];
/// Thermal-diffusion factors alpha_i.
const ALPHA_I: [f64; 6] = [0.0, 0.0, 0.0, 0.0, -0.40, -0.25];
/// Molecular-diffusion constants a_i (1/(m s)) and b_i (index 0, N2, unused).
const A_I: [f64; 6] = [0.0, 6.986e20, 4.863e20, 4.487e20, 1.700e21, 3.305e21];
const B_I: [f64; 6] = [0.0, 0.750, 0.750, 0.870, 0.691, 0.500];
/// Vertical-transport constants (O, O2, Ar, He): Q (1/km^3), U (km), W (1/km^3).
const Q_I: [f64; 5] = [0.0, -5.809644e-4, 1.366212e-4, 9.434079e-5, -2.457369e-4];
const U_I: [f64; 5] = [0.0, 56.90311, 86.0, 86.0, 86.0];
const W_I: [f64; 5] = [0.0, 2.706240e-5, 8.333333e-5, 8.333333e-5, 6.666667e-4];
/// Second transport term of O below 97 km: q (1/km^3), u (km), w (1/km^3).
const Q_O2ND: f64 = -3.416248e-3;
const U_O2ND: f64 = 97.0;
const W_O2ND: f64 = 5.008765e-4;
/// Hydrogen: number density at 500 km (1/m^3), flux (1/(m^2 s)), temperature at 500 km (K).
const N_H_500: f64 = 8.0e10;
const PHI_H: f64 = 7.2e11;
const T11: f64 = 999.2356;

// ---------------------------------------------------------------------------------------------
// Exact model below 86 km.
// ---------------------------------------------------------------------------------------------

/// Layer base temperatures and pressures, computed from the layer equations.
fn layer_bases() -> ([f64; 8], [f64; 8]) {
    let mut tb = [0.0; 8];
    let mut pb = [0.0; 8];
    tb[0] = T0;
    pb[0] = P0;
    for i in 0..7 {
        let dh = H_B[i + 1] - H_B[i];
        tb[i + 1] = tb[i] + L_B[i] * dh;
        pb[i + 1] = layer_pressure(pb[i], tb[i], L_B[i], dh);
    }
    (tb, pb)
}

/// Hydrostatic pressure at `dh` geopotential metres above a layer base.
fn layer_pressure(pb: f64, tb: f64, lb: f64, dh: f64) -> f64 {
    let gmr = G0 * M0 / R_STAR;
    if lb == 0.0 {
        pb * (-gmr * dh / tb).exp()
    } else {
        pb * (tb / (tb + lb * dh)).powf(gmr / lb)
    }
}

/// Exact US76 layer model at geometric altitude `alt_m` in [-5 km, 86 km] (clamped).
///
/// Returns the kinetic temperature, pressure, density, speed of sound (`sqrt(gamma R* T_M / M0)`)
/// and the analytic density scale height (one-sided at a layer corner: the upper layer's).
pub fn us76_lower_exact(alt_m: f64) -> AtmosphereSample {
    let z = alt_m.clamp(US76_MIN_ALT_M, US76_ALT_86KM_M);
    let (tb, pb) = layer_bases();
    let h = R0_M * z / (R0_M + z);
    let mut i = 0;
    while i < 6 && h >= H_B[i + 1] {
        i += 1;
    }
    let dh = h - H_B[i];
    let tm = tb[i] + L_B[i] * dh;
    let p = layer_pressure(pb[i], tb[i], L_B[i], dh);
    let rho = p * M0 / (R_STAR * tm);
    // d ln rho / dz = (dH/dz) * (-(g0 M0 / (R* T_M)) - L / T_M), dH/dz = (r0 / (r0 + z))^2.
    let dhdz = (R0_M / (R0_M + z)).powi(2);
    let dlnrho = dhdz * (-(G0 * M0 / (R_STAR * tm)) - L_B[i] / tm);
    AtmosphereSample {
        temperature_k: tm * mol_weight_ratio(z),
        pressure_pa: p,
        density_kg_m3: rho,
        speed_of_sound_m_s: (GAMMA * R_STAR * tm / M0).sqrt(),
        density_scale_height_m: -1.0 / dlnrho,
    }
}

/// M/M0 of Table 8 (1 below 80 km), linear between the 0.5 km entries.
fn mol_weight_ratio(z_m: f64) -> f64 {
    if z_m <= 80_000.0 {
        return 1.0;
    }
    let u = ((z_m - 80_000.0) / 500.0).min(12.0);
    let i = (u.floor() as usize).min(11);
    let f = u - i as f64;
    MOL_WEIGHT_RATIO_80_86[i] * (1.0 - f) + MOL_WEIGHT_RATIO_80_86[i + 1] * f
}

// ---------------------------------------------------------------------------------------------
// Exact model above 86 km.
// ---------------------------------------------------------------------------------------------

/// Kinetic temperature (K) and its gradient (K/km) above 86 km, Eq 3.4-3.7 (z in km).
fn upper_temperature(z: f64) -> (f64, f64) {
    if z <= Z8 {
        (T7, 0.0)
    } else if z <= Z9 {
        let x = (z - Z8) / B_ELL_KM;
        let s = (1.0 - x * x).max(0.0).sqrt();
        (TC + A_ELL * s, -A_ELL / B_ELL_KM * x / s.max(1e-300))
    } else if z <= Z10 {
        (T9 + LK9_K_KM * (z - Z9), LK9_K_KM)
    } else {
        let ratio = (R0_KM + Z10) / (R0_KM + z);
        let xi = (z - Z10) * ratio;
        let e = (-LAMBDA_KM * xi).exp();
        (
            T_INF - (T_INF - T10) * e,
            LAMBDA_KM * (T_INF - T10) * ratio * ratio * e,
        )
    }
}

/// Gravity of the standard at geometric altitude z (km), m/s^2.
fn gravity_std(z_km: f64) -> f64 {
    let r = R0_KM / (R0_KM + z_km);
    G0 * r * r
}

/// Eddy-diffusion coefficient, m^2/s (z in km).
fn eddy_k(z: f64) -> f64 {
    if z < 95.0 {
        120.0
    } else if z < 115.0 {
        let d = z - 95.0;
        120.0 * (1.0 - 400.0 / (400.0 - d * d)).exp()
    } else {
        0.0
    }
}

/// Vertical-transport term of species `i` (1..=4: O, O2, Ar, He), 1/km.
fn transport_term(i: usize, z: f64) -> f64 {
    if z > 150.0 {
        return 0.0;
    }
    let d = z - U_I[i];
    let mut v = Q_I[i] * d * d * (-W_I[i] * d * d * d).exp();
    if i == 1 && z <= U_O2ND {
        let d2 = U_O2ND - z;
        v += Q_O2ND * d2 * d2 * (-W_O2ND * d2 * d2 * d2).exp();
    }
    v
}

/// d ln n_i / dz (1/km) for N2, O, O2, Ar, He given ln n (state) at altitude z (km).
fn species_rhs(z: f64, ln_n: &[f64; 5]) -> [f64; 5] {
    let (t, dtdz_km) = upper_temperature(z);
    let g = gravity_std(z);
    let dtdz_m = dtdz_km * 1e-3;
    let k = eddy_k(z);
    let mut out = [0.0; 5];
    // N2: mixed with M = M0 up to 100 km, then M(N2).
    let m_n2_eq = if z <= 100.0 { M0 } else { M_I[0] };
    out[0] = -dtdz_km / t - 1e3 * m_n2_eq * g / (R_STAR * t);
    let (n_n2, n_o, n_o2) = (ln_n[0].exp(), ln_n[1].exp(), ln_n[2].exp());
    let n_bg_3 = n_n2 + n_o + n_o2;
    // Mean molecular weight of the N2 + O + O2 background gas.
    let m_bg_3 = (n_n2 * M_I[0] + n_o * M_I[1] + n_o2 * M_I[2]) / n_bg_3;
    for i in 1..5 {
        // Background gas: N2 for O and O2; N2 + O + O2 for Ar and He.
        let n_bg = if i <= 2 { n_n2 } else { n_bg_3 };
        // Mean molecular weight M in the eddy (mixing) term: M0 up to 100 km (as for N2), then
        // that of the species' background gas (M(N2) for O and O2, the N2 + O + O2 mixture for
        // Ar and He). K = 0 above 115 km, so only 86-115 km is affected.
        let m_mix = if z <= 100.0 {
            M0
        } else if i <= 2 {
            M_I[0]
        } else {
            m_bg_3
        };
        let f = if k > 0.0 {
            let dcoef = A_I[i] / n_bg * (t / 273.15).powf(B_I[i]);
            (g / (R_STAR * t))
                * (dcoef / (dcoef + k))
                * (M_I[i] + m_mix * k / dcoef + ALPHA_I[i] * R_STAR * dtdz_m / g)
        } else {
            (g / (R_STAR * t)) * (M_I[i] + ALPHA_I[i] * R_STAR * dtdz_m / g)
        };
        out[i] = -dtdz_km / t - 1e3 * f - transport_term(i, z);
    }
    out
}

/// One point of the upper-atmosphere profile.
#[derive(Debug, Clone, Copy)]
pub struct UpperPoint {
    /// Geometric altitude, m.
    pub alt_m: f64,
    /// Kinetic temperature, K.
    pub temperature_k: f64,
    /// Number densities of N2, O, O2, Ar, He, H (1/m^3), see [`UPPER_SPECIES`].
    pub number_density_m3: [f64; 6],
}

/// Names of the species of [`UpperPoint::number_density_m3`].
pub const UPPER_SPECIES: [&str; 6] = SPECIES;

impl UpperPoint {
    /// Total number density, 1/m^3.
    pub fn total_number_density_m3(&self) -> f64 {
        self.number_density_m3.iter().sum()
    }
    /// Pressure p = N k T (Eq 3.8), Pa.
    pub fn pressure_pa(&self) -> f64 {
        self.total_number_density_m3() * K_BOLTZMANN * self.temperature_k
    }
    /// Density sum(n_i M_i) / N_A, kg/m^3.
    pub fn density_kg_m3(&self) -> f64 {
        self.number_density_m3
            .iter()
            .zip(M_I.iter())
            .map(|(n, m)| n * m)
            .sum::<f64>()
            / N_A
    }
    /// Mean molecular weight, kg/kmol.
    pub fn mean_molecular_weight(&self) -> f64 {
        self.density_kg_m3() * N_A / self.total_number_density_m3()
    }
}

/// Integration steps of the upper profile, km: 50 m below 150 km, 250 m above.
const UPPER_STEP_LOW_KM: f64 = 0.05;
const UPPER_STEP_HIGH_KM: f64 = 0.25;

/// The exact upper-atmosphere profile (86-1000 km) on the integration grid (50 m steps up to
/// 150 km, 250 m above), integrated with RK4 from the standard's 86 km number densities.
pub fn us76_upper_profile() -> Vec<UpperPoint> {
    let n_low = ((150.0 - Z7) / UPPER_STEP_LOW_KM).round() as usize;
    let n_high = ((Z12 - 150.0) / UPPER_STEP_HIGH_KM).round() as usize;
    let mut z_grid = Vec::with_capacity(n_low + n_high + 1);
    for k in 0..=n_low {
        z_grid.push(Z7 + k as f64 * UPPER_STEP_LOW_KM);
    }
    for k in 1..=n_high {
        z_grid.push(150.0 + k as f64 * UPPER_STEP_HIGH_KM);
    }
    // RK4 in ln n for the five diffusing species.
    let mut y = [0.0; 5];
    for i in 0..5 {
        y[i] = N_86[i].ln();
    }
    let mut ln_n = Vec::with_capacity(z_grid.len());
    ln_n.push(y);
    for w in z_grid.windows(2) {
        let (z, h) = (w[0], w[1] - w[0]);
        let add = |a: &[f64; 5], b: &[f64; 5], s: f64| {
            let mut r = *a;
            for i in 0..5 {
                r[i] += s * b[i];
            }
            r
        };
        let k1 = species_rhs(z, &y);
        let k2 = species_rhs(z + 0.5 * h, &add(&y, &k1, 0.5 * h));
        let k3 = species_rhs(z + 0.5 * h, &add(&y, &k2, 0.5 * h));
        let k4 = species_rhs(z + h, &add(&y, &k3, h));
        for i in 0..5 {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        ln_n.push(y);
    }
    // Hydrogen (150-1000 km): tau(z) = int_500^z M_H g / (R* T) dz, trapezoid on the grid.
    let i150 = n_low;
    let m = z_grid.len();
    let tau_integrand = |z: f64| 1e3 * M_I[5] * gravity_std(z) / (R_STAR * upper_temperature(z).0);
    let mut cum = vec![0.0; m]; // int_150^z
    for j in (i150 + 1)..m {
        let h = z_grid[j] - z_grid[j - 1];
        cum[j] = cum[j - 1] + 0.5 * h * (tau_integrand(z_grid[j - 1]) + tau_integrand(z_grid[j]));
    }
    let i500 = i150 + ((Z11 - 150.0) / UPPER_STEP_HIGH_KM).round() as usize;
    let tau: Vec<f64> = cum.iter().map(|c| c - cum[i500]).collect();
    // Flux integral int_z^500 (phi / D_H) (T/T11)^(1+alpha) e^tau dz (m^-3), trapezoid, backwards.
    let alpha_h = ALPHA_I[5];
    let flux_integrand = |j: usize| {
        let z = z_grid[j];
        let t = upper_temperature(z).0;
        let n_bg: f64 = ln_n[j].iter().map(|v| v.exp()).sum();
        let d_h = A_I[5] / n_bg * (t / 273.15).powf(B_I[5]);
        PHI_H / d_h * (t / T11).powf(1.0 + alpha_h) * tau[j].exp() * 1e3 // per km of dz
    };
    let mut flux = vec![0.0; m];
    for j in (i150..i500).rev() {
        let h = z_grid[j + 1] - z_grid[j];
        flux[j] = flux[j + 1] + 0.5 * h * (flux_integrand(j) + flux_integrand(j + 1));
    }
    z_grid
        .iter()
        .enumerate()
        .map(|(j, &z)| {
            let t = upper_temperature(z).0;
            let mut n = [0.0; 6];
            for i in 0..5 {
                n[i] = ln_n[j][i].exp();
            }
            if j >= i150 {
                let base = if j < i500 { N_H_500 - flux[j] } else { N_H_500 };
                n[5] = base.max(0.0) * (T11 / t).powf(1.0 + alpha_h) * (-tau[j]).exp();
            }
            UpperPoint {
                alt_m: z * 1e3,
                temperature_k: t,
                number_density_m3: n,
            }
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Spline table.
// ---------------------------------------------------------------------------------------------

/// Knot spacing below 150 km and above, m.
const KNOT_STEP_LOW_M: f64 = 100.0;
const KNOT_STEP_HIGH_M: f64 = 1000.0;
const KNOT_SPLIT_M: f64 = 150_000.0;
/// Number of intervals below and above the split.
const N_INT_LOW: usize = ((KNOT_SPLIT_M - US76_MIN_ALT_M) / KNOT_STEP_LOW_M) as usize;
const N_INT_HIGH: usize = ((US76_MAX_ALT_M - KNOT_SPLIT_M) / KNOT_STEP_HIGH_M) as usize;

/// Cubic coefficients of one interval: value = c0 + t (c1 + t (c2 + t c3)), t = h - h_i (m).
#[derive(Debug, Clone, Copy, Default)]
struct Interval {
    h0: f64,
    ln_rho: [f64; 4],
    ln_p: [f64; 4],
    temp: [f64; 4],
}

/// US Standard Atmosphere 1976, -5..1000 km geometric altitude (see the module docs).
///
/// Build it once ([`Us76::new`], ~2 ms); cloning is cheap (the table is shared behind an `Arc`).
#[derive(Debug, Clone)]
pub struct Us76 {
    intervals: std::sync::Arc<[Interval]>,
    /// Factor on the density (1 = the standard; the verification's density perturbation).
    /// The speed of sound is not changed.
    pub density_factor: f64,
}

impl Default for Us76 {
    fn default() -> Self {
        Self::new()
    }
}

/// Natural cubic spline coefficients for knots `x`, values `y` (per interval [c0, c1, c2, c3]).
fn natural_spline(x: &[f64], y: &[f64]) -> Vec<[f64; 4]> {
    let n = x.len();
    debug_assert!(n >= 3 && y.len() == n);
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    // Solve for second derivatives m (m_0 = m_{n-1} = 0) with the Thomas algorithm.
    let mut m = vec![0.0; n];
    let mut c_prime = vec![0.0; n];
    let mut d_prime = vec![0.0; n];
    for i in 1..n - 1 {
        let a = h[i - 1];
        let b = 2.0 * (h[i - 1] + h[i]);
        let c = h[i];
        let d = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
        let denom = b - a * c_prime[i - 1];
        c_prime[i] = c / denom;
        d_prime[i] = (d - a * d_prime[i - 1]) / denom;
    }
    for i in (1..n - 1).rev() {
        m[i] = d_prime[i] - c_prime[i] * m[i + 1];
    }
    (0..n - 1)
        .map(|i| {
            let hi = h[i];
            [
                y[i],
                (y[i + 1] - y[i]) / hi - hi * (2.0 * m[i] + m[i + 1]) / 6.0,
                m[i] / 2.0,
                (m[i + 1] - m[i]) / (6.0 * hi),
            ]
        })
        .collect()
}

#[inline(always)]
fn cubic(c: &[f64; 4], t: f64) -> f64 {
    c[0] + t * (c[1] + t * (c[2] + t * c[3]))
}

#[inline(always)]
fn cubic_deriv(c: &[f64; 4], t: f64) -> f64 {
    c[1] + t * (2.0 * c[2] + t * 3.0 * c[3])
}

impl Us76 {
    /// Build the table (integrates the upper atmosphere; a few milliseconds in release).
    pub fn new() -> Self {
        let upper = us76_upper_profile();
        let mut knots = Vec::with_capacity(N_INT_LOW + N_INT_HIGH + 1);
        for k in 0..=N_INT_LOW {
            knots.push(US76_MIN_ALT_M + k as f64 * KNOT_STEP_LOW_M);
        }
        for k in 1..=N_INT_HIGH {
            knots.push(KNOT_SPLIT_M + k as f64 * KNOT_STEP_HIGH_M);
        }
        let mut ln_rho = Vec::with_capacity(knots.len());
        let mut ln_p = Vec::with_capacity(knots.len());
        let mut temp = Vec::with_capacity(knots.len());
        let mut j = 0usize;
        for &z in &knots {
            if z <= US76_ALT_86KM_M {
                let s = us76_lower_exact(z);
                ln_rho.push(s.density_kg_m3.ln());
                ln_p.push(s.pressure_pa.ln());
                temp.push(s.temperature_k);
            } else {
                // Knots lie on the integration grid: find the matching point.
                while j + 1 < upper.len() && upper[j].alt_m < z - 1e-6 {
                    j += 1;
                }
                let u = &upper[j];
                ln_rho.push(u.density_kg_m3().ln());
                ln_p.push(u.pressure_pa().ln());
                temp.push(u.temperature_k);
            }
        }
        let s_rho = natural_spline(&knots, &ln_rho);
        let s_p = natural_spline(&knots, &ln_p);
        let s_t = natural_spline(&knots, &temp);
        let intervals = (0..knots.len() - 1)
            .map(|i| Interval {
                h0: knots[i],
                ln_rho: s_rho[i],
                ln_p: s_p[i],
                temp: s_t[i],
            })
            .collect::<Vec<_>>()
            .into();
        Self {
            intervals,
            density_factor: 1.0,
        }
    }

    /// The spline interval of `alt_m` (clamped) and the offset in it, m.
    #[inline(always)]
    fn interval(&self, alt_m: f64) -> (&Interval, f64) {
        let h = alt_m.clamp(US76_MIN_ALT_M, US76_MAX_ALT_M);
        // `as u32` saturates (NaN -> 0), so the index is always in range (and it is cheaper
        // than `as usize`: one conversion instead of two plus the fix-ups; the result is the
        // same after the `min`). The index uses the reciprocal step (no division); next to a
        // knot it may pick the neighbouring interval, which has the same value there (C2
        // spline) to rounding.
        let i = if h < KNOT_SPLIT_M {
            ((((h - US76_MIN_ALT_M) * (1.0 / KNOT_STEP_LOW_M)) as u32) as usize).min(N_INT_LOW - 1)
        } else {
            (N_INT_LOW + (((h - KNOT_SPLIT_M) * (1.0 / KNOT_STEP_HIGH_M)) as u32) as usize)
                .min(N_INT_LOW + N_INT_HIGH - 1)
        };
        let iv = &self.intervals[i];
        (iv, h - iv.h0)
    }

    /// Density (kg/m^3) and speed of sound (m/s) at `alt_m`: the same values as the fields of
    /// [`Us76::sample`], without the pressure, temperature and scale height (the equations of
    /// motion need only these two).
    #[inline]
    pub fn density_and_speed_of_sound(&self, alt_m: f64) -> (f64, f64) {
        let (iv, t) = self.interval(alt_m);
        let ln_rho = cubic(&iv.ln_rho, t);
        let ln_p = cubic(&iv.ln_p, t);
        (
            ln_rho.exp() * self.density_factor,
            (GAMMA * (ln_p - ln_rho).exp()).sqrt(),
        )
    }

    /// Atmospheric state at geometric altitude `alt_m` (clamped to [-5 km, 1000 km]).
    #[inline]
    pub fn sample(&self, alt_m: f64) -> AtmosphereSample {
        let (iv, t) = self.interval(alt_m);
        let ln_rho = cubic(&iv.ln_rho, t);
        let ln_p = cubic(&iv.ln_p, t);
        let dln_rho = cubic_deriv(&iv.ln_rho, t);
        let rho = ln_rho.exp() * self.density_factor;
        let scale_height = if dln_rho < -1e-12 {
            -1.0 / dln_rho
        } else {
            1e12
        };
        AtmosphereSample {
            temperature_k: cubic(&iv.temp, t),
            pressure_pa: ln_p.exp(),
            density_kg_m3: rho,
            speed_of_sound_m_s: (GAMMA * (ln_p - ln_rho).exp()).sqrt(),
            density_scale_height_m: scale_height,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layer_bases_match_the_standard() {
        // US76 Table 4 (base pressures, Pa), 1e-5 relative (printed digits).
        let (_, pb) = layer_bases();
        let reference = [
            101_325.0, 22_632.06, 5_474.889, 868.0187, 110.9063, 66.93887, 3.956420,
        ];
        for (p, r) in pb.iter().zip(reference.iter()) {
            assert!((p / r - 1.0).abs() < 1e-5, "{p} vs {r}");
        }
    }

    #[test]
    fn natural_spline_reproduces_a_cubic_interior() {
        let x: Vec<f64> = (0..50).map(|i| i as f64 * 0.3).collect();
        let y: Vec<f64> = x.iter().map(|v| 2.0 * v + 1.0).collect();
        let s = natural_spline(&x, &y);
        for (i, c) in s.iter().enumerate() {
            assert!((cubic(c, 0.15) - (2.0 * (x[i] + 0.15) + 1.0)).abs() < 1e-12);
        }
    }
}
