//! Hypervolume against exact values of analytic fronts (the hand-made exact cases and the
//! inclusion-exclusion cross-check are unit tests in `algo::hypervolume`).
//!
//! A finite sample of a front dominates less than the front itself, so every sampled value must
//! lie below the analytic one and approach it as the sample gets denser.

use ascent_moo::algo::hypervolume::hypervolume;
use std::f64::consts::PI;

/// Simplex lattice with H divisions in m objectives, mapped by `map`.
fn lattice(m: usize, h: usize, map: &dyn Fn(&[f64]) -> Vec<f64>) -> Vec<Vec<f64>> {
    fn rec(m: usize, left: usize, cur: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        if cur.len() == m - 1 {
            cur.push(left);
            out.push(cur.clone());
            cur.pop();
            return;
        }
        for k in 0..=left {
            cur.push(k);
            rec(m, left - k, cur, out);
            cur.pop();
        }
    }
    let mut out = Vec::new();
    rec(m, h, &mut Vec::new(), &mut out);
    out.iter()
        .map(|w| map(&w.iter().map(|&k| k as f64 / h as f64).collect::<Vec<_>>()))
        .collect()
}

fn sphere(w: &[f64]) -> Vec<f64> {
    let n = w.iter().map(|v| v * v).sum::<f64>().sqrt();
    w.iter().map(|v| v / n).collect()
}

/// ZDT1 (f2 = 1 - sqrt f1) and ZDT2 (f2 = 1 - f1²) fronts, reference (11, 11): exact
/// 121 - 1/3 and 121 - 2/3. For n points evenly spaced in f1 (gap h = 1/(n-1)) each missing
/// step is at most h × Δf2 and the Δf2 sum to 1, so 0 <= exact - HV <= h: a bound from the
/// geometry, not a fit.
#[test]
fn val_analytic_zdt_fronts_2d() {
    for (name, exact, f2) in [
        (
            "zdt1",
            121.0 - 1.0 / 3.0,
            (|x: f64| 1.0 - x.sqrt()) as fn(f64) -> f64,
        ),
        ("zdt2", 121.0 - 2.0 / 3.0, |x: f64| 1.0 - x * x),
    ] {
        for n in [11usize, 101, 10_001] {
            let h = 1.0 / (n - 1) as f64;
            let pts: Vec<Vec<f64>> = (0..n)
                .map(|i| {
                    let x = i as f64 * h;
                    vec![x, f2(x)]
                })
                .collect();
            let hv = hypervolume(&pts, &[11.0, 11.0]);
            let gap = exact - hv;
            println!("{name} n={n}: HV {hv:.8} exact {exact:.8} gap {gap:.2e} bound {h:.2e}");
            assert!(gap >= -1e-12 && gap <= h + 1e-12, "{name} n={n}: gap {gap}");
        }
    }
}

/// Linear front sum f = 1 sampled on the simplex lattice with H divisions, reference 1^m: a
/// point y of the unit cube is dominated iff sum floor(H y_i) >= H, so the undominated volume
/// is the number of integer cells with sum <= H - 1 over H^m and HV = 1 - C(H+m-1, m) / H^m
/// exactly. This checks the 3-D sweep and WFG (4-D, 5-D) on hundreds of points with many ties;
/// tolerance 1e-12 relative (round-off only).
#[test]
fn val_exact_linear_lattice_fronts() {
    fn binom(n: usize, k: usize) -> f64 {
        (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
    }
    for (m, hs) in [
        (3usize, vec![6usize, 40]),
        (4, vec![5, 10]),
        (5, vec![4, 7]),
    ] {
        for h in hs {
            let pts = lattice(m, h, &|w: &[f64]| w.to_vec());
            let exact = 1.0 - binom(h + m - 1, m) / (h as f64).powi(m as i32);
            let hv = hypervolume(&pts, &vec![1.0; m]);
            println!(
                "linear m={m} H={h} ({} points): HV {hv:.12} exact {exact:.12}",
                pts.len()
            );
            assert!(
                (hv - exact).abs() <= 1e-12 * exact,
                "m={m} H={h}: {hv} vs {exact}"
            );
        }
    }
}

/// DTLZ2-type spheres (octant of the unit m-ball), reference 1^m: exact 1 - V_m / 2^m, i.e.
/// 1 - pi/6 (3-D, sweep), 1 - pi²/32 (4-D, WFG), 1 - pi²/60 (5-D, WFG). Lattice samples must
/// stay below the exact value and the relative gap must shrink like 1/H (the uncovered band
/// between lattice points has a width of order 1/H): asserted monotone, and gap × H within
/// [0.5, 2] at the finest H (measured 1.65, 1.26 and 0.98).
#[test]
fn val_analytic_sphere_fronts_3d_to_5d() {
    let cases: Vec<(&str, usize, f64, Vec<usize>)> = vec![
        ("sphere-3d", 3, 1.0 - PI / 6.0, vec![6, 12, 40, 100]),
        ("sphere-4d", 4, 1.0 - PI * PI / 32.0, vec![4, 8, 12]),
        ("sphere-5d", 5, 1.0 - PI * PI / 60.0, vec![3, 5, 7]),
    ];
    for (name, m, exact, hs) in cases {
        let mut gaps = Vec::new();
        for &h in &hs {
            let pts = lattice(m, h, &sphere);
            let hv = hypervolume(&pts, &vec![1.0; m]);
            let gap = (exact - hv) / exact;
            println!(
                "{name} H={h} ({} points): HV {hv:.6} exact {exact:.6} rel gap {gap:.4} gap*H {:.3}",
                pts.len(),
                gap * h as f64
            );
            assert!(
                hv <= exact + 1e-12,
                "{name}: sample above the analytic value"
            );
            gaps.push(gap);
        }
        assert!(
            gaps.windows(2).all(|w| w[1] < w[0]),
            "{name}: gap must shrink {gaps:?}"
        );
        let gh = gaps.last().unwrap() * *hs.last().unwrap() as f64;
        assert!((0.5..=2.0).contains(&gh), "{name}: gap*H = {gh}");
    }
}
