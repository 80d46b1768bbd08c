//! The figure of `ascent experiment`: union hypervolume against evaluations, one line per
//! variant (the mean over seeds of the step functions) in a band from the seeds' minimum to
//! their maximum, and a dashed vertical line at the comparison point E*. Drawn here with
//! plotters (SVG) because the `plots` crate draws hypervolume against generation without
//! bands; the text uses the same embedded DejaVu Sans as the `plots` crate.

use anyhow::{anyhow, Result};
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

/// DejaVu Sans of the `plots` crate (licence in plots/fonts/LICENSE-DejaVu.txt).
static FONT_TTF: &[u8] = include_bytes!("../../plots/fonts/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

/// One point of a band: (evaluations, min, mean, max) over the seeds.
pub type BandPoint = (u64, f64, f64, f64);
/// A labelled band.
pub type BandSeries = (String, Vec<BandPoint>);

/// Line colours in variant order (the first variant black).
const COLOURS: [RGBColor; 6] = [
    BLACK,
    BLUE,
    RED,
    RGBColor(0, 140, 0),
    MAGENTA,
    RGBColor(200, 110, 0),
];

fn ensure_font() -> Result<()> {
    static OK: OnceLock<bool> = OnceLock::new();
    if *OK
        .get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT_TTF).is_ok())
    {
        Ok(())
    } else {
        Err(anyhow!("the embedded font could not be registered"))
    }
}

/// Step-function vertices of `(x, y)` points: each value holds until the next x.
fn steps(pts: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    for (x, y) in pts {
        if let Some(&(_, prev)) = out.last() {
            out.push((x, prev));
        }
        out.push((x, y));
    }
    out
}

/// Writes the figure (SVG, or PNG for a `.png` path): `series` are (label, (evaluations, min,
/// mean, max)) in variant order, the first drawn black.
pub fn hypervolume_bands(
    path: &Path,
    title: &str,
    caption: &str,
    series: &[BandSeries],
    e_star: u64,
) -> Result<()> {
    ensure_font()?;
    let draw_err = |e: &dyn std::fmt::Display| anyhow!("{}: {e}", path.display());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (_, pts) in series {
        for &(x, lo, _, hi) in pts {
            x0 = x0.min(x as f64);
            x1 = x1.max(x as f64);
            y0 = y0.min(lo);
            y1 = y1.max(hi);
        }
    }
    if !(x0.is_finite() && y0.is_finite()) {
        (x0, x1, y0, y1) = (0.0, e_star.max(1) as f64, 0.0, 1.0);
    }
    x0 = x0.min(e_star as f64);
    x1 = x1.max(e_star as f64);
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    let pad = ((y1 - y0) * 0.05).max(1e-9);
    let (y0, y1) = (y0 - pad, y1 + pad);
    let frame = Frame {
        title,
        caption,
        series,
        e_star,
        x: (x0, x1),
        y: (y0, y1),
    };
    let size = (1000, 640);
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
    {
        draw(BitMapBackend::new(path, size).into_drawing_area(), &frame)
    } else {
        draw(SVGBackend::new(path, size).into_drawing_area(), &frame)
    }
    .map_err(|e| draw_err(&e))
}

struct Frame<'a> {
    title: &'a str,
    caption: &'a str,
    series: &'a [BandSeries],
    e_star: u64,
    x: (f64, f64),
    y: (f64, f64),
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    f: &Frame,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let draw_err = |e: &dyn std::fmt::Display| e.to_string();
    let (title, caption, series, e_star) = (f.title, f.caption, f.series, f.e_star);
    let ((x0, x1), (y0, y1)) = (f.x, f.y);
    root.fill(&WHITE).map_err(|e| draw_err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FAMILY, 22).into_font())
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(0f64.min(x0)..x1 * 1.02, y0..y1)
        .map_err(|e| draw_err(&e))?;
    chart
        .configure_mesh()
        .x_desc(format!("evaluations (-); {caption}"))
        .x_label_formatter(&|x| format!("{x:.0}"))
        .light_line_style(RGBColor(238, 238, 238))
        .y_desc("union hypervolume (objective units)")
        .axis_desc_style((FAMILY, 14))
        .label_style((FAMILY, 12))
        .draw()
        .map_err(|e| draw_err(&e))?;
    for (k, (label, pts)) in series.iter().enumerate() {
        let c = COLOURS[k % COLOURS.len()];
        if pts.is_empty() {
            continue;
        }
        let upper = steps(pts.iter().map(|p| (p.0 as f64, p.3)));
        let mut poly = upper.clone();
        let lower = steps(pts.iter().map(|p| (p.0 as f64, p.1)));
        poly.extend(lower.into_iter().rev());
        chart
            .draw_series(std::iter::once(Polygon::new(poly, c.mix(0.15).filled())))
            .map_err(|e| draw_err(&e))?;
        let line = steps(pts.iter().map(|p| (p.0 as f64, p.2)));
        chart
            .draw_series(LineSeries::new(line, c.stroke_width(2)))
            .map_err(|e| draw_err(&e))?
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3)));
    }
    // E*: dashed vertical line.
    let e = e_star as f64;
    let n = 40;
    let dashes = (0..n).step_by(2).map(|i| {
        let a = y0 + (y1 - y0) * f64::from(i) / f64::from(n);
        let b = y0 + (y1 - y0) * f64::from(i + 1) / f64::from(n);
        PathElement::new(
            vec![(e, a), (e, b)],
            RGBColor(110, 110, 110).stroke_width(1),
        )
    });
    chart.draw_series(dashes).map_err(|e| draw_err(&e))?;
    chart
        .configure_series_labels()
        .label_font((FAMILY, 13))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(|e| draw_err(&e))?;
    root.present().map_err(|e| draw_err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_bands_and_empty_series() {
        let dir = std::env::temp_dir().join(format!("ascent-exp-fig-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("hv.svg");
        let series = vec![
            (
                "a (3 seeds)".to_string(),
                vec![(20, 1.0, 1.5, 2.0), (40, 2.0, 2.5, 3.0)],
            ),
            ("b (0 seeds)".to_string(), vec![]),
        ];
        hypervolume_bands(&p, "t", "c", &series, 40).unwrap();
        let svg = std::fs::read_to_string(&p).unwrap();
        assert!(svg.contains("<svg") && svg.contains("a (3 seeds)"), "{svg}");
        hypervolume_bands(&p, "t", "c", &[], 10).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
    }
}
