//! Why a motion is rejected: what the file says, what it names, and where
//! along its path the boundary would go wrong.

use thiserror::Error;

/// Why a motion was rejected.
#[derive(Debug, Error, PartialEq)]
pub enum MotionError {
    /// The text is not JSON.
    #[error("motion file, line {line}: {message}")]
    Json {
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A key the schema does not know: a misspelt key must not be ignored.
    #[error("motion file, {at}: unknown key {key:?} (known keys: {known})")]
    UnknownKey {
        /// Where: `top level`, `moves[0]`, `moves[1].keyframes[2]`, ...
        at: String,
        /// The key.
        key: String,
        /// The keys allowed there, comma-separated.
        known: &'static str,
    },
    /// A value of the wrong type, or a missing key.
    #[error("motion file, {at}: {message}")]
    Schema {
        /// Where, as for [`MotionError::UnknownKey`].
        at: String,
        /// What is wrong.
        message: String,
    },
    /// `frames` is not a positive integer of sensible size.
    #[error("motion file: \"frames\" must be a whole number from 1 to {max}, found {found}")]
    BadFrames {
        /// The value as written.
        found: String,
        /// The largest accepted value.
        max: usize,
    },
    /// A move's combination of transforms or keyframes is not allowed.
    #[error("move {index} (boundary {boundary:?}): {message}")]
    BadMove {
        /// Index in `moves`.
        index: usize,
        /// Its group.
        boundary: String,
        /// What is wrong.
        message: String,
    },
    /// Keyframe times that do not strictly increase.
    #[error(
        "move {index} (boundary {boundary:?}): keyframe {keyframe} has time {time}, \
         not after keyframe {}'s time {previous} (times must increase)",
        keyframe - 1
    )]
    KeyframeOrder {
        /// Index in `moves`.
        index: usize,
        /// Its group.
        boundary: String,
        /// Index of the offending keyframe (at least 1).
        keyframe: usize,
        /// Its time.
        time: f64,
        /// The time of the keyframe before it.
        previous: f64,
    },
    /// A number in the motion is not finite.
    #[error("move {index} (boundary {boundary:?}) has a non-finite number")]
    NonFinite {
        /// Index in `moves`.
        index: usize,
        /// Its group.
        boundary: String,
    },
    /// The group named by a move does not exist.
    #[error(
        "unknown boundary group {name:?} ({})",
        if known.is_empty() {
            "the mesh names no boundary group: give its curves Gmsh physical names \
             (Physical Curve), or move vertices one by one with a CSV of vertex,x,y"
                .to_string()
        } else {
            format!("known: {known}")
        }
    )]
    UnknownGroup {
        /// The name.
        name: String,
        /// Known names, comma-separated.
        known: String,
    },
    /// A vertex of two groups gets two different targets.
    #[error("vertex {vertex} is in groups {first:?} and {second:?}, which move it differently")]
    Inconsistent {
        /// The vertex.
        vertex: u32,
        /// First group moving it.
        first: String,
        /// Second group moving it.
        second: String,
    },
    /// A move sends a vertex to an infinite or undefined position (numbers
    /// too large for the mesh's coordinates).
    #[error("the move of boundary {boundary:?} sends vertex {vertex} to a non-finite position")]
    NonFiniteTarget {
        /// The vertex.
        vertex: u32,
        /// The group moving it.
        boundary: String,
    },
    /// A CSV line is malformed.
    #[error("targets CSV, line {line}: {message}")]
    Csv {
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A boundary edge names a vertex that does not exist.
    #[error("boundary edge {edge:?} names a vertex beyond the {vertices} vertices")]
    EdgeOutOfRange {
        /// The edge.
        edge: [u32; 2],
        /// Number of vertices.
        vertices: usize,
    },
    /// Two boundary edges intersect after the move.
    #[error("the moved boundary self-intersects: edge {a:?} crosses edge {b:?}")]
    SelfIntersection {
        /// First edge (vertex pair).
        a: [u32; 2],
        /// Second edge.
        b: [u32; 2],
    },
    /// Along the path: two boundary edges intersect at a frame.
    #[error(
        "frame {frame} (time {time}): boundary edge {a:?} of {a_body} crosses or touches edge {b:?} of {b_body}"
    )]
    Crossing {
        /// The frame.
        frame: usize,
        /// Its time.
        time: f64,
        /// First edge.
        a: [u32; 2],
        /// The boundary loop of `a`, by its group names.
        a_body: String,
        /// Second edge.
        b: [u32; 2],
        /// The boundary loop of `b`.
        b_body: String,
    },
    /// Along the path: a body is no longer inside a loop it started in (for
    /// a hole, the domain's outer boundary).
    #[error(
        "frame {frame} (time {time}): {body} leaves the domain (its vertex {vertex} is no longer inside {container})"
    )]
    LeavesDomain {
        /// The frame.
        frame: usize,
        /// Its time.
        time: f64,
        /// The body, by its group names.
        body: String,
        /// A vertex of it.
        vertex: u32,
        /// The loop it left.
        container: String,
    },
    /// Along the path: one body lies inside another.
    #[error(
        "frame {frame} (time {time}): {body} and {other} overlap (vertex {vertex} of {body} is inside {other})"
    )]
    Overlap {
        /// The frame.
        frame: usize,
        /// Its time.
        time: f64,
        /// The body inside.
        body: String,
        /// The body around it.
        other: String,
        /// A vertex of `body`.
        vertex: u32,
    },
    /// Along the path: the targets of a frame cannot be resolved.
    #[error("frame {frame} (time {time}): {source}")]
    AtFrame {
        /// The frame.
        frame: usize,
        /// Its time.
        time: f64,
        /// Why.
        source: Box<MotionError>,
    },
}
