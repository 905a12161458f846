//! glTF 2.0 (`.gltf` JSON and `.glb` binary).
//!
//! Reading: the JSON document is parsed and validated by the `gltf` crate; the GLB
//! container, the buffers (GLB `BIN` chunk, base64 `data:` URIs, external files beside
//! the input) and the accessors are read here with checked arithmetic, so a short buffer
//! or a bogus count is an error and never a panic. Every triangle primitive of every mesh
//! reachable from the default scene (or from the roots of all scenes when there is no
//! default, or from every parentless node when there are no scenes) is read, with node
//! transforms (matrix or TRS) composed down the hierarchy and applied to the positions;
//! a mirroring transform reverses the winding so faces keep facing out.
//! `TRIANGLES`, `TRIANGLE_STRIP` (degenerate strip triangles dropped) and `TRIANGLE_FAN`
//! are converted; `POINTS` and the line modes are an [`IoError::NotTriangles`].
//! Indices may be u8, u16 or u32, or absent. Primitives of one node that share a
//! `POSITION` accessor share vertices. Each distinct (mesh, primitive) gets a triangle tag
//! 1, 2, ... in the order met, named after the mesh (`name#p` when the mesh has several
//! primitives). Sparse accessors are not supported.
//!
//! Writing: GLB (or `.gltf` with an embedded base64 buffer), positions as **f32** (the
//! format's only float type: f64 coordinates are rounded) and u32 indices; one mesh and
//! node per triangle tag, named after its group, all sharing one position accessor.

use super::{read_bytes, require_triangles, Group, IoError, MeshData};
use base64::Engine as _;
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::{Mode, Semantic};
use std::borrow::Cow;
use std::collections::HashMap;
use std::path::Path;

/// Reads a `.gltf` or `.glb` file; external buffers are looked up beside it.
pub fn read_gltf(path: &Path) -> Result<MeshData, IoError> {
    let bytes = read_bytes(path)?;
    parse(&bytes, path, path.parent())
}

/// Parses glTF or GLB from memory; `name` is used in errors. External buffer files cannot
/// be resolved (only GLB and `data:` buffers).
pub fn read_gltf_bytes(bytes: &[u8], name: &str) -> Result<MeshData, IoError> {
    parse(bytes, Path::new(name), None)
}

fn fmt_err(path: &Path, msg: impl Into<String>) -> IoError {
    IoError::Format {
        path: path.to_path_buf(),
        msg: msg.into(),
    }
}

fn le_u32(b: &[u8], at: usize) -> Option<u32> {
    let s = b.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
}

/// Splits a GLB container into its JSON and optional BIN chunk.
fn split_glb<'a>(b: &'a [u8], path: &Path) -> Result<(&'a [u8], Option<&'a [u8]>), IoError> {
    let truncated = |what: &str| IoError::Truncated {
        path: path.to_path_buf(),
        what: what.into(),
    };
    let version = le_u32(b, 4).ok_or_else(|| truncated("GLB header"))?;
    if version != 2 {
        return Err(IoError::Unsupported {
            path: path.to_path_buf(),
            what: format!("GLB version {version} (only 2)"),
        });
    }
    let total = le_u32(b, 8).ok_or_else(|| truncated("GLB header"))? as usize;
    if total > b.len() {
        return Err(truncated(&format!(
            "GLB declares {total} bytes, file has {}",
            b.len()
        )));
    }
    let b = &b[..total];
    let mut at = 12usize;
    let mut json = None;
    let mut bin = None;
    while at < b.len() {
        let len = le_u32(b, at).ok_or_else(|| truncated("GLB chunk header"))? as usize;
        let ty = le_u32(b, at + 4).ok_or_else(|| truncated("GLB chunk header"))?;
        let start = at + 8;
        let data = start
            .checked_add(len)
            .and_then(|end| b.get(start..end))
            .ok_or_else(|| truncated(&format!("GLB chunk at byte {at} of {len} bytes")))?;
        match ty {
            0x4E4F_534A if json.is_none() => json = Some(data),
            0x004E_4942 if bin.is_none() => bin = Some(data),
            _ => {} // unknown chunks are skipped, as the specification asks
        }
        at = start + len;
    }
    let json = json.ok_or_else(|| IoError::Missing {
        path: path.to_path_buf(),
        what: "GLB JSON chunk".into(),
    })?;
    Ok((json, bin))
}

fn load_buffers<'a>(
    doc: &gltf::Document,
    bin: Option<&'a [u8]>,
    path: &Path,
    dir: Option<&Path>,
) -> Result<Vec<Cow<'a, [u8]>>, IoError> {
    let mut out = Vec::new();
    for buf in doc.buffers() {
        let i = buf.index();
        let missing = |why: String| IoError::Missing {
            path: path.to_path_buf(),
            what: format!("buffer {i}: {why}"),
        };
        let data: Cow<'a, [u8]> = match buf.source() {
            gltf::buffer::Source::Bin => {
                Cow::Borrowed(bin.ok_or_else(|| missing("the GLB has no BIN chunk".into()))?)
            }
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                let b64 = uri
                    .split_once(";base64,")
                    .map(|(_, d)| d)
                    .ok_or_else(|| fmt_err(path, format!("buffer {i}: data URI is not base64")))?;
                Cow::Owned(
                    base64::engine::general_purpose::STANDARD
                        .decode(b64)
                        .map_err(|e| fmt_err(path, format!("buffer {i}: bad base64: {e}")))?,
                )
            }
            gltf::buffer::Source::Uri(uri) => {
                let dir = dir
                    .ok_or_else(|| missing(format!("external file `{uri}` cannot be resolved")))?;
                let file = dir.join(uri);
                Cow::Owned(
                    std::fs::read(&file)
                        .map_err(|e| missing(format!("`{}`: {e}", file.display())))?,
                )
            }
        };
        if data.len() < buf.length() {
            return Err(IoError::Truncated {
                path: path.to_path_buf(),
                what: format!(
                    "buffer {i} declares {} bytes but holds {}",
                    buf.length(),
                    data.len()
                ),
            });
        }
        out.push(data);
    }
    Ok(out)
}

/// The elements of an accessor as raw byte slices, one per element, with bounds checked.
fn elements<'b>(
    acc: &gltf::Accessor<'_>,
    buffers: &'b [Cow<'_, [u8]>],
    elem_size: usize,
    path: &Path,
    what: &str,
) -> Result<impl Iterator<Item = &'b [u8]> + 'b, IoError> {
    let a = acc.index();
    if acc.sparse().is_some() {
        return Err(IoError::Unsupported {
            path: path.to_path_buf(),
            what: format!("sparse accessor {a} ({what})"),
        });
    }
    let view = acc
        .view()
        .ok_or_else(|| fmt_err(path, format!("accessor {a} ({what}) has no buffer view")))?;
    let buf = buffers.get(view.buffer().index()).ok_or_else(|| {
        fmt_err(
            path,
            format!("accessor {a}: no buffer {}", view.buffer().index()),
        )
    })?;
    let view_end = view.offset().checked_add(view.length());
    let data = view_end
        .and_then(|e| buf.get(view.offset()..e))
        .ok_or_else(|| IoError::Truncated {
            path: path.to_path_buf(),
            what: format!("buffer view {} lies outside its buffer", view.index()),
        })?;
    let stride = view.stride().unwrap_or(elem_size).max(elem_size);
    let count = acc.count();
    // The last element must end inside the view: checked before allocating `count` slots.
    let need = count
        .checked_sub(1)
        .and_then(|c| c.checked_mul(stride))
        .and_then(|x| x.checked_add(acc.offset()))
        .and_then(|x| x.checked_add(elem_size));
    match need {
        None if count == 0 => {}
        Some(n) if n <= data.len() => {}
        _ => {
            return Err(IoError::CountTooLarge {
                path: path.to_path_buf(),
                what: format!("accessor {a} ({what})"),
                declared: count as u64,
                possible: (data.len().saturating_sub(acc.offset()) / stride) as u64,
            })
        }
    }
    // Streamed rather than collected: no table of slices the size of the buffer.
    let offset = acc.offset();
    Ok((0..count)
        .filter_map(move |k| data.get(offset + k * stride..offset + k * stride + elem_size)))
}

fn read_positions(
    acc: &gltf::Accessor<'_>,
    buffers: &[Cow<'_, [u8]>],
    path: &Path,
) -> Result<Vec<[f32; 3]>, IoError> {
    if acc.data_type() != DataType::F32 || acc.dimensions() != Dimensions::Vec3 {
        return Err(IoError::Unsupported {
            path: path.to_path_buf(),
            what: format!("POSITION accessor {} is not float VEC3", acc.index()),
        });
    }
    let els = elements(acc, buffers, 12, path, "POSITION")?;
    Ok(els
        .map(|e| {
            let f =
                |k: usize| f32::from_le_bytes([e[4 * k], e[4 * k + 1], e[4 * k + 2], e[4 * k + 3]]);
            [f(0), f(1), f(2)]
        })
        .collect())
}

fn read_indices(
    acc: &gltf::Accessor<'_>,
    buffers: &[Cow<'_, [u8]>],
    path: &Path,
) -> Result<Vec<u32>, IoError> {
    let size = match acc.data_type() {
        DataType::U8 => 1,
        DataType::U16 => 2,
        DataType::U32 => 4,
        t => {
            return Err(IoError::Unsupported {
                path: path.to_path_buf(),
                what: format!("index accessor {} of type {t:?}", acc.index()),
            })
        }
    };
    if acc.dimensions() != Dimensions::Scalar {
        return Err(fmt_err(
            path,
            format!("index accessor {} is not SCALAR", acc.index()),
        ));
    }
    let els = elements(acc, buffers, size, path, "indices")?;
    Ok(els
        .map(|e| match e.len() {
            1 => u32::from(e[0]),
            2 => u32::from(u16::from_le_bytes([e[0], e[1]])),
            _ => u32::from_le_bytes([e[0], e[1], e[2], e[3]]),
        })
        .collect())
}

type Mat = [[f64; 4]; 4];

const IDENTITY: Mat = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

/// Column-major product `a * b`.
fn mul(a: &Mat, b: &Mat) -> Mat {
    let mut c = [[0.0; 4]; 4];
    for (j, col) in c.iter_mut().enumerate() {
        for (i, v) in col.iter_mut().enumerate() {
            *v = (0..4).map(|k| a[k][i] * b[j][k]).sum();
        }
    }
    c
}

fn apply(m: &Mat, p: [f32; 3]) -> [f64; 3] {
    let p = p.map(f64::from);
    [0, 1, 2].map(|i| m[0][i] * p[0] + m[1][i] * p[1] + m[2][i] * p[2] + m[3][i])
}

fn det3(m: &Mat) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[2][1] * m[1][2])
        - m[1][0] * (m[0][1] * m[2][2] - m[2][1] * m[0][2])
        + m[2][0] * (m[0][1] * m[1][2] - m[1][1] * m[0][2])
}

/// Validates the document. The `gltf` validator itself indexes the accessor list with
/// the primitives' attribute indices unchecked, so those are checked first; any other
/// panic inside it is caught and reported as an invalid file.
fn validate(root: gltf::json::Root, path: &Path) -> Result<gltf::Document, IoError> {
    let n_acc = root.accessors.len();
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let bad = prim
                .attributes
                .values()
                .chain(prim.indices.as_ref())
                .map(|i| i.value())
                .find(|&i| i >= n_acc);
            if let Some(i) = bad {
                return Err(fmt_err(
                    path,
                    format!("mesh {m} primitive {p} refers to accessor {i}, but there are {n_acc}"),
                ));
            }
        }
    }
    match std::panic::catch_unwind(move || gltf::Document::from_json(root)) {
        Ok(Ok(doc)) => Ok(doc),
        Ok(Err(e)) => Err(fmt_err(path, e.to_string())),
        Err(_) => Err(fmt_err(
            path,
            "invalid glTF document (the validator gave up)",
        )),
    }
}

fn parse(bytes: &[u8], path: &Path, dir: Option<&Path>) -> Result<MeshData, IoError> {
    let bytes = super::text::without_bom(bytes);
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(IoError::Empty {
            path: path.to_path_buf(),
        });
    }
    let (json, bin) = if bytes.starts_with(b"glTF") {
        split_glb(bytes, path)?
    } else {
        (bytes, None)
    };
    let root = gltf::json::deserialize::from_slice(json)
        .map_err(|e| fmt_err(path, format!("glTF JSON: {e}")))?;
    let doc = validate(root, path)?;
    let buffers = load_buffers(&doc, bin, path, dir)?;

    // Root nodes: the default scene, else every scene, else every node without a parent.
    let mut roots: Vec<gltf::Node<'_>> = match doc.default_scene() {
        Some(s) => s.nodes().collect(),
        None => doc.scenes().flat_map(|s| s.nodes()).collect(),
    };
    if doc.scenes().len() == 0 {
        let mut is_child = vec![false; doc.nodes().len()];
        for n in doc.nodes() {
            for c in n.children() {
                if let Some(slot) = is_child.get_mut(c.index()) {
                    *slot = true;
                }
            }
        }
        roots = doc
            .nodes()
            .filter(|n| !is_child.get(n.index()).copied().unwrap_or(true))
            .collect();
    }
    let mut mesh = MeshData::default();
    let mut tags: HashMap<(usize, usize), u32> = HashMap::new();
    let mut shared = SharedVertices::new();
    let mut stack: Vec<(gltf::Node<'_>, Mat, usize)> =
        roots.into_iter().rev().map(|n| (n, IDENTITY, 0)).collect();
    let mut visited = 0usize;
    while let Some((node, parent, depth)) = stack.pop() {
        visited += 1;
        if depth > 128 || visited > 1_000_000 {
            return Err(fmt_err(path, "node hierarchy too deep or cyclic"));
        }
        let local = node.transform().matrix().map(|c| c.map(f64::from));
        let world = mul(&parent, &local);
        if let Some(m) = node.mesh() {
            add_mesh(
                &m,
                &world,
                &buffers,
                path,
                &mut mesh,
                &mut tags,
                &mut shared,
            )?;
        }
        for c in node.children().collect::<Vec<_>>().into_iter().rev() {
            stack.push((c, world, depth + 1));
        }
    }
    require_triangles(mesh, path)
}

/// Vertices already read, by (POSITION accessor, world transform bits): primitives that
/// share an accessor under the same transform share vertices (as in a GLB written here).
type SharedVertices = HashMap<(usize, [u64; 16]), (u32, usize)>;

fn add_mesh(
    m: &gltf::Mesh<'_>,
    world: &Mat,
    buffers: &[Cow<'_, [u8]>],
    path: &Path,
    out: &mut MeshData,
    tags: &mut HashMap<(usize, usize), u32>,
    base_of: &mut SharedVertices,
) -> Result<(), IoError> {
    let mirror = det3(world) < 0.0;
    let mesh_name = m
        .name()
        .map(str::to_string)
        .unwrap_or_else(|| format!("mesh{}", m.index()));
    let n_prims = m.primitives().len();
    let mut bits = [0u64; 16];
    for (k, b) in bits.iter_mut().enumerate() {
        *b = world[k / 4][k % 4].to_bits();
    }
    for prim in m.primitives() {
        let p = prim.index();
        let mode = prim.mode();
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            return Err(IoError::NotTriangles {
                path: path.to_path_buf(),
                mesh: m.index(),
                mesh_name: m.name().unwrap_or("unnamed").to_string(),
                primitive: p,
                mode: format!("{mode:?}").to_uppercase(),
            });
        }
        let pos = prim
            .get(&Semantic::Positions)
            .ok_or_else(|| IoError::Missing {
                path: path.to_path_buf(),
                what: format!("POSITION of mesh {} primitive {p}", m.index()),
            })?;
        let (base, n) = match base_of.get(&(pos.index(), bits)) {
            Some(&b) => b,
            None => {
                let pts = read_positions(&pos, buffers, path)?;
                let base = u32::try_from(out.positions.len() + pts.len())
                    .map(|_| out.positions.len() as u32)
                    .map_err(|_| IoError::Unsupported {
                        path: path.to_path_buf(),
                        what: "more than 2^32 vertices".into(),
                    })?;
                for (k, q) in pts.iter().enumerate() {
                    let w = apply(world, *q);
                    if !w.iter().all(|c| c.is_finite()) {
                        return Err(IoError::NonFinite {
                            path: path.to_path_buf(),
                            vertex: base as usize + k,
                            line: None,
                        });
                    }
                    out.positions.push(w);
                }
                base_of.insert((pos.index(), bits), (base, pts.len()));
                (base, pts.len())
            }
        };
        let idx: Vec<u32> = match prim.indices() {
            Some(acc) => read_indices(&acc, buffers, path)?,
            None => (0..n as u32).collect(),
        };
        if let Some((k, &bad)) = idx.iter().enumerate().find(|(_, &i)| i as usize >= n) {
            return Err(IoError::IndexOutOfRange {
                path: path.to_path_buf(),
                element: format!("mesh {} primitive {p} index {k}", m.index()),
                index: i64::from(bad),
                count: n,
            });
        }
        if mode == Mode::Triangles && idx.len() % 3 != 0 {
            return Err(fmt_err(
                path,
                format!(
                    "mesh {} primitive {p}: {} indices is not a multiple of 3",
                    m.index(),
                    idx.len()
                ),
            ));
        }
        let mut tris: Vec<[u32; 3]> = match mode {
            Mode::Triangles => idx.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
            Mode::TriangleStrip => idx
                .windows(3)
                .enumerate()
                .map(|(k, w)| {
                    if k % 2 == 0 {
                        [w[0], w[1], w[2]]
                    } else {
                        [w[1], w[0], w[2]]
                    }
                })
                .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
                .collect(),
            _ => match idx.split_first() {
                Some((&c, rest)) => rest.windows(2).map(|w| [c, w[0], w[1]]).collect(),
                None => Vec::new(),
            },
        };
        if mirror {
            for t in &mut tris {
                t.swap(1, 2);
            }
        }
        let next = tags.len() as u32 + 1;
        let tag = *tags.entry((m.index(), p)).or_insert_with(|| {
            let name = if n_prims == 1 {
                mesh_name.clone()
            } else {
                format!("{mesh_name}#{p}")
            };
            out.groups.push(Group {
                dim: 2,
                tag: next,
                name,
            });
            next
        });
        for t in tris {
            out.triangles.push(t.map(|i| base + i));
            out.triangle_tags.push(tag);
        }
    }
    Ok(())
}

/// The glTF JSON and binary buffer of `mesh` (see the module notes).
fn build(mesh: &MeshData, uri: Option<String>) -> (serde_json::Value, Vec<u8>) {
    use serde_json::json;
    let mut bin = Vec::with_capacity(mesh.positions.len() * 12 + mesh.triangles.len() * 12);
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in &mesh.positions {
        for k in 0..3 {
            let v = p[k] as f32;
            lo[k] = lo[k].min(v);
            hi[k] = hi[k].max(v);
            bin.extend_from_slice(&v.to_le_bytes());
        }
    }
    let pos_len = bin.len();
    let mut tags: Vec<u32> = mesh.triangle_tags.clone();
    tags.sort_unstable();
    tags.dedup();
    let mut views =
        vec![json!({"buffer": 0, "byteOffset": 0, "byteLength": pos_len, "target": 34962})];
    let mut accessors = vec![if mesh.positions.is_empty() {
        json!({"bufferView": 0, "componentType": 5126, "count": 0, "type": "VEC3"})
    } else {
        json!({"bufferView": 0, "componentType": 5126, "count": mesh.positions.len(), "type": "VEC3",
               "min": lo, "max": hi})
    }];
    let mut meshes = Vec::new();
    let mut nodes = Vec::new();
    for &tag in &tags {
        let start = bin.len();
        let mut count = 0usize;
        for (t, _) in mesh
            .triangles
            .iter()
            .zip(&mesh.triangle_tags)
            .filter(|(_, &g)| g == tag)
        {
            for &i in t {
                bin.extend_from_slice(&i.to_le_bytes());
            }
            count += 3;
        }
        views.push(json!({"buffer": 0, "byteOffset": start, "byteLength": bin.len() - start, "target": 34963}));
        accessors.push(json!({"bufferView": views.len() - 1, "componentType": 5125, "count": count, "type": "SCALAR"}));
        let name = match (tag, mesh.group_name(2, tag)) {
            (_, Some(n)) => n.to_string(),
            (0, None) => "untagged".to_string(),
            (t, None) => format!("tag{t}"),
        };
        meshes.push(json!({"name": name, "primitives": [
            {"attributes": {"POSITION": 0}, "indices": accessors.len() - 1, "mode": 4}]}));
        nodes.push(json!({"mesh": meshes.len() - 1}));
    }
    let mut buffer = json!({"byteLength": bin.len()});
    if let Some(u) = uri {
        buffer["uri"] = json!(u);
    }
    let doc = json!({
        "asset": {"version": "2.0", "generator": "halfmesh"},
        "scene": 0,
        "scenes": [{"nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": meshes,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [buffer],
    });
    (doc, bin)
}

/// The GLB bytes of `mesh`: positions as f32, indices as u32.
pub fn glb_to_bytes(mesh: &MeshData) -> Vec<u8> {
    let (doc, mut bin) = build(mesh, None);
    let mut json = doc.to_string().into_bytes();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

/// A `.gltf` JSON document of `mesh` with its buffer embedded as a base64 data URI.
pub fn gltf_embedded_to_string(mesh: &MeshData) -> String {
    let (_, bin) = build(mesh, None);
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    );
    let (doc, _) = build(mesh, Some(uri));
    serde_json::to_string_pretty(&doc).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// A document over one buffer: four positions (a unit square) then u8 indices 0..4.
    fn doc(primitives: serde_json::Value, nodes: serde_json::Value) -> Vec<u8> {
        let mut bin = Vec::new();
        for p in [
            [0f32, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
        ] {
            for c in p {
                bin.extend_from_slice(&c.to_le_bytes());
            }
        }
        bin.extend_from_slice(&[0, 1, 2, 3]);
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&bin)
        );
        json!({
            "asset": {"version": "2.0"},
            "scene": 0, "scenes": [{"nodes": [0]}],
            "nodes": nodes,
            "meshes": [{"name": "m", "primitives": primitives}],
            "accessors": [
                {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                 "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]},
                {"bufferView": 1, "componentType": 5121, "count": 4, "type": "SCALAR"}
            ],
            "bufferViews": [
                {"buffer": 0, "byteOffset": 0, "byteLength": 48},
                {"buffer": 0, "byteOffset": 48, "byteLength": 4}
            ],
            "buffers": [{"byteLength": 52, "uri": uri}]
        })
        .to_string()
        .into_bytes()
    }

    #[test]
    fn strips_fans_u8_indices_and_composed_trs() {
        let prims = json!([
            {"attributes": {"POSITION": 0}, "indices": 1, "mode": 5},
            {"attributes": {"POSITION": 0}, "mode": 6}
        ]);
        let nodes = json!([
            {"scale": [2.0, 2.0, 2.0], "children": [1]},
            {"translation": [1.0, 0.0, 0.0], "mesh": 0}
        ]);
        let m = read_gltf_bytes(&doc(prims, nodes), "s.gltf").unwrap();
        // Shared accessor under one transform: four vertices, world = S * T.
        assert_eq!(
            m.positions,
            vec![
                [2.0, 0.0, 0.0],
                [4.0, 0.0, 0.0],
                [2.0, 2.0, 0.0],
                [4.0, 2.0, 0.0]
            ]
        );
        // Strip 0 1 2 3 -> (0 1 2), (2 1 3); fan 0 1 2 3 -> (0 1 2), (0 2 3).
        assert_eq!(
            m.triangles,
            vec![[0, 1, 2], [2, 1, 3], [0, 1, 2], [0, 2, 3]]
        );
        assert_eq!(m.triangle_tags, vec![1, 1, 2, 2]);
        assert_eq!(m.group_name(2, 2), Some("m#1"));
    }

    #[test]
    fn mirroring_transform_reverses_winding() {
        let prims = json!([{"attributes": {"POSITION": 0}, "indices": 1, "mode": 4}]);
        let nodes = json!([{"scale": [-1.0, 1.0, 1.0], "mesh": 0}]);
        let b = doc(prims, nodes);
        let mut d: serde_json::Value = serde_json::from_slice(&b).unwrap();
        d["accessors"][1]["count"] = json!(3);
        let m = read_gltf_bytes(d.to_string().as_bytes(), "m.gltf").unwrap();
        assert_eq!(m.triangles, vec![[0, 2, 1]]);
    }

    #[test]
    fn lines_and_short_buffers_are_errors() {
        let prims = json!([{"attributes": {"POSITION": 0}, "mode": 1}]);
        let e = read_gltf_bytes(&doc(prims, json!([{"mesh": 0}])), "l.gltf").unwrap_err();
        assert!(
            matches!(e, IoError::NotTriangles { primitive: 0, ref mode, .. } if mode == "LINES")
        );
        let prims = json!([{"attributes": {"POSITION": 0}, "mode": 4}]);
        let mut d: serde_json::Value =
            serde_json::from_slice(&doc(prims, json!([{"mesh": 0}]))).unwrap();
        d["accessors"][0]["count"] = json!(4_000_000_000u64);
        let e = read_gltf_bytes(d.to_string().as_bytes(), "c.gltf").unwrap_err();
        assert!(matches!(e, IoError::CountTooLarge { .. }), "{e}");
    }
}
