//! What mesh pictures and charts share: axis ticks, and text and lines that both
//! the PNG and the SVG back end draw from one description.

use super::font::{draw_text, Anchor, SVG_FONT_FAMILY};
use super::raster::{Canvas, Image};
use std::fmt::Write as _;

/// A text item, in picture pixels (`y` is the baseline).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Label {
    pub x: f64,
    pub y: f64,
    pub size: f64,
    pub anchor: Anchor,
    pub colour: [u8; 3],
    pub text: String,
}

impl Label {
    /// Dark text.
    pub fn new(x: f64, y: f64, size: f64, anchor: Anchor, text: impl Into<String>) -> Label {
        Label {
            x,
            y,
            size,
            anchor,
            colour: INK,
            text: text.into(),
        }
    }
}

/// A straight stroke, in picture pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Mark {
    pub a: [f64; 2],
    pub b: [f64; 2],
    pub width: f64,
    pub colour: [u8; 3],
}

/// The four sides of the rectangle `[x0, y0, x1, y1]`.
pub(crate) fn outline(r: [f64; 4], width: f64, colour: [u8; 3]) -> [Mark; 4] {
    let [x0, y0, x1, y1] = r;
    let side = |a, b| Mark {
        a,
        b,
        width,
        colour,
    };
    [
        side([x0, y0], [x1, y0]),
        side([x1, y0], [x1, y1]),
        side([x1, y1], [x0, y1]),
        side([x0, y1], [x0, y0]),
    ]
}

/// Colour of text, ticks and frames.
pub(crate) const INK: [u8; 3] = [34, 34, 34];

/// `#rrggbb`.
pub(crate) fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// Text escaped for XML.
pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The opening of an SVG document of `w × h` pixels on a white background.
pub(crate) fn svg_open(s: &mut String, w: f64, h: f64) {
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="{SVG_FONT_FAMILY}" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
}

/// Adds `marks` to a canvas.
pub(crate) fn draw_marks(cv: &mut Canvas, marks: &[Mark]) {
    for m in marks {
        cv.line(m.a, m.b, m.width, true, m.colour);
    }
}

/// Draws `labels` onto a rendered picture.
pub(crate) fn draw_labels(img: &mut Image, labels: &[Label]) {
    for l in labels {
        draw_text(img, l.x, l.y, l.size, l.anchor, l.colour, &l.text);
    }
}

/// `marks` as SVG lines.
pub(crate) fn svg_marks(s: &mut String, marks: &[Mark]) {
    for m in marks {
        let _ = writeln!(
            s,
            r#"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="{}" stroke-width="{:.2}" stroke-linecap="square"/>"#,
            m.a[0],
            m.a[1],
            m.b[0],
            m.b[1],
            hex(m.colour),
            m.width
        );
    }
}

/// `labels` as SVG text.
pub(crate) fn svg_labels(s: &mut String, labels: &[Label]) {
    for l in labels {
        let anchor = match l.anchor {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        };
        let _ = writeln!(
            s,
            r#"<text x="{:.2}" y="{:.2}" font-size="{}" text-anchor="{anchor}" fill="{}">{}</text>"#,
            l.x,
            l.y,
            l.size,
            hex(l.colour),
            esc(&l.text)
        );
    }
}

/// Round tick values (1, 2 or 5 times a power of ten apart) covering `[lo, hi]`, about
/// `target` of them, and the number of decimals their labels need.
pub(crate) fn nice_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, usize) {
    if !(hi > lo && lo.is_finite() && hi.is_finite()) {
        return (Vec::new(), 0);
    }
    // Of the round steps near the range / target, the one whose tick count is closest.
    let raw = (hi - lo) / target.max(1) as f64;
    let p = 10f64.powf(raw.log10().floor());
    let count = |s: f64| ((hi / s).floor() - (lo / s).ceil() + 1.0).max(0.0);
    let step = [0.5, 1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .min_by(|a, b| {
            let t = target as f64;
            (count(*a) - t).abs().total_cmp(&(count(*b) - t).abs())
        })
        .unwrap_or(p);
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    let ticks = (first..=last)
        .map(|k| k as f64 * step)
        .map(|v| if v == 0.0 { 0.0 } else { v }) // no "-0"
        .collect();
    (ticks, decimals)
}

/// A quality figure: three decimals, in exponent form when large.
pub(crate) fn short(x: f64) -> String {
    if x >= 1e4 {
        format!("{x:.2e}")
    } else {
        format!("{x:.3}")
    }
}

/// A tick label with `decimals` decimals and a true minus sign.
pub(crate) fn tick_label(v: f64, decimals: usize) -> String {
    format!("{v:.decimals$}").replace('-', "−")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        let (t, d) = nice_ticks(-0.37, 2.2, 5);
        assert_eq!(t, vec![0.0, 0.5, 1.0, 1.5, 2.0]);
        assert_eq!(d, 1);
        assert_eq!(tick_label(-0.5, d), "−0.5");
        let (t, d) = nice_ticks(0.0, 0.0042, 4);
        assert_eq!(d, 3);
        assert_eq!(t.len(), 5); // 0, 0.001, .. 0.004
        assert_eq!(tick_label(t[4], d), "0.004");
        assert!(nice_ticks(1.0, 1.0, 5).0.is_empty());
    }
}
