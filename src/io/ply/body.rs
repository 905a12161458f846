//! The PLY body: the rows of every element, keeping vertex positions and face corner
//! lists, skipping every other property and element.

use super::header::{Element, Header, Kind, Scalar};
use super::source::{Fault, Source};
use super::PlyEncoding;
use crate::io::IoError;
use std::path::Path;

/// A face's corners, `corners[start..start + len]`, and the line it is on (0 in binary).
pub(crate) struct Face {
    pub(crate) start: usize,
    pub(crate) len: usize,
    pub(crate) line: usize,
}

/// What the body holds that a mesh needs.
#[derive(Default)]
pub(crate) struct Body {
    pub(crate) positions: Vec<[f64; 3]>,
    pub(crate) corners: Vec<u32>,
    pub(crate) faces: Vec<Face>,
}

/// Which properties of which elements are read.
pub(crate) struct Roles {
    pub(crate) vertex: usize,
    pub(crate) xyz: [usize; 3],
    /// The face element and its corner list, when there is one.
    pub(crate) face: Option<(usize, usize)>,
}

/// Finds the vertex coordinates and the face corner list in the header.
pub(crate) fn roles(h: &Header, path: &Path) -> Result<Roles, IoError> {
    let missing = |what: String| IoError::Missing {
        path: path.to_path_buf(),
        what,
    };
    let vertex = h
        .elements
        .iter()
        .position(|e| e.name == "vertex")
        .ok_or_else(|| missing("element vertex in the header".into()))?;
    let v = &h.elements[vertex];
    let mut xyz = [0; 3];
    for (slot, name) in xyz.iter_mut().zip(["x", "y", "z"]) {
        *slot = v.find(name).ok_or_else(|| {
            missing(format!(
                "property {name} of element vertex (header line {})",
                v.line
            ))
        })?;
        if !matches!(v.props[*slot].kind, Kind::Scalar(_)) {
            return Err(IoError::Parse {
                path: path.to_path_buf(),
                line: v.line,
                msg: format!("vertex property {name} is a list, not a number"),
            });
        }
    }
    let face = match h.elements.iter().position(|e| e.name == "face") {
        None => None,
        Some(fi) => {
            let f = &h.elements[fi];
            let li = f
                .find("vertex_indices")
                .or_else(|| f.find("vertex_index"))
                .ok_or_else(|| {
                    missing(format!(
                        "property vertex_indices of element face (header line {})",
                        f.line
                    ))
                })?;
            match f.props[li].kind {
                Kind::List { item, .. } if item.is_integer() => {}
                _ => {
                    return Err(IoError::Parse {
                        path: path.to_path_buf(),
                        line: f.line,
                        msg: format!(
                            "face property {} must be a list of integers",
                            f.props[li].name
                        ),
                    })
                }
            }
            Some((fi, li))
        }
    };
    Ok(Roles { vertex, xyz, face })
}

/// Where a row is, for messages: `vertex 12` or `face 7 on line 40`.
fn place(el: &Element, row: u64, line: Option<usize>) -> String {
    match line {
        Some(l) => format!("{} {row} on line {l}", el.name),
        None => format!("{} {row}", el.name),
    }
}

/// Reads every element's rows from `src`.
pub(crate) fn read_body<S: Source>(
    src: &mut S,
    h: &Header,
    roles: &Roles,
    path: &Path,
) -> Result<Body, IoError> {
    let nv = h.elements[roles.vertex].count;
    let mut body = Body::default();
    for (ei, el) in h.elements.iter().enumerate() {
        let min_row = el.min_row_bytes(h.encoding);
        let possible = src.remaining() / min_row.max(1);
        if min_row > 0 && el.count > possible {
            return Err(IoError::CountTooLarge {
                path: path.to_path_buf(),
                what: format!("element {} (header line {})", el.name, el.line),
                declared: el.count,
                possible,
            });
        }
        if min_row == 0 {
            // Rows without properties take no bytes: nothing to read, however many.
            continue;
        }
        let fail = |src: &S, row: u64, f: Fault| match f {
            Fault::End => IoError::Truncated {
                path: path.to_path_buf(),
                what: format!(
                    "{} {row} of {}: the file ends first ({} bytes)",
                    el.name,
                    el.count,
                    src.offset() as u64 + src.remaining()
                ),
            },
            Fault::Bad(msg) => match src.line() {
                Some(line) => IoError::Parse {
                    path: path.to_path_buf(),
                    line,
                    msg: format!("{} {row}: {msg}", el.name),
                },
                None => IoError::Format {
                    path: path.to_path_buf(),
                    msg: format!("{} {row}: {msg}", el.name),
                },
            },
        };
        if ei == roles.vertex {
            body.positions.reserve_exact(el.count as usize);
            for row in 0..el.count {
                let p = vertex_row(src, el, roles.xyz).map_err(|f| fail(src, row, f))?;
                if !p.iter().all(|c| c.is_finite()) {
                    return Err(IoError::NonFinite {
                        path: path.to_path_buf(),
                        vertex: row as usize,
                        line: src.line(),
                    });
                }
                body.positions.push(p);
            }
        } else if let Some((_, li)) = roles.face.filter(|&(fi, _)| fi == ei) {
            // Rows of at least three corners: a bound on the faces the bytes can hold.
            let corner_bytes = match el.props[li].kind {
                Kind::List { item, .. } if h.encoding != PlyEncoding::Ascii => item.size(),
                _ => 2,
            };
            let room = src.remaining() / (min_row + 3 * corner_bytes as u64);
            body.faces.reserve_exact(el.count.min(room) as usize);
            for row in 0..el.count {
                let start = body.corners.len();
                let out_of_range =
                    face_row(src, el, li, nv, &mut body.corners).map_err(|f| fail(src, row, f))?;
                if let Some(index) = out_of_range {
                    return Err(IoError::IndexOutOfRange {
                        path: path.to_path_buf(),
                        element: place(el, row, src.line()),
                        index,
                        count: nv as usize,
                    });
                }
                let len = body.corners.len() - start;
                if len < 3 {
                    return Err(fail(
                        src,
                        row,
                        Fault::Bad(format!("a face needs at least 3 vertices, found {len}")),
                    ));
                }
                body.faces.push(Face {
                    start,
                    len,
                    line: src.line().unwrap_or(0),
                });
            }
        } else {
            skip_element(src, el).map_err(|(row, f)| fail(src, row, f))?;
        }
    }
    Ok(body)
}

fn skip_property<S: Source>(src: &mut S, kind: Kind) -> Result<(), Fault> {
    match kind {
        Kind::Scalar(s) => src.skip(s, 1),
        Kind::List { count, item } => {
            let n = list_len(src, count)?;
            src.skip(item, n)
        }
    }
}

fn list_len<S: Source>(src: &mut S, count: Scalar) -> Result<u64, Fault> {
    let n = src.int(count)?;
    u64::try_from(n).map_err(|_| Fault::Bad(format!("negative list length {n}")))
}

fn vertex_row<S: Source>(src: &mut S, el: &Element, xyz: [usize; 3]) -> Result<[f64; 3], Fault> {
    src.begin_row()?;
    let mut p = [0.0; 3];
    for (k, prop) in el.props.iter().enumerate() {
        match (xyz.iter().position(|&i| i == k), prop.kind) {
            (Some(axis), Kind::Scalar(s)) => p[axis] = src.float(s)?,
            _ => skip_property(src, prop.kind)?,
        }
    }
    src.end_row()?;
    Ok(p)
}

/// Reads one face row, appending its corners; returns the first index out of
/// `0..nv`, if any.
fn face_row<S: Source>(
    src: &mut S,
    el: &Element,
    list: usize,
    nv: u64,
    corners: &mut Vec<u32>,
) -> Result<Option<i64>, Fault> {
    src.begin_row()?;
    let mut bad = None;
    for (k, prop) in el.props.iter().enumerate() {
        match prop.kind {
            Kind::List { count, item } if k == list => {
                let n = list_len(src, count)?;
                for _ in 0..n {
                    let i = src.int(item)?;
                    match u32::try_from(i) {
                        Ok(v) if u64::from(v) < nv => corners.push(v),
                        _ => {
                            bad.get_or_insert(i);
                        }
                    }
                }
            }
            kind => skip_property(src, kind)?,
        }
    }
    src.end_row()?;
    Ok(bad)
}

fn skip_element<S: Source>(src: &mut S, el: &Element) -> Result<(), (u64, Fault)> {
    let scalar_bytes: Option<u64> = el
        .props
        .iter()
        .map(|p| match p.kind {
            Kind::Scalar(s) => Some(s.size() as u64),
            Kind::List { .. } => None,
        })
        .sum();
    if let Some(row_bytes) = scalar_bytes {
        if src.skip_rows(el.count, row_bytes).map_err(|f| (0, f))? {
            return Ok(());
        }
    }
    for row in 0..el.count {
        let skip = |src: &mut S| -> Result<(), Fault> {
            src.begin_row()?;
            for p in &el.props {
                skip_property(src, p.kind)?;
            }
            src.end_row()
        };
        skip(src).map_err(|f| (row, f))?;
    }
    Ok(())
}
