//! Throttle law (thesis Eq 4.36-4.40) and gamma-alpha steering (Eq 4.33-4.34 as MODEL.md
//! solves it): commanded thrusts equal the printed formulas, the lowest wins, only the active
//! constraint is integrated, and the steering's Newton step converges to the alpha that makes
//! the commanded flight-path-angle rate.

use ascent_shared::dynamics::SphericalState;
use ascent_shared::env::constants::OMEGA_E_RAD_S;
use ascent_shared::guidance::reference::GammaAlphaSteering;
use ascent_shared::guidance::throttle::{ActiveConstraint, K_NI_N_PER_G_S, K_NP_N_PER_G};
use ascent_shared::guidance::{GuidanceInput, ThrottleLaw, ThrottleLimits};
use ascent_shared::vehicle::{AeroOptions, TvcMode, Vehicle};

fn input(vehicle: &Vehicle, q_pa: f64, qdot_w_m2: f64, n_a_g: f64) -> GuidanceInput<'_> {
    let v = 3_000.0;
    let rho = 2.0 * q_pa / (v * v);
    GuidanceInput {
        t_s: 100.0,
        dt_s: 0.2,
        sph: SphericalState {
            alt_m: 30_000.0,
            vel_m_s: v,
            gamma_rad: 0.01,
            chi_rad: std::f64::consts::FRAC_PI_2,
            lon_rad: 0.0,
            lat_rad: 0.0,
        },
        radius_m: 6_408_137.0,
        mass_kg: 110_000.0,
        e_hat: 0.2,
        mach: 10.0,
        q_pa,
        qdot_w_m2,
        n_a_g,
        density_kg_m3: rho,
        density_scale_height_m: 6_500.0,
        gravity_m_s2: 9.7,
        thrust_n: 1.2e6,
        thrust_max_n: 2.0e6,
        drag_n: 2.0e5,
        lift_n: 8.0e5,
        alpha_rad: 0.03,
        elevon_deg: 0.0,
        eps_t_rad: 0.0,
        phi: 0.8,
        on_ground: false,
        vehicle,
    }
}

/// Eq 4.36, 4.38, 4.40 with zero integrals, evaluated by hand (1e-9 relative).
#[test]
fn commanded_thrusts_match_the_printed_formulas() {
    let veh = Vehicle::wcc(AeroOptions::default());
    let u = input(&veh, 90_000.0, 5.0e6, 0.9);
    let law = ThrottleLaw::new(ThrottleLimits::default());
    let [tq, tqd, tn] = law.commanded_thrusts(&u);
    let (m, v, rho, hs) = (
        u.mass_kg,
        u.sph.vel_m_s,
        u.density_kg_m3,
        u.density_scale_height_m,
    );
    let hdot = v * u.sph.gamma_rad.sin();
    let want_q = u.drag_n
        + m * v / (2.0 * hs) * hdot
        + (-2.0 * m / (rho * v) * 0.7 * 0.75) * (u.q_pa - 95_000.0);
    let want_qd = u.drag_n
        + m * v / (2.0 * 3.0) * hdot / hs
        + (-2.0 * m * v / (3.0 * u.qdot_w_m2) * 0.7 * 0.075) * (u.qdot_w_m2 - 8.0e6);
    let want_n = u.thrust_n + K_NP_N_PER_G * (0.9 - 1.0);
    for (got, want) in [(tq, want_q), (tqd, want_qd), (tn, want_n)] {
        assert!(((got - want) / want).abs() < 1e-9, "{got} vs {want}");
    }
    assert_eq!(K_NP_N_PER_G, -262_500.0);
    assert_eq!(K_NI_N_PER_G_S, -140_625.0);
}

/// The lowest commanded thrust wins, its integrator alone runs, and phi is clamped.
#[test]
fn lowest_constraint_wins_and_only_it_integrates() {
    let veh = Vehicle::wcc(AeroOptions::default());
    // q above its limit: the q law commands least (a negative thrust: phi clamped at 0.4).
    let u = input(&veh, 96_000.0, 2.0e6, 0.5);
    let mut law = ThrottleLaw::new(ThrottleLimits::default());
    law.anti_windup = false;
    let before = law.commanded_thrusts(&u);
    let phi = law.command(&u);
    assert_eq!(law.active, Some(ActiveConstraint::DynamicPressure));
    assert_eq!(phi, 0.4);
    let after = law.commanded_thrusts(&u);
    // The q integral moved (error positive, gain negative: less thrust), the others did not.
    assert!(after[0] < before[0]);
    assert_eq!(after[1], before[1]);
    assert_eq!(after[2], before[2]);
    // With conditional integration (default) the clamped law does not wind up.
    let mut law = ThrottleLaw::new(ThrottleLimits::default());
    law.command(&u);
    assert_eq!(law.commanded_thrusts(&u), before);
    // n_a above its limit with q and Qdot far below: the n_a law is active.
    let mut law = ThrottleLaw::new(ThrottleLimits::default());
    let u = input(&veh, 60_000.0, 1.0e6, 1.1);
    law.command(&u);
    assert_eq!(law.active, Some(ActiveConstraint::AxialLoad));
}

/// Steering: with gamma_c = gamma (e = 0) the Newton iterations converge to the alpha at
/// which F(alpha) + G = m V gamma_dot_c = 0 (residual below 1e-6 of q S + T).
#[test]
fn steering_newton_step_converges_to_the_force_balance() {
    let veh = Vehicle::wcc(AeroOptions::default());
    let u = input(&veh, 60_000.0, 2.0e6, 0.6);
    let mut st = GammaAlphaSteering::new(0.05, TvcMode::Off);
    let mut alpha = 0.0;
    for _ in 0..30 {
        alpha = st.alpha_command(&u, u.sph.gamma_rad, u.thrust_n);
    }
    let s = &u.sph;
    let g = u.mass_kg
        * (-u.gravity_m_s2 * s.gamma_rad.cos()
            + s.vel_m_s * s.vel_m_s / u.radius_m * s.gamma_rad.cos()
            + 2.0 * OMEGA_E_RAD_S * s.vel_m_s
            + OMEGA_E_RAD_S * OMEGA_E_RAD_S * u.radius_m * s.gamma_rad.cos());
    let f = st.f_alpha(&u, alpha, u.thrust_n);
    let scale = u.q_pa * 334.73 + u.thrust_n;
    assert!(alpha > 0.0 && alpha < 12f64.to_radians(), "alpha {alpha}");
    assert!(((f + g) / scale).abs() < 1e-6, "F + G = {}", f + g);
}
