//! A small scanline rasterizer for pictures made of many convex shapes.
//!
//! Mesh pictures are tens of thousands of tiny opaque triangles; a general vector
//! renderer builds, clips and anti-aliases one path per triangle, which costs far more
//! than the pixels it covers. Here every shape is a convex polygon filled by scanlines
//! into a supersampled RGB buffer (one sample at each sub-pixel centre), then averaged
//! down box-filtered: the supersampling is the anti-aliasing. Neighbouring triangles
//! compute the x of a shared edge from the same two endpoints in the same order, so a
//! tiling has neither gaps nor double-covered samples.
//!
//! Shapes are recorded first ([`Canvas`]) and rasterized band by band in parallel: each
//! band replays the shapes that overlap it in recording order, so the result does not
//! depend on the number of threads.

use rayon::prelude::*;

/// An RGB picture, 8 bits per channel, rows top to bottom.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `3 · width · height` bytes.
    pub rgb: Vec<u8>,
}

impl Image {
    /// Blends `colour` into pixel `(x, y)` with opacity `alpha ∈ [0, 1]` (outside: nothing).
    pub(crate) fn blend(&mut self, x: i64, y: i64, colour: [u8; 3], alpha: f32) {
        if x < 0 || y < 0 || x >= i64::from(self.width) || y >= i64::from(self.height) {
            return;
        }
        let a = alpha.clamp(0.0, 1.0);
        let i = 3 * (y as usize * self.width as usize + x as usize);
        for (k, c) in colour.iter().enumerate() {
            let old = f32::from(self.rgb[i + k]);
            self.rgb[i + k] = (old + a * (f32::from(*c) - old)).round() as u8;
        }
    }

    /// The picture as PNG bytes (RGB, no alpha; fast deflate, which keeps the encoding
    /// a small share of the drawing time).
    pub fn to_png(&self) -> Result<Vec<u8>, String> {
        let mut out = Vec::with_capacity(self.rgb.len() / 8);
        {
            let mut e = png::Encoder::new(&mut out, self.width, self.height);
            e.set_color(png::ColorType::Rgb);
            e.set_depth(png::BitDepth::Eight);
            e.set_compression(png::Compression::Fast);
            let mut w = e.write_header().map_err(|e| format!("PNG encoding: {e}"))?;
            w.write_image_data(&self.rgb)
                .map_err(|e| format!("PNG encoding: {e}"))?;
            w.finish().map_err(|e| format!("PNG encoding: {e}"))?;
        }
        Ok(out)
    }
}

/// One recorded shape: a convex polygon (3 or 4 corners) of one colour, clipped to a
/// rectangle. 48 bytes: a picture of a million triangles holds a million of them.
#[derive(Debug, Clone, Copy)]
struct Shape {
    /// Corners in pixels, in single precision (rounding of at most a few thousandths of a
    /// pixel on any picture); rasterized in double precision from these stored values, so
    /// neighbours still agree on a shared edge to the bit.
    corners: [[f32; 2]; 4],
    /// Triangles only: half the width of the lines along its edges (0: none).
    edge_hw: f32,
    colour: [u8; 3],
    edge_colour: [u8; 3],
    n: u8,
    /// Its clip rectangle, an index into [`Canvas::clips`].
    clip: u32,
}

/// Shapes to draw on a picture of a given size, in drawing order.
#[derive(Debug, Clone)]
pub(crate) struct Canvas {
    width: u32,
    height: u32,
    background: [u8; 3],
    shapes: Vec<Shape>,
    /// Clip rectangles in pixels `[x0, y0, x1, y1]`; the last is the current one.
    clips: Vec<[f64; 4]>,
}

/// Output rows per parallel band (small enough to share the work, large enough that the
/// per-band scan over the shape list stays cheap).
const BAND_ROWS: u32 = 48;

impl Canvas {
    /// An empty canvas of `width × height` pixels filled with `background`.
    pub(crate) fn new(width: u32, height: u32, background: [u8; 3]) -> Canvas {
        Canvas {
            width,
            height,
            background,
            shapes: Vec::new(),
            clips: vec![[0.0, 0.0, f64::from(width), f64::from(height)]],
        }
    }

    /// Makes room for `n` more shapes.
    pub(crate) fn reserve(&mut self, n: usize) {
        self.shapes.reserve(n);
    }

    /// Clips later shapes to `[x0, y0, x1, y1]` (in pixels); `None` clips to the picture.
    pub(crate) fn set_clip(&mut self, clip: Option<[f64; 4]>) {
        let full = [0.0, 0.0, f64::from(self.width), f64::from(self.height)];
        let c = clip.map_or(full, |c| {
            [
                c[0].max(0.0),
                c[1].max(0.0),
                c[2].min(full[2]),
                c[3].min(full[3]),
            ]
        });
        if self.clips.last() != Some(&c) {
            self.clips.push(c);
        }
    }

    fn push(&mut self, corners: [[f64; 2]; 4], n: u8, colour: [u8; 3]) {
        self.push_with_edges(corners, n, colour, None);
    }

    fn push_with_edges(
        &mut self,
        corners: [[f64; 2]; 4],
        n: u8,
        colour: [u8; 3],
        edge: Option<(f64, [u8; 3])>,
    ) {
        let corners = corners.map(|c| c.map(|x| x as f32));
        if !corners[..n as usize]
            .iter()
            .flatten()
            .all(|x| x.is_finite())
        {
            return;
        }
        // Clips are only added, so the last one's index stays valid.
        let clip = (self.clips.len() - 1) as u32;
        let (hw, edge_colour) = edge.map_or((0.0, [0; 3]), |(hw, c)| (hw as f32, c));
        let shape = Shape {
            corners,
            edge_hw: hw,
            colour,
            edge_colour,
            n,
            clip,
        };
        let b = shape.bounds(&self.clips);
        if b[0] < b[2] && b[1] < b[3] {
            self.shapes.push(shape);
        }
    }

    /// A filled triangle (either orientation).
    pub(crate) fn triangle(&mut self, c: [[f64; 2]; 3], colour: [u8; 3]) {
        self.push([c[0], c[1], c[2], c[2]], 3, colour);
    }

    /// A filled triangle with lines of `width` pixels along its edges, drawn inside it:
    /// half a line each side, so two neighbours make one line of the full width at the
    /// cost of no extra shape.
    pub(crate) fn triangle_with_edges(
        &mut self,
        c: [[f64; 2]; 3],
        colour: [u8; 3],
        width: f64,
        edge_colour: [u8; 3],
    ) {
        self.push_with_edges(
            [c[0], c[1], c[2], c[2]],
            3,
            colour,
            Some((width / 2.0, edge_colour)),
        );
    }

    /// A filled axis-aligned rectangle.
    pub(crate) fn rect(&mut self, r: [f64; 4], colour: [u8; 3]) {
        let [x0, y0, x1, y1] = r;
        self.push([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], 4, colour);
    }

    /// A straight line of `width` pixels from `a` to `b`; `cap` extends it by half its
    /// width at both ends, so joined segments leave no notch.
    pub(crate) fn line(
        &mut self,
        a: [f64; 2],
        b: [f64; 2],
        width: f64,
        cap: bool,
        colour: [u8; 3],
    ) {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = (dx * dx + dy * dy).sqrt();
        if len == 0.0 || !len.is_finite() {
            return;
        }
        let h = width / 2.0;
        let (ux, uy) = (dx / len * h, dy / len * h);
        let (ex, ey) = if cap { (ux, uy) } else { (0.0, 0.0) };
        let (a, b) = ([a[0] - ex, a[1] - ey], [b[0] + ex, b[1] + ey]);
        self.push(
            [
                [a[0] - uy, a[1] + ux],
                [b[0] - uy, b[1] + ux],
                [b[0] + uy, b[1] - ux],
                [a[0] + uy, a[1] - ux],
            ],
            4,
            colour,
        );
    }

    /// Rasterizes every shape with `ss × ss` samples per pixel.
    pub(crate) fn render(&self, ss: u32) -> Image {
        let ss = ss.clamp(1, 4);
        let (w, h) = (self.width as usize, self.height as usize);
        let mut rgb = vec![0u8; 3 * w * h];
        let bins = self.bins();
        let band_bytes = 3 * w * BAND_ROWS as usize;
        rgb.par_chunks_mut(band_bytes.max(1))
            .enumerate()
            .for_each(|(k, out)| {
                let y0 = k as u32 * BAND_ROWS;
                let rows = (out.len() / (3 * w).max(1)) as u32;
                self.render_band(y0, rows, ss, &bins, out);
            });
        Image {
            width: self.width,
            height: self.height,
            rgb,
        }
    }

    /// The shapes of each band, in drawing order (a shape goes into every band its
    /// bounds touch).
    fn bins(&self) -> Vec<Vec<u32>> {
        let n = self.height.div_ceil(BAND_ROWS).max(1) as usize;
        let mut bins = vec![Vec::new(); n];
        let band = |y: f64| ((y.max(0.0) / f64::from(BAND_ROWS)) as usize).min(n - 1);
        for (i, sh) in self.shapes.iter().enumerate() {
            let bounds = sh.bounds(&self.clips);
            for b in &mut bins[band(bounds[1])..=band(bounds[3])] {
                b.push(i as u32);
            }
        }
        bins
    }

    /// Rows `y0 .. y0 + rows` of the picture into `out` (`3 · width · rows` bytes).
    fn render_band(&self, y0: u32, rows: u32, ss: u32, bins: &[Vec<u32>], out: &mut [u8]) {
        let band = (y0 / BAND_ROWS) as usize;
        let (w, s) = (self.width as usize, ss as usize);
        let (sw, sh) = (w * s, rows as usize * s);
        // One u32 per sample (0x00BBGGRR): spans fill as whole words.
        let mut buf: Vec<u32> = vec![pack(self.background); sw * sh];
        let ssf = f64::from(ss);
        // Sample rows are numbered over the whole picture, so a sample's y (and so its
        // coverage) does not depend on where the bands are cut.
        let (band_lo, band_hi) = (y0 as usize * s, y0 as usize * s + sh);
        for &i in &bins[band] {
            let shape = &self.shapes[i as usize];
            let b = shape.bounds(&self.clips);
            let edges = shape.edges();
            let lines = (shape.edge_hw > 0.0).then(|| {
                (
                    shape.inner_lines(f64::from(shape.edge_hw)),
                    pack(shape.edge_colour),
                )
            });
            let first = sample_at(b[1], ssf, band_lo, band_hi);
            let last = sample_at(b[3], ssf, band_lo, band_hi);
            for gy in first..last {
                let y = (gy as f64 + 0.5) / ssf;
                // Plain comparisons: every x here is finite, and `f64::min`'s NaN
                // handling was a tenth of the drawing time.
                let (mut xl, mut xr) = (b[0], b[2]);
                let (mut il, mut ir) = (f64::INFINITY, f64::NEG_INFINITY);
                for e in &edges[..shape.n as usize] {
                    // Half-open in y: an edge covers y_top ≤ y < y_bottom.
                    if e.y0 <= y && y < e.y1 {
                        let x = e.x0 + (y - e.y0) * e.slope;
                        if x < il {
                            il = x;
                        }
                        if x > ir {
                            ir = x;
                        }
                    }
                }
                if il > xl {
                    xl = il;
                }
                if ir < xr {
                    xr = ir;
                }
                if xl >= xr {
                    continue;
                }
                let lo = sample_at(xl, ssf, 0, sw);
                let hi = sample_at(xr, ssf, 0, sw);
                if lo < hi {
                    let row = &mut buf[(gy - band_lo) * sw..][..sw];
                    row[lo..hi].fill(pack(shape.colour));
                    if let Some((lines, c)) = &lines {
                        for l in lines {
                            let (a, b) = l.covered(y, xl, xr);
                            let a = sample_at(a, ssf, lo, hi);
                            let b = sample_at(b, ssf, lo, hi);
                            if a < b {
                                row[a..b].fill(*c);
                            }
                        }
                    }
                }
            }
        }
        match s {
            1 => downsample::<1>(&buf, sw, out),
            2 => downsample::<2>(&buf, sw, out),
            3 => downsample::<3>(&buf, sw, out),
            _ => downsample::<4>(&buf, sw, out),
        }
    }
}

/// The first sample (of `ss` per pixel, at sub-pixel centres) at or after pixel
/// coordinate `x`, clamped to `[lo, hi]`: `ceil(x · ss − ½)` in integers, without the
/// libm call that the baseline x86-64 target makes of `f64::ceil` (it sits in the
/// innermost loop).
fn sample_at(x: f64, ss: f64, lo: usize, hi: usize) -> usize {
    let v = x * ss - 0.5;
    // Saturating conversion; exact for |v| < 2⁶³.
    let t = v as i64;
    let c = if (t as f64) < v {
        t.saturating_add(1)
    } else {
        t
    };
    (c.max(lo as i64) as usize).min(hi)
}

fn pack(c: [u8; 3]) -> u32 {
    u32::from(c[0]) | u32::from(c[1]) << 8 | u32::from(c[2]) << 16
}

/// Box-filters rows of `S × S` samples (`sw` samples wide) into RGB pixels.
fn downsample<const S: usize>(buf: &[u32], sw: usize, out: &mut [u8]) {
    let n = (S * S) as u32;
    let w = sw / S;
    let mut sums = vec![[0u32; 3]; w];
    for (rows, dst) in buf.chunks_exact(sw * S).zip(out.chunks_exact_mut(3 * w)) {
        sums.fill([0; 3]);
        for row in rows.chunks_exact(sw) {
            for (sum, px) in sums.iter_mut().zip(row.chunks_exact(S)) {
                for &v in px {
                    sum[0] += v & 0xff;
                    sum[1] += (v >> 8) & 0xff;
                    sum[2] += v >> 16;
                }
            }
        }
        for (sum, o) in sums.iter().zip(dst.chunks_exact_mut(3)) {
            for k in 0..3 {
                o[k] = ((sum[k] + n / 2) / n) as u8;
            }
        }
    }
}

/// One edge of a shape, its endpoints ordered by (y, x): the x where it crosses a row
/// is `x0 + (y − y0) · slope`.
#[derive(Debug, Clone, Copy, Default)]
struct Edge {
    y0: f64,
    y1: f64,
    x0: f64,
    slope: f64,
}

/// Where a triangle is within `hw` of one of its edges' lines, on a row:
/// the signed distance `nx · x + ny · y + c` (positive inside) is below `hw`.
#[derive(Debug, Clone, Copy)]
struct InnerLine {
    nx: f64,
    /// `1 / nx` (0 when `nx` is), so a row costs no division.
    inv_nx: f64,
    ny: f64,
    c: f64,
    hw: f64,
}

impl InnerLine {
    /// The part of the span `[xl, xr)` at height `y` that lies on the line.
    fn covered(&self, y: f64, xl: f64, xr: f64) -> (f64, f64) {
        let rest = self.hw - self.ny * y - self.c;
        if self.nx > 0.0 {
            (xl, xl.max(rest * self.inv_nx))
        } else if self.nx < 0.0 {
            (xr.min(rest * self.inv_nx), xr)
        } else if rest > 0.0 {
            (xl, xr)
        } else {
            (xr, xr)
        }
    }
}

impl Shape {
    /// The corners in double precision.
    fn corners64(&self) -> [[f64; 2]; 4] {
        self.corners.map(|c| c.map(f64::from))
    }

    /// Its clip rectangle intersected with its bounding box, in pixels `[x0, y0, x1, y1]`.
    fn bounds(&self, clips: &[[f64; 4]]) -> [f64; 4] {
        let b = clips[self.clip as usize];
        let (mut lx, mut ly, mut hx, mut hy) = (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        );
        for c in &self.corners64()[..self.n as usize] {
            (lx, ly, hx, hy) = (lx.min(c[0]), ly.min(c[1]), hx.max(c[0]), hy.max(c[1]));
        }
        [b[0].max(lx), b[1].max(ly), b[2].min(hx), b[3].min(hy)]
    }

    /// The three edge lines of a triangle, with normals pointing inwards.
    fn inner_lines(&self, hw: f64) -> [InnerLine; 3] {
        let [a, b, c, _] = self.corners64();
        let area2 = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        let sign = if area2 < 0.0 { -1.0 } else { 1.0 };
        let pts = [a, b, c];
        std::array::from_fn(|k| {
            let (p, q) = (pts[k], pts[(k + 1) % 3]);
            let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
            let len = (dx * dx + dy * dy).sqrt().max(1e-300);
            // Left normal of p→q, which points inwards for a counter-clockwise
            // (positive area) triangle.
            let (nx, ny) = (-dy / len * sign, dx / len * sign);
            InnerLine {
                nx,
                inv_nx: if nx == 0.0 { 0.0 } else { 1.0 / nx },
                ny,
                c: -(nx * p[0] + ny * p[1]),
                hw,
            }
        })
    }

    /// The edges, each computed from its endpoints in (y, x) order, so the two shapes
    /// sharing an edge agree on its crossings to the bit.
    fn edges(&self) -> [Edge; 4] {
        let all = self.corners64();
        let c = &all[..self.n as usize];
        let mut out = [Edge::default(); 4];
        for (i, e) in out.iter_mut().enumerate().take(c.len()) {
            let (mut p, mut q) = (c[i], c[(i + 1) % c.len()]);
            if q[1] < p[1] || (q[1] == p[1] && q[0] < p[0]) {
                std::mem::swap(&mut p, &mut q);
            }
            *e = if q[1] > p[1] {
                Edge {
                    y0: p[1],
                    y1: q[1],
                    x0: p[0],
                    slope: (q[0] - p[0]) / (q[1] - p[1]),
                }
            } else {
                // Horizontal: crosses no sample row.
                Edge {
                    y0: f64::INFINITY,
                    y1: f64::NEG_INFINITY,
                    x0: 0.0,
                    slope: 0.0,
                }
            };
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count(img: &Image, c: [u8; 3]) -> usize {
        img.rgb.chunks_exact(3).filter(|p| *p == c).count()
    }

    #[test]
    fn a_tiling_leaves_no_gap_and_no_seam() {
        // Two triangles sharing a diagonal fill the square exactly: no background
        // pixel shows through inside it, whatever the sample grid.
        let mut cv = Canvas::new(40, 30, [255, 255, 255]);
        let (a, b, c, d) = ([3.3, 2.7], [31.1, 4.2], [29.8, 27.9], [5.2, 25.1]);
        cv.triangle([a, b, c], [10, 20, 30]);
        cv.triangle([a, c, d], [10, 20, 30]);
        for ss in 1..=3 {
            let img = cv.render(ss);
            let inside = (8..24).flat_map(|y| (9..28).map(move |x| (x, y)));
            for (x, y) in inside {
                let i = 3 * (y * 40 + x);
                assert_eq!(&img.rgb[i..i + 3], &[10, 20, 30], "ss {ss} at {x},{y}");
            }
        }
    }

    #[test]
    fn coverage_blends_at_the_edges_and_clip_holds() {
        let mut cv = Canvas::new(20, 20, [0, 0, 0]);
        cv.set_clip(Some([0.0, 0.0, 10.0, 20.0]));
        cv.rect([2.5, 2.0, 15.0, 8.0], [255, 255, 255]);
        let img = cv.render(2);
        // Columns 3..10 are white, column 2 half covered, columns ≥ 10 clipped away.
        assert_eq!(count(&img, [255, 255, 255]), 7 * 6);
        assert_eq!(count(&img, [128, 128, 128]), 6);
        let png = img.to_png().unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }

    #[test]
    fn a_shape_stays_small() {
        // A million-triangle picture holds a million shapes.
        assert!(std::mem::size_of::<Shape>() <= 48);
    }

    #[test]
    fn bands_do_not_change_the_picture() {
        // A picture taller than several bands equals the same shapes drawn one band at
        // a time in a single thread.
        let mut cv = Canvas::new(50, 3 * BAND_ROWS + 7, [255, 255, 255]);
        for k in 0..40 {
            let f = f64::from(k);
            cv.triangle(
                [
                    [f, f * 3.0],
                    [50.0 - f, f * 2.0 + 5.0],
                    [f * 0.5, 150.0 - f],
                ],
                [k as u8 * 6, 100, 200 - k as u8],
            );
            cv.line([0.0, f * 4.0], [50.0, f * 3.0], 0.7, true, [0, 0, 0]);
        }
        let par = cv.render(3);
        // One band of the whole height: every shape in it.
        let mut seq = vec![0u8; par.rgb.len()];
        let all = vec![(0..cv.shapes.len() as u32).collect()];
        cv.render_band(0, cv.height, 3, &all, &mut seq);
        assert!(par.rgb == seq, "banded and whole rendering differ");
    }
}
