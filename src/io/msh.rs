//! Gmsh MSH 4.1, ASCII and binary, and MSH 2.2, ASCII and binary (read only).
//!
//! ASCII and binary 2.2 files are parsed here (so errors carry line numbers or record
//! numbers, and every declared count is checked against the bytes left before anything is
//! allocated); binary 4.1 files go through `mshio` after the same count checks.
//! `$PhysicalNames` (which `mshio` skips) is always parsed here.
//!
//! Mapping: triangles (type 2) become [`MeshData::triangles`] tagged with the first
//! physical tag of their surface entity; lines (type 1) become [`MeshData::lines`] tagged
//! with the first physical tag of their curve entity; points (type 15) are ignored; any
//! other element type is an [`IoError::UnsupportedElement`]. Nodes are numbered 0.. in
//! the order they appear in `$Nodes` (for Gmsh's usual files node tag `t` is vertex
//! `t - 1`). `$NodeData` sections are read by [`read_msh_with_data`] (and skipped by
//! [`read_msh`], but for binary MSH 2.2, where only their records tell where they end);
//! other sections (`$Periodic`, `$ElementData`, ...) are skipped.

use super::text::{fmt_f64, fmt_point, lossy, Tokens};
use super::{line_of, read_bytes, require_triangles, Group, IoError, MeshData};
use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;
use std::path::Path;

/// A per-node field of an MSH file (a `$NodeData` section): `components`
/// values per vertex, vertex after vertex.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeData {
    /// The field's name (the section's first string tag).
    pub name: String,
    /// Values per node (1 for scalars, 3 for vectors, 9 for tensors).
    pub components: usize,
    /// `components` values per vertex; NaN for the vertices the section does
    /// not list (the writer leaves those out again).
    pub values: Vec<f64>,
}

/// Reads an MSH 4.1 file (ASCII or binary).
pub fn read_msh(path: &Path) -> Result<MeshData, IoError> {
    let bytes = read_bytes(path)?;
    parse_msh(&bytes, path, false).and_then(|(m, _)| require_triangles(m, path))
}

/// Reads an MSH 4.1 file with its `$NodeData` fields. When a name comes
/// back (a field at several time steps), the last section wins.
pub fn read_msh_with_data(path: &Path) -> Result<(MeshData, Vec<NodeData>), IoError> {
    let bytes = read_bytes(path)?;
    let (m, data) = parse_msh(&bytes, path, true)?;
    Ok((require_triangles(m, path)?, data))
}

/// Parses MSH 4.1 from memory; `name` is used in error messages.
pub fn read_msh_bytes(bytes: &[u8], name: &str) -> Result<MeshData, IoError> {
    let path = Path::new(name);
    parse_msh(bytes, path, false).and_then(|(m, _)| require_triangles(m, path))
}

/// [`read_msh_bytes`] with the `$NodeData` fields, as [`read_msh_with_data`].
pub fn read_msh_bytes_with_data(
    bytes: &[u8],
    name: &str,
) -> Result<(MeshData, Vec<NodeData>), IoError> {
    let path = Path::new(name);
    let (m, data) = parse_msh(bytes, path, true)?;
    Ok((require_triangles(m, path)?, data))
}

fn parse_msh(
    bytes: &[u8],
    path: &Path,
    with_data: bool,
) -> Result<(MeshData, Vec<NodeData>), IoError> {
    let bytes = super::text::without_bom(bytes);
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(IoError::Empty {
            path: path.to_path_buf(),
        });
    }
    let mut t = Tokens::new(bytes, path);
    let (first, line) = t.word("$MeshFormat")?;
    if first != b"$MeshFormat" {
        return Err(t.err_at(
            line,
            "expected `$MeshFormat` at the start of an MSH file".into(),
        ));
    }
    let (version, vline) = t.word("MSH version")?;
    let legacy = matches!(version, b"2" | b"2.0" | b"2.1" | b"2.2");
    if version != b"4.1" && !legacy {
        return Err(IoError::Unsupported {
            path: path.to_path_buf(),
            what: format!(
                "MSH version {} on line {vline} (4.1 and 2.2 are read; re-export with Gmsh's -format msh41)",
                String::from_utf8_lossy(version)
            ),
        });
    }
    let file_type = t.u64("file type")?;
    let data_size = t.u64("data size")?;
    match file_type {
        0 => {}
        1 if legacy => return legacy_binary::parse(t, data_size, with_data),
        1 => {
            let (mesh, map) = binary::parse(bytes, path, data_size)?;
            let data = if with_data {
                binary_node_data(bytes, path, &map, mesh.positions.len())?
            } else {
                Vec::new()
            };
            return Ok((mesh, data));
        }
        other => {
            return Err(t.err(format!(
                "file type {other} (expected 0 = ASCII or 1 = binary)"
            )))
        }
    }
    t.expect(b"$EndMeshFormat")?;
    let dialect = if legacy {
        Dialect::Text22
    } else {
        Dialect::Text41
    };
    sections(t, with_data, dialect)
}

/// Physical tags of entities: (dim, entity tag) → first physical tag.
type EntityTags = HashMap<(u8, i64), u32>;

/// How the sections after `$MeshFormat` are laid out (binary 4.1 goes
/// through `mshio`).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Dialect {
    /// MSH 4.1 text.
    Text41,
    /// MSH 2.x text, whose `$Nodes` and `$Elements` are flat lists
    /// (elements carrying their physical tag) and which has no `$Entities`.
    Text22,
    /// MSH 2.2 binary: the sections of 2.2 with binary records.
    Binary22,
}

/// The sections after `$MeshFormat`.
fn sections(
    mut t: Tokens<'_>,
    with_data: bool,
    dialect: Dialect,
) -> Result<(MeshData, Vec<NodeData>), IoError> {
    let mut mesh = MeshData::default();
    let mut data = Vec::new();
    let mut entities = EntityTags::new();
    let mut nodes: Option<NodeMap> = None;
    let mut have_elements = false;
    while let Some((word, line)) = t.next() {
        match word {
            b"$PhysicalNames" => mesh.groups = physical_names(&mut t)?,
            b"$Entities" => entities = entities_section(&mut t)?,
            b"$Nodes" => {
                if nodes.is_some() {
                    return Err(t.err_at(line, "a second $Nodes section".into()));
                }
                let positions = &mut mesh.positions;
                nodes = Some(match dialect {
                    Dialect::Text41 => nodes_section(&mut t, positions)?,
                    Dialect::Text22 => legacy::nodes(&mut t, positions, false)?,
                    Dialect::Binary22 => legacy::nodes(&mut t, positions, true)?,
                });
            }
            b"$Elements" => {
                let map = nodes.as_ref().ok_or_else(|| IoError::Missing {
                    path: t.path.to_path_buf(),
                    what: format!("$Nodes section (it must come before $Elements on line {line})"),
                })?;
                if have_elements {
                    return Err(t.err_at(line, "a second $Elements section".into()));
                }
                match dialect {
                    Dialect::Text41 => elements_section(&mut t, map, &entities, &mut mesh)?,
                    Dialect::Text22 => legacy::elements(&mut t, map, &mut mesh)?,
                    Dialect::Binary22 => legacy_binary::elements(&mut t, map, &mut mesh)?,
                }
                have_elements = true;
            }
            // Binary records are read even when the fields are not wanted: a
            // text search for the section's end could stop inside them.
            b"$NodeData" if with_data || dialect == Dialect::Binary22 => {
                let map = nodes.as_ref().ok_or_else(|| IoError::Missing {
                    path: t.path.to_path_buf(),
                    what: format!("$Nodes section (it must come before $NodeData on line {line})"),
                })?;
                let binary = dialect == Dialect::Binary22;
                let d = node_data_section(&mut t, map, mesh.positions.len(), binary)?;
                if with_data {
                    keep_last(&mut data, d);
                }
            }
            w if w.starts_with(b"$") && !w.starts_with(b"$End") => {
                let mut end = b"$End".to_vec();
                end.extend_from_slice(&w[1..]);
                t.skip_to(&end, line)?;
            }
            w => {
                return Err(t.err_at(
                    line,
                    format!("expected a section start `$Name`, found `{}`", lossy(w)),
                ))
            }
        }
    }
    if nodes.is_none() {
        return Err(IoError::Missing {
            path: t.path.to_path_buf(),
            what: "$Nodes section".into(),
        });
    }
    if !have_elements {
        return Err(IoError::Missing {
            path: t.path.to_path_buf(),
            what: "$Elements section".into(),
        });
    }
    Ok((mesh, data))
}

/// Adds `d`, replacing an earlier field of the same name.
fn keep_last(data: &mut Vec<NodeData>, d: NodeData) {
    data.retain(|x| x.name != d.name);
    data.push(d);
}

/// One `$NodeData` section after its opening word: string tags (the
/// first is the name), real tags (the time), integer tags (time step,
/// components, node count), then one record per node, as text or (in a
/// binary file) a 4-byte tag and the values as doubles.
fn node_data_section(
    t: &mut Tokens<'_>,
    map: &NodeMap,
    n_vertices: usize,
    binary: bool,
) -> Result<NodeData, IoError> {
    let start = t.line;
    let n_strings = t.count("number of string tags", 2)?;
    let mut name = None;
    for _ in 0..n_strings {
        t.skip_ws();
        let text = String::from_utf8_lossy(t.rest_of_line()).trim().to_string();
        let unquoted = text
            .strip_prefix('"')
            .and_then(|x| x.strip_suffix('"'))
            .unwrap_or(&text)
            .to_string();
        name.get_or_insert(unquoted);
    }
    let n_reals = t.count("number of real tags", 2)?;
    for _ in 0..n_reals {
        t.f64("real tag")?;
    }
    let n_ints = t.count("number of integer tags", 2)?;
    let mut ints = Vec::with_capacity(n_ints as usize);
    for _ in 0..n_ints {
        ints.push(t.i64("integer tag")?);
    }
    if ints.len() < 3 {
        return Err(t.err(format!(
            "$NodeData opened on line {start} has {} integer tags (time step, components and node count expected)",
            ints.len()
        )));
    }
    let components = match ints[1] {
        c @ (1 | 3 | 9) => c as usize,
        c => {
            return Err(t.err(format!(
                "$NodeData opened on line {start}: {c} components (1, 3 or 9 expected)"
            )))
        }
    };
    let count = u64::try_from(ints[2]).map_err(|_| {
        t.err(format!(
            "$NodeData opened on line {start}: node count {} is negative",
            ints[2]
        ))
    })?;
    // A record is at least a tag and the values: 2 bytes each as text.
    let min = if binary {
        4 + 8 * components
    } else {
        2 * (1 + components)
    } as u64;
    let possible = t.remaining() / min;
    if count > possible {
        return Err(IoError::CountTooLarge {
            path: t.path.to_path_buf(),
            what: format!("nodes of the $NodeData opened on line {start}"),
            declared: count,
            possible,
        });
    }
    let name = name.unwrap_or_else(|| format!("field{start}"));
    let mut values = vec![f64::NAN; n_vertices * components];
    let bad_tag = |t: &Tokens<'_>, tag: u64, line: usize| {
        t.err_at(
            line,
            format!("$NodeData {name:?}: node tag {tag} is not in $Nodes"),
        )
    };
    if binary {
        // The records start after the line of the last integer tag.
        t.rest_of_line();
        let record = 4 + 8 * components;
        for _ in 0..count {
            let at = t.pos;
            let Some(bytes) = t.s.get(at..at + record) else {
                return Err(IoError::Truncated {
                    path: t.path.to_path_buf(),
                    what: format!("$NodeData {name:?}: a node record"),
                });
            };
            let tag = i32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]);
            let index = u64::try_from(tag)
                .ok()
                .and_then(|tag| map.get(tag))
                .ok_or_else(|| bad_tag(t, tag.unsigned_abs().into(), t.line))?
                as usize;
            for c in 0..components {
                let b = &bytes[4 + 8 * c..12 + 8 * c];
                let v = f64::from_le_bytes(b.try_into().unwrap_or([0; 8]));
                if !v.is_finite() {
                    return Err(IoError::NonFinite {
                        path: t.path.to_path_buf(),
                        vertex: index,
                        line: None,
                    });
                }
                values[index * components + c] = v;
            }
            t.pos += record;
        }
    } else {
        for _ in 0..count {
            let (tag, line) = t.parse::<u64>("node tag")?;
            let index = map.get(tag).ok_or_else(|| bad_tag(t, tag, line))? as usize;
            for c in 0..components {
                let (v, line) = t.f64("node value")?;
                if !v.is_finite() {
                    return Err(IoError::NonFinite {
                        path: t.path.to_path_buf(),
                        vertex: index,
                        line: Some(line),
                    });
                }
                values[index * components + c] = v;
            }
        }
    }
    t.expect(b"$EndNodeData")?;
    Ok(NodeData {
        name,
        components,
        values,
    })
}

/// The `$NodeData` sections of a binary file: each starts on a line of its
/// own after the mesh (the headers are text, the records binary).
fn binary_node_data(
    bytes: &[u8],
    path: &Path,
    map: &NodeMap,
    n_vertices: usize,
) -> Result<Vec<NodeData>, IoError> {
    let key = b"\n$NodeData\n";
    let Some(end) = bytes.windows(13).position(|w| w == b"\n$EndElements") else {
        return Ok(Vec::new());
    };
    let mut data = Vec::new();
    let mut from = end;
    while let Some(k) = bytes[from..].windows(key.len()).position(|w| w == key) {
        let mut t = Tokens::new(bytes, path);
        t.pos = from + k + key.len();
        let d = node_data_section(&mut t, map, n_vertices, true)?;
        keep_last(&mut data, d);
        from = t.pos;
    }
    Ok(data)
}

fn physical_names(t: &mut Tokens<'_>) -> Result<Vec<Group>, IoError> {
    let n = t.count("number of physical names", 6)?;
    let mut groups = Vec::new();
    for _ in 0..n {
        let dim = t.u64("physical dimension")?;
        let (tag, line) = t.parse::<u32>("physical tag")?;
        if dim > 3 || tag == 0 {
            return Err(t.err_at(
                line,
                format!("invalid physical group (dim {dim}, tag {tag})"),
            ));
        }
        // The name is quoted and may contain spaces: read up to the closing quote.
        t.skip_ws();
        if t.s.get(t.pos) != Some(&b'"') {
            return Err(t.err("expected a quoted physical name".into()));
        }
        let start = t.pos + 1;
        let len = t.s[start..]
            .iter()
            .position(|&b| b == b'"' || b == b'\n')
            .filter(|&k| t.s.get(start + k) == Some(&b'"'))
            .ok_or_else(|| t.err("unterminated physical name".into()))?;
        let name = std::str::from_utf8(&t.s[start..start + len])
            .map_err(|_| t.err("physical name is not UTF-8".into()))?;
        t.pos = start + len + 1;
        groups.push(Group {
            dim: dim as u8,
            tag,
            name: name.to_string(),
        });
    }
    t.expect(b"$EndPhysicalNames")?;
    Ok(groups)
}

fn first_physical(t: &mut Tokens<'_>) -> Result<u32, IoError> {
    let n = t.count("number of physical tags", 2)?;
    let mut first = 0;
    for k in 0..n {
        let (p, line) = t.parse::<i64>("physical tag")?;
        // Gmsh may write a negative physical tag for a reversed orientation.
        let p = u32::try_from(p.unsigned_abs())
            .map_err(|_| t.err_at(line, format!("physical tag {p} out of range")))?;
        if k == 0 {
            first = p;
        }
    }
    Ok(first)
}

fn entities_section(t: &mut Tokens<'_>) -> Result<EntityTags, IoError> {
    let mut counts = [0u64; 4];
    for (d, c) in counts.iter_mut().enumerate() {
        *c = t.count(&format!("number of {d}D entities"), 10)?;
    }
    let mut map = EntityTags::new();
    for (dim, &n) in counts.iter().enumerate() {
        for _ in 0..n {
            let tag = t.i64("entity tag")?;
            let coords = if dim == 0 { 3 } else { 6 };
            for _ in 0..coords {
                t.f64("entity bounding box")?;
            }
            let phys = first_physical(t)?;
            if dim > 0 {
                let nb = t.count("number of bounding entities", 2)?;
                for _ in 0..nb {
                    t.i64("bounding entity tag")?;
                }
            }
            if phys != 0 {
                map.insert((dim as u8, tag), phys);
            }
        }
    }
    t.expect(b"$EndEntities")?;
    Ok(map)
}

/// Node tag → vertex index: a table indexed by tag while tags stay compact (Gmsh's usual
/// 1..N), a hash map for the far-out ones. The table never grows beyond twice the nodes
/// read so far, so a bogus tag cannot make it allocate.
#[derive(Default)]
struct NodeMap {
    dense: Vec<u32>,
    sparse: HashMap<u64, u32>,
    len: usize,
}

impl NodeMap {
    const NONE: u32 = u32::MAX;

    /// Adds `tag`; false when it was already there.
    fn insert(&mut self, tag: u64, index: u32) -> bool {
        if tag <= 2 * self.len as u64 + 1024 {
            let t = tag as usize;
            if t >= self.dense.len() {
                self.dense.resize(t + 1, Self::NONE);
            }
            if self.dense[t] != Self::NONE || self.sparse.contains_key(&tag) {
                return false;
            }
            self.dense[t] = index;
        } else if self.sparse.insert(tag, index).is_some() {
            return false;
        }
        self.len += 1;
        true
    }

    fn get(&self, tag: u64) -> Option<u32> {
        match usize::try_from(tag).ok().and_then(|t| self.dense.get(t)) {
            Some(&i) if i != Self::NONE => Some(i),
            _ => self.sparse.get(&tag).copied(),
        }
    }
}

fn nodes_section(t: &mut Tokens<'_>, positions: &mut Vec<[f64; 3]>) -> Result<NodeMap, IoError> {
    let n_blocks = t.count("number of node entity blocks", 8)?;
    // A node takes at least "t\nx y z\n": 8 bytes.
    let n_nodes = t.count("number of nodes", 8)?;
    let _min = t.u64("minimum node tag")?;
    let _max = t.u64("maximum node tag")?;
    if n_nodes > u64::from(u32::MAX) {
        return Err(t.err(format!("{n_nodes} nodes exceed the 32-bit vertex index")));
    }
    positions.reserve(n_nodes as usize);
    let mut map = NodeMap::default();
    let mut tags = Vec::new();
    for _ in 0..n_blocks {
        let dim = t.u64("node block entity dimension")?;
        let _entity = t.i64("node block entity tag")?;
        let parametric = t.u64("node block parametric flag")?;
        let n = t.count("number of nodes in block", 8)?;
        let extra = match (parametric, dim) {
            (0, _) => 0,
            (1, d @ 1..=2) => d,
            (1, _) => 0,
            (p, _) => return Err(t.err(format!("invalid parametric flag {p}"))),
        };
        tags.clear();
        for _ in 0..n {
            let (tag, line) = t.parse::<u64>("node tag")?;
            tags.push((tag, line));
        }
        for &(tag, tag_line) in &tags {
            let mut p = [0.0; 3];
            let mut line = 0;
            for c in &mut p {
                (*c, line) = t.f64("node coordinate")?;
            }
            for _ in 0..extra {
                t.f64("parametric coordinate")?;
            }
            let index = positions.len();
            if !p.iter().all(|c| c.is_finite()) {
                return Err(IoError::NonFinite {
                    path: t.path.to_path_buf(),
                    vertex: index,
                    line: Some(line),
                });
            }
            if !map.insert(tag, index as u32) {
                return Err(t.err_at(tag_line, format!("node tag {tag} appears twice")));
            }
            positions.push(p);
        }
    }
    if positions.len() as u64 != n_nodes {
        return Err(t.err(format!(
            "the $Nodes header declares {n_nodes} nodes but the blocks hold {}",
            positions.len()
        )));
    }
    t.expect(b"$EndNodes")?;
    Ok(map)
}

fn elements_section(
    t: &mut Tokens<'_>,
    nodes: &NodeMap,
    entities: &EntityTags,
    mesh: &mut MeshData,
) -> Result<(), IoError> {
    let n_blocks = t.count("number of element entity blocks", 8)?;
    // An element takes at least "t n\n": 4 bytes.
    let n_elements = t.count("number of elements", 4)?;
    let _min = t.u64("minimum element tag")?;
    let _max = t.u64("maximum element tag")?;
    let mut seen = 0u64;
    for _ in 0..n_blocks {
        let dim = t.u64("element block entity dimension")?;
        let entity = t.i64("element block entity tag")?;
        let (ty, ty_line) = t.parse::<i64>("element type")?;
        let n = t.count("number of elements in block", 4)?;
        let Some(n_nodes) = element_nodes(ty) else {
            let element_tag = if n > 0 { t.u64("element tag")? } else { 0 };
            return Err(IoError::UnsupportedElement {
                path: t.path.to_path_buf(),
                element_tag,
                element_type: ty,
                line: Some(ty_line),
            });
        };
        let phys = u8::try_from(dim)
            .ok()
            .and_then(|d| entities.get(&(d, entity)))
            .copied()
            .unwrap_or(0);
        for _ in 0..n {
            let (etag, line) = t.parse::<u64>("element tag")?;
            read_element(t, nodes, mesh, (etag, line), (ty, n_nodes), phys)?;
        }
        seen += n;
    }
    if seen != n_elements {
        return Err(t.err(format!(
            "the $Elements header declares {n_elements} elements but the blocks hold {seen}"
        )));
    }
    t.expect(b"$EndElements")?;
    Ok(())
}

/// Nodes of a supported element type: 1 = line, 2 = triangle, 15 = point.
fn element_nodes(ty: i64) -> Option<usize> {
    match ty {
        1 => Some(2),
        2 => Some(3),
        15 => Some(1),
        _ => None,
    }
}

/// Reads the node tags of element `etag` (opened on `line`) of type `ty`
/// with `n_nodes` nodes and adds a line or triangle tagged `phys` (a point
/// is read and dropped).
fn read_element(
    t: &mut Tokens<'_>,
    nodes: &NodeMap,
    mesh: &mut MeshData,
    (etag, line): (u64, usize),
    (ty, n_nodes): (i64, usize),
    phys: u32,
) -> Result<(), IoError> {
    let mut v = [0u32; 3];
    for slot in v.iter_mut().take(n_nodes) {
        let nt = t.u64("element node tag")?;
        *slot = nodes.get(nt).ok_or_else(|| IoError::IndexOutOfRange {
            path: t.path.to_path_buf(),
            element: format!("element {etag} (line {line})"),
            index: i64::try_from(nt).unwrap_or(i64::MAX),
            count: nodes.len,
        })?;
    }
    push_element(mesh, ty, v, phys);
    Ok(())
}

/// Adds a line (type 1) or triangle (type 2) of nodes `v` tagged `phys`;
/// a point is dropped.
fn push_element(mesh: &mut MeshData, ty: i64, v: [u32; 3], phys: u32) {
    match ty {
        1 => {
            mesh.lines.push([v[0], v[1]]);
            mesh.line_tags.push(phys);
        }
        2 => {
            mesh.triangles.push(v);
            mesh.triangle_tags.push(phys);
        }
        _ => {}
    }
}

mod legacy {
    //! MSH 2.x ASCII: `$Nodes` is `n` then `tag x y z` per node;
    //! `$Elements` is `n` then `tag type ntags tags… nodes…` per element,
    //! the first tag being the physical group (0 or absent: none).

    use super::{element_nodes, read_element, IoError, MeshData, NodeMap, Tokens};

    /// `$Nodes`, text or (`binary`) binary records.
    pub(super) fn nodes(
        t: &mut Tokens<'_>,
        positions: &mut Vec<[f64; 3]>,
        binary: bool,
    ) -> Result<NodeMap, IoError> {
        // A node takes at least "t x y z\n" as text (8 bytes), an int and
        // three doubles in binary (28).
        let n = t.count("number of nodes", if binary { 28 } else { 8 })?;
        if n > u64::from(u32::MAX) {
            return Err(t.err(format!("{n} nodes exceed the 32-bit vertex index")));
        }
        if binary {
            t.rest_of_line();
        }
        positions.reserve(n as usize);
        let mut map = NodeMap::default();
        for k in 0..n {
            let (tag, p, line) = if binary {
                let (tag, p) = super::legacy_binary::node(t, k, n)?;
                (tag, p, None)
            } else {
                let (tag, tag_line) = t.parse::<u64>("node tag")?;
                let mut p = [0.0; 3];
                for c in &mut p {
                    *c = t.f64("node coordinate")?.0;
                }
                (tag, p, Some(tag_line))
            };
            let index = positions.len();
            if !p.iter().all(|c| c.is_finite()) {
                return Err(IoError::NonFinite {
                    path: t.path.to_path_buf(),
                    vertex: index,
                    line,
                });
            }
            if !map.insert(tag, index as u32) {
                let msg = format!("node tag {tag} appears twice");
                return Err(match line {
                    Some(l) => t.err_at(l, msg),
                    None => IoError::Format {
                        path: t.path.to_path_buf(),
                        msg: format!("$Nodes: {msg}"),
                    },
                });
            }
            positions.push(p);
        }
        t.expect(b"$EndNodes")?;
        Ok(map)
    }

    pub(super) fn elements(
        t: &mut Tokens<'_>,
        nodes: &NodeMap,
        mesh: &mut MeshData,
    ) -> Result<(), IoError> {
        // An element takes at least "t y n v\n": 8 bytes.
        let n = t.count("number of elements", 8)?;
        for _ in 0..n {
            let (etag, line) = t.parse::<u64>("element tag")?;
            let (ty, ty_line) = t.parse::<i64>("element type")?;
            let Some(n_nodes) = element_nodes(ty) else {
                return Err(IoError::UnsupportedElement {
                    path: t.path.to_path_buf(),
                    element_tag: etag,
                    element_type: ty,
                    line: Some(ty_line),
                });
            };
            let n_tags = t.count("number of element tags", 2)?;
            let mut phys = 0u32;
            for k in 0..n_tags {
                let tag = t.i64("element tag value")?;
                if k == 0 {
                    phys = u32::try_from(tag).map_err(|_| {
                        t.err_at(
                            line,
                            format!("element {etag}: physical tag {tag} is not a group"),
                        )
                    })?;
                }
            }
            read_element(t, nodes, mesh, (etag, line), (ty, n_nodes), phys)?;
        }
        t.expect(b"$EndElements")?;
        Ok(())
    }
}

mod legacy_binary {
    //! MSH 2.2 binary. The section names and counts are text; after the
    //! format line comes the integer 1 in binary (the byte order). `$Nodes`
    //! records are `int tag, double x, y, z`; `$Elements` come in blocks,
    //! each headed by `int type, int count, int ntags` and holding `count`
    //! elements of `int tag, ntags ints (the first the physical group), the
    //! nodes' ints`. `$NodeData` records are `int tag` and doubles, as in
    //! binary 4.1. Ints are 4 bytes; only little-endian files with 8-byte
    //! doubles are read.

    use super::{element_nodes, push_element, IoError, MeshData, NodeData, NodeMap, Tokens};

    /// Takes `N` bytes at the cursor, or names what was cut off.
    fn take<const N: usize>(
        t: &mut Tokens<'_>,
        what: &dyn Fn() -> String,
    ) -> Result<[u8; N], IoError> {
        let b =
            t.s.get(t.pos..t.pos + N)
                .and_then(|b| <[u8; N]>::try_from(b).ok())
                .ok_or_else(|| IoError::Truncated {
                    path: t.path.to_path_buf(),
                    what: what(),
                })?;
        t.pos += N;
        // Line numbers after binary records stay those of the file.
        t.line += b.iter().filter(|&&x| x == b'\n').count();
        Ok(b)
    }

    fn int(t: &mut Tokens<'_>, what: &dyn Fn() -> String) -> Result<i32, IoError> {
        take::<4>(t, what).map(i32::from_le_bytes)
    }

    fn format_error(t: &Tokens<'_>, msg: String) -> IoError {
        IoError::Format {
            path: t.path.to_path_buf(),
            msg,
        }
    }

    /// The file after `2.2 1 SIZE` on the format line.
    pub(super) fn parse(
        mut t: Tokens<'_>,
        data_size: u64,
        with_data: bool,
    ) -> Result<(MeshData, Vec<NodeData>), IoError> {
        if data_size != 8 {
            return Err(IoError::Unsupported {
                path: t.path.to_path_buf(),
                what: format!("binary MSH 2.2 with {data_size}-byte doubles (only 8)"),
            });
        }
        t.rest_of_line();
        match int(&mut t, &|| {
            "the byte-order integer after the format line".into()
        })? {
            1 => {}
            x if x.swap_bytes() == 1 => {
                return Err(IoError::Unsupported {
                    path: t.path.to_path_buf(),
                    what: "big-endian binary MSH 2.2".into(),
                })
            }
            x => {
                return Err(format_error(
                    &t,
                    format!(
                        "binary MSH 2.2: byte-order integer {x} after the format line (1 expected)"
                    ),
                ))
            }
        }
        t.expect(b"$EndMeshFormat")?;
        super::sections(t, with_data, super::Dialect::Binary22)
    }

    /// Node record `k` of `n`: its tag and coordinates.
    pub(super) fn node(t: &mut Tokens<'_>, k: u64, n: u64) -> Result<(u64, [f64; 3]), IoError> {
        let what = || format!("$Nodes: node {k} of {n}");
        let tag = int(t, &what)?;
        let mut p = [0.0; 3];
        for c in &mut p {
            *c = f64::from_le_bytes(take::<8>(t, &what)?);
        }
        let tag = u64::try_from(tag)
            .map_err(|_| format_error(t, format!("$Nodes: node {k} has tag {tag}")))?;
        Ok((tag, p))
    }

    pub(super) fn elements(
        t: &mut Tokens<'_>,
        nodes: &NodeMap,
        mesh: &mut MeshData,
    ) -> Result<(), IoError> {
        // An element is at least a tag and a node: 8 bytes.
        let n = t.count("number of elements", 8)?;
        t.rest_of_line();
        let mut read = 0u64;
        while read < n {
            let what = || format!("$Elements: the block header after {read} of {n} elements");
            let (ty, count, n_tags) = (int(t, &what)?, int(t, &what)?, int(t, &what)?);
            let Some(n_nodes) = element_nodes(i64::from(ty)) else {
                let first =
                    t.s.get(t.pos..t.pos + 4)
                        .map_or(0, |b| i32::from_le_bytes(b.try_into().unwrap_or_default()));
                return Err(IoError::UnsupportedElement {
                    path: t.path.to_path_buf(),
                    element_tag: u64::try_from(first).unwrap_or(0),
                    element_type: i64::from(ty),
                    line: None,
                });
            };
            let count = u64::try_from(count)
                .ok()
                .filter(|&c| c >= 1 && c <= n - read);
            let n_tags = usize::try_from(n_tags).ok();
            let (Some(count), Some(n_tags)) = (count, n_tags) else {
                return Err(format_error(
                    t,
                    format!("$Elements: a block after {read} of {n} elements declares a bad element or tag count"),
                ));
            };
            for k in 0..count {
                let what = || format!("$Elements: element {} of {n}", read + k);
                let etag = int(t, &what)?;
                let mut phys = 0u32;
                for j in 0..n_tags {
                    let tag = int(t, &what)?;
                    if j == 0 {
                        phys = u32::try_from(tag).map_err(|_| {
                            format_error(
                                t,
                                format!("element {etag}: physical tag {tag} is not a group"),
                            )
                        })?;
                    }
                }
                let mut v = [0u32; 3];
                for slot in v.iter_mut().take(n_nodes) {
                    let nt = int(t, &what)?;
                    *slot = u64::try_from(nt)
                        .ok()
                        .and_then(|nt| nodes.get(nt))
                        .ok_or_else(|| IoError::IndexOutOfRange {
                            path: t.path.to_path_buf(),
                            element: format!("element {etag}"),
                            index: i64::from(nt),
                            count: nodes.len,
                        })?;
                }
                push_element(mesh, i64::from(ty), v, phys);
            }
            read += count;
        }
        t.expect(b"$EndElements")?;
        Ok(())
    }
}

/// Parses `$PhysicalNames` out of a binary file (that section is always text).
fn physical_names_anywhere(bytes: &[u8], path: &Path) -> Result<Vec<Group>, IoError> {
    let key = b"$PhysicalNames";
    let Some(at) = bytes.windows(key.len()).position(|w| w == key) else {
        return Ok(Vec::new());
    };
    let mut t = Tokens::new(&bytes[at + key.len()..], path);
    t.line = line_of(bytes, at);
    physical_names(&mut t)
}

mod binary {
    //! Binary MSH 4.1 through `mshio`, guarded: the declared node and element counts are
    //! checked against the file size first, and a panic inside the parser is turned into
    //! an error rather than taking the program down.
    use super::*;
    use mshio::mshfile::ElementType;

    fn find(bytes: &[u8], key: &[u8]) -> Option<usize> {
        bytes.windows(key.len()).position(|w| w == key)
    }

    /// Reads the `k`-th size_t of a section header that starts right after `key\n`.
    fn header_sizes(bytes: &[u8], key: &[u8], size_t: usize) -> Option<[u64; 4]> {
        let start = find(bytes, key)? + key.len() + 1;
        let mut out = [0u64; 4];
        for (k, o) in out.iter_mut().enumerate() {
            let b = bytes.get(start + k * size_t..start + (k + 1) * size_t)?;
            *o = b
                .iter()
                .rev()
                .fold(0u64, |acc, &x| acc.wrapping_shl(8) | u64::from(x));
        }
        Some(out)
    }

    fn check(
        path: &Path,
        bytes: &[u8],
        key: &[u8],
        what: &str,
        per: u64,
        size_t: usize,
    ) -> Result<(), IoError> {
        let Some([_, n, _, _]) = header_sizes(bytes, key, size_t) else {
            return Ok(());
        };
        let possible = bytes.len() as u64 / per;
        if n > possible {
            return Err(IoError::CountTooLarge {
                path: path.to_path_buf(),
                what: what.into(),
                declared: n,
                possible,
            });
        }
        if n == 0 {
            return Err(IoError::Missing {
                path: path.to_path_buf(),
                what: format!("{what} (the section declares none)"),
            });
        }
        Ok(())
    }

    pub(super) fn parse(
        bytes: &[u8],
        path: &Path,
        data_size: u64,
    ) -> Result<(MeshData, NodeMap), IoError> {
        if data_size != 8 {
            return Err(IoError::Unsupported {
                path: path.to_path_buf(),
                what: format!("binary MSH with size_t of {data_size} bytes (only 8)"),
            });
        }
        let st = 8usize;
        if find(bytes, b"$Nodes").is_none() {
            return Err(IoError::Missing {
                path: path.to_path_buf(),
                what: "$Nodes section".into(),
            });
        }
        // A binary node is at least a tag and three doubles; an element a tag and a node.
        check(path, bytes, b"$Nodes", "number of nodes", 8 + 24, st)?;
        if find(bytes, b"$Elements").is_none() {
            return Err(IoError::Missing {
                path: path.to_path_buf(),
                what: "$Elements section".into(),
            });
        }
        check(path, bytes, b"$Elements", "number of elements", 16, st)?;
        let groups = physical_names_anywhere(bytes, path)?;
        let parsed =
            std::panic::catch_unwind(|| mshio::parse_msh_bytes(bytes).map_err(|e| e.to_string()));
        let msh = match parsed {
            Ok(Ok(m)) => m,
            Ok(Err(msg)) => {
                return Err(IoError::Format {
                    path: path.to_path_buf(),
                    msg: format!(
                        "binary MSH: {}",
                        msg.lines().next().unwrap_or("parse error")
                    ),
                })
            }
            Err(_) => {
                return Err(IoError::Format {
                    path: path.to_path_buf(),
                    msg: "binary MSH: malformed file (the parser gave up)".into(),
                })
            }
        };
        convert(msh, groups, path)
    }

    fn convert(
        msh: mshio::MshFile<u64, i32, f64>,
        groups: Vec<Group>,
        path: &Path,
    ) -> Result<(MeshData, NodeMap), IoError> {
        let missing = |what: &str| IoError::Missing {
            path: path.to_path_buf(),
            what: what.into(),
        };
        let mut entities = EntityTags::new();
        if let Some(e) = &msh.data.entities {
            let first = |p: &[i32]| p.first().map(|t| t.unsigned_abs());
            for c in &e.curves {
                if let Some(p) = first(&c.physical_tags) {
                    entities.insert((1, i64::from(c.tag)), p);
                }
            }
            for s in &e.surfaces {
                if let Some(p) = first(&s.physical_tags) {
                    entities.insert((2, i64::from(s.tag)), p);
                }
            }
        }
        let nodes = msh.data.nodes.ok_or_else(|| missing("$Nodes section"))?;
        let elements = msh
            .data
            .elements
            .ok_or_else(|| missing("$Elements section"))?;
        let mut mesh = MeshData {
            groups,
            ..MeshData::default()
        };
        let mut map = NodeMap::default();
        for block in &nodes.node_blocks {
            // Without explicit sparse tags mshio means tags min_node_tag, min_node_tag+1, ...
            let mut by_index: Vec<u64> = vec![0; block.nodes.len()];
            match &block.node_tags {
                Some(m) => {
                    for (&tag, &i) in m {
                        if let Some(slot) = by_index.get_mut(i) {
                            *slot = tag;
                        }
                    }
                }
                None => {
                    let base = nodes.min_node_tag + mesh.positions.len() as u64;
                    for (i, slot) in by_index.iter_mut().enumerate() {
                        *slot = base + i as u64;
                    }
                }
            }
            for (node, tag) in block.nodes.iter().zip(by_index) {
                let p = [node.x, node.y, node.z];
                let index = mesh.positions.len();
                if !p.iter().all(|c| c.is_finite()) {
                    return Err(IoError::NonFinite {
                        path: path.to_path_buf(),
                        vertex: index,
                        line: None,
                    });
                }
                let index = u32::try_from(index).map_err(|_| IoError::Unsupported {
                    path: path.to_path_buf(),
                    what: "more than 2^32 nodes".into(),
                })?;
                if !map.insert(tag, index) {
                    return Err(IoError::Format {
                        path: path.to_path_buf(),
                        msg: format!("node tag {tag} appears twice"),
                    });
                }
                mesh.positions.push(p);
            }
        }
        for block in &elements.element_blocks {
            let ty = block.element_type;
            if !matches!(ty, ElementType::Lin2 | ElementType::Tri3 | ElementType::Pnt) {
                return Err(IoError::UnsupportedElement {
                    path: path.to_path_buf(),
                    element_tag: block.elements.first().map_or(0, |e| e.element_tag),
                    element_type: ty as i64,
                    line: None,
                });
            }
            let phys = u8::try_from(block.entity_dim)
                .ok()
                .and_then(|d| entities.get(&(d, i64::from(block.entity_tag))))
                .copied()
                .unwrap_or(0);
            for e in &block.elements {
                let mut v = [0u32; 3];
                for (slot, nt) in v.iter_mut().zip(&e.nodes) {
                    *slot = map.get(*nt).ok_or_else(|| IoError::IndexOutOfRange {
                        path: path.to_path_buf(),
                        element: format!("element {}", e.element_tag),
                        index: i64::try_from(*nt).unwrap_or(i64::MAX),
                        count: map.len,
                    })?;
                }
                match ty {
                    ElementType::Lin2 => {
                        mesh.lines.push([v[0], v[1]]);
                        mesh.line_tags.push(phys);
                    }
                    ElementType::Tri3 => {
                        mesh.triangles.push(v);
                        mesh.triangle_tags.push(phys);
                    }
                    _ => {}
                }
            }
        }
        Ok((mesh, map))
    }
}

/// What both MSH writers emit: the named groups, and one entity per distinct tag.
struct Layout<'a> {
    named: Vec<&'a Group>,
    /// Each curve entity.
    curves: Vec<Entity<2>>,
    /// Each surface entity (at least one, so the nodes have a home).
    surfaces: Vec<Entity<3>>,
}

/// (physical tag, entity tag, bounding box, elements) of one written entity.
type Entity<const N: usize> = (u32, u32, [f64; 6], Vec<[u32; N]>);

fn bbox(mesh: &MeshData, pts: impl Iterator<Item = u32>) -> [f64; 6] {
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for v in pts {
        if let Some(p) = mesh.positions.get(v as usize) {
            for k in 0..3 {
                b[k] = b[k].min(p[k]);
                b[k + 3] = b[k + 3].max(p[k]);
            }
        }
    }
    if b[0] > b[3] {
        b = [0.0; 6];
    }
    b
}

/// One entity per distinct tag of `elements`, with its elements and bounding box.
fn entities<const N: usize>(
    mesh: &MeshData,
    elements: &[[u32; N]],
    tags: &[u32],
) -> Vec<Entity<N>> {
    distinct(tags)
        .iter()
        .map(|(&tag, &ent)| {
            let els: Vec<[u32; N]> = elements
                .iter()
                .zip(tags)
                .filter(|(_, &t)| t == tag)
                .map(|(e, _)| *e)
                .collect();
            let b = bbox(mesh, els.iter().flatten().copied());
            (tag, ent, b, els)
        })
        .collect()
}

fn layout(mesh: &MeshData) -> Layout<'_> {
    let named = mesh.groups.iter().filter(|g| g.tag != 0).collect();
    let curves = entities(mesh, &mesh.lines, &mesh.line_tags);
    let mut surfaces = entities(mesh, &mesh.triangles, &mesh.triangle_tags);
    if surfaces.is_empty() {
        surfaces.push((0, 1, bbox(mesh, 0..mesh.positions.len() as u32), Vec::new()));
    }
    Layout {
        named,
        curves,
        surfaces,
    }
}

fn physical_names_text(l: &Layout<'_>) -> String {
    let mut s = String::new();
    if !l.named.is_empty() {
        let _ = writeln!(s, "$PhysicalNames\n{}", l.named.len());
        for g in &l.named {
            let _ = writeln!(s, "{} {} \"{}\"", g.dim, g.tag, g.name.replace('"', "'"));
        }
        s.push_str("$EndPhysicalNames\n");
    }
    s
}

/// Writes MSH 4.1 ASCII: `$PhysicalNames` for the groups, one curve entity per line tag
/// and one surface entity per triangle tag (each carrying that physical tag), all nodes
/// in one block (node tag = vertex index + 1), then the line and triangle elements,
/// grouped by tag.
pub fn msh_to_string(mesh: &MeshData) -> String {
    msh_to_string_with_data(mesh, &[])
}

/// [`msh_to_string`] followed by one `$NodeData` section per field (time
/// 0, time step 0), listing the nodes whose values are not NaN.
pub fn msh_to_string_with_data(mesh: &MeshData, data: &[NodeData]) -> String {
    let l = layout(mesh);
    let mut s = String::with_capacity(64 + mesh.positions.len() * 48 + mesh.triangles.len() * 32);
    s.push_str("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
    s.push_str(&physical_names_text(&l));
    let _ = writeln!(s, "$Entities\n0 {} {} 0", l.curves.len(), l.surfaces.len());
    let entity = |s: &mut String, ent: u32, tag: u32, b: &[f64; 6]| {
        let _ = write!(s, "{ent}");
        for &x in b {
            s.push(' ');
            fmt_f64(s, x);
        }
        if tag == 0 {
            s.push_str(" 0 0\n");
        } else {
            let _ = writeln!(s, " 1 {tag} 0");
        }
    };
    for (tag, ent, b, _) in &l.curves {
        entity(&mut s, *ent, *tag, b);
    }
    for (tag, ent, b, _) in &l.surfaces {
        entity(&mut s, *ent, *tag, b);
    }
    s.push_str("$EndEntities\n");
    let n = mesh.positions.len();
    let _ = writeln!(s, "$Nodes\n1 {n} {} {n}", n.min(1));
    let _ = writeln!(s, "2 {} 0 {n}", l.surfaces[0].1);
    for i in 1..=n {
        let _ = writeln!(s, "{i}");
    }
    for p in &mesh.positions {
        fmt_point(&mut s, p);
    }
    s.push_str("$EndNodes\n");
    let n_el = mesh.lines.len() + mesh.triangles.len();
    let blocks = l.curves.len() + l.surfaces.iter().filter(|x| !x.3.is_empty()).count();
    let _ = writeln!(s, "$Elements\n{blocks} {n_el} {} {n_el}", n_el.min(1));
    let mut etag = 1usize;
    for (_, ent, _, els) in &l.curves {
        let _ = writeln!(s, "1 {ent} 1 {}", els.len());
        for e in els {
            let _ = writeln!(s, "{etag} {} {}", e[0] + 1, e[1] + 1);
            etag += 1;
        }
    }
    for (_, ent, _, els) in l.surfaces.iter().filter(|x| !x.3.is_empty()) {
        let _ = writeln!(s, "2 {ent} 2 {}", els.len());
        for e in els {
            let _ = writeln!(s, "{etag} {} {} {}", e[0] + 1, e[1] + 1, e[2] + 1);
            etag += 1;
        }
    }
    s.push_str("$EndElements\n");
    for d in data {
        node_data_text(&mut s, d, mesh.positions.len());
    }
    s
}

fn node_data_text(s: &mut String, d: &NodeData, n: usize) {
    let c = d.components.max(1);
    let listed = |v: usize| {
        d.values
            .get(v * c..(v + 1) * c)
            .filter(|x| x.iter().all(|x| !x.is_nan()))
    };
    let count = (0..n).filter(|&v| listed(v).is_some()).count();
    // Quotes and line breaks would end the name's string tag early.
    let name: String = d
        .name
        .chars()
        .map(|ch| if ch == '"' || ch == '\n' { '_' } else { ch })
        .collect();
    let _ = writeln!(s, "$NodeData\n1\n\"{name}\"\n1\n0\n3\n0\n{c}\n{count}");
    for v in 0..n {
        if let Some(x) = listed(v) {
            let _ = write!(s, "{}", v + 1);
            for &x in x {
                s.push(' ');
                fmt_f64(s, x);
            }
            s.push('\n');
        }
    }
    s.push_str("$EndNodeData\n");
}

/// Writes `mesh` and its fields as MSH 4.1 text, atomically, never onto
/// one of `inputs`.
pub fn write_msh_with_data(
    path: &Path,
    mesh: &MeshData,
    data: &[NodeData],
    inputs: &[&Path],
) -> Result<(), IoError> {
    mesh.validate(path)?;
    if let Some(d) = data
        .iter()
        .find(|d| d.components == 0 || d.values.len() != d.components * mesh.positions.len())
    {
        return Err(IoError::Invalid {
            path: path.to_path_buf(),
            msg: format!(
                "field {:?} has {} values for {} vertices of {} components",
                d.name,
                d.values.len(),
                mesh.positions.len(),
                d.components
            ),
        });
    }
    let text = msh_to_string_with_data(mesh, data);
    super::write_atomic(path, inputs, |w| w.write_all(text.as_bytes()))
}

/// Writes MSH 4.1 binary (little endian, 8-byte size_t, 4-byte int): the same content as
/// [`msh_to_string`], with positions stored as f64 bit for bit.
pub fn msh_to_binary(mesh: &MeshData) -> Vec<u8> {
    let l = layout(mesh);
    let mut b: Vec<u8> =
        Vec::with_capacity(256 + mesh.positions.len() * 32 + mesh.triangles.len() * 32);
    let st = |b: &mut Vec<u8>, v: usize| b.extend_from_slice(&(v as u64).to_le_bytes());
    let int = |b: &mut Vec<u8>, v: i32| b.extend_from_slice(&v.to_le_bytes());
    let dbl = |b: &mut Vec<u8>, v: f64| b.extend_from_slice(&v.to_le_bytes());
    b.extend_from_slice(b"$MeshFormat\n4.1 1 8\n");
    int(&mut b, 1);
    b.extend_from_slice(b"\n$EndMeshFormat\n");
    b.extend_from_slice(physical_names_text(&l).as_bytes());
    b.extend_from_slice(b"$Entities\n");
    for c in [0, l.curves.len(), l.surfaces.len(), 0] {
        st(&mut b, c);
    }
    let entity = |b: &mut Vec<u8>, ent: u32, tag: u32, bb: &[f64; 6]| {
        int(b, ent as i32);
        for &x in bb {
            dbl(b, x);
        }
        st(b, usize::from(tag != 0));
        if tag != 0 {
            int(b, tag as i32);
        }
        st(b, 0);
    };
    for (tag, ent, bb, _) in &l.curves {
        entity(&mut b, *ent, *tag, bb);
    }
    for (tag, ent, bb, _) in &l.surfaces {
        entity(&mut b, *ent, *tag, bb);
    }
    b.extend_from_slice(b"\n$EndEntities\n$Nodes\n");
    let n = mesh.positions.len();
    for v in [1, n, n.min(1), n] {
        st(&mut b, v);
    }
    int(&mut b, 2);
    int(&mut b, l.surfaces[0].1 as i32);
    int(&mut b, 0);
    st(&mut b, n);
    for i in 1..=n {
        st(&mut b, i);
    }
    for p in &mesh.positions {
        for &c in p {
            dbl(&mut b, c);
        }
    }
    b.extend_from_slice(b"\n$EndNodes\n$Elements\n");
    let n_el = mesh.lines.len() + mesh.triangles.len();
    let blocks = l.curves.len() + l.surfaces.iter().filter(|x| !x.3.is_empty()).count();
    for v in [blocks, n_el, n_el.min(1), n_el] {
        st(&mut b, v);
    }
    let mut etag = 1usize;
    for (_, ent, _, els) in &l.curves {
        for v in [1, *ent as i32, 1] {
            int(&mut b, v);
        }
        st(&mut b, els.len());
        for e in els {
            st(&mut b, etag);
            for &k in e {
                st(&mut b, k as usize + 1);
            }
            etag += 1;
        }
    }
    for (_, ent, _, els) in l.surfaces.iter().filter(|x| !x.3.is_empty()) {
        for v in [2, *ent as i32, 2] {
            int(&mut b, v);
        }
        st(&mut b, els.len());
        for e in els {
            st(&mut b, etag);
            for &k in e {
                st(&mut b, k as usize + 1);
            }
            etag += 1;
        }
    }
    b.extend_from_slice(b"\n$EndElements\n");
    b
}

/// Distinct tags in increasing order, each with its entity number (1, 2, ...).
fn distinct(tags: &[u32]) -> BTreeMap<u32, u32> {
    let mut m: BTreeMap<u32, u32> = tags.iter().map(|&t| (t, 0)).collect();
    for (k, v) in m.values_mut().enumerate() {
        *v = k as u32 + 1;
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(tags: [u64; 3]) -> String {
        format!(
            "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 3 1 {m}\n2 1 0 3\n{a}\n{b}\n{c}\n\
             0 0 0\n1 0 0\n0 1 0\n$EndNodes\n$Elements\n1 1 1 1\n2 1 2 1\n1 {c} {a} {b}\n$EndElements\n",
            m = tags.iter().max().unwrap(),
            a = tags[0],
            b = tags[1],
            c = tags[2]
        )
    }

    #[test]
    fn sparse_and_duplicate_node_tags() {
        let m = read_msh_bytes(file([10, 5_000_000_000, 7]).as_bytes(), "s.msh").unwrap();
        assert_eq!(m.triangles, vec![[2, 0, 1]]);
        let e = read_msh_bytes(file([10, 9, 10]).as_bytes(), "d.msh").unwrap_err();
        assert!(matches!(e, IoError::Parse { line: 9, .. }), "{e}");
        let e = read_msh_bytes(file([5_000_000_000, 9, 5_000_000_000]).as_bytes(), "d.msh")
            .unwrap_err();
        assert!(matches!(e, IoError::Parse { line: 9, .. }), "{e}");
    }

    fn data_dir() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data")
    }

    #[test]
    fn node_data_text_sparse_and_named_with_spaces() {
        let (m, data) = read_msh_with_data(&data_dir().join("fields.msh")).unwrap();
        assert_eq!(m.positions.len(), 9);
        let t = &data[0];
        assert_eq!((t.name.as_str(), t.components), ("temperature", 1));
        assert_eq!(t.values[4], 1.75);
        let f = &data[1];
        assert_eq!((f.name.as_str(), f.components), ("flow velocity", 3));
        // Node tag 9 is vertex 8; vertices the section does not list are NaN.
        assert_eq!(&f.values[24..27], &[1.0, 0.0, 0.0]);
        assert_eq!(&f.values[3..6], &[-1.0, 0.5, 0.0]);
        assert!(f.values[0].is_nan());
        // The plain reader gives the same mesh.
        assert_eq!(read_msh(&data_dir().join("fields.msh")).unwrap(), m);
    }

    #[test]
    fn msh22_reads_as_its_msh41_twin() {
        // Both written by Gmsh from one model; the 2.2 file also carries a
        // $NodeData field (x + y).
        let (old, data) = read_msh_with_data(&data_dir().join("msh22.msh")).unwrap();
        let new = read_msh(&data_dir().join("msh22_as41.msh")).unwrap();
        assert_eq!(old.positions, new.positions);
        assert_eq!(old.triangles, new.triangles);
        assert_eq!(old.lines, new.lines);
        assert_eq!(old.line_tags, new.line_tags);
        assert_eq!(old.triangle_tags, new.triangle_tags);
        assert_eq!(old.groups, new.groups);
        assert_eq!(data.len(), 1);
        for (p, v) in old.positions.iter().zip(&data[0].values) {
            assert_eq!(*v, p[0] + p[1]);
        }
    }

    #[test]
    fn binary_msh22_reads_as_its_ascii_twin() {
        // Gmsh wrote the binary file from the ASCII one, with its field, and
        // numbered the nodes in another order: compare by coordinates.
        let (text, text_data) = read_msh_with_data(&data_dir().join("msh22.msh")).unwrap();
        let (bin, bin_data) = read_msh_with_data(&data_dir().join("msh22_binary.msh")).unwrap();
        let cells = |m: &MeshData| {
            let key = |v: u32| m.positions[v as usize].map(f64::to_bits);
            let mut t: Vec<_> = m
                .triangles
                .iter()
                .zip(&m.triangle_tags)
                .map(|(t, &g)| (t.map(key), g))
                .collect();
            let mut l: Vec<_> = m
                .lines
                .iter()
                .zip(&m.line_tags)
                .map(|(l, &g)| (l.map(key), g))
                .collect();
            t.sort_unstable();
            l.sort_unstable();
            (t, l)
        };
        assert_eq!(bin.positions.len(), text.positions.len());
        assert_eq!(cells(&bin), cells(&text));
        assert_eq!(bin.groups, text.groups);
        assert!(!bin.lines.is_empty() && bin.groups.len() == 3);
        let field = |m: &MeshData, d: &[NodeData]| {
            let mut v: Vec<_> = m
                .positions
                .iter()
                .zip(&d[0].values)
                .map(|(p, x)| (p.map(f64::to_bits), x.to_bits()))
                .collect();
            v.sort_unstable();
            v
        };
        assert_eq!(bin_data.len(), 1);
        assert_eq!(bin_data[0].name, text_data[0].name);
        assert_eq!(field(&bin, &bin_data), field(&text, &text_data));
    }

    /// An element as `(tag, tags, nodes)`.
    type Element22 = (i32, Vec<i32>, Vec<i32>);

    /// A binary MSH 2.2 file of nodes `(tag, x, y)` and element blocks
    /// `(type, ntags, elements)`, with `order` as its byte-order integer.
    fn msh22_binary(
        order: i32,
        nodes: &[(i32, f64, f64)],
        blocks: &[(i32, i32, Vec<Element22>)],
        declared_elements: usize,
    ) -> Vec<u8> {
        let mut b = b"$MeshFormat\n2.2 1 8\n".to_vec();
        b.extend(order.to_le_bytes());
        b.extend(format!("\n$EndMeshFormat\n$Nodes\n{}\n", nodes.len()).bytes());
        for &(tag, x, y) in nodes {
            b.extend(tag.to_le_bytes());
            for c in [x, y, 0.0] {
                b.extend(c.to_le_bytes());
            }
        }
        b.extend(format!("\n$EndNodes\n$Elements\n{declared_elements}\n").bytes());
        for (ty, ntags, els) in blocks {
            b.extend(ty.to_le_bytes());
            b.extend((els.len() as i32).to_le_bytes());
            b.extend(ntags.to_le_bytes());
            for (tag, tags, vs) in els {
                for x in std::iter::once(tag).chain(tags).chain(vs) {
                    b.extend(x.to_le_bytes());
                }
            }
        }
        b.extend(b"\n$EndElements\n");
        b
    }

    #[test]
    fn binary_msh22_errors_name_the_problem() {
        let nodes = [(1, 0.0, 0.0), (2, 1.0, 0.0), (3, 0.0, 1.0)];
        let tri = |v: Vec<i32>| vec![(7, vec![4, 1], v)];
        let ok = msh22_binary(
            1,
            &nodes,
            &[
                (2, 2, tri(vec![1, 2, 3])),
                (1, 2, vec![(8, vec![5, 2], vec![1, 2])]),
            ],
            2,
        );
        let m = read_msh_bytes(&ok, "ok.msh").unwrap();
        assert_eq!(
            (m.triangles.clone(), m.triangle_tags.clone()),
            (vec![[0, 1, 2]], vec![4])
        );
        assert_eq!(
            (m.lines.clone(), m.line_tags.clone()),
            (vec![[0, 1]], vec![5])
        );
        let err = |b: &[u8]| read_msh_bytes(b, "b.msh").unwrap_err().to_string();
        let e = err(&msh22_binary(
            1i32.swap_bytes(),
            &nodes,
            &[(2, 2, tri(vec![1, 2, 3]))],
            1,
        ));
        assert!(e.contains("big-endian"), "{e}");
        let e = err(&msh22_binary(1, &nodes, &[(2, 2, tri(vec![1, 2, 9]))], 1));
        assert!(e.contains("element 7") && e.contains("index 9"), "{e}");
        let e = err(&msh22_binary(
            1,
            &nodes,
            &[(3, 2, tri(vec![1, 2, 3, 3]))],
            1,
        ));
        assert!(e.contains("element 7") && e.contains("type 3"), "{e}");
        // A block of more elements than the section declares.
        let two = vec![
            (7, vec![4, 1], vec![1, 2, 3]),
            (9, vec![4, 1], vec![1, 3, 2]),
        ];
        let e = err(&msh22_binary(1, &nodes, &[(2, 2, two)], 1));
        assert!(e.contains("bad element or tag count"), "{e}");
        let mut cut = msh22_binary(1, &nodes, &[(2, 2, tri(vec![1, 2, 3]))], 1);
        cut.truncate(cut.len() - 30);
        let e = err(&cut);
        assert!(
            e.contains("truncated") && e.contains("element 0 of 1"),
            "{e}"
        );
        let e = err(&msh22_binary(
            1,
            &[(1, f64::NAN, 0.0), (2, 1.0, 0.0), (3, 0.0, 1.0)],
            &[(2, 2, tri(vec![1, 2, 3]))],
            1,
        ));
        assert!(e.contains("non-finite"), "{e}");
    }

    #[test]
    fn msh22_errors_name_their_place() {
        let head = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n1 0 0 0\n2 1 0 0\n3 0 1 0\n$EndNodes\n";
        let ok = format!("{head}$Elements\n1\n1 2 2 7 1 1 2 3\n$EndElements\n");
        let m = read_msh_bytes(ok.as_bytes(), "ok.msh").unwrap();
        assert_eq!(
            (m.triangles.clone(), m.triangle_tags.clone()),
            (vec![[0, 1, 2]], vec![7])
        );
        let quad = format!("{head}$Elements\n1\n4 3 2 7 1 1 2 3 3\n$EndElements\n");
        let e = read_msh_bytes(quad.as_bytes(), "q.msh").unwrap_err();
        assert!(
            matches!(
                e,
                IoError::UnsupportedElement {
                    element_tag: 4,
                    element_type: 3,
                    line: Some(12),
                    ..
                }
            ),
            "{e}"
        );
        let missing = format!("{head}$Elements\n1\n1 2 2 7 1 1 2 9\n$EndElements\n");
        let e = read_msh_bytes(missing.as_bytes(), "m.msh").unwrap_err();
        assert!(
            matches!(e, IoError::IndexOutOfRange { index: 9, .. }),
            "{e}"
        );
        let short = format!("{head}$Elements\n2\n1 2 2 7 1 1 2 3\n$EndElements\n");
        assert!(read_msh_bytes(short.as_bytes(), "s.msh").is_err());
        let v3 = "$MeshFormat\n3.0 0 8\n$EndMeshFormat\n";
        let e = read_msh_bytes(v3.as_bytes(), "v.msh").unwrap_err();
        assert!(e.to_string().contains("MSH version 3.0"), "{e}");
    }

    #[test]
    fn node_data_binary_from_another_writer() {
        // Written by meshio: 4-byte node tags, then the values as doubles.
        let (m, data) = read_msh_with_data(&data_dir().join("fields_binary.msh")).unwrap();
        assert_eq!(m.triangles.len(), 4);
        let t = data.iter().find(|d| d.name == "temperature").unwrap();
        assert_eq!(t.values, vec![1.0, 2.0, 3.0, 4.0, 2.5]);
        let f = data.iter().find(|d| d.name == "flow").unwrap();
        assert_eq!(&f.values[12..15], &[0.25, 0.5, 0.0]);
    }

    #[test]
    fn node_data_round_trip() {
        let (m, data) = read_msh_with_data(&data_dir().join("fields.msh")).unwrap();
        let text = msh_to_string_with_data(&m, &data);
        let (back_mesh, back) = read_msh_bytes_with_data(text.as_bytes(), "rt.msh").unwrap();
        assert_eq!(back_mesh, m);
        assert_eq!(back.len(), 2);
        for (a, b) in data.iter().zip(&back) {
            assert_eq!((&a.name, a.components), (&b.name, b.components));
            for (x, y) in a.values.iter().zip(&b.values) {
                assert!(x == y || (x.is_nan() && y.is_nan()), "{x} != {y}");
            }
        }
    }

    #[test]
    fn bad_node_data_is_refused_with_its_place() {
        let base = std::fs::read_to_string(data_dir().join("square.msh")).unwrap();
        let lines = base.lines().count();
        let with = |section: &str| {
            read_msh_bytes_with_data(format!("{base}{section}").as_bytes(), "bad.msh").unwrap_err()
        };
        let e = with("$NodeData\n1\n\"t\"\n1\n0\n3\n0\n1\n1\n42 1\n$EndNodeData\n");
        assert!(
            matches!(e, IoError::Parse { line, .. } if line == lines + 10),
            "{e}"
        );
        assert!(e.to_string().contains("node tag 42"), "{e}");
        let e = with("$NodeData\n1\n\"t\"\n1\n0\n3\n0\n2\n1\n1 1 1\n$EndNodeData\n");
        assert!(e.to_string().contains("2 components"), "{e}");
        let e = with("$NodeData\n1\n\"t\"\n1\n0\n3\n0\n1\n99999\n1 1\n$EndNodeData\n");
        assert!(matches!(e, IoError::CountTooLarge { .. }), "{e}");
        let e = with("$NodeData\n1\n\"t\"\n1\n0\n3\n0\n1\n1\n1 nan\n$EndNodeData\n");
        assert!(matches!(e, IoError::NonFinite { vertex: 0, .. }), "{e}");
        let e = with("$NodeData\n1\n\"t\"\n1\n0\n2\n0\n1\n$EndNodeData\n");
        assert!(e.to_string().contains("integer tags"), "{e}");
        // A binary file cut inside its records.
        let bin = std::fs::read(data_dir().join("fields_binary.msh")).unwrap();
        let cut = bin
            .windows(13)
            .position(|w| w == b"$EndNodeData\n")
            .unwrap()
            - 10;
        // The whole file fails in the binary mesh parser; the records alone
        // fail in ours, with a typed error rather than a read past the end.
        let e = read_msh_bytes_with_data(&bin[..cut], "cut.msh").unwrap_err();
        assert!(matches!(e, IoError::Format { .. }), "{e}");
        let mut map = NodeMap::default();
        for tag in 1..=5 {
            map.insert(tag, tag as u32 - 1);
        }
        let e = binary_node_data(&bin[..cut], Path::new("cut.msh"), &map, 5).unwrap_err();
        assert!(
            matches!(e, IoError::Truncated { .. } | IoError::CountTooLarge { .. }),
            "{e}"
        );
        // The plain reader skips what it does not need.
        assert!(read_msh_bytes(
            format!("{base}$NodeData\n1\n\"t\"\n1\n0\n3\n0\n2\n1\n1 1 1\n$EndNodeData\n")
                .as_bytes(),
            "ok.msh"
        )
        .is_ok());
    }
}
