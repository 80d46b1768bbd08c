//! Bit-identity check of flown trajectories (not objectives): prints one hash per case of the
//! exact JSON of every recorded trajectory (samples, stop reason, summary fields) of the bench
//! vector, the MODEL.md reference runs of every phase and every Table 4.1 set in every phase at
//! two seeded vectors. Used to show that a fitness change leaves hold-mode flights unchanged:
//! `cargo run --release -p ascent-shared --example trajectory_fingerprint` before and after.
use ascent_shared::ascent::{AscentConfig, AscentProblem};
use ascent_shared::guidance::ParameterSet;
use ascent_shared::phase::Phase;
use ascent_shared::propagation::{PropagationConfig, Simulator};
use ascent_shared::reference_flight::fly_reference;
use ascent_shared::Problem;
fn fnv(s: &str) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for b in s.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}
fn main() {
    let bx: Vec<f64> = serde_json::from_str(include_str!("../data/bench_x.json")).unwrap();
    let p = AscentProblem::new(AscentConfig::default()).unwrap();
    let f = p.fly(&bx).unwrap();
    for l in &f.legs {
        println!(
            "bench {:016x}",
            fnv(&serde_json::to_string(&l.trajectory).unwrap())
        );
    }
    let sim = Simulator::new(PropagationConfig::default());
    for ph in Phase::ALL {
        let t = fly_reference(ph, &sim);
        println!(
            "ref {} {:016x}",
            ph.name(),
            fnv(&serde_json::to_string(&t).unwrap())
        );
    }
    let mut seed: u64 = 0x9E3779B97F4A7C15;
    for ph in Phase::ALL {
        for set in ParameterSet::ALL {
            let mut c = AscentConfig::for_phase(ph);
            c.parameter_set = Some(set.name().into());
            let p = AscentProblem::new(c).unwrap();
            let b = p.bounds().clone();
            for _ in 0..2 {
                let x: Vec<f64> = b
                    .lower
                    .iter()
                    .zip(&b.upper)
                    .map(|(l, u)| {
                        seed ^= seed << 13;
                        seed ^= seed >> 7;
                        seed ^= seed << 17;
                        l + (u - l) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
                    })
                    .collect();
                let f = p.fly(&x).unwrap();
                let s: String = f
                    .legs
                    .iter()
                    .map(|l| serde_json::to_string(&l.trajectory).unwrap())
                    .collect();
                println!("{} {} {:016x}", ph.name(), set.name(), fnv(&s));
            }
        }
    }
}
