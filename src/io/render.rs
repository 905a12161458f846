//! Pictures of planar meshes: SVG, and PNG drawn by the scanline rasterizer of
//! `src/io/raster.rs` with text in the embedded DejaVu Sans.
//!
//! Triangles are filled by inverse mean ratio on a viridis-like perceptual colour map
//! (log scale from IMR 1 to [`IMR_TOP`], higher values clamp to the top colour), with a
//! colour bar at the right. Inverted triangles (exact `orient2d ≤ 0`) are outlined in red
//! and drawn last so they stay visible. Boundary lines ([`MeshData::lines`], or the
//! boundary edges when the mesh has none) are drawn thicker, one colour per group. An
//! optional window zooms onto part of the mesh. Each picture explains itself: an optional
//! title, a line with the triangle count, IMR average and maximum and the inverted
//! count, numbered axes in mesh units, and numbers on the colour bar.

use super::chart::{
    draw_labels, draw_marks, hex, nice_ticks, outline, short, svg_labels, svg_marks, svg_open,
    tick_label, Label, Mark, INK,
};
use super::font::Anchor;
use super::raster::Canvas;
pub use super::raster::Image;
use super::MeshData;
use crate::geom::{imr, orient2d, QualityStats};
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
    /// Optional title drawn above the mesh (the quality line below it is always drawn).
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
/// The legend's inverted swatch when there is none.
const NO_INVERTED: [u8; 3] = [150, 150, 150];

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

/// One triangle of the picture, in pixels.
struct Tri {
    px: [[f64; 2]; 3],
    colour: [u8; 3],
    inverted: bool,
    /// Large enough on screen for its edges to be drawn.
    edges: bool,
}

/// A boundary segment in pixels and the colour index of its group.
type Segment = ([[f64; 2]; 2], usize);

/// Everything both back ends draw, already in pixel coordinates.
struct Scene {
    width: f64,
    height: f64,
    /// The mesh area (triangles and boundary are clipped to it).
    plot: [f64; 4],
    triangles: Vec<Tri>,
    boundary: Vec<Segment>,
    edge_width: f64,
    /// The colour bar, when colouring by quality.
    bar: Option<[f64; 4]>,
    /// Legend swatches: (segment, colour, width).
    marks: Vec<Mark>,
    labels: Vec<Label>,
}

/// Right-hand legend width, margins, and the room for axis labels.
const LEGEND: f64 = 150.0;
const MARGIN: f64 = 12.0;
const AXIS_LEFT: f64 = 58.0;
const AXIS_BOTTOM: f64 = 34.0;
/// Triangles whose longest edge is at least this many pixels get their edges drawn.
const EDGE_MIN_PX: f64 = 4.0;
const TITLE_SIZE: f64 = 16.0;
const TEXT_SIZE: f64 = 12.5;
const EDGE: [u8; 3] = [45, 45, 45];
const FRAME: [u8; 3] = [120, 120, 120];

/// The bounding box of the mesh's vertices, `[x0, y0, x1, y1]` (the unit square when
/// there are none).
pub(crate) fn bounding_window(mesh: &MeshData) -> [f64; 4] {
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for q in &mesh.positions {
        b = [
            b[0].min(q[0]),
            b[1].min(q[1]),
            b[2].max(q[0]),
            b[3].max(q[1]),
        ];
    }
    if mesh.positions.is_empty() {
        b = [0.0, 0.0, 1.0, 1.0];
    }
    b
}

/// The second title line: size and quality of the whole mesh, as in the reports.
pub fn stats_line(mesh: &MeshData) -> String {
    let p = mesh.positions_2d();
    let q = QualityStats::from_triangles(mesh.triangles.iter().filter_map(|t| {
        Some([
            *p.get(t[0] as usize)?,
            *p.get(t[1] as usize)?,
            *p.get(t[2] as usize)?,
        ])
    }));
    format!(
        "{} triangles · IMR avg {:.4}, max {} · {} inverted",
        group_digits(mesh.triangles.len()),
        q.avg,
        short(q.max),
        q.inverted
    )
}

/// `1234567` as `1,234,567`.
fn group_digits(n: usize) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    out
}

fn scene(mesh: &MeshData, o: &RenderOptions) -> Result<Scene, String> {
    if !mesh.is_planar() {
        return Err("pictures need a planar mesh (every z = 0)".into());
    }
    let p = mesh.positions_2d();
    let corners = |t: &[u32; 3]| -> Option<[[f64; 2]; 3]> {
        Some([
            *p.get(t[0] as usize)?,
            *p.get(t[1] as usize)?,
            *p.get(t[2] as usize)?,
        ])
    };
    let [x0, y0, x1, y1] = o.window.unwrap_or_else(|| bounding_window(mesh));
    if !(x1 > x0 && y1 > y0 && [x0, y0, x1, y1].iter().all(|v| v.is_finite())) {
        return Err(format!("empty or invalid window [{x0}, {y0}, {x1}, {y1}]"));
    }
    let width = f64::from(o.width.clamp(200, 16000));
    let top = MARGIN + if o.title.is_some() { 44.0 } else { 22.0 };
    let pw = width - AXIS_LEFT - LEGEND - MARGIN;
    let scale = pw / (x1 - x0);
    let ph = ((y1 - y0) * scale).clamp(60.0, 4.0 * width);
    let scale = scale.min(ph / (y1 - y0));
    let plot = [
        AXIS_LEFT,
        top,
        AXIS_LEFT + (x1 - x0) * scale,
        top + (y1 - y0) * scale,
    ];
    let height = (plot[3] + AXIS_BOTTOM + MARGIN).max(340.0).round();
    let to_px = |q: [f64; 2]| [AXIS_LEFT + (q[0] - x0) * scale, top + (y1 - q[1]) * scale];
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
        let len = |a: [f64; 2], b: [f64; 2]| ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        let longest = len(px[0], px[1])
            .max(len(px[1], px[2]))
            .max(len(px[2], px[0]));
        if edge_len.len() < 2000 {
            edge_len.push(len(px[0], px[1]));
        }
        triangles.push(Tri {
            px,
            colour,
            inverted,
            edges: longest >= EDGE_MIN_PX,
        });
    }
    // Inverted triangles last, so their red outline is not covered by neighbours.
    triangles.sort_by_key(|t| t.inverted);
    edge_len.sort_by(f64::total_cmp);
    let typical = edge_len.get(edge_len.len() / 2).copied().unwrap_or(10.0);
    let edge_width = (typical / 25.0).clamp(0.5, 1.0);
    let (boundary, groups) = boundary_segments(mesh, &p, |a, b| {
        in_window(&[a, b]).then(|| [to_px(a), to_px(b)])
    });
    let mut sc = Scene {
        width,
        height,
        plot,
        triangles,
        boundary,
        edge_width,
        bar: None,
        marks: Vec::new(),
        labels: Vec::new(),
    };
    if let Some(t) = &o.title {
        sc.labels.push(Label::new(
            AXIS_LEFT,
            MARGIN + 16.0,
            TITLE_SIZE,
            Anchor::Start,
            t.clone(),
        ));
    }
    sc.labels.push(Label::new(
        AXIS_LEFT,
        top - 10.0,
        TEXT_SIZE,
        Anchor::Start,
        stats_line(mesh),
    ));
    add_axes(&mut sc, [x0, y0, x1, y1]);
    add_legend(&mut sc, o, &groups);
    Ok(sc)
}

/// Boundary segments in pixels with their group's colour index, and the groups'
/// (colour index, name) for the legend. The segments are the line elements, or the
/// edges of exactly one triangle when the mesh has none; `place` maps a segment to
/// pixels, or drops it when it is outside the window.
fn boundary_segments(
    mesh: &MeshData,
    p: &[[f64; 2]],
    place: impl Fn([f64; 2], [f64; 2]) -> Option<[[f64; 2]; 2]>,
) -> (Vec<Segment>, Vec<(usize, String)>) {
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
            Some((place(a, b)?, colour_of(t)))
        })
        .collect();
    (boundary, groups)
}

/// A frame around the mesh area with round coordinate ticks below and to the left.
fn add_axes(sc: &mut Scene, [x0, y0, x1, y1]: [f64; 4]) {
    let [px0, py0, px1, py1] = sc.plot;
    sc.marks.extend(outline(sc.plot, 1.0, FRAME));
    let tick = |a, b| Mark {
        a,
        b,
        width: 1.0,
        colour: INK,
    };
    let (xs, dx) = nice_ticks(x0, x1, ((px1 - px0) / 110.0).max(2.0) as usize);
    for v in xs {
        let x = px0 + (v - x0) / (x1 - x0) * (px1 - px0);
        sc.marks.push(tick([x, py1], [x, py1 + 5.0]));
        sc.labels.push(Label::new(
            x,
            py1 + 19.0,
            TEXT_SIZE,
            Anchor::Middle,
            tick_label(v, dx),
        ));
    }
    let (ys, dy) = nice_ticks(y0, y1, ((py1 - py0) / 70.0).max(2.0) as usize);
    for v in ys {
        let y = py1 - (v - y0) / (y1 - y0) * (py1 - py0);
        sc.marks.push(tick([px0 - 5.0, y], [px0, y]));
        sc.labels.push(Label::new(
            px0 - 8.0,
            y + 4.5,
            TEXT_SIZE,
            Anchor::End,
            tick_label(v, dy),
        ));
    }
}

/// Tick values of the colour bar.
const TICKS: [f64; 7] = [1.0, 1.2, 1.5, 2.0, 3.0, 5.0, 10.0];

/// The colour bar with its numbers, then the boundary groups and the inverted count.
fn add_legend(sc: &mut Scene, o: &RenderOptions, groups: &[(usize, String)]) {
    let bx0 = sc.width - LEGEND + 14.0;
    let top = sc.plot[1];
    let mut y = top + 6.0;
    if o.colour_by_quality {
        sc.labels.push(Label::new(
            bx0,
            y + 8.0,
            TEXT_SIZE,
            Anchor::Start,
            "IMR (log scale)",
        ));
        let by0 = y + 22.0;
        let by1 = by0 + (sc.height - by0 - 150.0).clamp(120.0, 360.0);
        let bx1 = bx0 + 20.0;
        sc.bar = Some([bx0, by0, bx1, by1]);
        // A number closer than a line of text to the one below it (1.2 over 1
        // on a short bar) is left out; its tick stays.
        let mut last_label = f64::INFINITY;
        for q in TICKS {
            let ty = by1 - imr_to_unit(q) * (by1 - by0);
            sc.marks.push(Mark {
                a: [bx1, ty],
                b: [bx1 + 5.0, ty],
                width: 1.0,
                colour: INK,
            });
            if last_label - ty < TEXT_SIZE && q != IMR_TOP {
                continue;
            }
            last_label = ty;
            let label = if q == IMR_TOP {
                format!("≥ {q}")
            } else {
                format!("{q}")
            };
            sc.labels.push(Label::new(
                bx1 + 9.0,
                ty + 4.5,
                TEXT_SIZE,
                Anchor::Start,
                label,
            ));
        }
        sc.labels.push(Label::new(
            bx0,
            by1 + 18.0,
            TEXT_SIZE - 1.5,
            Anchor::Start,
            "1 = equilateral",
        ));
        y = by1 + 44.0;
    }
    for (g, name) in groups {
        sc.marks.push(Mark {
            a: [bx0, y],
            b: [bx0 + 18.0, y],
            width: 3.0,
            colour: GROUP_COLOURS[*g],
        });
        sc.labels.push(Label::new(
            bx0 + 26.0,
            y + 4.5,
            TEXT_SIZE,
            Anchor::Start,
            name.clone(),
        ));
        y += 18.0;
    }
    let inverted = sc.triangles.iter().filter(|t| t.inverted).count();
    // The swatch is red only when there is something red to point at.
    let swatch = if inverted > 0 { RED } else { NO_INVERTED };
    sc.marks.extend(outline(
        [bx0 + 1.0, y - 5.0, bx0 + 17.0, y + 5.0],
        2.0,
        swatch,
    ));
    sc.labels.push(Label::new(
        bx0 + 26.0,
        y + 4.5,
        TEXT_SIZE,
        Anchor::Start,
        format!("inverted: {inverted}"),
    ));
}

/// Renders a planar mesh as SVG; an error says why it cannot be drawn.
pub fn svg_to_string(mesh: &MeshData, o: &RenderOptions) -> Result<String, String> {
    let sc = scene(mesh, o)?;
    let mut s = String::with_capacity(2000 + sc.triangles.len() * 90);
    svg_open(&mut s, sc.width, sc.height);
    let [px0, py0, px1, py1] = sc.plot;
    let _ = writeln!(
        s,
        r#"<clipPath id="plot"><rect x="{px0:.2}" y="{py0:.2}" width="{:.2}" height="{:.2}"/></clipPath>"#,
        px1 - px0,
        py1 - py0
    );
    let path = |s: &mut String, t: &Tri, extra: &str| {
        let c = &t.px;
        let _ = writeln!(
            s,
            r#"<path d="M{:.2} {:.2}L{:.2} {:.2}L{:.2} {:.2}Z" fill="{}"{extra}/>"#,
            c[0][0],
            c[0][1],
            c[1][0],
            c[1][1],
            c[2][0],
            c[2][1],
            hex(t.colour)
        );
    };
    let _ = writeln!(
        s,
        r#"<g clip-path="url(#plot)" stroke="{}" stroke-width="{:.2}" stroke-linejoin="round">"#,
        hex(EDGE),
        sc.edge_width
    );
    let red = format!(
        r#" stroke="{}" stroke-width="{:.2}""#,
        hex(RED),
        (sc.edge_width * 3.0).max(1.5)
    );
    for t in &sc.triangles {
        match (t.inverted, t.edges) {
            (true, _) => path(&mut s, t, &red),
            (false, true) => path(&mut s, t, ""),
            (false, false) => path(&mut s, t, r#" stroke="none""#),
        }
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
    if let Some([bx0, by0, bx1, by1]) = sc.bar {
        // A gradient through the anchors: the map is linear between them.
        s.push_str(r#"<linearGradient id="cmap" x1="0" y1="1" x2="0" y2="0">"#);
        for (k, a) in ANCHORS.iter().enumerate() {
            let _ = write!(
                s,
                r#"<stop offset="{}" stop-color="{}"/>"#,
                k as f64 / (ANCHORS.len() - 1) as f64,
                hex(*a)
            );
        }
        s.push_str("</linearGradient>\n");
        let _ = writeln!(
            s,
            r#"<rect x="{bx0}" y="{by0}" width="{}" height="{}" fill="url(#cmap)" stroke="{}"/>"#,
            bx1 - bx0,
            by1 - by0,
            hex(INK)
        );
    }
    svg_marks(&mut s, &sc.marks);
    svg_labels(&mut s, &sc.labels);
    s.push_str("</svg>\n");
    Ok(s)
}

/// Samples per pixel side for a picture of `pixels` pixels: 2 × 2 for ordinary sizes
/// (five levels of coverage at the edges; 3 × 3 looked no better on meshes and cost half
/// as much again, the work growing with the sample rows), one for huge pictures so the
/// sample buffer stays bounded.
fn supersampling(pixels: f64) -> u32 {
    if pixels <= 25e6 {
        2
    } else {
        1
    }
}

/// Renders a planar mesh into an RGB picture (the same picture as [`svg_to_string`]).
pub fn render_image(mesh: &MeshData, o: &RenderOptions) -> Result<Image, String> {
    let mut sc = scene(mesh, o)?;
    if sc.width * sc.height > 2e8 {
        return Err(format!(
            "picture of {} × {} pixels is too large",
            sc.width, sc.height
        ));
    }
    let mut cv = Canvas::new(sc.width as u32, sc.height as u32, [255, 255, 255]);
    cv.reserve(sc.triangles.len() * 4 + sc.boundary.len() + sc.marks.len() + 512);
    cv.set_clip(Some(sc.plot));
    // The scene's triangles are freed once they are shapes: with a million of
    // them, both lists at once would double the picture's memory.
    let triangles = std::mem::take(&mut sc.triangles);
    for t in triangles.iter().filter(|t| !t.inverted) {
        if t.edges {
            cv.triangle_with_edges(t.px, t.colour, sc.edge_width, EDGE);
        } else {
            cv.triangle(t.px, t.colour);
        }
    }
    let red_width = (sc.edge_width * 3.0).max(1.5);
    for t in triangles.iter().filter(|t| t.inverted) {
        cv.triangle(t.px, t.colour);
        for k in 0..3 {
            cv.line(t.px[k], t.px[(k + 1) % 3], red_width, true, RED);
        }
    }
    drop(triangles);
    let bw = (sc.edge_width * 5.0).max(2.0);
    for (seg, g) in &sc.boundary {
        cv.line(seg[0], seg[1], bw, true, GROUP_COLOURS[*g]);
    }
    cv.set_clip(None);
    if let Some([bx0, by0, bx1, by1]) = sc.bar {
        let rows = (by1 - by0).round().max(1.0) as usize;
        for k in 0..rows {
            let t = (k as f64 + 0.5) / rows as f64;
            let y = by1 - (k + 1) as f64;
            cv.rect([bx0, y, bx1, y + 1.0], colour_map(t));
        }
        draw_marks(&mut cv, &outline([bx0, by0, bx1, by1], 1.0, INK));
    }
    draw_marks(&mut cv, &sc.marks);
    let mut img = cv.render(supersampling(sc.width * sc.height));
    draw_labels(&mut img, &sc.labels);
    Ok(img)
}

/// Renders a planar mesh as PNG bytes (the same picture as [`svg_to_string`]).
pub fn png_to_bytes(mesh: &MeshData, o: &RenderOptions) -> Result<Vec<u8>, String> {
    render_image(mesh, o)?.to_png()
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
        let red = format!("stroke=\"{}\" stroke-width", hex(RED));
        let red_paths = svg
            .lines()
            .filter(|l| l.starts_with("<path") && l.contains(&red));
        assert_eq!(red_paths.count(), 1);
        assert!(svg.contains("inverted: 1"));
        let png = png_to_bytes(&m, &RenderOptions::default()).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let mut m3 = m.clone();
        m3.positions[0][2] = 1.0;
        assert!(svg_to_string(&m3, &RenderOptions::default()).is_err());
    }

    #[test]
    fn colour_bar_numbers_do_not_overlap() {
        let m = MeshData {
            positions: vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
            triangles: vec![[0, 1, 2]],
            triangle_tags: vec![0],
            ..MeshData::default()
        };
        let has = |width: u32, text: &str| {
            let o = RenderOptions {
                width,
                ..RenderOptions::default()
            };
            svg_to_string(&m, &o)
                .unwrap()
                .contains(&format!(">{text}<"))
        };
        // A tall bar numbers every tick; a short one drops 1.2, a line of
        // text above 1, and keeps the rest.
        assert!(has(1200, "1.2") && has(1200, "1.5"));
        assert!(!has(480, "1.2"));
        assert!(has(480, "1") && has(480, "1.5") && has(480, "≥ 10"));
    }
}
