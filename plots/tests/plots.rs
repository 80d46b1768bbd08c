//! Every plot type written as SVG and PNG from small real data (ZDT1/DTLZ2 evaluations and their
//! exact hypervolumes, the MODEL.md reference trajectories), checked for a well-formed file
//! that carries the title and every legend label; and the typed errors on bad input.

mod common;

use ascent_plots::{
    altitude_velocity, controls_vs_energy, hypervolume_history, objective_scatter, time_histories,
    Format, PlotError,
};
use ascent_shared::benchmarks::{Benchmark, BenchmarkKind};
use ascent_shared::phase::Phase;
use std::path::{Path, PathBuf};

/// A fresh directory under the system temp dir, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let p = std::env::temp_dir().join(format!("ascent-plots-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }
    fn file(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The file is an SVG document containing `title` and every label as text.
fn assert_svg(path: &Path, title: &str, labels: &[&str]) {
    let text = std::fs::read_to_string(path).expect("SVG file readable as UTF-8");
    assert!(
        text.starts_with("<svg"),
        "{} does not start with <svg",
        path.display()
    );
    assert!(
        text.trim_end().ends_with("</svg>"),
        "{} is not closed",
        path.display()
    );
    assert!(text.contains(&xml_escape(title)), "title {title:?} missing");
    for l in labels {
        assert!(
            text.contains(&xml_escape(l)),
            "label {l:?} missing in {}",
            path.display()
        );
    }
}

/// The file is a PNG (signature, IHDR) of at least `min_w` x `min_h` pixels and non-trivial size
/// (a blank white image of that size compresses to a few kB).
fn assert_png(path: &Path, min_w: u32, min_h: u32) {
    let b = std::fs::read(path).expect("PNG file");
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&b[12..16], b"IHDR");
    let w = u32::from_be_bytes(b[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(b[20..24].try_into().unwrap());
    assert!(w >= min_w && h >= min_h, "{w} x {h}");
    assert!(b.len() > 20_000, "{} bytes only", b.len());
}

fn names(n: &[&str]) -> Vec<String> {
    n.iter().map(|s| s.to_string()).collect()
}

#[test]
fn scatter_zdt1_two_objectives_svg_and_png() {
    let dir = TempDir::new("scatter2");
    let islands = common::zdt1_islands(3, 30);
    let front = Benchmark::new(BenchmarkKind::Zdt1).pareto_front(50);
    let n = names(&["f1 (-)", "f2 (-)"]);
    let title = "ZDT1 final populations";
    objective_scatter(
        &dir.file("s.svg"),
        title,
        &n,
        &islands,
        Some(&front),
        Format::Auto,
    )
    .unwrap();
    assert_svg(
        &dir.file("s.svg"),
        title,
        &[
            "island 0",
            "island 1",
            "island 2",
            "union front",
            "f1 (-)",
            "f2 (-)",
        ],
    );
    objective_scatter(
        &dir.file("s.png"),
        title,
        &n,
        &islands,
        Some(&front),
        Format::Auto,
    )
    .unwrap();
    assert_png(&dir.file("s.png"), 800, 600);
}

/// Three objectives: the three projections f2-f1, f3-f1, f3-f2 as panels; four objectives: six.
#[test]
fn scatter_dtlz2_projections() {
    let dir = TempDir::new("scatter3");
    let islands: Vec<(String, Vec<Vec<f64>>)> = (0..2)
        .map(|k| {
            (
                format!("isl {k}"),
                common::dtlz2_population(5, 0.55 + 0.05 * k as f64),
            )
        })
        .collect();
    let front = Benchmark::new(BenchmarkKind::Dtlz2).pareto_front(30);
    let n = names(&["cost (kg)", "heat (MJ/m2)", "time (s)"]);
    objective_scatter(
        &dir.file("s3.svg"),
        "DTLZ2 3-D",
        &n,
        &islands,
        Some(&front),
        Format::Svg,
    )
    .unwrap();
    assert_svg(
        &dir.file("s3.svg"),
        "DTLZ2 3-D",
        &[
            "heat vs cost",
            "time vs cost",
            "time vs heat",
            "isl 0",
            "isl 1",
            "union front",
        ],
    );
    let p4 = Benchmark::with_dims(BenchmarkKind::Dtlz2, 8, 4).unwrap();
    let front4 = p4.pareto_front(40);
    let n4 = names(&["a (-)", "b (-)", "c (-)", "d (-)"]);
    let isl4 = vec![("four".to_string(), front4.clone())];
    objective_scatter(
        &dir.file("s4.png"),
        "4 objectives",
        &n4,
        &isl4,
        None,
        Format::Auto,
    )
    .unwrap();
    assert_png(&dir.file("s4.png"), 1000, 800);
    objective_scatter(
        &dir.file("s4.svg"),
        "4 objectives",
        &n4,
        &isl4,
        None,
        Format::Auto,
    )
    .unwrap();
    let svg = std::fs::read_to_string(dir.file("s4.svg")).unwrap();
    for cap in ["b vs a", "c vs a", "d vs a", "c vs b", "d vs b", "d vs c"] {
        assert!(svg.contains(cap), "{cap}");
    }
}

/// Hypervolume histories of ZDT1 populations. The data are checked first: the union's
/// hypervolume is at least every island's and at most the analytic front's, 1.21 - 1/3 w.r.t.
/// (1.1, 1.1) (integral of 1.1 - (1 - sqrt f1) over [0, 1] plus 0.1 x 1.1), which a dense
/// 20,000-point front reproduces to 1e-4.
#[test]
fn hypervolume_history_svg_and_png() {
    let dir = TempDir::new("hv");
    let r = [1.1, 1.1];
    let (series, migrations) = common::zdt1_hv_histories(3, 100, r);
    let exact = common::hv_2d(&Benchmark::new(BenchmarkKind::Zdt1).pareto_front(20_000), r);
    assert!((exact - (1.21 - 1.0 / 3.0)).abs() < 1e-4, "{exact}");
    let (islands, union) = series.split_at(series.len() - 1);
    for (k, &(g, hv_union)) in union[0].1.iter().enumerate() {
        assert!(hv_union <= exact, "generation {g}");
        for (_, s) in islands {
            assert_eq!(s[k].0, g);
            assert!(hv_union >= s[k].1 - 1e-12, "generation {g}");
        }
    }
    let title = "ZDT1 hypervolume";
    hypervolume_history(
        &dir.file("hv.svg"),
        title,
        &series,
        &migrations,
        &r,
        Format::Auto,
    )
    .unwrap();
    assert_svg(
        &dir.file("hv.svg"),
        title,
        &[
            "island 0",
            "island 1",
            "island 2",
            "union",
            "migration (4 events)",
            "(1.1, 1.1)",
            "generation (-)",
        ],
    );
    hypervolume_history(
        &dir.file("hv.png"),
        title,
        &series,
        &migrations,
        &r,
        Format::Auto,
    )
    .unwrap();
    assert_png(&dir.file("hv.png"), 900, 600);
}

/// Altitude-velocity of the reference phases with the q and Qdot boundaries.
#[test]
fn altitude_velocity_reference_svg_and_png() {
    let dir = TempDir::new("hv-plane");
    let trajs: Vec<(String, Vec<(f64, f64)>)> = [Phase::TakeOff, Phase::Acceleration]
        .into_iter()
        .map(|p| {
            let t = common::reference_trajectory(p);
            assert!(t.samples.len() > 10);
            let vh = t.samples.iter().map(|s| (s.vel_m_s, s.alt_m)).collect();
            (format!("{p:?} reference"), vh)
        })
        .collect();
    let title = "Flight corridor";
    altitude_velocity(&dir.file("av.svg"), title, &trajs, 95e3, 8e6, Format::Auto).unwrap();
    assert_svg(
        &dir.file("av.svg"),
        title,
        &[
            "TakeOff reference",
            "Acceleration reference",
            "q = 95 kPa",
            "Qdot = 8 MW/m²",
            "velocity V (m/s)",
            "altitude h (km)",
        ],
    );
    altitude_velocity(&dir.file("av.png"), title, &trajs, 95e3, 8e6, Format::Auto).unwrap();
    assert_png(&dir.file("av.png"), 900, 600);
}

/// Time histories of the reference acceleration phase (8 panels with their units).
#[test]
fn time_histories_reference_svg_and_png() {
    let dir = TempDir::new("time");
    let acc = common::reference_trajectory(Phase::Acceleration);
    let take_off = common::reference_trajectory(Phase::TakeOff);
    let trajs = [
        ("acceleration".to_string(), &acc.samples[..]),
        ("take-off".to_string(), &take_off.samples[..]),
    ];
    let title = "Reference time histories";
    time_histories(&dir.file("t.svg"), title, &trajs, Format::Auto).unwrap();
    assert_svg(
        &dir.file("t.svg"),
        title,
        &[
            "acceleration",
            "take-off",
            "time t (s)",
            "α (deg)",
            "δ_e (deg)",
            "ε_T (deg)",
            "φ (-)",
            "q (kPa)",
            "Qdot (kW/m²)",
            "n_a (g)",
            "m (t)",
        ],
    );
    time_histories(&dir.file("t.png"), title, &trajs, Format::Png).unwrap();
    assert_png(&dir.file("t.png"), 1200, 1000);
}

/// Controls over E_hat: nodes sampled from the reference acceleration phase, Hermite curves.
#[test]
fn controls_vs_energy_svg_and_png() {
    let dir = TempDir::new("controls");
    let acc = common::reference_trajectory(Phase::Acceleration);
    let controls = common::controls_from(&acc, 6);
    let title = "Controls over energy";
    controls_vs_energy(&dir.file("c.svg"), title, &controls, Format::Auto).unwrap();
    assert_svg(
        &dir.file("c.svg"),
        title,
        &[
            "angle of attack α (deg)",
            "equivalence ratio φ (-)",
            "control nodes",
            "normalised energy Ê (-)",
        ],
    );
    controls_vs_energy(&dir.file("c.png"), title, &controls, Format::Auto).unwrap();
    assert_png(&dir.file("c.png"), 1000, 350);
}

/// Empty data draws empty axes with a note; empty series keep a "(no data)" legend entry.
#[test]
fn empty_data_draws_a_note() {
    let dir = TempDir::new("empty");
    let n = names(&["f1 (-)", "f2 (-)"]);
    let isl = vec![("lonely".to_string(), Vec::new())];
    objective_scatter(&dir.file("s.svg"), "empty", &n, &isl, None, Format::Auto).unwrap();
    assert_svg(
        &dir.file("s.svg"),
        "empty",
        &["no data", "lonely (no data)"],
    );
    objective_scatter(&dir.file("s0.svg"), "none", &n, &[], None, Format::Auto).unwrap();
    assert_svg(&dir.file("s0.svg"), "none", &["no data"]);
    hypervolume_history(
        &dir.file("h.svg"),
        "empty hv",
        &[("u".into(), vec![])],
        &[],
        &[],
        Format::Auto,
    )
    .unwrap();
    assert_svg(&dir.file("h.svg"), "empty hv", &["no data", "u (no data)"]);
    altitude_velocity(&dir.file("a.svg"), "empty av", &[], 95e3, 8e6, Format::Auto).unwrap();
    assert_svg(
        &dir.file("a.svg"),
        "empty av",
        &["no trajectory data", "q = 95 kPa"],
    );
    time_histories(
        &dir.file("t.svg"),
        "empty t",
        &[("x".into(), &[])],
        Format::Auto,
    )
    .unwrap();
    assert_svg(&dir.file("t.svg"), "empty t", &["no data", "x (no data)"]);
    controls_vs_energy(&dir.file("c.svg"), "empty c", &[], Format::Auto).unwrap();
    assert_svg(&dir.file("c.svg"), "empty c", &["no data", "control nodes"]);
    // PNG of empty data too.
    controls_vs_energy(&dir.file("c.png"), "empty c", &[], Format::Auto).unwrap();
    let b = std::fs::read(dir.file("c.png")).unwrap();
    assert_eq!(&b[..4], b"\x89PNG");
}

/// Bad input is a typed error and writes no file.
#[test]
fn bad_input_is_a_typed_error() {
    let dir = TempDir::new("errors");
    let n2 = names(&["f1", "f2"]);
    let bad = dir.file("bad.svg");
    let e = objective_scatter(&bad, "t", &names(&["f1"]), &[], None, Format::Auto).unwrap_err();
    assert!(matches!(e, PlotError::ObjectiveCount { got: 1, .. }), "{e}");
    let isl = vec![("a".to_string(), vec![vec![0.0, 1.0], vec![0.5]])];
    let e = objective_scatter(&bad, "t", &n2, &isl, None, Format::Auto).unwrap_err();
    assert!(
        matches!(
            e,
            PlotError::DimensionMismatch {
                index: 1,
                expected: 2,
                got: 1,
                ..
            }
        ),
        "{e}"
    );
    let isl = vec![("a".to_string(), vec![vec![0.0, f64::NAN]])];
    let e = objective_scatter(&bad, "t", &n2, &isl, None, Format::Auto).unwrap_err();
    assert!(matches!(e, PlotError::NonFinite { index: 0, .. }), "{e}");
    let e = hypervolume_history(
        &bad,
        "t",
        &[("x".into(), vec![(0, 1.0), (1, f64::INFINITY)])],
        &[],
        &[],
        Format::Auto,
    )
    .unwrap_err();
    assert!(matches!(e, PlotError::NonFinite { index: 1, .. }), "{e}");
    let e = hypervolume_history(&bad, "t", &[], &[], &[f64::NAN], Format::Auto).unwrap_err();
    assert!(matches!(e, PlotError::InvalidParameter { .. }), "{e}");
    for (q, qd) in [(0.0, 8e6), (95e3, -1.0), (f64::NAN, 8e6)] {
        let e = altitude_velocity(&bad, "t", &[], q, qd, Format::Auto).unwrap_err();
        assert!(matches!(e, PlotError::InvalidParameter { .. }), "{e}");
    }
    let e = altitude_velocity(
        &bad,
        "t",
        &[("x".into(), vec![(1.0, f64::NAN)])],
        95e3,
        8e6,
        Format::Auto,
    )
    .unwrap_err();
    assert!(matches!(e, PlotError::NonFinite { .. }), "{e}");
    let mut s = common::reference_trajectory(Phase::TakeOff).samples;
    s[3].q_pa = f64::NAN;
    let e = time_histories(&bad, "t", &[("x".into(), &s[..])], Format::Auto).unwrap_err();
    assert!(matches!(e, PlotError::NonFinite { index: 3, .. }), "{e}");
    let c = vec![("a".to_string(), vec![(0.0, 1.0)], vec![(f64::NAN, 1.0)])];
    let e = controls_vs_energy(&bad, "t", &c, Format::Auto).unwrap_err();
    assert!(matches!(e, PlotError::NonFinite { .. }), "{e}");
    assert!(!bad.exists(), "no file on error");
    let e = controls_vs_energy(&dir.file("x.jpg"), "t", &[], Format::Auto).unwrap_err();
    assert!(matches!(e, PlotError::UnsupportedExtension { .. }), "{e}");
    let e = controls_vs_energy(&dir.file("x.png"), "t", &[], Format::Svg).unwrap_err();
    assert!(matches!(e, PlotError::FormatMismatch { .. }), "{e}");
    // Explicit format without extension; missing parent directories are created.
    let nested = dir.file("a/b/plot");
    controls_vs_energy(&nested, "t", &[], Format::Png).unwrap();
    assert_eq!(&std::fs::read(&nested).unwrap()[..4], b"\x89PNG");
}

/// Many islands (the legend grows the figure), extreme and degenerate values: no panic, every
/// label present.
#[test]
fn many_series_and_extreme_values() {
    let dir = TempDir::new("many");
    let n = names(&["f1", "f2"]);
    let islands: Vec<(String, Vec<Vec<f64>>)> = (0..32)
        .map(|k| {
            (
                format!("island {k:02}"),
                common::zdt1_population(5, 0.01 * k as f64),
            )
        })
        .collect();
    objective_scatter(
        &dir.file("m.png"),
        "32 islands",
        &n,
        &islands,
        None,
        Format::Auto,
    )
    .unwrap();
    let b = std::fs::read(dir.file("m.png")).unwrap();
    let h = u32::from_be_bytes(b[20..24].try_into().unwrap());
    assert!(h >= 60 + 40 + 18 * 34, "legend rows fit: height {h}");
    objective_scatter(
        &dir.file("m.svg"),
        "32 islands",
        &n,
        &islands,
        None,
        Format::Auto,
    )
    .unwrap();
    let labels: Vec<String> = (0..32).map(|k| format!("island {k:02}")).collect();
    let refs: Vec<&str> = labels.iter().map(|s| s.as_str()).collect();
    assert_svg(&dir.file("m.svg"), "32 islands", &refs);
    let extreme = [
        (
            "huge".to_string(),
            vec![vec![-1e308, 1e308], vec![1e308, -1e308]],
        ),
        (
            "tiny".to_string(),
            vec![vec![1e-300, 1e-300], vec![1e-300, 1e-300]],
        ),
    ];
    for (i, isl) in extreme.iter().enumerate() {
        for ext in ["svg", "png"] {
            let f = dir.file(&format!("x{i}.{ext}"));
            objective_scatter(
                &f,
                "extreme",
                &n,
                std::slice::from_ref(isl),
                None,
                Format::Auto,
            )
            .unwrap();
            assert!(f.exists());
        }
    }
    let flat = vec![(
        "flat".to_string(),
        vec![(0.5, 2.0), (0.5, 2.0)],
        vec![(0.5, 2.0)],
    )];
    controls_vs_energy(&dir.file("flat.png"), "flat", &flat, Format::Auto).unwrap();
    let huge_hv = vec![("huge".to_string(), vec![(0, 0.0), (1, 1e300), (2, -1e300)])];
    hypervolume_history(
        &dir.file("huge.png"),
        "huge",
        &huge_hv,
        &[1],
        &[],
        Format::Auto,
    )
    .unwrap();
    let hv = vec![("one".to_string(), vec![(7, 0.25)])];
    hypervolume_history(
        &dir.file("one.svg"),
        "one point",
        &hv,
        &[7],
        &[1.0, 1.0],
        Format::Auto,
    )
    .unwrap();
    assert_svg(
        &dir.file("one.svg"),
        "one point",
        &["one", "migration (1 event)"],
    );
}
