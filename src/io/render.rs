//! Pictures of planar meshes: SVG, and PNG rasterized with `tiny-skia`.
//!
//! Triangles are filled by inverse mean ratio on a viridis-like perceptual colour map
//! (log scale from IMR 1 to [`IMR_TOP`], higher values clamp to the top colour), with a
//! colour bar at the right. Inverted triangles (exact `orient2d ≤ 0`) are outlined in red
//! and drawn last so they stay visible. Boundary lines ([`MeshData::lines`], or the
//! boundary edges when the mesh has none) are drawn thicker, one colour per group. An
//! optional window zooms onto part of the mesh.

use super::MeshData;
use crate::geom::{imr, orient2d};
use std::collections::HashMap;
use std::fmt::Write as _;

/// IMR value at the top of the colour bar.
pub const IMR_TOP: f64 = 10.0;

/// How to draw a mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Picture width in pixels (the height follows the aspect ratio of the window).
    pub width: u32,
    /// The region to show, `[x0, y0, x1, y1]`; the bounding box of the mesh when `None`.
    pub window: Option<[f64; 4]>,
    /// Fill triangles by IMR quality (otherwise a neutral grey).
    pub colour_by_quality: bool,
    /// Optional title drawn above the mesh (SVG only).
    pub title: Option<String>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 1200,
            window: None,
            colour_by_quality: true,
            title: None,
        }
    }
}

/// Anchor colours of the map, evenly spaced from 0 to 1 (viridis).
const ANCHORS: [[u8; 3]; 9] = [
    [68, 1, 84],
    [72, 40, 120],
    [62, 73, 137],
    [49, 104, 142],
    [38, 130, 142],
    [31, 158, 137],
    [53, 183, 121],
    [110, 206, 88],
    [253, 231, 37],
];

/// Colours of boundary groups, in order of tag.
const GROUP_COLOURS: [[u8; 3]; 8] = [
    [0, 0, 0],
    [230, 97, 1],
    [0, 114, 178],
    [204, 121, 167],
    [0, 158, 115],
    [86, 64, 0],
    [240, 228, 66],
    [86, 180, 233],
];

const RED: [u8; 3] = [220, 20, 30];

/// Colour of `t ∈ [0, 1]` on the map (linear interpolation between anchors).
pub fn colour_map(t: f64) -> [u8; 3] {
    let t = if t.is_nan() { 1.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (ANCHORS.len() - 1) as f64;
    let i = (x.floor() as usize).min(ANCHORS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (ANCHORS[i], ANCHORS[i + 1]);
    [0, 1, 2].map(|k| (f64::from(a[k]) + f * (f64::from(b[k]) - f64::from(a[k]))).round() as u8)
}

/// Position of an IMR value on the colour bar (0 at 1, 1 at [`IMR_TOP`], log scale).
pub fn imr_to_unit(q: f64) -> f64 {
    if !q.is_finite() {
        return 1.0;
    }
    (q.max(1.0).log10() / IMR_TOP.log10()).clamp(0.0, 1.0)
}

/// Everything both back ends draw, already in pixel coordinates.
struct Scene {
    width: f64,
    height: f64,
    /// Top of the mesh area (below the title).
    top: f64,
    plot: [f64; 4],
    triangles: Vec<([[f64; 2]; 3], [u8; 3], bool)>,
    boundary: Vec<([[f64; 2]; 2], usize)>,
    edge_width: f64,
    /// Legend: (colour index, name) of each boundary group.
    groups: Vec<(usize, String)>,
    bar: [f64; 4],
}

const LEGEND: f64 = 130.0;
const MARGIN: f64 = 12.0;

fn scene(mesh: &MeshData, o: &RenderOptions) -> Result<Scene, String> {
    if !mesh.is_planar() {
        return Err("pictures need a planar mesh (every z = 0)".into());
    }
    let p = mesh.positions_2d();
    let n = p.len();
    let corners = |t: &[u32; 3]| -> Option<[[f64; 2]; 3]> {
        Some([
            *p.get(t[0] as usize)?,
            *p.get(t[1] as usize)?,
            *p.get(t[2] as usize)?,
        ])
    };
    let [x0, y0, x1, y1] = match o.window {
        Some(w) => w,
        None => {
            let mut b = [
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
            ];
            for q in &p {
                b = [
                    b[0].min(q[0]),
                    b[1].min(q[1]),
                    b[2].max(q[0]),
                    b[3].max(q[1]),
                ];
            }
            if n == 0 {
                b = [0.0, 0.0, 1.0, 1.0];
            }
            b
        }
    };
    if !(x1 > x0 && y1 > y0 && [x0, y0, x1, y1].iter().all(|v| v.is_finite())) {
        return Err(format!("empty or invalid window [{x0}, {y0}, {x1}, {y1}]"));
    }
    let width = f64::from(o.width.clamp(200, 16000));
    let top = if o.title.is_some() { 36.0 } else { MARGIN };
    let pw = width - LEGEND - 2.0 * MARGIN;
    let scale = pw / (x1 - x0);
    let ph = ((y1 - y0) * scale).clamp(60.0, 4.0 * width);
    let scale = scale.min(ph / (y1 - y0));
    let height = (top + ph + MARGIN).max(320.0);
    let to_px = |q: [f64; 2]| [MARGIN + (q[0] - x0) * scale, top + (y1 - q[1]) * scale];
    let in_window = |c: &[[f64; 2]]| {
        let (lx, hx) = c.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, q| {
            (a.0.min(q[0]), a.1.max(q[0]))
        });
        let (ly, hy) = c.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, q| {
            (a.0.min(q[1]), a.1.max(q[1]))
        });
        hx >= x0 && lx <= x1 && hy >= y0 && ly <= y1
    };
    let mut triangles = Vec::with_capacity(mesh.triangles.len());
    let mut edge_len = Vec::new();
    for t in &mesh.triangles {
        let Some(c) = corners(t) else { continue };
        if !in_window(&c) {
            continue;
        }
        let inverted = orient2d(c[0], c[1], c[2]) <= 0.0;
        let colour = if o.colour_by_quality {
            colour_map(imr_to_unit(imr(c[0], c[1], c[2])))
        } else {
            [215, 215, 215]
        };
        let px = c.map(to_px);
        if edge_len.len() < 2000 {
            edge_len.push(((px[1][0] - px[0][0]).powi(2) + (px[1][1] - px[0][1]).powi(2)).sqrt());
        }
        triangles.push((px, colour, inverted));
    }
    // Inverted triangles last, so their red outline is not covered by neighbours.
    triangles.sort_by_key(|t| t.2);
    edge_len.sort_by(f64::total_cmp);
    let typical = edge_len.get(edge_len.len() / 2).copied().unwrap_or(10.0);
    let edge_width = (typical / 25.0).clamp(0.15, 1.0);
    // Boundary: the line elements by group, or the edges of exactly one triangle.
    let mut segs: Vec<([u32; 2], u32)> = mesh
        .lines
        .iter()
        .zip(mesh.line_tags.iter().chain(std::iter::repeat(&0)))
        .map(|(l, &t)| (*l, t))
        .collect();
    if segs.is_empty() {
        let mut count: HashMap<[u32; 2], u32> = HashMap::new();
        for t in &mesh.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *count.entry([a.min(b), a.max(b)]).or_insert(0) += 1;
            }
        }
        segs = count
            .into_iter()
            .filter(|&(_, c)| c == 1)
            .map(|(e, _)| (e, 0))
            .collect();
        segs.sort_unstable();
    }
    let mut tags: Vec<u32> = segs.iter().map(|s| s.1).collect();
    tags.sort_unstable();
    tags.dedup();
    let colour_of = |t: u32| tags.iter().position(|&x| x == t).unwrap_or(0) % GROUP_COLOURS.len();
    let groups = tags
        .iter()
        .map(|&t| {
            let name = mesh
                .group_name(1, t)
                .map(str::to_string)
                .unwrap_or_else(|| {
                    if t == 0 {
                        "boundary".into()
                    } else {
                        format!("tag {t}")
                    }
                });
            (colour_of(t), name)
        })
        .collect();
    let boundary = segs
        .iter()
        .filter_map(|&(l, t)| {
            let a = *p.get(l[0] as usize)?;
            let b = *p.get(l[1] as usize)?;
            in_window(&[a, b]).then(|| ([to_px(a), to_px(b)], colour_of(t)))
        })
        .collect();
    let bx = width - LEGEND + 20.0;
    Ok(Scene {
        width,
        height,
        top,
        plot: [
            MARGIN,
            top,
            MARGIN + (x1 - x0) * scale,
            top + (y1 - y0) * scale,
        ],
        triangles,
        boundary,
        edge_width,
        groups,
        bar: [
            bx,
            top + 20.0,
            bx + 22.0,
            top + 20.0 + (height - top - 60.0).min(400.0),
        ],
    })
}

fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Tick values of the colour bar.
const TICKS: [f64; 5] = [1.0, 1.5, 2.0, 5.0, 10.0];

/// Renders a planar mesh as SVG; an error says why it cannot be drawn.
pub fn svg_to_string(mesh: &MeshData, o: &RenderOptions) -> Result<String, String> {
    let sc = scene(mesh, o)?;
    let mut s = String::with_capacity(200 + sc.triangles.len() * 90);
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#,
        w = sc.width,
        h = sc.height
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let [px0, py0, px1, py1] = sc.plot;
    let _ = writeln!(
        s,
        r#"<clipPath id="plot"><rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}"/></clipPath>"#,
        px0 - MARGIN / 2.0,
        py0 - MARGIN / 2.0,
        px1 - px0 + MARGIN,
        py1 - py0 + MARGIN
    );
    if let Some(t) = &o.title {
        let _ = writeln!(
            s,
            r#"<text x="{MARGIN}" y="24" font-size="16">{}</text>"#,
            esc(t)
        );
    }
    let _ = writeln!(
        s,
        r##"<g clip-path="url(#plot)" stroke="#333" stroke-width="{:.2}" stroke-linejoin="round">"##,
        sc.edge_width
    );
    for (c, col, inv) in &sc.triangles {
        let red = if *inv {
            format!(
                r#" stroke="{}" stroke-width="{:.2}""#,
                hex(RED),
                (sc.edge_width * 3.0).max(1.5)
            )
        } else {
            String::new()
        };
        let _ = writeln!(
            s,
            r#"<path d="M{:.2} {:.2}L{:.2} {:.2}L{:.2} {:.2}Z" fill="{}"{red}/>"#,
            c[0][0],
            c[0][1],
            c[1][0],
            c[1][1],
            c[2][0],
            c[2][1],
            hex(*col)
        );
    }
    let bw = (sc.edge_width * 5.0).max(2.0);
    for (seg, g) in &sc.boundary {
        let _ = writeln!(
            s,
            r#"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="{}" stroke-width="{bw:.2}" stroke-linecap="round"/>"#,
            seg[0][0],
            seg[0][1],
            seg[1][0],
            seg[1][1],
            hex(GROUP_COLOURS[*g])
        );
    }
    s.push_str("</g>\n");
    // Colour bar: a gradient through the anchors, labelled on the log scale.
    let [bx0, by0, bx1, by1] = sc.bar;
    if o.colour_by_quality {
        s.push_str(r#"<linearGradient id="cmap" x1="0" y1="1" x2="0" y2="0">"#);
        for (k, a) in ANCHORS.iter().enumerate() {
            let _ = write!(
                s,
                r#"<stop offset="{}" stop-color="{}"/>"#,
                k as f64 / 8.0,
                hex(*a)
            );
        }
        s.push_str("</linearGradient>\n");
        let _ = writeln!(
            s,
            r##"<rect x="{bx0}" y="{by0}" width="{}" height="{}" fill="url(#cmap)" stroke="#333"/>"##,
            bx1 - bx0,
            by1 - by0
        );
        let _ = writeln!(s, r#"<text x="{bx0}" y="{}">IMR</text>"#, by0 - 6.0);
        for q in TICKS {
            let y = by1 - imr_to_unit(q) * (by1 - by0);
            let label = if q == IMR_TOP {
                format!("≥{q}")
            } else {
                format!("{q}")
            };
            let _ = writeln!(
                s,
                r##"<line x1="{bx1}" y1="{y:.2}" x2="{}" y2="{y:.2}" stroke="#333"/><text x="{}" y="{:.2}">{label}</text>"##,
                bx1 + 5.0,
                bx1 + 8.0,
                y + 4.0
            );
        }
    }
    // Legend of boundary groups and of the red outline.
    let mut y = by1 + 24.0;
    for (g, name) in &sc.groups {
        let _ = writeln!(
            s,
            r#"<line x1="{bx0}" y1="{y}" x2="{}" y2="{y}" stroke="{}" stroke-width="3"/><text x="{}" y="{}">{}</text>"#,
            bx0 + 18.0,
            hex(GROUP_COLOURS[*g]),
            bx0 + 24.0,
            y + 4.0,
            esc(name)
        );
        y += 16.0;
    }
    let inverted = sc.triangles.iter().filter(|t| t.2).count();
    let _ = writeln!(
        s,
        r#"<rect x="{bx0}" y="{}" width="18" height="10" fill="none" stroke="{}" stroke-width="2"/><text x="{}" y="{}">inverted: {inverted}</text>"#,
        y - 5.0,
        hex(RED),
        bx0 + 24.0,
        y + 4.0
    );
    let _ = sc.top;
    s.push_str("</svg>\n");
    Ok(s)
}

/// Renders a planar mesh as PNG bytes (the same picture as [`svg_to_string`], with the
/// colour bar and its tick marks but no text).
pub fn png_to_bytes(mesh: &MeshData, o: &RenderOptions) -> Result<Vec<u8>, String> {
    use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};
    let sc = scene(mesh, o)?;
    let mut pm = Pixmap::new(sc.width as u32, sc.height as u32).ok_or("picture too large")?;
    pm.fill(Color::WHITE);
    let paint = |c: [u8; 3]| {
        let mut p = Paint::default();
        p.set_color_rgba8(c[0], c[1], c[2], 255);
        p.anti_alias = true;
        p
    };
    let [px0, py0, px1, py1] = sc.plot;
    let clip =
        Rect::from_ltrb(px0 as f32, py0 as f32, px1 as f32, py1 as f32).ok_or("empty plot")?;
    let mut mask = tiny_skia::Mask::new(pm.width(), pm.height()).ok_or("picture too large")?;
    mask.fill_path(
        &PathBuilder::from_rect(clip),
        FillRule::Winding,
        false,
        Transform::identity(),
    );
    let tri_path = |c: &[[f64; 2]; 3]| {
        let mut pb = PathBuilder::new();
        pb.move_to(c[0][0] as f32, c[0][1] as f32);
        pb.line_to(c[1][0] as f32, c[1][1] as f32);
        pb.line_to(c[2][0] as f32, c[2][1] as f32);
        pb.close();
        pb.finish()
    };
    let thin = Stroke {
        width: sc.edge_width as f32,
        ..Stroke::default()
    };
    let thick_red = Stroke {
        width: (sc.edge_width * 3.0).max(1.5) as f32,
        ..Stroke::default()
    };
    let edge_paint = paint([51, 51, 51]);
    for (c, col, inv) in &sc.triangles {
        let Some(path) = tri_path(c) else { continue };
        pm.fill_path(
            &path,
            &paint(*col),
            FillRule::Winding,
            Transform::identity(),
            Some(&mask),
        );
        let (stroke, sp) = if *inv {
            (&thick_red, paint(RED))
        } else {
            (&thin, edge_paint.clone())
        };
        pm.stroke_path(&path, &sp, stroke, Transform::identity(), Some(&mask));
    }
    let bw = Stroke {
        width: (sc.edge_width * 5.0).max(2.0) as f32,
        line_cap: tiny_skia::LineCap::Round,
        ..Stroke::default()
    };
    for (seg, g) in &sc.boundary {
        let mut pb = PathBuilder::new();
        pb.move_to(seg[0][0] as f32, seg[0][1] as f32);
        pb.line_to(seg[1][0] as f32, seg[1][1] as f32);
        if let Some(path) = pb.finish() {
            pm.stroke_path(
                &path,
                &paint(GROUP_COLOURS[*g]),
                &bw,
                Transform::identity(),
                Some(&mask),
            );
        }
    }
    if o.colour_by_quality {
        let [bx0, by0, bx1, by1] = sc.bar;
        let steps = (by1 - by0).max(1.0) as usize;
        for k in 0..steps {
            let t = (k as f64 + 0.5) / steps as f64;
            let y = by1 - (k + 1) as f64;
            if let Some(r) = Rect::from_xywh(bx0 as f32, y as f32, (bx1 - bx0) as f32, 1.0) {
                pm.fill_rect(r, &paint(colour_map(t)), Transform::identity(), None);
            }
        }
        let outline = Stroke::default();
        if let Some(path) = Rect::from_ltrb(bx0 as f32, by0 as f32, bx1 as f32, by1 as f32)
            .map(PathBuilder::from_rect)
        {
            pm.stroke_path(&path, &edge_paint, &outline, Transform::identity(), None);
        }
        for q in TICKS {
            let y = by1 - imr_to_unit(q) * (by1 - by0);
            let mut pb = PathBuilder::new();
            pb.move_to(bx1 as f32, y as f32);
            pb.line_to((bx1 + 6.0) as f32, y as f32);
            if let Some(path) = pb.finish() {
                pm.stroke_path(&path, &edge_paint, &outline, Transform::identity(), None);
            }
        }
    }
    pm.encode_png().map_err(|e| format!("PNG encoding: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_map_ends_and_monotone_scale() {
        assert_eq!(colour_map(0.0), ANCHORS[0]);
        assert_eq!(colour_map(1.0), ANCHORS[8]);
        assert_eq!(colour_map(0.5), ANCHORS[4]);
        assert_eq!(imr_to_unit(1.0), 0.0);
        assert_eq!(imr_to_unit(IMR_TOP), 1.0);
        assert!(imr_to_unit(2.0) < imr_to_unit(3.0));
        assert_eq!(imr_to_unit(f64::INFINITY), 1.0);
    }

    #[test]
    fn inverted_triangle_is_outlined_in_red() {
        let m = MeshData {
            positions: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [1.0, 1.0, 0.0],
            ],
            triangles: vec![[0, 1, 2], [1, 2, 3]],
            triangle_tags: vec![0, 0],
            ..MeshData::default()
        };
        let svg = svg_to_string(&m, &RenderOptions::default()).unwrap();
        assert_eq!(svg.matches(&format!("stroke=\"{}\"", hex(RED))).count(), 2); // triangle + legend
        assert!(svg.contains("inverted: 1"));
        let png = png_to_bytes(&m, &RenderOptions::default()).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let mut m3 = m.clone();
        m3.positions[0][2] = 1.0;
        assert!(svg_to_string(&m3, &RenderOptions::default()).is_err());
    }
}
