//! # ascent-plots
//!
//! Figures of Ascent optimisation runs and simulated trajectories, written as SVG (default) or
//! PNG files. Every figure function here is a pure function of its arguments that writes one
//! file (kept in memory instead inside [`capture_svg`]):
//!
//! * [`objective_scatter`]: final populations in objective space, per island, with the union
//!   front; all 2-D projections for three or more objectives (thesis figures 7.16-7.21);
//! * [`hypervolume_history`]: hypervolume against generation per island and for the union, with
//!   the migration events;
//! * [`altitude_velocity`]: altitude against velocity with the dynamic-pressure and heat-rate
//!   boundaries of the US76 atmosphere (thesis figures 2.11 and 7.28); the boundary altitudes
//!   themselves are [`boundary::q_boundary_alt_m`] and [`boundary::qdot_boundary_alt_m`];
//! * [`time_histories`]: alpha, elevon, eps_T, phi, q, Qdot, n_a and mass against time;
//! * [`controls_vs_energy`]: guidance controls against the normalised energy E_hat with their
//!   nodes;
//! * [`archipelago_graph`]: the islands as nodes and the migration edges as arrows labelled
//!   with the migrants offered and accepted.
//!
//! [`capture_svg`] keeps the figures drawn inside it in memory as SVG text instead of writing
//! their files (pages that inline figures, such as `ascent dashboard`).
//!
//! Every figure has a title, axis labels with units and a legend naming every curve. The output
//! format is chosen by [`Format`] (`Format::Auto` takes it from the file extension, `.svg` or
//! `.png`; no extension means SVG). Text is rendered with DejaVu Sans embedded in the crate
//! (`fonts/`, Bitstream Vera licence), so PNG output needs no system font and SVG output is
//! laid out with the same metrics (the SVG names the `sans-serif` family).
//!
//! Empty data never panics: a figure whose series hold no point is drawn with empty axes and
//! a "no data" note, and an empty series keeps its legend entry marked "(no data)". Malformed
//! data (non-finite values, points of the wrong dimension, fewer than two objectives, a
//! non-positive limit) is a [`PlotError`]. The parent directory of the output file is created
//! if missing.
//!
//! Must never: read global state other than the process-wide font registration (done once) and
//! this thread's [`capture_svg`], draw outside the given file, or panic on any input.

pub mod boundary;
mod controls;
mod graph;
mod history;
pub mod legs;
mod render;
mod scatter;
mod trajectory;

pub use controls::{controls_vs_energy, ControlCurve, NODES_LABEL};
pub use graph::{archipelago_graph, GraphEdge, MAX_LABELLED_EDGES};
pub use history::hypervolume_history;
pub use render::{capture_svg, CapturedSvg, Format};
pub use scatter::{objective_scatter, MAX_OBJECTIVES, UNION_LABEL};
pub use trajectory::{altitude_velocity, time_histories};

use std::path::PathBuf;

/// Errors of the plotting functions.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// `Format::Auto` and the file extension is neither `svg` nor `png`.
    #[error("{path}: unsupported file extension {ext:?} (expected .svg or .png)")]
    UnsupportedExtension { path: PathBuf, ext: String },
    /// An explicit format contradicts the file extension (`Format::Svg` for `x.png`).
    #[error("{path}: format {requested:?} does not match the file extension")]
    FormatMismatch { path: PathBuf, requested: Format },
    /// Creating the output directory failed.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A value to plot is NaN or infinite.
    #[error("{what}: series {series:?}, point {index} is not finite")]
    NonFinite {
        what: &'static str,
        series: String,
        index: usize,
    },
    /// A point has the wrong number of coordinates.
    #[error("{what}: series {series:?}, point {index} has {got} values, expected {expected}")]
    DimensionMismatch {
        what: &'static str,
        series: String,
        index: usize,
        expected: usize,
        got: usize,
    },
    /// Objective scatter with fewer than 2 or more than [`MAX_OBJECTIVES`] objectives.
    #[error("objective scatter needs 2..={max} objective names, got {got}")]
    ObjectiveCount { got: usize, max: usize },
    /// A limit or reference value is not finite and positive (or a wrong length).
    #[error("invalid {name}: {value}")]
    InvalidParameter { name: &'static str, value: String },
    /// The embedded font could not be registered (should not happen).
    #[error("embedded font could not be loaded")]
    Font,
    /// The drawing backend failed (includes file write errors).
    #[error("{path}: drawing failed: {message}")]
    Draw { path: PathBuf, message: String },
}
