//! The archipelago as a graph: islands as numbered nodes on a circle, each migration edge as an
//! arrow from source to destination labelled with the migrants offered and accepted on it.

use crate::render::{colour, render, DrawFail, Figure, OrFail, FAMILY};
use crate::{Format, PlotError};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// One directed migration edge and the migrants that went along it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GraphEdge {
    pub source: usize,
    pub destination: usize,
    /// Migrants offered along the edge (summed over its migrations).
    pub offered: u64,
    /// Migrants the destination accepted.
    pub accepted: u64,
}

/// Edges drawn with their offered/accepted label; above this count the labels are left out
/// (they would overlap), and the arrows alone remain.
pub const MAX_LABELLED_EDGES: usize = 60;

/// Colour of an edge that carried migrants, and of one that has not (yet).
const USED: RGBColor = RGBColor(31, 119, 180);
const UNUSED: RGBColor = RGBColor(170, 170, 170);
const NOTE: RGBColor = RGBColor(100, 100, 100);

struct GraphFig<'a> {
    title: &'a str,
    islands: &'a [String],
    edges: &'a [GraphEdge],
}

/// Writes the archipelago graph to `out`: island `i` is a node numbered `i` with the label
/// `islands[i]` beside it, placed clockwise from the top; every edge is one arrow (a two-way
/// pair is two parallel arrows), drawn blue and labelled `offered/accepted` near its source
/// when it carried migrants, grey when it did not. Each edge is exactly one polyline of the
/// SVG (arrow heads are polygons), so the drawn edges can be counted.
///
/// Errors: an edge naming an island outside `islands`, or a drawing/file failure. No island
/// draws a "no islands" note.
pub fn archipelago_graph(
    out: &Path,
    title: &str,
    islands: &[String],
    edges: &[GraphEdge],
    fmt: Format,
) -> Result<(), PlotError> {
    if let Some(e) = edges
        .iter()
        .find(|e| e.source >= islands.len() || e.destination >= islands.len())
    {
        return Err(PlotError::InvalidParameter {
            name: "archipelago edge",
            value: format!(
                "{} -> {} with {} islands",
                e.source,
                e.destination,
                islands.len()
            ),
        });
    }
    render(
        out,
        fmt,
        &GraphFig {
            title,
            islands,
            edges,
        },
    )
}

fn text_style(px: i32, c: &'static RGBColor, h: HPos) -> TextStyle<'static> {
    TextStyle::from((FAMILY, px).into_font())
        .color(c)
        .pos(Pos::new(h, VPos::Center))
}

fn to_px(p: (f64, f64)) -> (i32, i32) {
    (p.0.round() as i32, p.1.round() as i32)
}

impl Figure for GraphFig<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 700)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawFail> {
        let body = root
            .titled(self.title, (FAMILY, 24).into_font().color(&BLACK))
            .or_fail()?;
        let (w, h) = body.dim_in_pixel();
        let (w, h) = (f64::from(w), f64::from(h));
        let n = self.islands.len();
        let footer = "arrows: migration edges, labelled offered/accepted migrants (summed over \
                      the job's migrations); grey: none yet";
        body.draw(&Text::new(
            footer,
            (10, h as i32 - 14),
            text_style(13, &BLACK, HPos::Left),
        ))
        .or_fail()?;
        if n == 0 {
            return body
                .draw(&Text::new(
                    "no islands",
                    ((w / 2.0) as i32, (h / 2.0) as i32),
                    text_style(16, &NOTE, HPos::Center),
                ))
                .or_fail();
        }
        let centre = (w / 2.0, (h - 30.0) / 2.0);
        let ring = ((w.min(h - 30.0)) / 2.0 - 90.0).max(40.0);
        let node_r = (30.0 - n as f64).clamp(12.0, 24.0);
        let pos: Vec<(f64, f64)> = (0..n)
            .map(|i| {
                if n == 1 {
                    return centre;
                }
                let a = -std::f64::consts::FRAC_PI_2 + std::f64::consts::TAU * i as f64 / n as f64;
                (centre.0 + ring * a.cos(), centre.1 + ring * a.sin())
            })
            .collect();
        let labelled = self.edges.len() <= MAX_LABELLED_EDGES;
        for e in self.edges {
            let c = if e.offered > 0 { USED } else { UNUSED };
            let width = 1 + (u64::BITS - e.accepted.leading_zeros()).min(4);
            let (a, b) = (pos[e.source], pos[e.destination]);
            if e.source == e.destination {
                // A loop above the node.
                let lc = (a.0, a.1 - node_r - 9.0);
                let pts: Vec<(i32, i32)> = (0..=16)
                    .map(|k| {
                        let t = std::f64::consts::TAU * f64::from(k) / 16.0;
                        to_px((lc.0 + 9.0 * t.cos(), lc.1 + 9.0 * t.sin()))
                    })
                    .collect();
                body.draw(&PathElement::new(pts, c.stroke_width(width)))
                    .or_fail()?;
                continue;
            }
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len = dx.hypot(dy).max(1e-9);
            let u = (dx / len, dy / len);
            let nrm = (-u.1, u.0);
            let off = 6.0;
            let start = (
                a.0 + u.0 * node_r + nrm.0 * off,
                a.1 + u.1 * node_r + nrm.1 * off,
            );
            let tip = (
                b.0 - u.0 * (node_r + 2.0) + nrm.0 * off,
                b.1 - u.1 * (node_r + 2.0) + nrm.1 * off,
            );
            let base = (tip.0 - u.0 * 11.0, tip.1 - u.1 * 11.0);
            body.draw(&PathElement::new(
                vec![to_px(start), to_px(base)],
                c.stroke_width(width),
            ))
            .or_fail()?;
            body.draw(&Polygon::new(
                vec![
                    to_px(tip),
                    to_px((base.0 + nrm.0 * 5.0, base.1 + nrm.1 * 5.0)),
                    to_px((base.0 - nrm.0 * 5.0, base.1 - nrm.1 * 5.0)),
                ],
                c.filled(),
            ))
            .or_fail()?;
            if labelled {
                let at = (
                    start.0 + (tip.0 - start.0) * 0.3 + nrm.0 * 12.0,
                    start.1 + (tip.1 - start.1) * 0.3 + nrm.1 * 12.0,
                );
                body.draw(&Text::new(
                    format!("{}/{}", e.offered, e.accepted),
                    to_px(at),
                    text_style(15, &BLACK, HPos::Center),
                ))
                .or_fail()?;
            }
        }
        for (i, (p, label)) in pos.iter().zip(self.islands).enumerate() {
            body.draw(&Circle::new(to_px(*p), node_r as i32, colour(i).filled()))
                .or_fail()?;
            body.draw(&Text::new(
                i.to_string(),
                to_px(*p),
                text_style(16, &WHITE, HPos::Center),
            ))
            .or_fail()?;
            // The label outside the ring, on the node's side of the centre.
            let (dx, dy) = (p.0 - centre.0, p.1 - centre.1);
            let d = dx.hypot(dy);
            let (ux, uy) = if d > 1e-9 {
                (dx / d, dy / d)
            } else {
                (0.0, 1.0)
            };
            let anchor = if ux > 0.3 {
                HPos::Left
            } else if ux < -0.3 {
                HPos::Right
            } else {
                HPos::Center
            };
            let at = (p.0 + ux * (node_r + 10.0), p.1 + uy * (node_r + 12.0));
            body.draw(&Text::new(
                label.clone(),
                to_px(at),
                text_style(16, &BLACK, anchor),
            ))
            .or_fail()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capture_svg;

    fn draw(islands: usize, edges: &[GraphEdge]) -> Result<String, PlotError> {
        let names: Vec<String> = (0..islands).map(|i| format!("island {i}")).collect();
        let (r, mut svgs) = capture_svg(|| {
            archipelago_graph(
                Path::new("graph.svg"),
                "Archipelago <test>",
                &names,
                edges,
                Format::Svg,
            )
        });
        r?;
        assert_eq!(svgs.len(), 1);
        Ok(svgs.remove(0).svg)
    }

    fn edge(source: usize, destination: usize, offered: u64, accepted: u64) -> GraphEdge {
        GraphEdge {
            source,
            destination,
            offered,
            accepted,
        }
    }

    /// One polyline per edge (two-way pairs, a loop and unused edges included), one node per
    /// island, a label per edge, and the title escaped.
    #[test]
    fn one_polyline_per_edge() {
        let edges = [
            edge(0, 1, 10, 7),
            edge(1, 0, 10, 3),
            edge(1, 2, 0, 0),
            edge(2, 0, 5, 5),
            edge(2, 2, 1, 0),
        ];
        let svg = draw(3, &edges).unwrap();
        assert_eq!(svg.matches("<polyline").count(), edges.len(), "{svg}");
        assert_eq!(svg.matches("<circle").count(), 3);
        for l in ["10/7", "10/3", "0/0", "5/5", "island 2"] {
            assert!(svg.contains(l), "{l} missing");
        }
        assert!(svg.contains("Archipelago &lt;test&gt;"));
        assert!(!svg.contains("<test>"));
    }

    #[test]
    fn empty_and_bad_input() {
        let svg = draw(0, &[]).unwrap();
        assert!(svg.contains("no islands"));
        let svg = draw(1, &[]).unwrap();
        assert_eq!(svg.matches("<circle").count(), 1);
        assert!(matches!(
            draw(2, &[edge(0, 2, 1, 1)]),
            Err(PlotError::InvalidParameter { .. })
        ));
    }

    /// Outside a capture nothing is kept; PNG inside a capture is an error, not a file.
    #[test]
    fn capture_is_svg_only_and_scoped() {
        let (r, svgs) = capture_svg(|| {
            archipelago_graph(
                Path::new("graph.png"),
                "t",
                &["a".to_string()],
                &[],
                Format::Auto,
            )
        });
        assert!(matches!(r, Err(PlotError::InvalidParameter { .. })));
        assert!(svgs.is_empty());
        assert!(!Path::new("graph.png").exists());
    }
}
