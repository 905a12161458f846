//! Legacy VTK unstructured grids of triangles, for ParaView: written as
//! text, read as text or binary.
//!
//! The writer emits `DATASET UNSTRUCTURED_GRID` with the triangles as cells (type 5),
//! coordinates in shortest round-trip form (at most 17 significant digits), and
//! `CELL_DATA`: the triangle `tag`, and for planar meshes the `imr` quality (capped at
//! [`crate::geom::IMR_CAP`]) and `inverted` (1 when the exact orientation is
//! ≤ 0); plus any extra arrays of a [`VtkExtras`]. The reader accepts legacy ASCII or BINARY
//! (big-endian) unstructured grids (classic `CELLS` or the 5.1 `OFFSETS`/`CONNECTIVITY` layout) made of
//! triangles, lines (kept as [`MeshData::lines`]) and vertices (ignored), and returns the
//! `SCALARS`/`VECTORS`/`NORMALS`/`FIELD` arrays it finds; a cell array named `tag` becomes
//! the triangle tags.

use super::text::{fmt_f64, fmt_u32, lossy, Tokens};
use super::{read_bytes, require_triangles, write_atomic, IoError, MeshData};
use crate::geom::{imr, orient2d, IMR_CAP};
use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

/// Extra per-cell and per-point arrays written with (or read from) a VTK file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VtkExtras {
    /// Per-triangle scalars (one value per triangle).
    pub cell_scalars: Vec<(String, Vec<f64>)>,
    /// Per-vertex scalars (for example vertex tags).
    pub point_scalars: Vec<(String, Vec<f64>)>,
    /// Per-vertex vectors (for example displacements).
    pub point_vectors: Vec<(String, Vec<[f64; 3]>)>,
}

impl VtkExtras {
    /// The per-vertex vector array called `name`.
    pub fn point_vector(&self, name: &str) -> Option<&[[f64; 3]]> {
        self.point_vectors
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }

    /// The per-cell scalar array called `name`.
    pub fn cell_scalar(&self, name: &str) -> Option<&[f64]> {
        self.cell_scalars
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }
}

/// Reads a legacy ASCII VTK unstructured grid.
pub fn read_vtk(path: &Path) -> Result<(MeshData, VtkExtras), IoError> {
    let bytes = read_bytes(path)?;
    parse(&bytes, path)
}

/// Parses a legacy ASCII VTK unstructured grid from memory; `name` is used in errors.
pub fn read_vtk_bytes(bytes: &[u8], name: &str) -> Result<(MeshData, VtkExtras), IoError> {
    parse(bytes, Path::new(name))
}

/// Writes `mesh` (with `extras`) as a legacy VTK file, atomically, refusing to overwrite
/// any of `inputs`.
pub fn write_vtk(
    path: &Path,
    mesh: &MeshData,
    extras: &VtkExtras,
    inputs: &[&Path],
) -> Result<(), IoError> {
    mesh.validate(path)?;
    check_extras(mesh, extras).map_err(|msg| IoError::Invalid {
        path: path.to_path_buf(),
        msg,
    })?;
    write_atomic(path, inputs, |w| write_vtk_to(w, mesh, extras, true))
}

fn check_extras(mesh: &MeshData, x: &VtkExtras) -> Result<(), String> {
    let (nc, np) = (mesh.triangles.len(), mesh.positions.len());
    for (name, v) in &x.cell_scalars {
        if v.len() != nc {
            return Err(format!(
                "cell array {name} has {} values for {nc} triangles",
                v.len()
            ));
        }
    }
    for (name, v) in &x.point_scalars {
        if v.len() != np {
            return Err(format!(
                "point array {name} has {} values for {np} vertices",
                v.len()
            ));
        }
    }
    for (name, v) in &x.point_vectors {
        if v.len() != np {
            return Err(format!(
                "point array {name} has {} vectors for {np} vertices",
                v.len()
            ));
        }
    }
    Ok(())
}

/// VTK array names cannot contain spaces.
fn array_name(n: &str) -> String {
    let s: String = n
        .chars()
        .map(|c| if c.is_whitespace() { '_' } else { c })
        .collect();
    if s.is_empty() {
        "unnamed".into()
    } else {
        s
    }
}

/// The VTK text of `mesh`; `quality` adds the `imr` and `inverted` cell arrays when the
/// mesh is planar. Extras whose length does not match are skipped (use [`write_vtk`] to
/// have them checked).
pub fn vtk_to_string(mesh: &MeshData, extras: &VtkExtras, quality: bool) -> String {
    let mut out = Vec::with_capacity(128 + mesh.positions.len() * 48 + mesh.triangles.len() * 40);
    // Writing into memory cannot fail, and the writer emits UTF-8 only.
    let _ = write_vtk_to(&mut out, mesh, extras, quality);
    String::from_utf8(out).unwrap_or_default()
}

/// Text is built in a buffer of about this size and handed to the writer when full, so a
/// large file streams out without being held whole and without a call per number.
const CHUNK: usize = 1 << 16;

/// A text buffer that streams into `w` in [`CHUNK`]-sized pieces.
struct Chunks<'a> {
    s: String,
    w: &'a mut dyn Write,
}

impl Chunks<'_> {
    fn line_done(&mut self) -> std::io::Result<()> {
        self.s.push('\n');
        self.flush_full()
    }

    fn finish(self) -> std::io::Result<()> {
        self.w.write_all(self.s.as_bytes())
    }

    /// Lines `0..n`, line `i` written by `item` (without its newline): the
    /// lines are formatted in parallel, [`PIECE`] to a piece and a bounded
    /// window of pieces at a time, and written in order, so the text is
    /// the sequential one byte for byte and memory stays bounded.
    fn lines(
        &mut self,
        n: usize,
        item: &(dyn Fn(&mut String, usize) + Sync),
    ) -> std::io::Result<()> {
        use rayon::prelude::*;
        let piece = |lo: usize, hi: usize| {
            let mut s = String::with_capacity((hi - lo) * 24);
            for i in lo..hi {
                item(&mut s, i);
                s.push('\n');
            }
            s
        };
        if n <= PIECE {
            self.s.push_str(&piece(0, n));
            return self.flush_full();
        }
        self.w.write_all(self.s.as_bytes())?;
        self.s.clear();
        let mut lo = 0;
        while lo < n {
            let hi = (lo + PIECE * WINDOW).min(n);
            let starts: Vec<usize> = (lo..hi).step_by(PIECE).collect();
            let texts: Vec<String> = starts
                .par_iter()
                .map(|&a| piece(a, (a + PIECE).min(hi)))
                .collect();
            for t in &texts {
                self.w.write_all(t.as_bytes())?;
            }
            lo = hi;
        }
        Ok(())
    }

    fn flush_full(&mut self) -> std::io::Result<()> {
        if self.s.len() >= CHUNK {
            self.w.write_all(self.s.as_bytes())?;
            self.s.clear();
        }
        Ok(())
    }
}

/// Lines per piece of [`Chunks::lines`].
const PIECE: usize = 8192;
/// Pieces formatted at once by [`Chunks::lines`] (a few megabytes of text).
const WINDOW: usize = 32;

/// Writes the VTK text of `mesh` (see [`vtk_to_string`]) into `w`.
pub fn write_vtk_to(
    w: &mut dyn Write,
    mesh: &MeshData,
    extras: &VtkExtras,
    quality: bool,
) -> std::io::Result<()> {
    let (nc, np) = (mesh.triangles.len(), mesh.positions.len());
    let mut c = Chunks {
        s: String::with_capacity(CHUNK + 256),
        w,
    };
    c.s.push_str("# vtk DataFile Version 3.0\nhalfmesh\nASCII\nDATASET UNSTRUCTURED_GRID\n");
    let _ = write!(c.s, "POINTS {np} double");
    c.line_done()?;
    let triple = |s: &mut String, p: &[f64; 3]| {
        fmt_f64(s, p[0]);
        s.push(' ');
        fmt_f64(s, p[1]);
        s.push(' ');
        fmt_f64(s, p[2]);
    };
    c.lines(np, &|s, i| triple(s, &mesh.positions[i]))?;
    let _ = write!(c.s, "CELLS {nc} {}", 4 * nc);
    c.line_done()?;
    c.lines(nc, &|s, i| {
        let t = mesh.triangles[i];
        s.push_str("3 ");
        fmt_u32(s, t[0]);
        s.push(' ');
        fmt_u32(s, t[1]);
        s.push(' ');
        fmt_u32(s, t[2]);
    })?;
    let _ = write!(c.s, "CELL_TYPES {nc}");
    c.line_done()?;
    c.lines(nc, &|s, _| s.push('5'))?;
    let _ = write!(c.s, "CELL_DATA {nc}");
    c.line_done()?;
    let int_array = |c: &mut Chunks, name: &str, n: usize, val: &(dyn Fn(usize) -> u32 + Sync)| {
        let _ = write!(c.s, "SCALARS {name} int 1\nLOOKUP_TABLE default");
        c.line_done()?;
        c.lines(n, &|s, i| fmt_u32(s, val(i)))
    };
    let float_array =
        |c: &mut Chunks, name: &str, n: usize, val: &(dyn Fn(usize) -> f64 + Sync)| {
            let _ = write!(
                c.s,
                "SCALARS {} double 1\nLOOKUP_TABLE default",
                array_name(name)
            );
            c.line_done()?;
            c.lines(n, &|s, i| fmt_f64(s, val(i)))
        };
    let tags = &mesh.triangle_tags;
    int_array(&mut c, "tag", tags.len(), &|i| tags[i])?;
    if quality && mesh.is_planar() {
        let p2 = mesh.positions_2d();
        let corners =
            |i: usize| mesh.triangles[i].map(|k| p2.get(k as usize).copied().unwrap_or([0.0; 2]));
        float_array(&mut c, "imr", nc, &|i| {
            let [a, b, d] = corners(i);
            imr(a, b, d).min(IMR_CAP)
        })?;
        int_array(&mut c, "inverted", nc, &|i| {
            let [a, b, d] = corners(i);
            u32::from(orient2d(a, b, d) <= 0.0)
        })?;
    }
    for (name, v) in extras.cell_scalars.iter().filter(|(_, v)| v.len() == nc) {
        float_array(&mut c, name, nc, &|i| v[i])?;
    }
    let ps: Vec<_> = extras
        .point_scalars
        .iter()
        .filter(|(_, v)| v.len() == np)
        .collect();
    let pv: Vec<_> = extras
        .point_vectors
        .iter()
        .filter(|(_, v)| v.len() == np)
        .collect();
    if !ps.is_empty() || !pv.is_empty() {
        let _ = write!(c.s, "POINT_DATA {np}");
        c.line_done()?;
        for (name, v) in ps {
            float_array(&mut c, name, np, &|i| v[i])?;
        }
        for (name, v) in pv {
            let _ = write!(c.s, "VECTORS {} double", array_name(name));
            c.line_done()?;
            c.lines(np, &|s, i| triple(s, &v[i]))?;
        }
    }
    c.finish()
}

fn parse(bytes: &[u8], path: &Path) -> Result<(MeshData, VtkExtras), IoError> {
    let bytes = super::text::without_bom(bytes);
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(IoError::Empty {
            path: path.to_path_buf(),
        });
    }
    let mut t = Tokens::new(bytes, path);
    let head = t.rest_of_line();
    if !head.starts_with(b"# vtk DataFile") {
        return Err(t.err_at(
            1,
            "expected `# vtk DataFile Version ...` on the first line".into(),
        ));
    }
    let _title = t.rest_of_line();
    let (kind, line) = t.word("ASCII or BINARY")?;
    let binary = kind.eq_ignore_ascii_case(b"BINARY");
    if !binary && !kind.eq_ignore_ascii_case(b"ASCII") {
        return Err(t.err_at(
            line,
            format!("expected ASCII or BINARY, found `{}`", lossy(kind)),
        ));
    }
    t.expect(b"DATASET")?;
    let (ds, line) = t.word("dataset type")?;
    if ds != b"UNSTRUCTURED_GRID" {
        return Err(IoError::Unsupported {
            path: path.to_path_buf(),
            what: format!(
                "dataset {} on line {line} (only UNSTRUCTURED_GRID)",
                lossy(ds)
            ),
        });
    }
    let mut mesh = MeshData::default();
    let mut extras = VtkExtras::default();
    let mut cells: Vec<Vec<u32>> = Vec::new();
    let mut cell_lines: Vec<usize> = Vec::new();
    let mut types: Option<Vec<(u64, usize)>> = None;
    let mut have_points = false;
    // Which attribute section we are in: (is_point_data, count).
    let mut section: Option<(bool, u64)> = None;
    while let Some((kw, line)) = t.next() {
        match kw {
            b"POINTS" => {
                let n = t.count("number of points", if binary { 12 } else { 6 })?;
                let (ty, _) = t.word("point data type")?;
                if binary {
                    let v = binary_values(&mut t, n.saturating_mul(3), ty, "POINTS", line)?;
                    for (i, c) in v.chunks_exact(3).enumerate() {
                        if !c.iter().all(|x| x.is_finite()) {
                            return Err(IoError::NonFinite {
                                path: path.to_path_buf(),
                                vertex: i,
                                line: None,
                            });
                        }
                        mesh.positions.push([c[0], c[1], c[2]]);
                    }
                    have_points = true;
                    continue;
                }
                mesh.positions.reserve(n as usize);
                for i in 0..n as usize {
                    let mut p = [0.0; 3];
                    let mut l = line;
                    for c in &mut p {
                        (*c, l) = t.f64("point coordinate")?;
                    }
                    if !p.iter().all(|c| c.is_finite()) {
                        return Err(IoError::NonFinite {
                            path: path.to_path_buf(),
                            vertex: i,
                            line: Some(l),
                        });
                    }
                    mesh.positions.push(p);
                }
                have_points = true;
            }
            b"CELLS" => {
                let n = t.count("number of cells", 2)?;
                let size = t.u64("cell list size")?;
                let save = (t.pos, t.line);
                if t.next().map(|(w, _)| w) == Some(b"OFFSETS") {
                    if binary {
                        read_cells_51_binary(&mut t, n, size, mesh.positions.len(), &mut cells)?;
                        cell_lines.resize(cells.len(), line);
                    } else {
                        read_cells_51(
                            &mut t,
                            n,
                            mesh.positions.len(),
                            &mut cells,
                            &mut cell_lines,
                        )?;
                    }
                } else if binary {
                    (t.pos, t.line) = save;
                    let v = binary_values(&mut t, size, b"int", "CELLS", line)?;
                    let mut rest = v.as_slice();
                    for _ in 0..n {
                        let bad = || t.err_at(line, "CELLS list shorter than its cells".into());
                        let (&k, tail) = rest.split_first().ok_or_else(bad)?;
                        if !(0.0..=64.0).contains(&k) || tail.len() < k as usize {
                            return Err(t.err_at(line, format!("cell of {k} points")));
                        }
                        let (c, tail) = tail.split_at(k as usize);
                        cells.push(point_indices(&t, c, mesh.positions.len(), line)?);
                        cell_lines.push(line);
                        rest = tail;
                    }
                } else {
                    (t.pos, t.line) = save;
                    for _ in 0..n {
                        let (k, l) = t.parse::<u64>("cell size")?;
                        if k > 64 {
                            return Err(t.err_at(l, format!("cell of {k} points")));
                        }
                        let mut c = Vec::with_capacity(k as usize);
                        for _ in 0..k {
                            c.push(point_index(&mut t, mesh.positions.len())?);
                        }
                        cells.push(c);
                        cell_lines.push(l);
                    }
                }
            }
            b"CELL_TYPES" => {
                let n = t.count("number of cell types", if binary { 4 } else { 2 })?;
                if binary {
                    let v = binary_values(&mut t, n, b"int", "CELL_TYPES", line)?;
                    types = Some(v.iter().map(|&x| (x.max(0.0) as u64, line)).collect());
                    continue;
                }
                let mut v = Vec::with_capacity(n as usize);
                for _ in 0..n {
                    v.push(t.parse::<u64>("cell type")?);
                }
                types = Some(v);
            }
            b"CELL_DATA" => section = Some((false, t.count("number of cell values", 2)?)),
            b"POINT_DATA" => section = Some((true, t.count("number of point values", 2)?)),
            b"SCALARS" | b"VECTORS" | b"NORMALS" | b"FIELD" => {
                let Some((points, n)) = section else {
                    return Err(
                        t.err_at(line, format!("{} outside CELL_DATA/POINT_DATA", lossy(kw)))
                    );
                };
                read_attribute(&mut t, kw, points, n, binary, &mut extras)?;
            }
            // Array metadata (component names, ranges), as VTK 9 writes
            // after an array: up to the next blank line.
            b"METADATA" => skip_metadata(&mut t),
            w => return Err(t.err_at(line, format!("unexpected keyword `{}`", lossy(w)))),
        }
    }
    if !have_points {
        return Err(IoError::Missing {
            path: path.to_path_buf(),
            what: "POINTS".into(),
        });
    }
    let types = types.ok_or_else(|| IoError::Missing {
        path: path.to_path_buf(),
        what: "CELL_TYPES".into(),
    })?;
    if types.len() != cells.len() {
        return Err(IoError::Format {
            path: path.to_path_buf(),
            msg: format!("{} cells but {} cell types", cells.len(), types.len()),
        });
    }
    // Cell arrays are per cell; keep the values of the triangles only.
    let mut keep = Vec::with_capacity(cells.len());
    for (i, (c, &(ty, tl))) in cells.iter().zip(&types).enumerate() {
        let bad = |what: &str| IoError::Parse {
            path: path.to_path_buf(),
            line: tl,
            msg: format!(
                "cell {i} (defined on line {}): {what}",
                cell_lines.get(i).copied().unwrap_or(0)
            ),
        };
        match (ty, c.as_slice()) {
            (5, &[a, b, d]) => {
                mesh.triangles.push([a, b, d]);
                keep.push(true);
            }
            (3, &[a, b]) => {
                mesh.lines.push([a, b]);
                mesh.line_tags.push(0);
                keep.push(false);
            }
            (1, _) => keep.push(false),
            (5, _) | (3, _) => return Err(bad(&format!("type {ty} with {} points", c.len()))),
            (ty, _) => {
                return Err(IoError::Unsupported {
                    path: path.to_path_buf(),
                    what: format!(
                        "cell {i} has VTK type {ty} (only triangles 5, lines 3, vertices 1)"
                    ),
                })
            }
        }
    }
    let ncells = cells.len();
    for (_, v) in &mut extras.cell_scalars {
        if v.len() == ncells {
            let mut k = keep.iter();
            v.retain(|_| k.next().copied().unwrap_or(false));
        }
    }
    mesh.triangle_tags = match extras.cell_scalar("tag") {
        Some(v) if v.len() == mesh.triangles.len() => {
            v.iter().map(|&x| x.max(0.0) as u32).collect()
        }
        _ => vec![0; mesh.triangles.len()],
    };
    Ok((require_triangles(mesh, path)?, extras))
}

fn point_index(t: &mut Tokens<'_>, n: usize) -> Result<u32, IoError> {
    let (i, line) = t.parse::<i64>("point index")?;
    u32::try_from(i)
        .ok()
        .filter(|&k| (k as usize) < n)
        .ok_or_else(|| IoError::IndexOutOfRange {
            path: t.path.to_path_buf(),
            element: format!("cell on line {line}"),
            index: i,
            count: n,
        })
}

fn read_cells_51(
    t: &mut Tokens<'_>,
    n_offsets: u64,
    n_points: usize,
    cells: &mut Vec<Vec<u32>>,
    cell_lines: &mut Vec<usize>,
) -> Result<(), IoError> {
    t.word("offsets type")?;
    let mut offsets = Vec::new();
    for _ in 0..n_offsets {
        offsets.push(t.parse::<u64>("offset")?);
    }
    t.expect(b"CONNECTIVITY")?;
    t.word("connectivity type")?;
    let points = t.remaining(); // bounds the loop below; indices are checked later
    let mut prev = 0u64;
    for &(o, l) in offsets.iter().skip(1) {
        if o < prev || o - prev > 64 || o > points {
            return Err(t.err_at(l, format!("invalid offset {o}")));
        }
        let mut c = Vec::with_capacity((o - prev) as usize);
        for _ in prev..o {
            c.push(point_index(t, n_points)?);
        }
        cells.push(c);
        cell_lines.push(l);
        prev = o;
    }
    Ok(())
}

fn read_attribute(
    t: &mut Tokens<'_>,
    kw: &[u8],
    points: bool,
    n: u64,
    binary: bool,
    extras: &mut VtkExtras,
) -> Result<(), IoError> {
    let mut keep = |name: String, comps: u64, vals: Vec<f64>| match (points, comps) {
        (true, 3) => extras.point_vectors.push((
            name,
            vals.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        )),
        (true, 1) => extras.point_scalars.push((name, vals)),
        (false, 1) => extras.cell_scalars.push((name, vals)),
        // Other shapes are read (to stay in sync) but not kept.
        _ => {}
    };
    let values = |t: &mut Tokens<'_>, total: u64, ty: &[u8], name: &str| {
        if binary {
            let line = t.line;
            binary_values(t, total, ty, name, line)
        } else {
            ascii_values(t, total, name)
        }
    };
    match kw {
        b"SCALARS" => {
            let name = lossy(t.word("array name")?.0);
            let (ty, _) = t.word("array type")?;
            // Optional component count, then an optional LOOKUP_TABLE line
            // (always there before binary data, which a token peek would
            // misread).
            let mut comps = 1;
            let header_line = t.line;
            let save = (t.pos, t.line);
            match t.next() {
                Some((w, _)) if w == b"LOOKUP_TABLE" => {
                    t.word("lookup table name")?;
                }
                Some((w, l)) if l == header_line || !binary => {
                    comps = std::str::from_utf8(w)
                        .ok()
                        .and_then(|s| s.parse::<u64>().ok())
                        .filter(|c| (1..=4).contains(c))
                        .ok_or_else(|| {
                            t.err_at(l, format!("invalid component count `{}`", lossy(w)))
                        })?;
                    let save2 = (t.pos, t.line);
                    if t.next().map(|(w, _)| w) == Some(b"LOOKUP_TABLE") {
                        t.word("lookup table name")?;
                    } else {
                        (t.pos, t.line) = save2;
                    }
                }
                _ => (t.pos, t.line) = save,
            }
            let vals = values(t, n.saturating_mul(comps), ty, &name)?;
            keep(name, comps, vals);
            Ok(())
        }
        b"VECTORS" | b"NORMALS" => {
            let name = lossy(t.word("array name")?.0);
            let (ty, _) = t.word("array type")?;
            let vals = values(t, n.saturating_mul(3), ty, &name)?;
            keep(name, 3, vals);
            Ok(())
        }
        _ => {
            t.word("field name")?;
            let k = t.count("number of field arrays", 8)?;
            for _ in 0..k {
                let name = lossy(t.word("array name")?.0);
                let comps = t.u64("number of components")?;
                let tuples = t.u64("number of tuples")?;
                let (ty, _) = t.word("array type")?;
                let vals = values(t, tuples.saturating_mul(comps), ty, &name)?;
                // An array not attached to every point or cell is read past.
                if tuples == n && (1..=9).contains(&comps) {
                    keep(name, comps, vals);
                }
                // VTK 9 may follow an array with its metadata.
                let save = (t.pos, t.line);
                if t.next().map(|(w, _)| w) == Some(b"METADATA") {
                    skip_metadata(t);
                } else {
                    (t.pos, t.line) = save;
                }
            }
            Ok(())
        }
    }
}

/// `total` numbers in text.
fn ascii_values(t: &mut Tokens<'_>, total: u64, name: &str) -> Result<Vec<f64>, IoError> {
    if total > t.remaining() / 2 {
        return Err(IoError::CountTooLarge {
            path: t.path.to_path_buf(),
            what: format!("array {name} (line {})", t.line),
            declared: total,
            possible: t.remaining() / 2,
        });
    }
    let mut vals = Vec::with_capacity(total as usize);
    for _ in 0..total {
        vals.push(t.f64("array value")?.0);
    }
    Ok(vals)
}

/// `total` big-endian numbers of the VTK type `ty`, starting after the
/// header line that declared them (`line`, named with `what` in errors).
fn binary_values(
    t: &mut Tokens<'_>,
    total: u64,
    ty: &[u8],
    what: &str,
    line: usize,
) -> Result<Vec<f64>, IoError> {
    let lower = ty.to_ascii_lowercase();
    let (size, float) = match lower.as_slice() {
        b"bit" => {
            return Err(IoError::Unsupported {
                path: t.path.to_path_buf(),
                what: format!("bit arrays ({what}, line {line})"),
            })
        }
        b"char" | b"unsigned_char" | b"vtktypeint8" | b"vtktypeuint8" => (1, false),
        b"short" | b"unsigned_short" | b"vtktypeint16" | b"vtktypeuint16" => (2, false),
        b"int" | b"unsigned_int" | b"vtktypeint32" | b"vtktypeuint32" => (4, false),
        b"long" | b"unsigned_long" | b"vtktypeint64" | b"vtktypeuint64" | b"vtkidtype" => {
            (8, false)
        }
        b"float" | b"vtktypefloat32" => (4, true),
        b"double" | b"vtktypefloat64" => (8, true),
        other => {
            return Err(t.err_at(
                line,
                format!("unknown data type `{}` for {what}", lossy(other)),
            ))
        }
    };
    let signed = !lower.starts_with(b"unsigned") && !lower.starts_with(b"vtktypeuint");
    // The data starts after the header line's end.
    t.rest_of_line();
    let possible = t.remaining() / size as u64;
    if total > possible {
        return Err(IoError::CountTooLarge {
            path: t.path.to_path_buf(),
            what: format!("binary {what} (line {line})"),
            declared: total,
            possible,
        });
    }
    let bytes = &t.s[t.pos..t.pos + total as usize * size];
    t.pos += bytes.len();
    Ok(bytes
        .chunks_exact(size)
        .map(|b| match (size, float, signed) {
            (4, true, _) => f32::from_be_bytes([b[0], b[1], b[2], b[3]]) as f64,
            (8, true, _) => f64::from_be_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]),
            (1, _, true) => b[0] as i8 as f64,
            (1, _, false) => b[0] as f64,
            (2, _, true) => i16::from_be_bytes([b[0], b[1]]) as f64,
            (2, _, false) => u16::from_be_bytes([b[0], b[1]]) as f64,
            (4, _, true) => i32::from_be_bytes([b[0], b[1], b[2], b[3]]) as f64,
            (4, _, false) => u32::from_be_bytes([b[0], b[1], b[2], b[3]]) as f64,
            (_, _, true) => {
                i64::from_be_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]) as f64
            }
            _ => u64::from_be_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]) as f64,
        })
        .collect())
}

/// Point indices given as numbers, each checked against `n` points.
fn point_indices(t: &Tokens<'_>, c: &[f64], n: usize, line: usize) -> Result<Vec<u32>, IoError> {
    c.iter()
        .map(|&x| {
            Some(x)
                .filter(|x| x.fract() == 0.0 && *x >= 0.0 && *x < n as f64)
                .map(|x| x as u32)
                .ok_or_else(|| IoError::IndexOutOfRange {
                    path: t.path.to_path_buf(),
                    element: format!("binary cell list (line {line})"),
                    index: if x.is_finite() { x as i64 } else { i64::MAX },
                    count: n,
                })
        })
        .collect()
}

/// The 5.1 layout in binary: `OFFSETS type` (n values), `CONNECTIVITY
/// type` (`size` values).
fn read_cells_51_binary(
    t: &mut Tokens<'_>,
    n_offsets: u64,
    size: u64,
    n_points: usize,
    cells: &mut Vec<Vec<u32>>,
) -> Result<(), IoError> {
    let (ty, line) = t.word("offsets type")?;
    let offsets = binary_values(t, n_offsets, ty, "OFFSETS", line)?;
    t.expect(b"CONNECTIVITY")?;
    let (ty, line) = t.word("connectivity type")?;
    let conn = binary_values(t, size, ty, "CONNECTIVITY", line)?;
    let mut prev = 0usize;
    for &o in offsets.iter().skip(1) {
        if !(o >= prev as f64 && o - prev as f64 <= 64.0 && o <= conn.len() as f64) {
            return Err(t.err_at(line, format!("invalid offset {o}")));
        }
        let o = o as usize;
        cells.push(point_indices(t, &conn[prev..o], n_points, line)?);
        prev = o;
    }
    Ok(())
}

/// Skips a `METADATA` block: lines up to the next blank one (or the end).
fn skip_metadata(t: &mut Tokens<'_>) {
    t.rest_of_line();
    while t.remaining() > 0 {
        if t.rest_of_line().iter().all(u8::is_ascii_whitespace) {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> MeshData {
        MeshData {
            positions: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.1, 0.3, 0.0],
            ],
            triangles: vec![[0, 1, 2], [0, 3, 2]],
            triangle_tags: vec![4, 7],
            ..MeshData::default()
        }
    }

    fn data(name: &str) -> (MeshData, VtkExtras) {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
        read_vtk(&dir.join(name)).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn binary_files_of_another_writer_read_as_its_text() {
        // Written by meshio from one mesh: binary in the 5.1 layout
        // (OFFSETS/CONNECTIVITY, 64-bit) and the classic one, and text.
        let (text, tx) = data("meshio_ascii51.vtk");
        assert_eq!((text.triangles.len(), text.lines.len()), (116, 36));
        for name in ["meshio_binary51.vtk", "meshio_binary42.vtk"] {
            let (m, x) = data(name);
            assert_eq!(m.positions, text.positions, "{name}");
            assert_eq!(m.triangles, text.triangles, "{name}");
            assert_eq!(m.lines, text.lines, "{name}");
            assert_eq!(m.triangle_tags, text.triangle_tags, "{name}");
            assert!(m.triangle_tags.contains(&6));
            assert_eq!(x.point_vectors, tx.point_vectors, "{name}");
            // "temp" is single precision: its text is the shortest decimal.
            let (a, b) = (&x.point_scalars[0], &tx.point_scalars[0]);
            assert_eq!((a.0.as_str(), a.1.len()), (b.0.as_str(), 76));
            for (u, v) in a.1.iter().zip(&b.1) {
                assert_eq!(*u as f32, *v as f32, "{name}");
            }
        }
    }

    #[test]
    fn metadata_blocks_are_skipped_and_bad_binary_is_named() {
        let text = "# vtk DataFile Version 5.1\nt\nASCII\nDATASET UNSTRUCTURED_GRID\n\
            POINTS 3 double\n0 0 0 1 0 0 0 1 0\nMETADATA\nINFORMATION 1\n\
            NAME L2_NORM_RANGE LOCATION vtkDataArray\nDATA 2 0 1\n\n\
            CELLS 2 3\nOFFSETS vtktypeint64\n0 3\nCONNECTIVITY vtktypeint64\n0 1 2\n\
            CELL_TYPES 1\n5\nPOINT_DATA 3\nSCALARS u double\nLOOKUP_TABLE default\n1 2 3\n\
            METADATA\nCOMPONENT_NAMES\nu\n\n";
        let (m, x) = read_vtk_bytes(text.as_bytes(), "meta.vtk").unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
        assert_eq!(x.point_scalars[0].1, vec![1.0, 2.0, 3.0]);
        // A binary block shorter than declared, and a cell list naming a
        // point that is not there.
        let mut bin =
            b"# vtk DataFile Version 4.2\nt\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 3 float\n"
                .to_vec();
        for c in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
            bin.extend_from_slice(&c.to_be_bytes());
        }
        bin.extend_from_slice(b"\nCELLS 1 4\n");
        let short = bin.clone();
        let e = read_vtk_bytes(&short, "short.vtk").unwrap_err();
        assert!(matches!(e, IoError::CountTooLarge { .. }), "{e}");
        for v in [3i32, 0, 1, 7] {
            bin.extend_from_slice(&v.to_be_bytes());
        }
        bin.extend_from_slice(b"\nCELL_TYPES 1\n");
        bin.extend_from_slice(&5i32.to_be_bytes());
        let e = read_vtk_bytes(&bin, "far.vtk").unwrap_err();
        assert!(
            matches!(
                e,
                IoError::IndexOutOfRange {
                    index: 7,
                    count: 3,
                    ..
                }
            ),
            "{e}"
        );
        let n = bin.len();
        bin[n - 22..n - 18].copy_from_slice(&2i32.to_be_bytes());
        let (m, _) = read_vtk_bytes(&bin, "ok.vtk").unwrap();
        assert_eq!(
            (m.triangles, m.positions[1]),
            (vec![[0, 1, 2]], [1.0, 0.0, 0.0])
        );
    }

    #[test]
    fn quality_and_extras_round_trip() {
        let m = square();
        let extras = VtkExtras {
            point_vectors: vec![(
                "displacement".into(),
                vec![
                    [0.1, -0.2, 0.0],
                    [1e-300, 0.0, 0.0],
                    [0.0; 3],
                    [1.0 / 3.0, 0.0, 0.0],
                ],
            )],
            point_scalars: vec![("vertex_tag".into(), vec![1.0, 0.0, 2.0, 0.0])],
            ..VtkExtras::default()
        };
        let text = vtk_to_string(&m, &extras, true);
        let (back, x) = read_vtk_bytes(text.as_bytes(), "t.vtk").unwrap();
        assert_eq!(back.positions, m.positions);
        assert_eq!(back.triangles, m.triangles);
        assert_eq!(back.triangle_tags, m.triangle_tags);
        // The second triangle (0, 3, 2) is clockwise: inverted.
        assert_eq!(x.cell_scalar("inverted"), Some(&[0.0, 1.0][..]));
        let q = x.cell_scalar("imr").unwrap();
        assert!(q[0] > 1.0 && q[0] < 2.0);
        assert_eq!(
            x.point_vector("displacement"),
            Some(extras.point_vectors[0].1.as_slice())
        );
        assert_eq!(x.point_scalars, extras.point_scalars);
    }

    /// A mesh with more cells than one window of parallel pieces: the text
    /// is the same on one and two threads, and reads back as written, in
    /// order, with one line per number group.
    #[test]
    fn large_meshes_are_formatted_in_order_on_any_thread_count() {
        let w = 381usize;
        let id = |i: usize, j: usize| (j * w + i) as u32;
        let mut m = MeshData::default();
        for j in 0..w {
            for i in 0..w {
                m.positions
                    .push([i as f64 / 3.0, j as f64 * 0.1 + (i % 7) as f64 * 1e-3, 0.0]);
            }
        }
        for j in 0..w - 1 {
            for i in 0..w - 1 {
                m.triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                m.triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        m.triangle_tags = (0..m.triangles.len() as u32).map(|t| t % 5).collect();
        assert!(m.triangles.len() > PIECE * WINDOW);
        let extras = VtkExtras {
            point_vectors: vec![(
                "velocity".into(),
                m.positions.iter().map(|p| [p[1], -p[0], 0.0]).collect(),
            )],
            point_scalars: vec![(
                "h".into(),
                (0..m.positions.len()).map(|v| v as f64 * 0.5).collect(),
            )],
            ..VtkExtras::default()
        };
        let on = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| vtk_to_string(&m, &extras, true))
        };
        let text = on(2);
        assert!(text == on(1), "the text differs between 1 and 2 threads");
        // 18 header lines; per point its position, `h` and velocity; per
        // cell its connectivity, type, tag, IMR and inverted flag.
        let lines = 18 + 3 * m.positions.len() + 5 * m.triangles.len();
        assert_eq!(text.lines().count(), lines);
        let (back, x) = read_vtk_bytes(text.as_bytes(), "t.vtk").unwrap();
        assert_eq!(back.positions, m.positions);
        assert_eq!(back.triangles, m.triangles);
        assert_eq!(back.triangle_tags, m.triangle_tags);
        assert_eq!(x.point_scalars, extras.point_scalars);
        assert_eq!(
            x.point_vector("velocity"),
            Some(extras.point_vectors[0].1.as_slice())
        );
        let inverted = x.cell_scalar("inverted").unwrap();
        assert!(inverted.iter().all(|&v| v == 0.0));
    }

    #[test]
    fn mismatched_extras_are_refused() {
        let m = square();
        let extras = VtkExtras {
            cell_scalars: vec![("x".into(), vec![1.0])],
            ..VtkExtras::default()
        };
        let p = std::env::temp_dir().join(format!("halfmesh-vtk-{}.vtk", std::process::id()));
        let e = write_vtk(&p, &m, &extras, &[]).unwrap_err();
        assert!(matches!(e, IoError::Invalid { .. }));
        assert!(!p.exists());
    }

    #[test]
    fn bad_index_names_the_line() {
        let text = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 3 double\n0 0 0\n1 0 0\n0 1 0\nCELLS 1 4\n3 0 1 3\nCELL_TYPES 1\n5\n";
        match read_vtk_bytes(text.as_bytes(), "b.vtk") {
            Err(IoError::IndexOutOfRange {
                element,
                index: 3,
                count: 3,
                ..
            }) => {
                assert_eq!(element, "cell on line 10")
            }
            other => panic!("{other:?}"),
        }
    }
}
