//! One chart of the quality distributions of several meshes (the steps of a run).
//!
//! Each [`Distribution`] is drawn as a step line of the share of triangles per IMR bin,
//! both axes logarithmic: the x axis because IMR grows multiplicatively (1 is
//! equilateral, 2 already poor), the y axis so that the few bad triangles in the tail,
//! which decide a mesh's worth, show beside the bulk. The legend gives each line's
//! average, maximum and inverted count.

use super::chart::{
    draw_labels, draw_marks, hex, outline, short, svg_labels, svg_marks, svg_open, Label, Mark, INK,
};
use super::font::Anchor;
use super::raster::{Canvas, Image};
use crate::geom::{imr_signed, IMR_CAP};
use std::fmt::Write as _;

/// The IMR values of one mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Distribution {
    /// Legend name, e.g. `"02 femwarp"`.
    pub label: String,
    /// |IMR| of every triangle, capped at [`IMR_CAP`].
    pub imr: Vec<f64>,
    /// Triangles whose exact orientation is not counter-clockwise.
    pub inverted: usize,
}

impl Distribution {
    /// The distribution of the triangles `faces` over `positions` (out-of-range
    /// corners are skipped).
    pub fn of(label: impl Into<String>, positions: &[[f64; 2]], faces: &[[u32; 3]]) -> Self {
        let mut inverted = 0;
        let imr = faces
            .iter()
            .filter_map(|f| {
                let c = f.map(|v| positions.get(v as usize).copied());
                let q = imr_signed(c[0]?, c[1]?, c[2]?);
                inverted += usize::from(q <= 0.0);
                Some(q.abs().min(IMR_CAP))
            })
            .collect();
        Distribution {
            label: label.into(),
            imr,
            inverted,
        }
    }

    fn avg_max(&self) -> (f64, f64) {
        let n = self.imr.len().max(1) as f64;
        let max = self.imr.iter().copied().fold(0.0, f64::max);
        (self.imr.iter().sum::<f64>() / n, max)
    }
}

/// Line colours (Okabe–Ito, distinguishable with colour-vision deficiencies).
const LINES: [[u8; 3]; 8] = [
    [0, 0, 0],
    [230, 159, 0],
    [86, 180, 233],
    [0, 158, 115],
    [204, 121, 167],
    [0, 114, 178],
    [213, 94, 0],
    [150, 150, 150],
];

const WIDTH: f64 = 960.0;
const HEIGHT: f64 = 540.0;
const PLOT: [f64; 4] = [78.0, 56.0, 640.0, 480.0];
const BINS_PER_DECADE: f64 = 40.0;
/// At least this many bins over the x range (about 9 px each): a run that stays
/// under IMR 2, as a path's frames do, would otherwise get 13 bins, and the
/// initial and final lines differ within a bin's width.
const MIN_BINS: usize = 60;
const TEXT: f64 = 12.5;
const GRID: [u8; 3] = [225, 225, 225];

/// The chart in pixels: polylines per distribution, grid and axes, text.
struct Chart {
    lines: Vec<(Vec<[f64; 2]>, [u8; 3])>,
    grid: Vec<Mark>,
    marks: Vec<Mark>,
    labels: Vec<Label>,
}

/// IMR values labelled on the x axis, densest first; the sparsest set that still has
/// at least three ticks in range is used.
fn x_ticks(top: f64) -> Vec<f64> {
    let decades = top.log10().ceil() as i32;
    let mut dense = vec![1.0, 1.2, 1.5, 2.0, 3.0, 5.0];
    let mut sparse = Vec::new();
    for d in 0..=decades {
        let p = 10f64.powi(d);
        if d >= 1 {
            dense.extend([p, 2.0 * p, 5.0 * p]);
        }
        sparse.push(p);
    }
    let pick = if decades <= 1 {
        dense
    } else if decades <= 3 {
        (0..=decades)
            .flat_map(|d| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(d)))
            .collect()
    } else {
        sparse
    };
    pick.into_iter().filter(|&v| v <= top * 1.0001).collect()
}

fn fmt_imr(v: f64) -> String {
    if v >= 1e4 {
        format!("1e{}", v.log10().round())
    } else {
        format!("{v}")
    }
}

/// Bins over `decades` of IMR: [`BINS_PER_DECADE`], at least [`MIN_BINS`].
fn bin_count(decades: f64) -> usize {
    ((decades * BINS_PER_DECADE).ceil() as usize).max(MIN_BINS)
}

fn chart(title: &str, series: &[Distribution]) -> Chart {
    let [px0, py0, px1, py1] = PLOT;
    let data_max = series
        .iter()
        .flat_map(|s| s.imr.iter().copied())
        .filter(|q| q.is_finite())
        .fold(1.0, f64::max);
    // The x range ends on a round value above the worst triangle, at least 2.
    let top = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .flat_map(|m| (0..7).map(move |d| m * 10f64.powi(d)))
        .filter(|&v| v >= data_max.max(2.0))
        .fold(IMR_CAP, f64::min);
    let lx = top.log10();
    let bins = bin_count(lx);
    let counts: Vec<Vec<usize>> = series
        .iter()
        .map(|s| {
            let mut c = vec![0; bins];
            for &q in &s.imr {
                let b = (q.max(1.0).log10() / lx * bins as f64) as usize;
                c[b.min(bins - 1)] += 1;
            }
            c
        })
        .collect();
    // y: percent of triangles per bin, log scale from one triangle of the largest mesh.
    let n_max = series.iter().map(|s| s.imr.len()).max().unwrap_or(1).max(1);
    let y_lo = 10f64.powf((100.0 / n_max as f64).log10().floor());
    let (ly0, ly1) = (y_lo.log10(), 2.0); // 100 %
    let to_x = |q: f64| px0 + q.max(1.0).log10() / lx * (px1 - px0);
    let to_y = |pct: f64| py1 - (pct.log10() - ly0) / (ly1 - ly0) * (py1 - py0);
    let mut ch = Chart {
        lines: Vec::new(),
        grid: Vec::new(),
        marks: Vec::new(),
        labels: Vec::new(),
    };
    for (k, (s, c)) in series.iter().zip(&counts).enumerate() {
        let n = s.imr.len().max(1) as f64;
        let mut pts = vec![[px0, py1]];
        for (b, &m) in c.iter().enumerate() {
            let y = if m == 0 {
                py1
            } else {
                to_y(100.0 * m as f64 / n)
            };
            let (xa, xb) = (
                px0 + b as f64 / bins as f64 * (px1 - px0),
                px0 + (b + 1) as f64 / bins as f64 * (px1 - px0),
            );
            pts.push([xa, y]);
            pts.push([xb, y]);
        }
        pts.push([px1, py1]);
        ch.lines.push((pts, LINES[k % LINES.len()]));
    }
    let mark = |a, b, colour| Mark {
        a,
        b,
        width: 1.0,
        colour,
    };
    for d in (ly0 as i32)..=2 {
        let pct = 10f64.powi(d);
        let y = to_y(pct);
        ch.grid.push(mark([px0, y], [px1, y], GRID));
        ch.marks.push(mark([px0 - 5.0, y], [px0, y], INK));
        let text = if d >= 0 {
            format!("{pct}%")
        } else {
            format!("{pct:.*}%", (-d) as usize)
        };
        ch.labels
            .push(Label::new(px0 - 8.0, y + 4.5, TEXT, Anchor::End, text));
    }
    for q in x_ticks(top) {
        let x = to_x(q);
        ch.grid.push(mark([x, py0], [x, py1], GRID));
        ch.marks.push(mark([x, py1], [x, py1 + 5.0], INK));
        ch.labels
            .push(Label::new(x, py1 + 19.0, TEXT, Anchor::Middle, fmt_imr(q)));
    }
    ch.marks.extend(outline(PLOT, 1.0, INK));
    ch.labels
        .push(Label::new(px0, 24.0, 16.0, Anchor::Start, title));
    ch.labels.push(Label::new(
        px0,
        py0 - 10.0,
        TEXT,
        Anchor::Start,
        "share of triangles per bin (log scale)",
    ));
    ch.labels.push(Label::new(
        (px0 + px1) / 2.0,
        py1 + 40.0,
        TEXT,
        Anchor::Middle,
        "IMR (log scale; 1 = equilateral, larger is worse)",
    ));
    let lx0 = px1 + 24.0;
    let mut y = py0 + 8.0;
    for (k, s) in series.iter().enumerate() {
        let (avg, max) = s.avg_max();
        let colour = LINES[k % LINES.len()];
        ch.marks.push(Mark {
            a: [lx0, y - 4.0],
            b: [lx0 + 22.0, y - 4.0],
            width: 2.5,
            colour,
        });
        ch.labels.push(Label::new(
            lx0 + 30.0,
            y,
            TEXT,
            Anchor::Start,
            s.label.clone(),
        ));
        ch.labels.push(Label {
            colour: [90, 90, 90],
            ..Label::new(
                lx0 + 30.0,
                y + 16.0,
                TEXT - 1.5,
                Anchor::Start,
                format!("avg {avg:.4}, max {}, {} inverted", short(max), s.inverted),
            )
        });
        y += 40.0;
    }
    ch
}

/// The chart as SVG.
pub fn histogram_svg(title: &str, series: &[Distribution]) -> String {
    let ch = chart(title, series);
    let mut s = String::with_capacity(20_000);
    svg_open(&mut s, WIDTH, HEIGHT);
    svg_marks(&mut s, &ch.grid);
    for (pts, colour) in &ch.lines {
        s.push_str(r#"<polyline fill="none" stroke-width="2" stroke-linejoin="round" points=""#);
        for p in pts {
            let _ = write!(s, "{:.1},{:.1} ", p[0], p[1]);
        }
        let _ = writeln!(s, r#"" stroke="{}"/>"#, hex(*colour));
    }
    svg_marks(&mut s, &ch.marks);
    svg_labels(&mut s, &ch.labels);
    s.push_str("</svg>\n");
    s
}

/// The chart as a picture.
pub fn histogram_image(title: &str, series: &[Distribution]) -> Image {
    let ch = chart(title, series);
    let mut cv = Canvas::new(WIDTH as u32, HEIGHT as u32, [255, 255, 255]);
    draw_marks(&mut cv, &ch.grid);
    cv.set_clip(Some([PLOT[0], PLOT[1] - 1.0, PLOT[2], PLOT[3]]));
    for (pts, colour) in &ch.lines {
        for w in pts.windows(2) {
            cv.line(w[0], w[1], 2.0, true, *colour);
        }
    }
    cv.set_clip(None);
    draw_marks(&mut cv, &ch.marks);
    let mut img = cv.render(3);
    draw_labels(&mut img, &ch.labels);
    img
}

/// The chart as PNG bytes.
pub fn histogram_png(title: &str, series: &[Distribution]) -> Result<Vec<u8>, String> {
    histogram_image(title, series).to_png()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distributions_count_inverted_and_reach_the_chart() {
        let p = [[0.0, 0.0], [1.0, 0.0], [0.5, 0.8], [0.5, -0.1]];
        let d = Distribution::of("a", &p, &[[0, 1, 2], [0, 3, 1], [0, 1, 3]]);
        assert_eq!(d.inverted, 1);
        assert_eq!(d.imr.len(), 3);
        assert!(d.imr[1] > 4.0 && d.imr[1] == d.imr[2]);
        let good = Distribution::of("b", &p, &[[0, 1, 2]]);
        let svg = histogram_svg("t", &[d.clone(), good.clone()]);
        assert_eq!(svg.matches("<polyline").count(), 2);
        assert!(svg.contains("1 inverted") && svg.contains("0 inverted"));
        let img = histogram_image("t", &[d, good]);
        // Both line colours appear in the plot.
        let has = |c: [u8; 3]| img.rgb.chunks_exact(3).any(|px| px == c);
        assert!(has(LINES[0]) && has(LINES[1]));
    }

    #[test]
    fn a_narrow_range_still_gets_fine_bins() {
        let under_two = 2f64.log10();
        assert_eq!(bin_count(under_two), MIN_BINS);
        assert_eq!(bin_count(6.0), 240);
        // Under IMR 2 a bin spans less than 2 % of the IMR.
        let width = 10f64.powf(under_two / bin_count(under_two) as f64);
        assert!(width < 1.02, "{width}");
    }

    #[test]
    fn x_axis_ends_above_the_worst_triangle() {
        assert_eq!(x_ticks(2.0), vec![1.0, 1.2, 1.5, 2.0]);
        assert_eq!(*x_ticks(500.0).last().unwrap(), 500.0);
        assert_eq!(x_ticks(1e6).len(), 7);
    }
}
