//! Small helpers shared by the line-oriented and binary readers of camera
//! models: every failure becomes an [`IoError`] naming the file and where.

use std::path::Path;
use std::str::FromStr;

use crate::io::error::{IoError, Result};

/// Read a whole text file (UTF-8; a stray invalid byte is an error naming the file).
pub(crate) fn read_text(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| IoError::file(path, e))?;
    String::from_utf8(bytes).map_err(|e| {
        let upto = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = upto.iter().filter(|&&b| b == b'\n').count() + 1;
        IoError::malformed(path, format!("line {line}"), "not UTF-8 text")
    })
}

/// Read a whole binary file.
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|e| IoError::file(path, e))
}

/// One line of a text file, with its 1-based number.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Line<'a> {
    pub path: &'a Path,
    pub number: usize,
    pub text: &'a str,
}

impl<'a> Line<'a> {
    pub fn at(&self) -> String {
        format!("line {}", self.number)
    }

    pub fn error(&self, message: impl Into<String>) -> IoError {
        IoError::malformed(self.path, self.at(), message)
    }

    /// Whitespace-separated fields.
    pub fn fields(&self) -> Vec<&'a str> {
        self.text.split_whitespace().collect()
    }

    /// Parse one field; `what` names it in the error.
    pub fn parse<T: FromStr>(&self, token: &str, what: &str) -> Result<T> {
        parse_token(token, what).map_err(|m| self.error(m))
    }

    /// Exactly `n` fields parsed as `T`.
    pub fn parse_exactly<T: FromStr>(&self, n: usize, what: &str) -> Result<Vec<T>> {
        let fields = self.fields();
        if fields.len() != n {
            return Err(self.error(format!(
                "expected {n} {what}, found {} field{}",
                fields.len(),
                if fields.len() == 1 { "" } else { "s" }
            )));
        }
        fields.iter().map(|t| self.parse(t, what)).collect()
    }
}

/// Parse a token, rejecting non-finite floats.
pub(crate) fn parse_token<T: FromStr>(token: &str, what: &str) -> std::result::Result<T, String> {
    let value: T = token
        .parse()
        .map_err(|_| format!("{what}: {token:?} is not a valid number"))?;
    // Non-finite floats parse ("nan", "inf") but are never valid camera data.
    if let Ok(f) = token.parse::<f64>()
        && !f.is_finite()
    {
        return Err(format!("{what}: {token:?} is not a finite number"));
    }
    Ok(value)
}

/// The lines of a text, numbered from 1, without their line endings.
pub(crate) fn lines<'a>(path: &'a Path, text: &'a str) -> impl Iterator<Item = Line<'a>> + 'a {
    text.lines().enumerate().map(move |(i, l)| Line {
        path,
        number: i + 1,
        text: l.trim_end_matches('\r'),
    })
}

/// A little-endian cursor over a binary file; errors name the record being read.
pub(crate) struct BinCursor<'a> {
    path: &'a Path,
    data: &'a [u8],
    pos: usize,
}

impl<'a> BinCursor<'a> {
    pub fn new(path: &'a Path, data: &'a [u8]) -> Self {
        Self { path, data, pos: 0 }
    }

    pub fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }

    pub fn position(&self) -> usize {
        self.pos
    }

    pub fn error(&self, record: &str, message: impl Into<String>) -> IoError {
        IoError::malformed(self.path, format!("{record} (byte {})", self.pos), message)
    }

    pub fn take(&mut self, n: usize, record: &str, what: &str) -> Result<&'a [u8]> {
        if self.remaining() < n {
            return Err(self.error(
                record,
                format!("truncated: {what} needs {n} bytes, {} left", self.remaining()),
            ));
        }
        let s = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    pub fn u8(&mut self, record: &str, what: &str) -> Result<u8> {
        Ok(self.take(1, record, what)?[0])
    }

    pub fn u32(&mut self, record: &str, what: &str) -> Result<u32> {
        let b = self.take(4, record, what)?;
        Ok(u32::from_le_bytes(b.try_into().expect("4 bytes")))
    }

    pub fn i32(&mut self, record: &str, what: &str) -> Result<i32> {
        let b = self.take(4, record, what)?;
        Ok(i32::from_le_bytes(b.try_into().expect("4 bytes")))
    }

    pub fn u64(&mut self, record: &str, what: &str) -> Result<u64> {
        let b = self.take(8, record, what)?;
        Ok(u64::from_le_bytes(b.try_into().expect("8 bytes")))
    }

    pub fn f64(&mut self, record: &str, what: &str) -> Result<f64> {
        let b = self.take(8, record, what)?;
        let v = f64::from_le_bytes(b.try_into().expect("8 bytes"));
        if !v.is_finite() {
            self.pos -= 8;
            return Err(self.error(record, format!("{what} is not a finite number")));
        }
        Ok(v)
    }

    /// A NUL-terminated UTF-8 string.
    pub fn c_string(&mut self, record: &str, what: &str) -> Result<String> {
        let rest = &self.data[self.pos..];
        let Some(len) = rest.iter().position(|&b| b == 0) else {
            return Err(self.error(record, format!("truncated: {what} has no terminating NUL")));
        };
        let s = std::str::from_utf8(&rest[..len])
            .map_err(|_| self.error(record, format!("{what} is not UTF-8")))?
            .to_owned();
        self.pos += len + 1;
        Ok(s)
    }

    /// A count that must fit in what is left of the file at `min_bytes_each`.
    pub fn count(&mut self, min_bytes_each: usize, record: &str, what: &str) -> Result<usize> {
        let n = self.u64(record, what)?;
        let left = self.remaining() as u64;
        if min_bytes_each > 0 && n > left / min_bytes_each as u64 {
            self.pos -= 8;
            return Err(self.error(
                record,
                format!(
                    "{what} is {n}, but only {left} bytes are left (at least {min_bytes_each} each): truncated or corrupt"
                ),
            ));
        }
        Ok(n as usize)
    }
}
