//! A whitespace tokenizer with line numbers, shared by the text-format readers.

use super::IoError;
use std::path::Path;

/// `b` without a leading UTF-8 byte-order mark (which editors on Windows
/// write at the start of text files).
pub(crate) fn without_bom(b: &[u8]) -> &[u8] {
    b.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(b)
}

/// At most 40 characters of `w`, for error messages.
pub(crate) fn lossy(w: &[u8]) -> String {
    String::from_utf8_lossy(w).chars().take(40).collect()
}

/// Whitespace-separated tokens with line numbers.
pub(crate) struct Tokens<'a> {
    pub(crate) s: &'a [u8],
    pub(crate) pos: usize,
    pub(crate) line: usize,
    pub(crate) path: &'a Path,
}

impl<'a> Tokens<'a> {
    pub(crate) fn new(s: &'a [u8], path: &'a Path) -> Self {
        Tokens {
            s,
            pos: 0,
            line: 1,
            path,
        }
    }

    pub(crate) fn skip_ws(&mut self) {
        while let Some(&b) = self.s.get(self.pos) {
            if !b.is_ascii_whitespace() {
                break;
            }
            if b == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
    }

    pub(crate) fn next(&mut self) -> Option<(&'a [u8], usize)> {
        self.skip_ws();
        let start = self.pos;
        while self
            .s
            .get(self.pos)
            .is_some_and(|b| !b.is_ascii_whitespace())
        {
            self.pos += 1;
        }
        (self.pos > start).then(|| (&self.s[start..self.pos], self.line))
    }

    pub(crate) fn remaining(&self) -> u64 {
        (self.s.len() - self.pos.min(self.s.len())) as u64
    }

    pub(crate) fn err_at(&self, line: usize, msg: String) -> IoError {
        IoError::Parse {
            path: self.path.to_path_buf(),
            line,
            msg,
        }
    }

    pub(crate) fn err(&self, msg: String) -> IoError {
        self.err_at(self.line, msg)
    }

    pub(crate) fn word(&mut self, what: &str) -> Result<(&'a [u8], usize), IoError> {
        self.next().ok_or_else(|| IoError::Truncated {
            path: self.path.to_path_buf(),
            what: format!("{what} expected after line {}", self.line),
        })
    }

    pub(crate) fn expect(&mut self, want: &[u8]) -> Result<(), IoError> {
        let (w, line) = self.word(&lossy(want))?;
        if w == want {
            Ok(())
        } else {
            Err(self.err_at(
                line,
                format!("expected `{}`, found `{}`", lossy(want), lossy(w)),
            ))
        }
    }

    pub(crate) fn parse<T: std::str::FromStr>(
        &mut self,
        what: &str,
    ) -> Result<(T, usize), IoError> {
        let (w, line) = self.word(what)?;
        std::str::from_utf8(w)
            .ok()
            .and_then(|s| s.parse().ok())
            .map(|v| (v, line))
            .ok_or_else(|| self.err_at(line, format!("invalid {what} `{}`", lossy(w))))
    }

    pub(crate) fn u64(&mut self, what: &str) -> Result<u64, IoError> {
        self.parse(what).map(|(v, _)| v)
    }

    pub(crate) fn i64(&mut self, what: &str) -> Result<i64, IoError> {
        self.parse(what).map(|(v, _)| v)
    }

    pub(crate) fn f64(&mut self, what: &str) -> Result<(f64, usize), IoError> {
        self.parse(what)
    }

    /// A count of items that each take at least `min_bytes` bytes: refused when the rest
    /// of the file cannot hold them, so no allocation is ever sized by a bogus count.
    pub(crate) fn count(&mut self, what: &str, min_bytes: u64) -> Result<u64, IoError> {
        let n = self.u64(what)?;
        let possible = self.remaining() / min_bytes;
        if n > possible {
            return Err(IoError::CountTooLarge {
                path: self.path.to_path_buf(),
                what: format!("{what} (line {})", self.line),
                declared: n,
                possible,
            });
        }
        Ok(n)
    }

    pub(crate) fn skip_to(&mut self, end: &[u8], start_line: usize) -> Result<(), IoError> {
        while let Some((w, _)) = self.next() {
            if w == end {
                return Ok(());
            }
        }
        Err(IoError::Truncated {
            path: self.path.to_path_buf(),
            what: format!(
                "`{}` for the section opened on line {start_line}",
                lossy(end)
            ),
        })
    }
}

impl<'a> Tokens<'a> {
    /// The rest of the current line (without the newline), moving past it.
    pub(crate) fn rest_of_line(&mut self) -> &'a [u8] {
        let start = self.pos.min(self.s.len());
        let len = self.s[start..]
            .iter()
            .position(|&b| b == b'\n')
            .unwrap_or(self.s.len() - start);
        self.pos = start + len;
        if self.pos < self.s.len() {
            self.pos += 1;
            self.line += 1;
        }
        &self.s[start..start + len]
    }
}

/// Writes `x y z` and a line break, each coordinate as [`fmt_f64`] does.
pub(crate) fn fmt_point(out: &mut String, p: &[f64; 3]) {
    fmt_f64(out, p[0]);
    out.push(' ');
    fmt_f64(out, p[1]);
    out.push(' ');
    fmt_f64(out, p[2]);
    out.push('\n');
}

/// Formats an f64 with the shortest representation that reads back to the same value,
/// in exponent form for very large or small magnitudes so no number is written with
/// hundreds of zeros. `ryu` (already in the tree through `serde_json`) does this several
/// times faster than `core::fmt`; a trailing `.0` is dropped, so integers stay short.
pub(crate) fn fmt_f64(out: &mut String, x: f64) {
    let mut b = ryu::Buffer::new();
    let t = b.format(x);
    out.push_str(t.strip_suffix(".0").unwrap_or(t));
}

/// Appends the decimal digits of `n`.
pub(crate) fn fmt_u32(out: &mut String, n: u32) {
    out.push_str(itoa::Buffer::new().format(n));
}
