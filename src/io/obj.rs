//! Wavefront OBJ: positions, faces, polylines and groups.
//!
//! The reader is the project's own rather than `tobj`: `tobj` renumbers vertices per
//! object/group (so a vertex shared by two groups becomes two vertices and the mesh falls
//! apart at group borders), stores f32 unless its `use_f64` feature is on (so the
//! 17-digit bench coordinates would not round-trip), and reports no line numbers. Read: `v x y z [w]` (w and vertex
//! colours ignored), `f` with `i`, `i/t`, `i//n`, `i/t/n` corners and 1-based or negative
//! (relative) indices, `l` polylines (as [`MeshData::lines`]), and `g`/`o` names as the
//! tags of the faces and of the lines that follow (per dimension 1, 2, ... in order of
//! first use, each named in [`MeshData::groups`]; faces and lines before any name, or
//! after a bare `g`, get tag 0), so boundary groups travel through OBJ as through MSH.
//! Polygons are fanned when strictly convex in their best-fit plane and ear-clipped
//! otherwise (see `triangulate`); the other statements of the specification (`vt`, `vn`,
//! `usemtl`, `s`, free-form geometry, ...) are ignored. Index 0, an out-of-range index, a
//! NaN or infinite coordinate, a malformed statement or one the specification does not
//! have (so a text file or a Git LFS pointer saved as `.obj` is refused) is an error
//! naming the line; a file without a triangle is [`IoError::Empty`].
//!
//! The writer uses the shortest representation that reads back to the same f64.

use super::text::{fmt_point, lossy};
use super::triangulate::triangulate;
use super::{read_bytes, require_triangles, Group, IoError, MeshData};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

/// Reads an OBJ file.
pub fn read_obj(path: &Path) -> Result<MeshData, IoError> {
    let bytes = read_bytes(path)?;
    parse(&bytes, path)
}

/// Parses OBJ from memory; `name` is used in error messages.
pub fn read_obj_bytes(bytes: &[u8], name: &str) -> Result<MeshData, IoError> {
    parse(bytes, Path::new(name))
}

/// The statements of the OBJ specification (Wavefront's Appendix B1, with its
/// superseded ones) that the reader knows and skips: texture and normal data,
/// materials, smoothing, points, free-form geometry and display attributes.
const UNUSED_STATEMENTS: &[&str] = &[
    "vt",
    "vn",
    "vp",
    "p",
    "s",
    "mg",
    "usemtl",
    "mtllib",
    "usemap",
    "maplib",
    "cstype",
    "deg",
    "bmat",
    "step",
    "curv",
    "curv2",
    "surf",
    "parm",
    "trim",
    "hole",
    "scrv",
    "sp",
    "end",
    "con",
    "bevel",
    "c_interp",
    "d_interp",
    "lod",
    "shadow_obj",
    "trace_obj",
    "ctech",
    "stech",
    "call",
    "csh",
    "bsp",
    "bzp",
    "cdc",
    "cdp",
    "res",
];

/// A face or polyline waiting for the final vertex count (OBJ allows forward
/// references); its corners are `pool[start..start + len]`.
struct Pending {
    line: usize,
    start: usize,
    len: usize,
    tag: u32,
}

fn parse(bytes: &[u8], path: &Path) -> Result<MeshData, IoError> {
    let bytes = super::text::without_bom(bytes);
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(IoError::Empty {
            path: path.to_path_buf(),
        });
    }
    let ends_with_newline = bytes.last() == Some(&b'\n');
    let n_lines = bytes.split(|&b| b == b'\n').count();
    let err = |line: usize, msg: String| {
        // A malformed last line without its newline is most likely a cut-off file.
        if line == n_lines && !ends_with_newline {
            IoError::Truncated {
                path: path.to_path_buf(),
                what: format!("line {line}: {msg}"),
            }
        } else {
            IoError::Parse {
                path: path.to_path_buf(),
                line,
                msg,
            }
        }
    };
    let mut mesh = MeshData::default();
    let mut pool: Vec<i64> = Vec::new();
    let mut faces: Vec<Pending> = Vec::new();
    let mut polylines: Vec<Pending> = Vec::new();
    // The current `g`/`o` name, and its tag per dimension (faces 2, lines
    // 1), given at the name's first face or line.
    let mut names: [HashMap<String, u32>; 2] = [HashMap::new(), HashMap::new()];
    let mut current: Option<String> = None;
    let mut tags: [Option<u32>; 2] = [Some(0), Some(0)];
    for (k, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = k + 1;
        let text = std::str::from_utf8(raw)
            .map_err(|_| err(line, "not UTF-8 text (is this a binary file?)".into()))?;
        if text.contains('\0') {
            return Err(err(line, "NUL byte (is this a binary file?)".into()));
        }
        let text = text.split('#').next().unwrap_or("");
        let mut it = text.split_whitespace();
        let Some(kw) = it.next() else { continue };
        match kw {
            "v" => {
                let mut p = [0.0f64; 3];
                for c in &mut p {
                    let w = it
                        .next()
                        .ok_or_else(|| err(line, "a vertex needs x, y and z".into()))?;
                    *c = w
                        .parse()
                        .map_err(|_| err(line, format!("invalid coordinate `{w}`")))?;
                }
                if !p.iter().all(|c| c.is_finite()) {
                    return Err(IoError::NonFinite {
                        path: path.to_path_buf(),
                        vertex: mesh.positions.len(),
                        line: Some(line),
                    });
                }
                mesh.positions.push(p);
            }
            "f" | "l" => {
                let n = mesh.positions.len() as i64;
                let start = pool.len();
                for w in it {
                    let first = w.split('/').next().unwrap_or("");
                    let i: i64 = first
                        .parse()
                        .map_err(|_| err(line, format!("invalid vertex reference `{w}`")))?;
                    // Negative indices count back from the last vertex defined so far.
                    let abs = if i < 0 { n + i + 1 } else { i };
                    if abs <= 0 {
                        return Err(IoError::IndexOutOfRange {
                            path: path.to_path_buf(),
                            element: format!(
                                "{} on line {line}",
                                if kw == "f" { "face" } else { "line" }
                            ),
                            index: i,
                            count: n as usize,
                        });
                    }
                    pool.push(abs);
                }
                let len = pool.len() - start;
                let d = usize::from(kw == "f");
                let tag = *tags[d].get_or_insert_with(|| {
                    let name = current.clone().unwrap_or_default();
                    let next = names[d].len() as u32 + 1;
                    *names[d].entry(name.clone()).or_insert_with(|| {
                        mesh.groups.push(Group {
                            dim: d as u8 + 1,
                            tag: next,
                            name,
                        });
                        next
                    })
                });
                let item = Pending {
                    line,
                    start,
                    len,
                    tag,
                };
                if kw == "f" {
                    if len < 3 {
                        return Err(err(
                            line,
                            format!("a face needs at least 3 vertices, found {len}"),
                        ));
                    }
                    faces.push(item);
                } else {
                    if len < 2 {
                        return Err(err(line, "a line needs at least 2 vertices".into()));
                    }
                    polylines.push(item);
                }
            }
            "g" | "o" => {
                let name = it.collect::<Vec<_>>().join(" ");
                if name.is_empty() {
                    current = None;
                    tags = [Some(0), Some(0)];
                } else {
                    current = Some(name);
                    tags = [None, None];
                }
            }
            w if UNUSED_STATEMENTS.contains(&w) => {}
            w => {
                // Not `err`: an unknown first word is no sign of a cut-off file.
                let lfs = if k == 0 && w == "version" && text.contains("git-lfs") {
                    " (a Git LFS pointer, not the mesh: fetch it with `git lfs pull`)"
                } else {
                    ""
                };
                return Err(IoError::Parse {
                    path: path.to_path_buf(),
                    line,
                    msg: format!("unknown statement \"{}\"{lfs}", lossy(w.as_bytes())),
                });
            }
        }
    }
    let n = mesh.positions.len();
    let index = |line: usize, what: &str, i: i64| -> Result<u32, IoError> {
        if i as u64 > n as u64 {
            return Err(IoError::IndexOutOfRange {
                path: path.to_path_buf(),
                element: format!("{what} on line {line}"),
                index: i,
                count: n,
            });
        }
        Ok((i - 1) as u32)
    };
    let corners = |p: &Pending| pool.get(p.start..p.start + p.len).unwrap_or_default();
    mesh.triangles.reserve(faces.len());
    mesh.triangle_tags.reserve(faces.len());
    for f in &faces {
        if let &[a, b, c] = corners(f) {
            let t = [
                index(f.line, "face", a)?,
                index(f.line, "face", b)?,
                index(f.line, "face", c)?,
            ];
            mesh.triangles.push(t);
            mesh.triangle_tags.push(f.tag);
            continue;
        }
        let v = corners(f)
            .iter()
            .map(|&i| index(f.line, "face", i))
            .collect::<Result<Vec<u32>, _>>()?;
        let pts: Vec<[f64; 3]> = v.iter().map(|&k| mesh.positions[k as usize]).collect();
        let tris = triangulate(&pts)
            .map_err(|m| err(f.line, format!("face of {} vertices: {m}", v.len())))?;
        for t in tris {
            mesh.triangles.push(t.map(|k| v[k]));
            mesh.triangle_tags.push(f.tag);
        }
    }
    for l in &polylines {
        let v = corners(l)
            .iter()
            .map(|&i| index(l.line, "line", i))
            .collect::<Result<Vec<u32>, _>>()?;
        for w in v.windows(2) {
            mesh.lines.push([w[0], w[1]]);
            mesh.line_tags.push(l.tag);
        }
    }
    require_triangles(mesh, path)
}

/// `t`, then zeros for ever (tags missing at the end are 0).
fn padded(t: &[u32]) -> impl Iterator<Item = u32> + '_ {
    t.iter().copied().chain(std::iter::repeat(0))
}

/// The OBJ text of `mesh`: vertices, then faces, then lines as `l a b`, with a
/// `g NAME` line whenever the group changes (the face or line tag's name; a bare `g`
/// for tag 0, `g tagN` for an unnamed tag), so both dimensions' groups read back.
pub fn obj_to_string(mesh: &MeshData) -> String {
    let mut s = String::with_capacity(32 + mesh.positions.len() * 48 + mesh.triangles.len() * 24);
    s.push_str("# halfmesh\n");
    for p in &mesh.positions {
        s.push_str("v ");
        fmt_point(&mut s, p);
    }
    // The group in force (`None` before any name and after a bare `g`).
    let mut active: Option<String> = None;
    let mut switch = |s: &mut String, dim: u8, tag: u32| {
        let want = match (tag, mesh.group_name(dim, tag)) {
            (0, _) => None,
            (_, Some(name)) => Some(name.to_owned()),
            (t, None) => Some(format!("tag{t}")),
        };
        if want != active {
            match &want {
                None => s.push_str("g\n"),
                Some(name) => {
                    let _ = writeln!(s, "g {name}");
                }
            }
            active = want;
        }
    };
    for (t, tag) in mesh.triangles.iter().zip(padded(&mesh.triangle_tags)) {
        switch(&mut s, 2, tag);
        let _ = writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    for (l, tag) in mesh.lines.iter().zip(padded(&mesh.line_tags)) {
        switch(&mut s, 1, tag);
        let _ = writeln!(s, "l {} {}", l[0] + 1, l[1] + 1);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_groups_are_read_and_written_apart_from_face_groups() {
        // A name applies to what follows it, faces and lines each getting
        // their own tags; lines before any name or after a bare `g` get 0.
        let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nl 1 2\ng domain\nf 1 2 3\nf 1 3 4\n\
                    g wall\nl 2 3 4\ng\nl 4 1\ng domain\nl 1 3\n";
        let m = read_obj_bytes(text.as_bytes(), "t.obj").unwrap();
        assert_eq!(m.triangle_tags, [1, 1]);
        assert_eq!(m.lines, [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]]);
        assert_eq!(m.line_tags, [0, 1, 1, 0, 2]);
        assert_eq!(m.group_name(2, 1), Some("domain"));
        assert_eq!(m.group_name(1, 1), Some("wall"));
        assert_eq!(m.group_name(1, 2), Some("domain"));
        assert_eq!(m.groups.len(), 3, "{:?}", m.groups);
        // Written and read again: the same tags and names.
        let back = read_obj_bytes(obj_to_string(&m).as_bytes(), "u.obj").unwrap();
        assert_eq!(back.triangle_tags, m.triangle_tags);
        assert_eq!(back.lines, m.lines);
        assert_eq!(back.line_tags, m.line_tags);
        for (dim, tag) in [(2, 1), (1, 1), (1, 2)] {
            assert_eq!(back.group_name(dim, tag), m.group_name(dim, tag));
        }
    }

    #[test]
    fn groups_negative_indices_and_polygons() {
        let text = "# t\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0.5 0\n\
                    f 1//1 2//1 3//1\ng left\nf -5 -3 -2\no right\nf 2/1 5/2 3/3\n\
                    g left\nf 1 2 5 3 4\n";
        let m = read_obj_bytes(text.as_bytes(), "t.obj").unwrap();
        assert_eq!(m.positions.len(), 5);
        assert_eq!(&m.triangles[..3], &[[0, 1, 2], [0, 2, 3], [1, 4, 2]]);
        assert_eq!(&m.triangle_tags[..3], &[0, 1, 2]);
        // The pentagon (1 2 5 3 4) is convex: fanned into three triangles of group left.
        assert_eq!(&m.triangles[3..], &[[0, 1, 4], [0, 4, 2], [0, 2, 3]]);
        assert_eq!(&m.triangle_tags[3..], &[1, 1, 1]);
        assert_eq!(m.group_name(2, 1), Some("left"));
        assert_eq!(m.group_name(2, 2), Some("right"));
    }

    #[test]
    fn errors_name_the_line() {
        let bad = |t: &str| read_obj_bytes(t.as_bytes(), "b.obj").unwrap_err();
        match bad("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n") {
            IoError::IndexOutOfRange {
                element,
                index: 4,
                count: 3,
                ..
            } => {
                assert_eq!(element, "face on line 4")
            }
            e => panic!("{e:?}"),
        }
        match bad("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n") {
            IoError::IndexOutOfRange { index: 0, .. } => {}
            e => panic!("{e:?}"),
        }
        match bad("v 0 0 0\nv nan 0 0\n") {
            IoError::NonFinite {
                vertex: 1,
                line: Some(2),
                ..
            } => {}
            e => panic!("{e:?}"),
        }
        match bad("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2") {
            IoError::Truncated { .. } => {}
            e => panic!("{e:?}"),
        }
        match bad("v 0 0 0\nv 1 x 0\nv 0 1 0\n") {
            IoError::Parse { line: 2, .. } => {}
            e => panic!("{e:?}"),
        }
    }

    #[test]
    fn write_read_round_trip_is_exact() {
        let m = MeshData {
            positions: vec![
                [0.1, 1.0 / 3.0, -2.5e-300],
                [1e300, 0.0, -0.0],
                [std::f64::consts::PI, 5e-324, 7.0],
            ],
            triangles: vec![[0, 1, 2], [2, 1, 0], [0, 2, 1]],
            triangle_tags: vec![0, 1, 2],
            lines: vec![[0, 1]],
            line_tags: vec![0],
            groups: vec![
                Group {
                    dim: 2,
                    tag: 1,
                    name: "a b".into(),
                },
                Group {
                    dim: 2,
                    tag: 2,
                    name: "c".into(),
                },
            ],
        };
        let back = read_obj_bytes(obj_to_string(&m).as_bytes(), "r.obj").unwrap();
        assert_eq!(back, m);
        assert!(back.positions[1][2].is_sign_negative());
    }
}
