//! Closed-loop guidance parameter sets (thesis section 8.2, "Guidance Parameters": define the
//! aerodynamic guidance by the flight-path angle rate instead of alpha): `gamma-*` (gamma_c nodes
//! tracked by the gamma-alpha steering of MODEL.md, Eq 4.33-4.34) and `gammadot-*` (gamma_dot_c
//! nodes inverted for alpha), with the thrust settings of Table 4.1.

use ascent_shared::ascent::{
    AscentConfig, AscentProblem, ControlBounds, InitialControls, PropagationSettings,
};
use ascent_shared::guidance::{ParameterSet, Steering};
use ascent_shared::phase::Phase;
use ascent_shared::Problem;

/// The 18 closed-loop sets: names, parse round trip, the Table 4.1 thrust settings, and the
/// decision-vector dimension of Eq 5.26 (the steering parameter takes alpha's place).
#[test]
fn closed_loop_sets_have_the_table_4_1_layouts() {
    let sets = ParameterSet::closed_loop();
    assert_eq!(sets.len(), 18);
    for s in &sets {
        assert_eq!(ParameterSet::parse(s.name()).unwrap(), *s);
        let alpha_twin = ParameterSet::new(s.magnitude, s.direction);
        assert_eq!(s.n_params(), alpha_twin.n_params());
        let prefix = match s.steering {
            Steering::Gamma => "gamma-",
            Steering::GammaDot => "gammadot-",
            Steering::Alpha => unreachable!(),
        };
        assert_eq!(
            s.name().strip_prefix(prefix),
            alpha_twin.name().strip_prefix("alpha-")
        );
        let p = AscentProblem::new(AscentConfig {
            parameter_set: Some(s.name().into()),
            ..AscentConfig::default()
        })
        .unwrap();
        assert_eq!(p.dim(), alpha_twin.n_params() * 7, "{}", s.name());
    }
    // gamma_c bounds default to [0, 30] deg; gamma_dot_c to [-1, 1] deg/s (acceleration).
    let g = AscentProblem::new(AscentConfig {
        parameter_set: Some("gamma-law".into()),
        ..AscentConfig::default()
    })
    .unwrap();
    assert_eq!(g.bounds().lower[7], 0.0);
    assert!((g.bounds().upper[7] - 30f64.to_radians()).abs() < 1e-15);
    let gd = AscentProblem::new(AscentConfig {
        parameter_set: Some("gammadot-law".into()),
        ..AscentConfig::default()
    })
    .unwrap();
    assert!((gd.bounds().lower[7] + 1f64.to_radians()).abs() < 1e-15);
    assert!(ParameterSet::parse("gamma-warp").is_err());
}

fn short_flight(set: &str, init: InitialControls, seconds: f64) -> AscentProblem {
    AscentProblem::new(AscentConfig {
        phase: "acceleration".into(),
        parameter_set: Some(set.into()),
        initial_controls: init,
        bounds: ControlBounds {
            phi: Some([0.4, 1.0]),
            ..ControlBounds::default()
        },
        propagation: PropagationSettings {
            max_time_s: seconds,
            ..PropagationSettings::default()
        },
        ..AscentConfig::for_phase(Phase::Acceleration)
    })
    .unwrap()
}

/// gamma-law tracks a constant commanded flight-path angle: from the acceleration start
/// (gamma 25 deg) with gamma_c = 5 deg at every node, the steering's second-order loop
/// (K_p 2 /s, K_i 1.8 /s^2) settles within 30 s while alpha is unsaturated, and at t = 50 s
/// gamma is 5 deg within 0.01 deg.
#[test]
fn gamma_law_tracks_a_constant_gamma_command() {
    let p = short_flight(
        "gamma-law",
        InitialControls {
            gamma_deg: Some(5.0),
            ..InitialControls::default()
        },
        50.0,
    );
    let mut x = vec![0.002, 0.004, 0.006, 0.01, 0.05, 0.5, 1.0];
    x.extend(std::iter::repeat_n(5f64.to_radians(), 7));
    let f = p.fly(&x).unwrap();
    let end = f.legs[0].trajectory.final_sample;
    assert!((end.t_s - 50.0).abs() < 1e-9);
    assert!(
        (end.gamma_rad.to_degrees() - 5.0).abs() < 0.01,
        "gamma {} deg",
        end.gamma_rad.to_degrees()
    );
    assert!(end.alpha_rad > 0.0 && end.alpha_rad < 12f64.to_radians());
}

/// gammadot-law with gamma_dot_c = 0: the flight-path angle is held (the alpha inversion of
/// m V gamma_dot = F(alpha) + G): between t = 40 s and 100 s gamma changes by less than 0.5 deg
/// (the open-loop comparison, alpha held at 3.5 deg and phi 1, changes by more than 2 deg).
#[test]
fn gammadot_law_holds_the_flight_path_angle_at_zero_rate() {
    let p = short_flight("gammadot-law", InitialControls::default(), 100.0);
    let mut x = vec![0.002, 0.0025, 0.004, 0.01, 0.05, 0.5, 1.0];
    x.extend([-0.5f64.to_radians(), -0.3f64.to_radians()]);
    x.extend(std::iter::repeat_n(0.0, 5));
    let f = p.fly(&x).unwrap();
    let s = &f.legs[0].trajectory.samples;
    let at = |t: f64| {
        s.iter()
            .min_by(|a, b| (a.t_s - t).abs().total_cmp(&(b.t_s - t).abs()))
            .unwrap()
            .gamma_rad
            .to_degrees()
    };
    let (g40, g100) = (at(40.0), at(100.0));
    assert!((g40 - g100).abs() < 0.5, "gamma {g40} -> {g100} deg");
    // The open-loop comparison: alpha-phi nodes all at alpha 3.5 deg, phi 1.
    let open = short_flight("alpha-phi", InitialControls::default(), 100.0);
    let mut xo = vec![0.002, 0.0025, 0.004, 0.01, 0.05, 0.5, 1.0];
    xo.extend(std::iter::repeat_n(3.5f64.to_radians(), 7));
    xo.extend(std::iter::repeat_n(1.0, 7));
    let fo = open.fly(&xo).unwrap();
    let so = &fo.legs[0].trajectory.samples;
    let go = |t: f64| {
        so.iter()
            .min_by(|a, b| (a.t_s - t).abs().total_cmp(&(b.t_s - t).abs()))
            .unwrap()
            .gamma_rad
            .to_degrees()
    };
    assert!((go(40.0) - go(100.0)).abs() > 2.0);
}
