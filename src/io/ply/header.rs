//! The PLY header: format line, elements and their properties, up to `end_header`.

use super::PlyEncoding;
use crate::io::text::lossy;
use crate::io::IoError;
use std::path::Path;

/// A PLY scalar type (each has a C name and a sized alias).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(w: &str) -> Option<Scalar> {
        Some(match w {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    /// Bytes in the binary encodings.
    pub(crate) fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    pub(crate) fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }
}

/// A property: one scalar, or a list of scalars preceded by its length.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug, Clone)]
pub(crate) struct Property {
    pub(crate) name: String,
    pub(crate) kind: Kind,
}

#[derive(Debug, Clone)]
pub(crate) struct Element {
    pub(crate) name: String,
    pub(crate) count: u64,
    pub(crate) props: Vec<Property>,
    /// The header line that declares it.
    pub(crate) line: usize,
}

impl Element {
    /// The fewest bytes one row can take: every scalar and list length present, lists
    /// empty; in ASCII one digit and one separator per value.
    pub(crate) fn min_row_bytes(&self, encoding: PlyEncoding) -> u64 {
        self.props
            .iter()
            .map(|p| match (encoding, p.kind) {
                (PlyEncoding::Ascii, _) => 2,
                (_, Kind::Scalar(s) | Kind::List { count: s, .. }) => s.size() as u64,
            })
            .sum()
    }

    /// The position of the property called `name`.
    pub(crate) fn find(&self, name: &str) -> Option<usize> {
        self.props.iter().position(|p| p.name == name)
    }
}

#[derive(Debug)]
pub(crate) struct Header {
    pub(crate) encoding: PlyEncoding,
    pub(crate) elements: Vec<Element>,
    /// Byte offset of the first byte after `end_header` and its line break.
    pub(crate) body_start: usize,
    /// 1-based line number of the first body line (ASCII).
    pub(crate) body_line: usize,
}

/// Parses the header at the start of `bytes`.
pub(crate) fn parse_header(bytes: &[u8], path: &Path) -> Result<Header, IoError> {
    let err = |line: usize, msg: String| IoError::Parse {
        path: path.to_path_buf(),
        line,
        msg,
    };
    let mut pos = 0usize;
    let mut line = 0usize;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        if pos >= bytes.len() {
            return Err(IoError::Truncated {
                path: path.to_path_buf(),
                what: format!("`end_header` expected after line {line}"),
            });
        }
        let rest = &bytes[pos..];
        let len = rest.iter().position(|&b| b == b'\n');
        let raw = &rest[..len.unwrap_or(rest.len())];
        pos += raw.len() + usize::from(len.is_some());
        line += 1;
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        if line == 1 {
            if raw != b"ply" {
                return Err(err(1, "expected `ply` on the first line".into()));
            }
            continue;
        }
        let text = std::str::from_utf8(raw)
            .map_err(|_| err(line, "the header is not ASCII text".into()))?;
        let mut words = text.split_ascii_whitespace();
        let Some(keyword) = words.next() else {
            continue;
        };
        match keyword {
            "comment" | "obj_info" => {}
            "format" => {
                let enc = match words.next() {
                    Some("ascii") => PlyEncoding::Ascii,
                    Some("binary_little_endian") => PlyEncoding::BinaryLittleEndian,
                    Some("binary_big_endian") => PlyEncoding::BinaryBigEndian,
                    w => {
                        return Err(err(
                            line,
                            format!(
                                "unknown format `{}` (expected ascii, binary_little_endian \
                                 or binary_big_endian)",
                                w.unwrap_or("")
                            ),
                        ))
                    }
                };
                match words.next() {
                    Some("1.0" | "1") => {}
                    v => {
                        return Err(err(
                            line,
                            format!("unsupported PLY version `{}`", v.unwrap_or("")),
                        ))
                    }
                }
                encoding = Some(enc);
            }
            "element" => {
                let (Some(name), Some(count), None) = (words.next(), words.next(), words.next())
                else {
                    return Err(err(line, "expected `element NAME COUNT`".into()));
                };
                let count = count
                    .parse()
                    .map_err(|_| err(line, format!("invalid element count `{count}`")))?;
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    props: Vec::new(),
                    line,
                });
            }
            "property" => {
                let Some(element) = elements.last_mut() else {
                    return Err(err(line, "a property before any element".into()));
                };
                let ty = |w: Option<&str>| -> Result<Scalar, IoError> {
                    let w = w.unwrap_or("");
                    Scalar::parse(w).ok_or_else(|| {
                        err(
                            line,
                            format!("unknown property type `{}`", lossy(w.as_bytes())),
                        )
                    })
                };
                let first = words.next();
                let kind = if first == Some("list") {
                    let count = ty(words.next())?;
                    if !count.is_integer() {
                        return Err(err(line, "a list length must be an integer type".into()));
                    }
                    let item = ty(words.next())?;
                    Kind::List { count, item }
                } else {
                    Kind::Scalar(ty(first)?)
                };
                let (Some(name), None) = (words.next(), words.next()) else {
                    return Err(err(line, "expected `property TYPE NAME`".into()));
                };
                element.props.push(Property {
                    name: name.to_string(),
                    kind,
                });
            }
            "end_header" => {
                let encoding = encoding
                    .ok_or_else(|| err(line, "`end_header` before any `format` line".into()))?;
                return Ok(Header {
                    encoding,
                    elements,
                    body_start: pos,
                    body_line: line + 1,
                });
            }
            w => {
                return Err(err(
                    line,
                    format!("unknown header keyword `{}`", lossy(w.as_bytes())),
                ))
            }
        }
    }
}
