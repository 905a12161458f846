//! ASCII STL: `solid NAME`, facets of `facet normal` / `outer loop` / three `vertex`
//! lines / `endloop` / `endfacet`, then `endsolid`; several solids may follow each other.

use super::Weld;
use crate::io::text::{lossy, Tokens};
use crate::io::IoError;
use std::path::Path;

/// Reads the triangles of an ASCII STL into `weld`.
pub(crate) fn read(bytes: &[u8], path: &Path, weld: &mut Weld) -> Result<(), IoError> {
    let mut t = Tokens::new(bytes, path);
    t.expect(b"solid")?;
    t.rest_of_line();
    loop {
        let (w, line) = t.word("`facet` or `endsolid`")?;
        match w {
            b"facet" => facet(&mut t, weld)?,
            b"endsolid" => {
                t.rest_of_line();
                match t.next() {
                    None => return Ok(()),
                    Some((b"solid", _)) => {
                        t.rest_of_line();
                    }
                    Some((w, line)) => {
                        return Err(t.err_at(
                            line,
                            format!(
                                "expected `solid` or the end of the file, found `{}`",
                                lossy(w)
                            ),
                        ))
                    }
                }
            }
            w => {
                return Err(t.err_at(
                    line,
                    format!("expected `facet` or `endsolid`, found `{}`", lossy(w)),
                ))
            }
        }
    }
}

fn facet(t: &mut Tokens<'_>, weld: &mut Weld) -> Result<(), IoError> {
    t.expect(b"normal")?;
    for _ in 0..3 {
        // Normals are recomputed by whoever needs them, and exporters write `nan` or
        // `-nan` for degenerate facets: the three words are skipped unread.
        t.word("normal component")?;
    }
    t.expect(b"outer")?;
    t.expect(b"loop")?;
    let mut corners = [[0.0; 3]; 3];
    for (k, p) in corners.iter_mut().enumerate() {
        t.expect(b"vertex")?;
        let mut line = t.line;
        for c in p.iter_mut() {
            (*c, line) = t.f64("coordinate")?;
        }
        if !p.iter().all(|c| c.is_finite()) {
            return Err(IoError::NonFinite {
                path: t.path.to_path_buf(),
                vertex: 3 * weld.len() + k,
                line: Some(line),
            });
        }
    }
    t.expect(b"endloop")?;
    t.expect(b"endfacet")?;
    weld.push(corners);
    Ok(())
}
