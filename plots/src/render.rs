//! Shared drawing machinery: output format and backend, the embedded font, colours and markers,
//! the legend column, axis ranges, line decimation and panel layout. Internal to the crate.
//! Must never panic on data: every drawing failure becomes a [`DrawFail`] and then a
//! [`PlotError::Draw`] naming the output file.

use crate::PlotError;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// DejaVu Sans 2.37 (Debian fonts-dejavu-core; licence in `fonts/LICENSE-DejaVu.txt`).
static FONT_TTF: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// Font family name used everywhere (plotters' default family, registered with the embedded
/// font so that no system font is needed).
pub(crate) const FAMILY: &str = "sans-serif";

/// Output file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Format {
    /// From the file extension: `.svg` (or no extension) gives SVG, `.png` gives PNG,
    /// anything else is [`PlotError::UnsupportedExtension`].
    #[default]
    Auto,
    /// Scalable vector graphics (text as `<text>` elements).
    Svg,
    /// Portable network graphics (RGB bitmap, text rasterised with the embedded font).
    Png,
}

impl Format {
    /// The concrete format for `path` (never `Auto`).
    pub fn resolve(self, path: &Path) -> Result<Format, PlotError> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        let from_ext = match ext.as_deref() {
            None => None,
            Some("svg") => Some(Format::Svg),
            Some("png") => Some(Format::Png),
            Some(other) => {
                if self == Format::Auto {
                    return Err(PlotError::UnsupportedExtension {
                        path: path.to_path_buf(),
                        ext: other.to_string(),
                    });
                }
                None
            }
        };
        match (self, from_ext) {
            (Format::Auto, Some(f)) => Ok(f),
            (Format::Auto, None) => Ok(Format::Svg),
            (f, Some(e)) if f != e => Err(PlotError::FormatMismatch {
                path: path.to_path_buf(),
                requested: f,
            }),
            (f, _) => Ok(f),
        }
    }

    /// File extension without the dot (`svg` for `Auto`).
    pub fn extension(self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Svg | Format::Auto => "svg",
        }
    }
}

/// A drawing failure inside a figure (turned into [`PlotError::Draw`] by [`render`]).
#[derive(Debug)]
pub(crate) struct DrawFail(pub String);

/// `?`-friendly conversion of plotters errors.
pub(crate) trait OrFail<T> {
    fn or_fail(self) -> Result<T, DrawFail>;
}

impl<T, E: std::fmt::Display> OrFail<T> for Result<T, E> {
    fn or_fail(self) -> Result<T, DrawFail> {
        self.map_err(|e| DrawFail(e.to_string()))
    }
}

/// A figure that can be drawn on any plotters backend.
pub(crate) trait Figure {
    /// Size in pixels (width, height).
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawFail>;
}

fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, FONT_TTF).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

/// A figure drawn inside [`capture_svg`]: the path it would have been written to, and its SVG.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CapturedSvg {
    pub path: PathBuf,
    pub svg: String,
}

thread_local! {
    /// `Some` while [`capture_svg`] runs on this thread: the figures drawn so far.
    static CAPTURE: std::cell::RefCell<Option<Vec<CapturedSvg>>> =
        const { std::cell::RefCell::new(None) };
}

/// Runs `f` with every figure that it draws on this thread kept in memory as SVG text instead
/// of being written to its file (nothing is written, no directory is created); returns `f`'s
/// value and the figures in the order drawn. For pages that inline their figures (`ascent
/// dashboard`) while reusing the code that writes figure files. A figure whose format resolves
/// to PNG is an error inside the capture ([`PlotError::InvalidParameter`] "format"). Captures
/// nest (the inner one takes the figures it encloses) and a panic in `f` ends the capture.
pub fn capture_svg<T>(f: impl FnOnce() -> T) -> (T, Vec<CapturedSvg>) {
    /// Puts the enclosing capture back, also when `f` panics.
    struct Restore(Option<Option<Vec<CapturedSvg>>>);
    impl Drop for Restore {
        fn drop(&mut self) {
            if let Some(prev) = self.0.take() {
                CAPTURE.with(|c| *c.borrow_mut() = prev);
            }
        }
    }
    let mut restore = Restore(Some(CAPTURE.with(|c| c.replace(Some(Vec::new())))));
    let value = f();
    let prev = restore.0.take().unwrap_or_default();
    let got = CAPTURE.with(|c| c.replace(prev)).unwrap_or_default();
    (value, got)
}

/// Draws `fig` as SVG text and adds it to the running capture; `false` when none runs.
fn captured<F: Figure>(out: &Path, fmt: Format, fig: &F) -> Result<bool, PlotError> {
    if CAPTURE.with(|c| c.borrow().is_none()) {
        return Ok(false);
    }
    if fmt != Format::Svg {
        return Err(PlotError::InvalidParameter {
            name: "format",
            value: format!(
                "{fmt:?} inside capture_svg (SVG only) for {}",
                out.display()
            ),
        });
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, fig.size()).into_drawing_area();
        draw_root(&root, fig).map_err(|e| PlotError::Draw {
            path: PathBuf::from(out),
            message: e.0,
        })?;
    }
    CAPTURE.with(|c| {
        if let Some(v) = c.borrow_mut().as_mut() {
            v.push(CapturedSvg {
                path: out.to_path_buf(),
                svg,
            });
        }
    });
    Ok(true)
}

/// Draws `fig` into `out` in format `fmt` (resolved against the extension), or into the
/// running [`capture_svg`].
pub(crate) fn render<F: Figure>(out: &Path, fmt: Format, fig: &F) -> Result<(), PlotError> {
    let fmt = fmt.resolve(out)?;
    ensure_font()?;
    if captured(out, fmt, fig)? {
        return Ok(());
    }
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|source| PlotError::Io {
            path: parent.to_path_buf(),
            source,
        })?;
    }
    // Draw into a temporary file beside the target (whose extension tells the PNG encoder the
    // format, whatever `out` is called), then rename: a failure leaves no partial file.
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "plot".into());
    static SEQ: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let seq = SEQ.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = out.with_file_name(format!(
        ".{name}.{}-{seq}.tmp.{}",
        std::process::id(),
        fmt.extension()
    ));
    let fail = |e: DrawFail| PlotError::Draw {
        path: PathBuf::from(out),
        message: e.0,
    };
    let drawn = match fmt {
        Format::Png => {
            let root = BitMapBackend::new(&tmp, fig.size()).into_drawing_area();
            draw_root(&root, fig)
        }
        Format::Svg | Format::Auto => {
            let root = SVGBackend::new(&tmp, fig.size()).into_drawing_area();
            draw_root(&root, fig)
        }
    };
    let result = drawn.map_err(fail).and_then(|()| {
        std::fs::rename(&tmp, out).map_err(|source| PlotError::Io {
            path: out.to_path_buf(),
            source,
        })
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Fills the background, draws the figure and writes the file (backend dropped here).
fn draw_root<DB: DrawingBackend, F: Figure>(
    root: &DrawingArea<DB, Shift>,
    fig: &F,
) -> Result<(), DrawFail> {
    root.fill(&WHITE).or_fail()?;
    fig.draw(root)?;
    root.present().or_fail()
}

/// Ten well-separated colours (Tableau 10).
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Colour of series `i`.
pub(crate) fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Point marker shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Marker {
    Circle,
    Triangle,
    Square,
    Diamond,
    Cross,
    InvTriangle,
    /// Unfilled circle (the union front).
    Ring,
}

const MARKERS: [Marker; 6] = [
    Marker::Circle,
    Marker::Triangle,
    Marker::Square,
    Marker::Diamond,
    Marker::Cross,
    Marker::InvTriangle,
];

/// Marker of series `i`: the (colour, marker) pair is distinct for the first 60 series.
pub(crate) fn marker(i: usize) -> Marker {
    MARKERS[(i + i / PALETTE.len()) % MARKERS.len()]
}

/// Draws one marker of half-size `r` px centred on `at` (data coordinates of `area`).
pub(crate) fn draw_marker<DB, CT>(
    area: &DrawingArea<DB, CT>,
    at: CT::From,
    m: Marker,
    c: RGBColor,
    r: i32,
) -> Result<(), DrawFail>
where
    DB: DrawingBackend,
    CT: plotters::coord::CoordTranslate,
{
    let fill = c.filled();
    let stroke = c.stroke_width(2);
    let e = EmptyElement::at(at);
    match m {
        Marker::Circle => area.draw(&(e + Circle::new((0, 0), r, fill))),
        Marker::Ring => area.draw(&(e + Circle::new((0, 0), r, c.stroke_width(1)))),
        Marker::Square => {
            area.draw(&(e + Rectangle::new([(-r + 1, -r + 1), (r - 1, r - 1)], fill)))
        }
        Marker::Triangle => {
            area.draw(&(e + Polygon::new(vec![(0, -r - 1), (r, r - 1), (-r, r - 1)], fill)))
        }
        Marker::InvTriangle => {
            area.draw(&(e + Polygon::new(vec![(0, r + 1), (r, 1 - r), (-r, 1 - r)], fill)))
        }
        Marker::Diamond => {
            area.draw(&(e + Polygon::new(vec![(0, -r - 1), (r, 0), (0, r + 1), (-r, 0)], fill)))
        }
        Marker::Cross => area.draw(
            &(e + PathElement::new(vec![(-r, -r), (r, r)], stroke)
                + PathElement::new(vec![(-r, r), (r, -r)], stroke)),
        ),
    }
    .or_fail()
}

/// Line style of a legend swatch / series.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Line {
    Solid(u32),
    Dashed(u32),
}

/// One legend row: a swatch (line and/or marker) and a label.
#[derive(Debug, Clone)]
pub(crate) struct LegendEntry {
    pub label: String,
    pub colour: RGBColor,
    pub line: Option<Line>,
    pub marker: Option<Marker>,
}

impl LegendEntry {
    pub fn line(label: impl Into<String>, colour: RGBColor, line: Line) -> Self {
        Self {
            label: label.into(),
            colour,
            line: Some(line),
            marker: None,
        }
    }
    pub fn marker(label: impl Into<String>, colour: RGBColor, marker: Marker) -> Self {
        Self {
            label: label.into(),
            colour,
            line: None,
            marker: Some(marker),
        }
    }
}

/// Width in pixels of a legend column fitting `entries` (estimated from the label lengths).
pub(crate) fn legend_width(entries: &[LegendEntry]) -> u32 {
    let chars = entries
        .iter()
        .map(|e| e.label.chars().count())
        .max()
        .unwrap_or(0) as u32;
    (chars * 8 + 70).clamp(150, 420)
}

/// `size` grown in height so that the legend rows keep at least 18 px each.
pub(crate) fn fit_legend(size: (u32, u32), entries: &[LegendEntry]) -> (u32, u32) {
    let need = 60 + 40 + 18 * (entries.len() as u32 + 2);
    (size.0, size.1.max(need))
}

/// Draws the legend entries top-down in `area` (pixel coordinates), with a frame.
pub(crate) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
) -> Result<(), DrawFail> {
    if entries.is_empty() {
        return Ok(());
    }
    let (w, h) = area.dim_in_pixel();
    let top = 40i32;
    let n = entries.len() as i32 + 1;
    let row = ((h as i32 - top - 10) / n).clamp(10, 24);
    let font_px = (row - 6).clamp(9, 15);
    let style = TextStyle::from((FAMILY, font_px).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let head = TextStyle::from((FAMILY, font_px + 1).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let bottom = top + row * n;
    area.draw(&Rectangle::new(
        [(4, top - 12), (w as i32 - 6, bottom - row / 2)],
        BLACK.mix(0.4).stroke_width(1),
    ))
    .or_fail()?;
    area.draw(&Text::new("Legend", (12, top), head)).or_fail()?;
    for (k, e) in entries.iter().enumerate() {
        let y = top + row * (k as i32 + 1);
        let (x0, x1) = (12, 42);
        match e.line {
            Some(Line::Solid(wd)) => area
                .draw(&PathElement::new(
                    vec![(x0, y), (x1, y)],
                    e.colour.stroke_width(wd),
                ))
                .or_fail()?,
            Some(Line::Dashed(wd)) => {
                for s in [(x0, x0 + 7), (x0 + 11, x0 + 18), (x0 + 22, x1)] {
                    area.draw(&PathElement::new(
                        vec![(s.0, y), (s.1, y)],
                        e.colour.stroke_width(wd),
                    ))
                    .or_fail()?;
                }
            }
            None => {}
        }
        if let Some(m) = e.marker {
            draw_marker(area, ((x0 + x1) / 2, y), m, e.colour, 4)?;
        }
        area.draw(&Text::new(e.label.clone(), (x1 + 8, y), style.clone()))
            .or_fail()?;
    }
    Ok(())
}

/// A pixel-addressed drawing area.
pub(crate) type Area<DB> = DrawingArea<DB, Shift>;

/// Splits `root` into a title strip, the body and a legend column on the right; draws the title.
pub(crate) fn layout<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    legend: &[LegendEntry],
) -> Result<(Area<DB>, Area<DB>), DrawFail> {
    let body = root
        .titled(title, (FAMILY, 24).into_font().color(&BLACK))
        .or_fail()?;
    let (w, _) = body.dim_in_pixel();
    let lw = legend_width(legend).min(w / 2);
    let (main, leg) = body.split_horizontally(w.saturating_sub(lw));
    draw_legend(&leg, legend)?;
    Ok((main, leg))
}

/// Largest magnitude an axis reaches; larger values are drawn outside the plotting area.
pub(crate) const AXIS_LIMIT: f64 = 1e100;

/// A data point limited to 1.5 [`AXIS_LIMIT`], so that it maps to pixel coordinates well
/// inside i32 (every axis covers all data up to the limit).
pub(crate) fn safe(p: (f64, f64)) -> (f64, f64) {
    let l = 1.5 * AXIS_LIMIT;
    (p.0.clamp(-l, l), p.1.clamp(-l, l))
}

/// A closed interval of data values for an axis.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Span {
    lo: f64,
    hi: f64,
}

impl Span {
    pub fn empty() -> Self {
        Span {
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
        }
    }
    pub fn include(&mut self, x: f64) {
        if x.is_finite() {
            self.lo = self.lo.min(x);
            self.hi = self.hi.max(x);
        }
    }
    pub fn is_empty(&self) -> bool {
        self.lo > self.hi
    }
    /// The axis range: `default` when empty, widened when degenerate, padded by `pad` of the
    /// width on both sides.
    pub fn axis(&self, pad: f64, default: (f64, f64)) -> std::ops::Range<f64> {
        let (mut lo, mut hi) = if self.is_empty() {
            default
        } else {
            // plotters' tick search does not terminate for ranges near f64::MAX.
            (
                self.lo.clamp(-AXIS_LIMIT, AXIS_LIMIT),
                self.hi.clamp(-AXIS_LIMIT, AXIS_LIMIT),
            )
        };
        let width = hi - lo;
        if width <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
            let d = if lo.abs() > 0.0 { 0.05 * lo.abs() } else { 1.0 };
            lo -= d;
            hi += d;
        } else {
            lo -= pad * width;
            hi += pad * width;
        }
        lo..hi
    }
    /// Like [`Span::axis`] but never below `floor` when the data are not.
    pub fn axis_floor(&self, pad: f64, default: (f64, f64), floor: f64) -> std::ops::Range<f64> {
        let r = self.axis(pad, default);
        let lo = if self.is_empty() || self.lo >= floor {
            r.start.max(floor)
        } else {
            r.start
        };
        lo..r.end
    }
}

/// Reduces a polyline to at most about `max` points, keeping in each bucket the first, the
/// minimum and the maximum (in y) so that spikes survive, and always the last point.
pub(crate) fn decimate(points: &[(f64, f64)], max: usize) -> Vec<(f64, f64)> {
    let max = max.max(8);
    if points.len() <= max {
        return points.to_vec();
    }
    let per = points.len().div_ceil(max / 3);
    let mut out = Vec::with_capacity(max + 3);
    for chunk in points.chunks(per) {
        let (mut imin, mut imax) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[imin].1 {
                imin = i;
            }
            if p.1 > chunk[imax].1 {
                imax = i;
            }
        }
        let mut idx = [0, imin, imax];
        idx.sort_unstable();
        let mut last = usize::MAX;
        for i in idx {
            if i != last {
                out.push(chunk[i]);
                last = i;
            }
        }
    }
    if let (Some(l), Some(o)) = (points.last(), out.last()) {
        if l != o {
            out.push(*l);
        }
    }
    out
}

/// A cartesian chart with f64 axes.
pub(crate) type Chart2d<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Builds a panel chart with a caption, axis descriptions and a light mesh.
pub(crate) fn panel<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    caption: Option<&str>,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    x_desc: &str,
    y_desc: &str,
) -> Result<Chart2d<'a, DB>, DrawFail> {
    let mut b = ChartBuilder::on(area);
    b.margin(8)
        .margin_right(16)
        .x_label_area_size(42)
        .y_label_area_size(64);
    if let Some(c) = caption {
        b.caption(c, (FAMILY, 15).into_font().color(&BLACK));
    }
    let mut chart = b.build_cartesian_2d(x, y).or_fail()?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .axis_desc_style((FAMILY, 14).into_font().color(&BLACK))
        .label_style((FAMILY, 12).into_font().color(&BLACK))
        .light_line_style(BLACK.mix(0.06))
        .bold_line_style(BLACK.mix(0.15))
        .x_labels(8)
        .y_labels(9)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()
        .or_fail()?;
    Ok(chart)
}

/// A name without its trailing unit in parentheses ("f1 (kg)" -> "f1"), for panel captions.
pub(crate) fn short_name(name: &str) -> &str {
    let t = name.trim_end();
    match (t.ends_with(')'), t.rfind(" (")) {
        (true, Some(i)) if i > 0 => t[..i].trim_end(),
        _ => t,
    }
}

/// Tick label text: compact, no trailing noise.
pub(crate) fn tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e6).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = if a >= 100.0 {
            format!("{v:.0}")
        } else if a >= 1.0 {
            format!("{v:.2}")
        } else {
            format!("{v:.4}")
        };
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    }
}

/// Writes a centred note (e.g. "no data") into a chart's plotting area.
pub(crate) fn note<DB: DrawingBackend>(
    chart: &Chart2d<'_, DB>,
    text: &str,
) -> Result<(), DrawFail> {
    let area = chart.plotting_area();
    let (xr, yr) = (area.get_x_range(), area.get_y_range());
    let at = (0.5 * (xr.start + xr.end), 0.5 * (yr.start + yr.end));
    area.draw(&Text::new(
        text.to_string(),
        at,
        TextStyle::from((FAMILY, 16).into_font())
            .color(&BLACK.mix(0.6))
            .pos(Pos::new(HPos::Center, VPos::Center)),
    ))
    .or_fail()
}

/// Draws a polyline (decimated above 3000 points) in a chart.
pub(crate) fn draw_line<DB: DrawingBackend>(
    chart: &mut Chart2d<'_, DB>,
    pts: &[(f64, f64)],
    c: RGBColor,
    line: Line,
) -> Result<(), DrawFail> {
    if pts.is_empty() {
        return Ok(());
    }
    let pts: Vec<(f64, f64)> = decimate(pts, 3000).into_iter().map(safe).collect();
    match line {
        Line::Solid(1) => chart
            .draw_series(LineSeries::new(pts, c.stroke_width(1)))
            .map(|_| ())
            .or_fail(),
        Line::Solid(w) => {
            // plotters fills a thick polyline as one polygon, which loses pieces at sharp
            // turns (spikes, steps) in bitmaps: draw runs without sharp turns separately.
            let px: Vec<(i32, i32)> = pts.iter().map(|p| chart.backend_coord(p)).collect();
            let runs = smooth_runs(&px);
            chart
                .draw_series(
                    runs.into_iter()
                        .map(|(a, b)| PathElement::new(pts[a..=b].to_vec(), c.stroke_width(w))),
                )
                .map(|_| ())
                .or_fail()
        }
        Line::Dashed(w) => chart
            .draw_series(DashedLineSeries::new(pts, 8, 5, c.stroke_width(w)))
            .map(|_| ())
            .or_fail(),
    }
}

/// Splits a pixel polyline into index ranges `(first, last)` (inclusive, sharing end points)
/// inside which the direction turns by less than 45 degrees at every vertex. Segments shorter
/// than a pixel do not change the direction.
pub(crate) fn smooth_runs(px: &[(i32, i32)]) -> Vec<(usize, usize)> {
    if px.len() < 2 {
        return Vec::new();
    }
    let cos_max_turn = std::f64::consts::FRAC_1_SQRT_2;
    let mut runs = Vec::new();
    let mut start = 0;
    let mut dir: Option<(f64, f64)> = None;
    for k in 0..px.len() - 1 {
        let (dx, dy) = (
            f64::from(px[k + 1].0 - px[k].0),
            f64::from(px[k + 1].1 - px[k].1),
        );
        let len = dx.hypot(dy);
        if len < 1.0 {
            continue;
        }
        let d = (dx / len, dy / len);
        if let Some(prev) = dir {
            if prev.0 * d.0 + prev.1 * d.1 < cos_max_turn && k > start {
                runs.push((start, k));
                start = k;
            }
        }
        dir = Some(d);
    }
    runs.push((start, px.len() - 1));
    runs
}

/// Rows and columns of a grid of `n` panels with at most `max_cols` columns.
pub(crate) fn grid(n: usize, max_cols: usize) -> (usize, usize) {
    let cols = n.clamp(1, max_cols.max(1));
    (n.div_ceil(cols).max(1), cols)
}

/// Checks that every value is finite.
pub(crate) fn check_finite(
    what: &'static str,
    series: &str,
    values: impl IntoIterator<Item = f64>,
) -> Result<(), PlotError> {
    for (index, v) in values.into_iter().enumerate() {
        if !v.is_finite() {
            return Err(PlotError::NonFinite {
                what,
                series: series.to_string(),
                index,
            });
        }
    }
    Ok(())
}

/// Checks pairs of values and reports the index of the first non-finite pair.
pub(crate) fn check_pairs(
    what: &'static str,
    series: &str,
    pts: &[(f64, f64)],
) -> Result<(), PlotError> {
    match pts
        .iter()
        .position(|p| !(p.0.is_finite() && p.1.is_finite()))
    {
        Some(index) => Err(PlotError::NonFinite {
            what,
            series: series.to_string(),
            index,
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_from_extension() {
        let f = |p: &str, f: Format| f.resolve(Path::new(p));
        assert_eq!(f("a/b.svg", Format::Auto).unwrap(), Format::Svg);
        assert_eq!(f("a/b.PNG", Format::Auto).unwrap(), Format::Png);
        assert_eq!(f("a/b", Format::Auto).unwrap(), Format::Svg);
        assert_eq!(f("a/b", Format::Png).unwrap(), Format::Png);
        assert!(matches!(
            f("a/b.jpg", Format::Auto),
            Err(PlotError::UnsupportedExtension { .. })
        ));
        assert!(matches!(
            f("a/b.png", Format::Svg),
            Err(PlotError::FormatMismatch { .. })
        ));
    }

    #[test]
    fn decimate_keeps_extremes_and_ends() {
        let pts: Vec<(f64, f64)> = (0..10_000)
            .map(|i| (i as f64, if i == 4321 { 100.0 } else { (i as f64).sin() }))
            .collect();
        let d = decimate(&pts, 900);
        assert!(d.len() <= 910, "{}", d.len());
        assert_eq!(d.first(), pts.first());
        assert_eq!(d.last(), pts.last());
        assert!(d.iter().any(|p| p.1 == 100.0));
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
    }

    #[test]
    fn span_axis_handles_degenerate_and_empty() {
        let mut s = Span::empty();
        let r = s.axis(0.05, (0.0, 1.0));
        assert!((r.start + 0.05).abs() < 1e-12 && (r.end - 1.05).abs() < 1e-12);
        s.include(3.0);
        let r = s.axis(0.05, (0.0, 1.0));
        assert!(r.start < 3.0 && r.end > 3.0);
        s.include(f64::NAN);
        s.include(5.0);
        let r = s.axis(0.0, (0.0, 1.0));
        assert_eq!(r, 3.0..5.0);
    }

    #[test]
    fn smooth_runs_split_at_sharp_turns_only() {
        // A gentle curve stays one run; a step (right, up, right) splits at both corners.
        let gentle: Vec<(i32, i32)> = (0..50).map(|i| (i * 4, (i * i) / 20)).collect();
        assert_eq!(smooth_runs(&gentle), vec![(0, 49)]);
        let step = [(0, 0), (10, 0), (20, 0), (20, -50), (30, -50), (40, -50)];
        assert_eq!(smooth_runs(&step), vec![(0, 2), (2, 3), (3, 5)]);
        // Sub-pixel jitter does not split.
        let jitter = [(0, 0), (10, 0), (10, 0), (20, 0)];
        assert_eq!(smooth_runs(&jitter), vec![(0, 3)]);
        assert!(smooth_runs(&[(1, 1)]).is_empty());
    }

    #[test]
    fn short_names_drop_units() {
        assert_eq!(short_name("f1 (kg)"), "f1");
        assert_eq!(short_name("angle of attack α (deg)"), "angle of attack α");
        assert_eq!(short_name("payload"), "payload");
        assert_eq!(short_name("(x)"), "(x)");
    }

    #[test]
    fn tick_labels() {
        assert_eq!(tick(0.0), "0");
        assert_eq!(tick(2.5), "2.5");
        assert_eq!(tick(1500.0), "1500");
        assert_eq!(tick(0.125), "0.125");
        assert_eq!(tick(2.0e7), "2.0e7");
    }
}
