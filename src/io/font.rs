//! Text in PNG pictures: the embedded DejaVu Sans, drawn with `ab_glyph`.
//!
//! The font ships inside the library (`assets/fonts/DejaVuSans.ttf`, under its
//! Bitstream Vera licence beside it), so a picture reads the same on every machine,
//! with or without fonts installed. DejaVu Sans covers the few symbols the labels use
//! (≥, ·, ×, −) and stays legible at 11 px. `ab_glyph` was chosen over `fontdue`
//! because it is the maintained rasterizer of the `glyph_brush`/`imageproc` family, has
//! no dependencies beyond `ttf-parser`, and gives each glyph's exact coverage, which is
//! blended here straight into the RGB picture.

use super::raster::Image;
use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};
use std::sync::OnceLock;

static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// The family name SVG pictures ask for, with generic fallbacks.
pub(crate) const SVG_FONT_FAMILY: &str = "DejaVu Sans, Verdana, sans-serif";

fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    // The embedded file is a valid font: a failure here is a build defect, caught by
    // every text test.
    FONT.get_or_init(|| FontRef::try_from_slice(DEJAVU_SANS).expect("embedded DejaVu Sans"))
}

/// Where a text's `x` lies on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Anchor {
    /// `x` is the left end.
    Start,
    /// `x` is the centre.
    Middle,
    /// `x` is the right end.
    End,
}

/// Width of `s` in pixels at `size` pixels per em.
pub(crate) fn text_width(s: &str, size: f64) -> f64 {
    let f = font().as_scaled(PxScale::from(size as f32));
    let mut w = 0.0f32;
    let mut prev = None;
    for c in s.chars() {
        let g = f.glyph_id(c);
        if let Some(p) = prev {
            w += f.kern(p, g);
        }
        w += f.h_advance(g);
        prev = Some(g);
    }
    f64::from(w)
}

/// Draws `s` with its baseline at `y`, anchored at `x`, in `colour`.
pub(crate) fn draw_text(
    img: &mut Image,
    x: f64,
    y: f64,
    size: f64,
    anchor: Anchor,
    colour: [u8; 3],
    s: &str,
) {
    let scale = PxScale::from(size as f32);
    let f = font().as_scaled(scale);
    let start = match anchor {
        Anchor::Start => x,
        Anchor::Middle => x - text_width(s, size) / 2.0,
        Anchor::End => x - text_width(s, size),
    };
    let mut pen = start as f32;
    let mut prev = None;
    for c in s.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            pen += f.kern(p, id);
        }
        let glyph = id.with_scale_and_position(scale, point(pen, y as f32));
        pen += f.h_advance(id);
        prev = Some(id);
        let Some(outline) = font().outline_glyph(glyph) else {
            continue; // blank glyphs (spaces) have no outline
        };
        let b = outline.px_bounds();
        outline.draw(|gx, gy, coverage| {
            img.blend(
                i64::from(b.min.x as i32) + i64::from(gx),
                i64::from(b.min.y as i32) + i64::from(gy),
                colour,
                coverage,
            );
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_drawn_where_asked_and_measured() {
        let mut img = Image {
            width: 120,
            height: 30,
            rgb: vec![255; 3 * 120 * 30],
        };
        let w = text_width("IMR 1.5", 14.0);
        assert!(w > 30.0 && w < 80.0, "{w}");
        assert!(text_width("IMR 1.55", 14.0) > w);
        draw_text(
            &mut img,
            60.0,
            20.0,
            14.0,
            Anchor::Middle,
            [0, 0, 0],
            "IMR 1.5",
        );
        let dark: Vec<(usize, usize)> = (0..30)
            .flat_map(|y| (0..120).map(move |x| (x, y)))
            .filter(|&(x, y)| img.rgb[3 * (y * 120 + x)] < 128)
            .collect();
        assert!(dark.len() > 40);
        // Centred on x = 60, above the baseline y = 20.
        let (lx, hx) = dark
            .iter()
            .fold((120, 0), |a, p| (a.0.min(p.0), a.1.max(p.0)));
        assert!((lx as f64 - (60.0 - w / 2.0)).abs() < 3.0);
        assert!((hx as f64 - (60.0 + w / 2.0)).abs() < 3.0);
        assert!(dark.iter().all(|p| p.1 <= 20 && p.1 >= 5));
    }
}
