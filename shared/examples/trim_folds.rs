//! Folds of the WCC trim (diagnostic): for each Mach, the angles of attack where the trim's
//! elevon (the root nearest 0 deg, as the hold-mode solver picks it) jumps by more than 2 deg
//! between alpha steps of 0.01 deg: where a trim branch ends and the elevon would have to jump
//! to another root. `cargo run --release -p ascent-shared --example trim_folds -- MASS_KG`.
use ascent_shared::vehicle::{AeroOptions, TrimInput, TvcMode, Vehicle};
fn main() {
    let mass: f64 = std::env::args()
        .nth(1)
        .map_or(122_000.0, |s| s.parse().expect("mass"));
    let v = Vehicle::wcc(AeroOptions::default());
    let trim = |mach: f64, a: f64| {
        v.trim(&TrimInput {
            mach,
            alpha_rad: a.to_radians(),
            q_pa: 60_000.0,
            thrust_n: 0.0,
            mass_kg: mass,
            tvc: TvcMode::Off,
        })
    };
    let mut mach = 2.0;
    while mach <= 5.0 + 1e-9 {
        let mut folds = Vec::new();
        let mut prev = trim(mach, 0.0).elevon_deg;
        let mut a = 0.01;
        while a <= 12.0 {
            let e = trim(mach, a).elevon_deg;
            if (e - prev).abs() > 2.0 {
                folds.push(format!("{a:.2} deg ({prev:.1} -> {e:.1})"));
            }
            prev = e;
            a += 0.01;
        }
        println!(
            "M {mach:.2}: {}",
            if folds.is_empty() {
                "none".into()
            } else {
                folds.join(", ")
            }
        );
        mach += 0.1;
    }
}
