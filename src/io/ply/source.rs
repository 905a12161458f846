//! The two ways a PLY body holds its values: whitespace-separated ASCII rows, one per
//! line, or packed binary numbers of either byte order.

use super::header::Scalar;

/// Why a value could not be read (the caller adds which element and row).
pub(crate) enum Fault {
    /// The data ends first.
    End,
    /// The value is malformed.
    Bad(String),
}

/// A reader of the values of consecutive rows.
pub(crate) trait Source {
    /// Moves to the next row (in ASCII, the next non-blank line).
    fn begin_row(&mut self) -> Result<(), Fault>;
    /// Checks nothing is left of the row (in ASCII, of its line).
    fn end_row(&mut self) -> Result<(), Fault>;
    /// A value of an integer type.
    fn int(&mut self, s: Scalar) -> Result<i64, Fault>;
    /// A value of any type, as f64.
    fn float(&mut self, s: Scalar) -> Result<f64, Fault>;
    /// Skips `n` values of type `s`.
    fn skip(&mut self, s: Scalar, n: u64) -> Result<(), Fault>;
    /// Skips `rows` rows of `row_bytes` bytes each at once, when the encoding allows it
    /// (binary); returns false to ask for row-by-row skipping.
    fn skip_rows(&mut self, rows: u64, row_bytes: u64) -> Result<bool, Fault>;
    /// Bytes not read yet.
    fn remaining(&self) -> u64;
    /// The line of the current row (ASCII only).
    fn line(&self) -> Option<usize>;
    /// The byte offset reached, for messages.
    fn offset(&self) -> usize;
}

/// Packed binary values.
pub(crate) struct Binary<'a> {
    pub(crate) bytes: &'a [u8],
    pub(crate) pos: usize,
    pub(crate) big_endian: bool,
}

macro_rules! number {
    ($self:ident, $t:ty) => {
        $self.take().map(|a| {
            if $self.big_endian {
                <$t>::from_be_bytes(a)
            } else {
                <$t>::from_le_bytes(a)
            }
        })
    };
}

impl Binary<'_> {
    fn take<const N: usize>(&mut self) -> Result<[u8; N], Fault> {
        let end = self.pos.checked_add(N).ok_or(Fault::End)?;
        let a: [u8; N] = self
            .bytes
            .get(self.pos..end)
            .and_then(|s| s.try_into().ok())
            .ok_or(Fault::End)?;
        self.pos = end;
        Ok(a)
    }
}

impl Source for Binary<'_> {
    fn begin_row(&mut self) -> Result<(), Fault> {
        Ok(())
    }

    fn end_row(&mut self) -> Result<(), Fault> {
        Ok(())
    }

    fn int(&mut self, s: Scalar) -> Result<i64, Fault> {
        match s {
            Scalar::I8 => number!(self, i8).map(i64::from),
            Scalar::U8 => number!(self, u8).map(i64::from),
            Scalar::I16 => number!(self, i16).map(i64::from),
            Scalar::U16 => number!(self, u16).map(i64::from),
            Scalar::I32 => number!(self, i32).map(i64::from),
            Scalar::U32 => number!(self, u32).map(i64::from),
            Scalar::F32 | Scalar::F64 => Err(Fault::Bad("an integer expected".into())),
        }
    }

    fn float(&mut self, s: Scalar) -> Result<f64, Fault> {
        match s {
            Scalar::F32 => number!(self, f32).map(f64::from),
            Scalar::F64 => number!(self, f64),
            _ => self.int(s).map(|v| v as f64),
        }
    }

    fn skip(&mut self, s: Scalar, n: u64) -> Result<(), Fault> {
        self.skip_rows(n, s.size() as u64).map(|_| ())
    }

    fn skip_rows(&mut self, rows: u64, row_bytes: u64) -> Result<bool, Fault> {
        let len = rows.checked_mul(row_bytes).ok_or(Fault::End)?;
        if len > self.remaining() {
            self.pos = self.bytes.len();
            return Err(Fault::End);
        }
        self.pos += len as usize;
        Ok(true)
    }

    fn remaining(&self) -> u64 {
        (self.bytes.len() - self.pos.min(self.bytes.len())) as u64
    }

    fn line(&self) -> Option<usize> {
        None
    }

    fn offset(&self) -> usize {
        self.pos
    }
}

/// ASCII rows: one row per line, values separated by spaces or tabs.
pub(crate) struct Ascii<'a> {
    pub(crate) bytes: &'a [u8],
    /// Start of the next line.
    pub(crate) pos: usize,
    /// 1-based number of the next line.
    pub(crate) next_line: usize,
    /// The current row's line and how much of it is read.
    pub(crate) row: &'a [u8],
    pub(crate) row_line: usize,
}

impl<'a> Ascii<'a> {
    pub(crate) fn new(bytes: &'a [u8], pos: usize, line: usize) -> Self {
        Ascii {
            bytes,
            pos,
            next_line: line,
            row: &[],
            row_line: line,
        }
    }

    fn word(&mut self) -> Result<&'a str, Fault> {
        let start = self
            .row
            .iter()
            .position(|b| !b.is_ascii_whitespace())
            .ok_or(Fault::Bad("the row has too few values".into()))?;
        let rest = &self.row[start..];
        let len = rest
            .iter()
            .position(|b| b.is_ascii_whitespace())
            .unwrap_or(rest.len());
        self.row = &rest[len..];
        std::str::from_utf8(&rest[..len]).map_err(|_| Fault::Bad("not ASCII text".into()))
    }

    fn parsed<T: std::str::FromStr>(&mut self, what: &str) -> Result<T, Fault> {
        let w = self.word()?;
        w.parse().map_err(|_| {
            Fault::Bad(format!(
                "invalid {what} `{}`",
                w.chars().take(40).collect::<String>()
            ))
        })
    }
}

impl Source for Ascii<'_> {
    fn begin_row(&mut self) -> Result<(), Fault> {
        loop {
            if self.pos >= self.bytes.len() {
                return Err(Fault::End);
            }
            let rest = &self.bytes[self.pos..];
            let len = rest.iter().position(|&b| b == b'\n');
            let line = &rest[..len.unwrap_or(rest.len())];
            self.pos += line.len() + usize::from(len.is_some());
            self.row_line = self.next_line;
            self.next_line += 1;
            if line.iter().any(|b| !b.is_ascii_whitespace()) {
                self.row = line;
                return Ok(());
            }
        }
    }

    fn end_row(&mut self) -> Result<(), Fault> {
        if self.row.iter().all(|b| b.is_ascii_whitespace()) {
            Ok(())
        } else {
            Err(Fault::Bad(
                "the row has more values than its element declares".into(),
            ))
        }
    }

    fn int(&mut self, _: Scalar) -> Result<i64, Fault> {
        self.parsed("integer")
    }

    fn float(&mut self, _: Scalar) -> Result<f64, Fault> {
        self.parsed("number")
    }

    fn skip(&mut self, _: Scalar, n: u64) -> Result<(), Fault> {
        for _ in 0..n {
            self.word()?;
        }
        Ok(())
    }

    fn skip_rows(&mut self, _: u64, _: u64) -> Result<bool, Fault> {
        Ok(false)
    }

    fn remaining(&self) -> u64 {
        (self.bytes.len() - self.pos.min(self.bytes.len())) as u64
    }

    fn line(&self) -> Option<usize> {
        Some(self.row_line)
    }

    fn offset(&self) -> usize {
        self.pos
    }
}
