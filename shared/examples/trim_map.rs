//! Trimmable angle-of-attack ranges of the WCC over Mach and mass (no TVC): where the trim
//! solver finds a deflection within +-20 deg (T) and where it saturates (U), with the elevon at
//! each change. `cargo run --release -p ascent-shared --example trim_map` (docs/jobs.md,
//! `trim_limiter`, quotes its figures).
use ascent_shared::vehicle::{AeroOptions, TrimInput, TvcMode, Vehicle};
fn main() {
    let v = Vehicle::wcc(AeroOptions::default());
    for &m in &[136_077.0, 100_000.0, 70_000.0] {
        println!("mass {m}");
        for &mach in &[
            0.3, 0.8, 1.2, 2.0, 3.0, 4.0, 6.0, 8.0, 10.0, 12.0, 15.0, 18.0, 20.0, 23.0, 25.0,
        ] {
            let mut s = String::new();
            let mut prev: Option<bool> = None;
            let mut a = 0.0;
            while a <= 12.0 + 1e-9 {
                let r = v.trim(&TrimInput {
                    mach,
                    alpha_rad: f64::to_radians(a),
                    q_pa: 10_000.0,
                    thrust_n: 0.0,
                    mass_kg: m,
                    tvc: TvcMode::Off,
                });
                let ok = !r.saturated_elevon;
                if prev != Some(ok) {
                    s += &format!(
                        " {a:.1}:{}({:.1})",
                        if ok { "T" } else { "U" },
                        r.elevon_deg
                    );
                    prev = Some(ok);
                }
                a += 0.1;
            }
            println!("  M {mach:5.1}:{s}");
        }
    }
}
