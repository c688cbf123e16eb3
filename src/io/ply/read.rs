//! PLY reader: ASCII, binary little- and big-endian.
//!
//! Reads the `vertex` element's `x`, `y`, `z` (any numeric type) and the
//! `face` element's `vertex_indices` (or `vertex_index`) list (any count and
//! index types); polygons are fan-triangulated, faces of fewer than three
//! corners dropped. Every other property and element is skipped, list
//! properties included.
//!
//! Robustness: the header's counts are checked against the bytes that follow
//! before anything is reserved, so a truncated or lying header gives an error,
//! never a panic or an unbounded allocation. Errors name the file and where:
//! header line, vertex or face number, byte offset (binary) or line (ASCII).

use std::path::Path;

use nalgebra::Point3;

use crate::engine::mesh::{Mesh, MeshError};
use crate::io::error::{IoError, Result};

/// Read a PLY mesh from a file.
pub fn read_ply_file(path: &Path) -> Result<Mesh> {
    let bytes = std::fs::read(path).map_err(|e| IoError::file(path, e))?;
    read_ply(&bytes, path)
}

/// Read a PLY mesh from bytes; `name` is used in error messages (a path or an
/// upload's file name).
pub fn read_ply(bytes: &[u8], name: &Path) -> Result<Mesh> {
    let header = parse_header(bytes, name)?;
    let body = &bytes[header.body_start..];
    let mut reader = BodyReader {
        name,
        body,
        body_start: header.body_start,
        pos: 0,
        ascii: header.format == Format::Ascii,
        line: header.lines + 1,
        token_line: header.lines + 1,
    };
    let mut positions: Vec<Point3<f64>> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut vertex_count: Option<usize> = None;
    for element in &header.elements {
        match element.role {
            Role::Vertex(ref xyz) => {
                positions = reader.read_vertices(header.format, element, xyz)?;
                vertex_count = Some(positions.len());
            }
            Role::Face(list) => {
                triangles = reader.read_faces(header.format, element, list, vertex_count)?;
            }
            Role::Other => reader.skip_element(header.format, element)?,
        }
    }
    if vertex_count.is_none() {
        return Err(IoError::malformed(name, "header", "no `vertex` element"));
    }
    Mesh::new(positions, triangles).map_err(|e| match e {
        MeshError::NonFinite { vertex } => {
            IoError::malformed(name, format!("vertex {vertex}"), "coordinate is not finite")
        }
        // Faces read before the vertices are checked only here.
        MeshError::IndexOutOfRange {
            triangle,
            index,
            vertices,
        } => IoError::malformed(
            name,
            format!("triangle {triangle}"),
            format!("vertex index {index} out of range ({vertices} vertices)"),
        ),
    })
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Format {
    Ascii,
    LittleEndian,
    BigEndian,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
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
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "char" | "int8" => Self::I8,
            "uchar" | "uint8" => Self::U8,
            "short" | "int16" => Self::I16,
            "ushort" | "uint16" => Self::U16,
            "int" | "int32" => Self::I32,
            "uint" | "uint32" => Self::U32,
            "float" | "float32" => Self::F32,
            "double" | "float64" => Self::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Self::F32 | Self::F64)
    }

    /// Decode one value from exactly `self.size()` bytes.
    #[inline(always)]
    fn decode_f64(self, b: &[u8], big: bool) -> f64 {
        macro_rules! get {
            ($t:ty, $n:expr) => {{
                let a: [u8; $n] = b[..$n].try_into().unwrap();
                if big {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                }
            }};
        }
        match self {
            Self::I8 => b[0] as i8 as f64,
            Self::U8 => b[0] as f64,
            Self::I16 => get!(i16, 2) as f64,
            Self::U16 => get!(u16, 2) as f64,
            Self::I32 => get!(i32, 4) as f64,
            Self::U32 => get!(u32, 4) as f64,
            Self::F32 => get!(f32, 4) as f64,
            Self::F64 => get!(f64, 8),
        }
    }

    /// Decode an integer (counts, indices).
    #[inline(always)]
    fn decode_int(self, b: &[u8], big: bool) -> i64 {
        macro_rules! get {
            ($t:ty, $n:expr) => {{
                let a: [u8; $n] = b[..$n].try_into().unwrap();
                if big {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                }
            }};
        }
        match self {
            Self::I8 => b[0] as i8 as i64,
            Self::U8 => b[0] as i64,
            Self::I16 => get!(i16, 2) as i64,
            Self::U16 => get!(u16, 2) as i64,
            Self::I32 => get!(i32, 4) as i64,
            Self::U32 => get!(u32, 4) as i64,
            // Not reached: list count and index types are checked to be integers.
            Self::F32 => get!(f32, 4) as i64,
            Self::F64 => get!(f64, 8) as i64,
        }
    }
}

#[derive(Clone, Debug)]
enum Property {
    Scalar {
        name: String,
        ty: Scalar,
    },
    List {
        name: String,
        count: Scalar,
        item: Scalar,
    },
}

impl Property {
    fn name(&self) -> &str {
        match self {
            Property::Scalar { name, .. } | Property::List { name, .. } => name,
        }
    }
}

#[derive(Clone, Debug)]
enum Role {
    /// Indices of the x, y, z properties.
    Vertex([usize; 3]),
    /// Index of the vertex index list property.
    Face(usize),
    Other,
}

#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: u64,
    properties: Vec<Property>,
    role: Role,
    /// Header line where the element is declared (for error messages).
    line: usize,
}

impl Element {
    /// Size in bytes of one record if it has no list property.
    fn fixed_size(&self) -> Option<usize> {
        self.properties
            .iter()
            .map(|p| match p {
                Property::Scalar { ty, .. } => Some(ty.size()),
                Property::List { .. } => None,
            })
            .sum()
    }

    /// The fewest bytes one binary record can take (lists empty).
    fn min_binary_size(&self) -> usize {
        self.properties
            .iter()
            .map(|p| match p {
                Property::Scalar { ty, .. } => ty.size(),
                Property::List { count, .. } => count.size(),
            })
            .sum()
    }
}

struct Header {
    format: Format,
    elements: Vec<Element>,
    body_start: usize,
    /// Number of header lines (the body starts on the next line in ASCII).
    lines: usize,
}

fn parse_header(bytes: &[u8], name: &Path) -> Result<Header> {
    let err = |line: usize, msg: String| IoError::malformed(name, format!("header line {line}"), msg);
    let mut pos = 0;
    let mut line_no = 0;
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        line_no += 1;
        let Some(len) = bytes[pos..].iter().position(|&b| b == b'\n') else {
            if line_no == 1 && !bytes.starts_with(b"ply") {
                return Err(IoError::malformed(
                    name,
                    "byte 0",
                    "not a PLY file (no `ply` magic)",
                ));
            }
            return Err(err(line_no, "header ends before `end_header`".into()));
        };
        let raw = &bytes[pos..pos + len];
        pos += len + 1;
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        let Ok(text) = std::str::from_utf8(raw) else {
            if line_no == 1 {
                return Err(IoError::malformed(
                    name,
                    "byte 0",
                    "not a PLY file (no `ply` magic)",
                ));
            }
            return Err(err(line_no, "header line is not text".into()));
        };
        if line_no == 1 {
            if text.trim_end() != "ply" {
                return Err(IoError::malformed(
                    name,
                    "byte 0",
                    "not a PLY file (no `ply` magic)",
                ));
            }
            continue;
        }
        let mut words = text.split_ascii_whitespace();
        let Some(keyword) = words.next() else {
            continue; // tolerate blank lines
        };
        match keyword {
            "comment" | "obj_info" => {}
            "format" => {
                let f = match words.next() {
                    Some("ascii") => Format::Ascii,
                    Some("binary_little_endian") => Format::LittleEndian,
                    Some("binary_big_endian") => Format::BigEndian,
                    other => {
                        return Err(err(line_no, format!("unknown format {:?}", other.unwrap_or(""))));
                    }
                };
                match words.next() {
                    Some("1.0") | Some("1") => {}
                    v => {
                        return Err(err(
                            line_no,
                            format!("unsupported PLY version {:?}", v.unwrap_or("")),
                        ));
                    }
                }
                format = Some(f);
            }
            "element" => {
                let (Some(ename), Some(count)) = (words.next(), words.next()) else {
                    return Err(err(line_no, "expected `element NAME COUNT`".into()));
                };
                let count: u64 = count
                    .parse()
                    .map_err(|_| err(line_no, format!("element count {count:?} is not a number")))?;
                elements.push(Element {
                    name: ename.to_string(),
                    count,
                    properties: Vec::new(),
                    role: Role::Other,
                    line: line_no,
                });
            }
            "property" => {
                let Some(element) = elements.last_mut() else {
                    return Err(err(line_no, "property before any element".into()));
                };
                let first = words.next().unwrap_or("");
                let property = if first == "list" {
                    let (Some(c), Some(i), Some(pname)) = (words.next(), words.next(), words.next()) else {
                        return Err(err(
                            line_no,
                            "expected `property list COUNT_TYPE ITEM_TYPE NAME`".into(),
                        ));
                    };
                    let count =
                        Scalar::parse(c).ok_or_else(|| err(line_no, format!("unknown type {c:?}")))?;
                    let item = Scalar::parse(i).ok_or_else(|| err(line_no, format!("unknown type {i:?}")))?;
                    if !count.is_integer() {
                        return Err(err(
                            line_no,
                            format!("list count type {c:?} is not an integer type"),
                        ));
                    }
                    Property::List {
                        name: pname.to_string(),
                        count,
                        item,
                    }
                } else {
                    let Some(pname) = words.next() else {
                        return Err(err(line_no, "expected `property TYPE NAME`".into()));
                    };
                    let ty = Scalar::parse(first)
                        .ok_or_else(|| err(line_no, format!("unknown type {first:?}")))?;
                    Property::Scalar {
                        name: pname.to_string(),
                        ty,
                    }
                };
                element.properties.push(property);
            }
            "end_header" => break,
            other => return Err(err(line_no, format!("unknown header keyword {other:?}"))),
        }
    }
    let format = format.ok_or_else(|| IoError::malformed(name, "header", "no `format` line"))?;
    // Assign roles.
    for element in &mut elements {
        let find = |n: &str| element.properties.iter().position(|p| p.name() == n);
        if element.name == "vertex" {
            let mut xyz = [0; 3];
            for (k, axis) in ["x", "y", "z"].into_iter().enumerate() {
                let Some(i) = find(axis) else {
                    return Err(IoError::malformed(
                        name,
                        format!("header line {}", element.line),
                        format!("element `vertex` has no property `{axis}`"),
                    ));
                };
                if let Property::List { .. } = element.properties[i] {
                    return Err(IoError::malformed(
                        name,
                        format!("header line {}", element.line),
                        format!("vertex property `{axis}` is a list"),
                    ));
                }
                xyz[k] = i;
            }
            element.role = Role::Vertex(xyz);
        } else if element.name == "face" {
            let Some(i) = find("vertex_indices").or_else(|| find("vertex_index")) else {
                return Err(IoError::malformed(
                    name,
                    format!("header line {}", element.line),
                    "element `face` has no list property `vertex_indices` or `vertex_index`",
                ));
            };
            match element.properties[i] {
                Property::List { item, .. } if item.is_integer() => {}
                _ => {
                    return Err(IoError::malformed(
                        name,
                        format!("header line {}", element.line),
                        "face `vertex_indices` must be a list of integers",
                    ));
                }
            }
            element.role = Role::Face(i);
        }
    }
    Ok(Header {
        format,
        elements,
        body_start: pos,
        lines: line_no,
    })
}

struct BodyReader<'a> {
    name: &'a Path,
    body: &'a [u8],
    body_start: usize,
    pos: usize,
    ascii: bool,
    /// Current line (ASCII only), 1-based over the whole file.
    line: usize,
    /// Line of the last token read.
    token_line: usize,
}

impl<'a> BodyReader<'a> {
    fn remaining(&self) -> usize {
        self.body.len() - self.pos
    }

    fn at(&self, what: &str, i: u64) -> String {
        if self.ascii {
            format!("{what} {i} (line {})", self.line)
        } else {
            format!("{what} {i} (byte {})", self.body_start + self.pos)
        }
    }

    /// Check up front that `element.count` records can fit in what is left,
    /// and return a safe reservation size.
    fn check_count(&self, format: Format, element: &Element) -> Result<usize> {
        let remaining = self.remaining() as u64;
        // ASCII: at least one digit and one separator per value (the last
        // separator may be missing).
        let (min, slack) = match format {
            Format::Ascii => (2 * element.properties.len().max(1) as u64, 1),
            _ => (element.min_binary_size() as u64, 0),
        };
        let need = element.count.checked_mul(min);
        match need {
            Some(need) if need <= remaining + slack => {}
            _ => {
                return Err(IoError::malformed(
                    self.name,
                    format!("header line {}", element.line),
                    format!(
                        "element `{}` claims {} records, but only {} bytes follow (truncated file or lying header)",
                        element.name,
                        element.count,
                        self.remaining()
                    ),
                ));
            }
        }
        Ok(element.count as usize)
    }

    fn truncated(&self, what: &str, i: u64) -> IoError {
        IoError::malformed(
            self.name,
            format!("{what} {i} (byte {})", self.body_start + self.pos),
            "file ends in the middle of the record (truncated)",
        )
    }

    fn read_vertices(
        &mut self,
        format: Format,
        element: &Element,
        xyz: &[usize; 3],
    ) -> Result<Vec<Point3<f64>>> {
        let n = self.check_count(format, element)?;
        if n as u64 > u32::MAX as u64 {
            return Err(IoError::unsupported(
                self.name,
                format!("{} vertices: more than u32 indices can address", element.count),
            ));
        }
        let mut out = Vec::with_capacity(n);
        match format {
            Format::Ascii => {
                let mut values = vec![0.0; element.properties.len()];
                for i in 0..n as u64 {
                    for (k, p) in element.properties.iter().enumerate() {
                        match p {
                            Property::Scalar { .. } => values[k] = self.ascii_f64("vertex", i)?,
                            Property::List { .. } => {
                                let c = self.ascii_count("vertex", i)?;
                                for _ in 0..c {
                                    self.ascii_f64("vertex", i)?;
                                }
                            }
                        }
                    }
                    out.push(Point3::new(values[xyz[0]], values[xyz[1]], values[xyz[2]]));
                }
            }
            _ => {
                let big = format == Format::BigEndian;
                if let Some(stride) = element.fixed_size() {
                    // Fast path: fixed records, offsets known.
                    let mut offs = [(0usize, Scalar::U8); 3];
                    for (k, &pi) in xyz.iter().enumerate() {
                        let off: usize = element.properties[..pi]
                            .iter()
                            .map(|p| match p {
                                Property::Scalar { ty, .. } => ty.size(),
                                Property::List { .. } => unreachable!(),
                            })
                            .sum();
                        let Property::Scalar { ty, .. } = element.properties[pi] else {
                            unreachable!()
                        };
                        offs[k] = (off, ty);
                    }
                    let bytes = &self.body[self.pos..self.pos + n * stride];
                    let all_f32_le = !big
                        && offs.iter().all(|o| o.1 == Scalar::F32)
                        && offs[1].0 == offs[0].0 + 4
                        && offs[2].0 == offs[0].0 + 8;
                    if all_f32_le {
                        let o = offs[0].0;
                        out.extend(bytes.chunks_exact(stride).map(|r| {
                            let f = |k: usize| {
                                f32::from_le_bytes(r[o + 4 * k..o + 4 * k + 4].try_into().unwrap())
                            };
                            Point3::new(f(0) as f64, f(1) as f64, f(2) as f64)
                        }));
                    } else {
                        out.extend(bytes.chunks_exact(stride).map(|r| {
                            let f = |k: usize| {
                                let (o, ty) = offs[k];
                                ty.decode_f64(&r[o..o + ty.size()], big)
                            };
                            Point3::new(f(0), f(1), f(2))
                        }));
                    }
                    self.pos += n * stride;
                } else {
                    let mut values = vec![0.0; element.properties.len()];
                    for i in 0..n as u64 {
                        for (k, p) in element.properties.iter().enumerate() {
                            match *p {
                                Property::Scalar { ty, .. } => {
                                    let b =
                                        self.take(ty.size()).ok_or_else(|| self.truncated("vertex", i))?;
                                    values[k] = ty.decode_f64(b, big);
                                }
                                Property::List { count, item, .. } => {
                                    let c = self.binary_count(count, big, "vertex", i)?;
                                    self.take(c * item.size())
                                        .ok_or_else(|| self.truncated("vertex", i))?;
                                }
                            }
                        }
                        out.push(Point3::new(values[xyz[0]], values[xyz[1]], values[xyz[2]]));
                    }
                }
            }
        }
        Ok(out)
    }

    fn read_faces(
        &mut self,
        format: Format,
        element: &Element,
        list: usize,
        vertices: Option<usize>,
    ) -> Result<Vec<[u32; 3]>> {
        let n = self.check_count(format, element)?;
        let mut out = Vec::with_capacity(n);
        let limit = vertices.map(|v| v as i64).unwrap_or(u32::MAX as i64 + 1);
        let mut corners: Vec<u32> = Vec::with_capacity(16);
        let big = format == Format::BigEndian;
        // Fast path: binary, the face holds only its index list.
        if format != Format::Ascii && element.properties.len() == 1 {
            let Property::List { count, item, .. } = element.properties[0] else {
                unreachable!()
            };
            let (cs, is) = (count.size(), item.size());
            for j in 0..n as u64 {
                let Some(cb) = self.body.get(self.pos..self.pos + cs) else {
                    return Err(self.truncated("face", j));
                };
                let c = count.decode_int(cb, big);
                if c < 0 {
                    return Err(self.bad_count("face", j, c));
                }
                let c = c as usize;
                let start = self.pos + cs;
                let Some(ib) = self.body.get(start..start + c * is) else {
                    return Err(self.truncated("face", j));
                };
                if c == 3 {
                    let a = item.decode_int(&ib[0..is], big);
                    let b = item.decode_int(&ib[is..2 * is], big);
                    let d = item.decode_int(&ib[2 * is..3 * is], big);
                    if (a as u64) < limit as u64 && (b as u64) < limit as u64 && (d as u64) < limit as u64 {
                        out.push([a as u32, b as u32, d as u32]);
                        self.pos = start + 3 * is;
                        continue;
                    }
                }
                corners.clear();
                for k in 0..c {
                    let v = item.decode_int(&ib[k * is..(k + 1) * is], big);
                    if v < 0 || v >= limit {
                        return Err(self.bad_index(j, v, vertices));
                    }
                    corners.push(v as u32);
                }
                self.pos = start + c * is;
                fan(&corners, &mut out);
            }
            return Ok(out);
        }
        for j in 0..n as u64 {
            for (k, p) in element.properties.iter().enumerate() {
                match *p {
                    Property::Scalar { ty, .. } => {
                        if format == Format::Ascii {
                            self.ascii_f64("face", j)?;
                        } else {
                            self.take(ty.size()).ok_or_else(|| self.truncated("face", j))?;
                        }
                    }
                    Property::List { count, item, .. } => {
                        let c = if format == Format::Ascii {
                            self.ascii_count("face", j)?
                        } else {
                            self.binary_count(count, big, "face", j)?
                        };
                        if k != list {
                            if format == Format::Ascii {
                                for _ in 0..c {
                                    self.ascii_f64("face", j)?;
                                }
                            } else {
                                self.take(c * item.size())
                                    .ok_or_else(|| self.truncated("face", j))?;
                            }
                            continue;
                        }
                        corners.clear();
                        for _ in 0..c {
                            let v = if format == Format::Ascii {
                                self.ascii_int("face", j)?
                            } else {
                                let b = self.take(item.size()).ok_or_else(|| self.truncated("face", j))?;
                                item.decode_int(b, big)
                            };
                            if v < 0 || v >= limit {
                                return Err(self.bad_index(j, v, vertices));
                            }
                            corners.push(v as u32);
                        }
                    }
                }
            }
            fan(&corners, &mut out);
        }
        Ok(out)
    }

    fn skip_element(&mut self, format: Format, element: &Element) -> Result<()> {
        let n = self.check_count(format, element)?;
        let what = element.name.as_str();
        if format != Format::Ascii
            && let Some(stride) = element.fixed_size()
        {
            // check_count guarantees it fits.
            self.pos += n * stride;
            return Ok(());
        }
        let big = format == Format::BigEndian;
        for i in 0..n as u64 {
            for p in &element.properties {
                match *p {
                    Property::Scalar { ty, .. } => {
                        if format == Format::Ascii {
                            self.ascii_f64(what, i)?;
                        } else {
                            self.take(ty.size()).ok_or_else(|| self.truncated(what, i))?;
                        }
                    }
                    Property::List { count, item, .. } => {
                        if format == Format::Ascii {
                            let c = self.ascii_count(what, i)?;
                            for _ in 0..c {
                                self.ascii_f64(what, i)?;
                            }
                        } else {
                            let c = self.binary_count(count, big, what, i)?;
                            self.take(c * item.size())
                                .ok_or_else(|| self.truncated(what, i))?;
                        }
                    }
                }
            }
        }
        Ok(())
    }

    fn bad_index(&self, face: u64, index: i64, vertices: Option<usize>) -> IoError {
        let msg = match vertices {
            Some(v) => format!("vertex index {index} out of range ({v} vertices)"),
            None => format!("vertex index {index} out of range"),
        };
        IoError::malformed(self.name, self.at("face", face), msg)
    }

    fn bad_count(&self, what: &str, i: u64, c: i64) -> IoError {
        IoError::malformed(self.name, self.at(what, i), format!("negative list length {c}"))
    }

    #[inline]
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let b = self.body.get(self.pos..self.pos.checked_add(n)?)?;
        self.pos += n;
        Some(b)
    }

    fn binary_count(&mut self, ty: Scalar, big: bool, what: &str, i: u64) -> Result<usize> {
        let b = self.take(ty.size()).ok_or_else(|| self.truncated(what, i))?;
        let c = ty.decode_int(b, big);
        if c < 0 {
            return Err(self.bad_count(what, i, c));
        }
        Ok(c as usize)
    }

    /// Next whitespace-separated token (ASCII body), counting lines.
    fn token(&mut self, what: &str, i: u64) -> Result<&'a str> {
        let body = self.body;
        while let Some(&b) = body.get(self.pos) {
            if b == b'\n' {
                self.line += 1;
            } else if !b.is_ascii_whitespace() {
                break;
            }
            self.pos += 1;
        }
        let start = self.pos;
        while let Some(&b) = body.get(self.pos) {
            if b.is_ascii_whitespace() {
                break;
            }
            self.pos += 1;
        }
        if start == self.pos {
            return Err(IoError::malformed(
                self.name,
                format!("{what} {i} (line {})", self.token_line),
                "file ends in the middle of the record (truncated)",
            ));
        }
        self.token_line = self.line;
        std::str::from_utf8(&body[start..self.pos]).map_err(|_| self.not_a_number(what, i, "non-text bytes"))
    }

    fn not_a_number(&self, what: &str, i: u64, token: &str) -> IoError {
        IoError::malformed(
            self.name,
            format!("{what} {i} (line {})", self.line),
            format!("expected a number, found {token:?}"),
        )
    }

    fn ascii_f64(&mut self, what: &str, i: u64) -> Result<f64> {
        let t = self.token(what, i)?;
        t.parse::<f64>().map_err(|_| self.not_a_number(what, i, t))
    }

    fn ascii_int(&mut self, what: &str, i: u64) -> Result<i64> {
        let t = self.token(what, i)?;
        if let Ok(v) = t.parse::<i64>() {
            return Ok(v);
        }
        match t.parse::<f64>() {
            Ok(v) if v.fract() == 0.0 && v.abs() < 9e15 => Ok(v as i64),
            _ => Err(IoError::malformed(
                self.name,
                format!("{what} {i} (line {})", self.line),
                format!("expected an integer, found {t:?}"),
            )),
        }
    }

    fn ascii_count(&mut self, what: &str, i: u64) -> Result<usize> {
        let c = self.ascii_int(what, i)?;
        if c < 0 {
            return Err(IoError::malformed(
                self.name,
                format!("{what} {i} (line {})", self.line),
                format!("negative list length {c}"),
            ));
        }
        // Each item needs at least two bytes: a cheap guard against absurd counts.
        if c as u64 > self.remaining() as u64 / 2 + 1 {
            return Err(IoError::malformed(
                self.name,
                format!("{what} {i} (line {})", self.line),
                format!("list of {c} items, but the file ends before (truncated)"),
            ));
        }
        Ok(c as usize)
    }
}

/// Fan-triangulate a polygon; fewer than three corners give nothing.
fn fan(corners: &[u32], out: &mut Vec<[u32; 3]>) {
    for k in 1..corners.len().saturating_sub(1) {
        out.push([corners[0], corners[k], corners[k + 1]]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::mesh::shared_data;
    use crate::io::ply::{PlyPrecision, write_ply};
    use proptest::prelude::*;

    fn read_str(s: &[u8]) -> Result<Mesh> {
        read_ply(s, Path::new("test.ply"))
    }

    fn err_text(s: &[u8]) -> String {
        match read_str(s) {
            Ok(m) => panic!("expected an error, read {} triangles", m.num_triangles()),
            Err(e) => e.to_string(),
        }
    }

    fn area(m: &Mesh) -> f64 {
        (0..m.num_triangles())
            .map(|i| {
                let [a, b, c] = m.triangle(i);
                (b - a).cross(&(c - a)).norm() / 2.0
            })
            .sum()
    }

    #[test]
    fn reads_the_real_meshes() {
        let Some(sceaux) = shared_data("sceaux/mesh.ply") else {
            return;
        };
        let m = read_ply_file(&sceaux).unwrap();
        assert_eq!((m.num_vertices(), m.num_triangles()), (87_685, 174_899));
        let Some(bin) = shared_data("fountain/scene/fountain_uv_bin.ply") else {
            return;
        };
        let Some(ascii) = shared_data("fountain/scene/mesh_blender.ply") else {
            return;
        };
        let b = read_ply_file(&bin).unwrap();
        let a = read_ply_file(&ascii).unwrap();
        assert_eq!((b.num_vertices(), b.num_triangles()), (48_980, 16_328));
        assert_eq!(a.num_triangles(), 16_328);
        // Same geometry: bounds to the ASCII file's six decimals, same area.
        let (ba, bb) = (a.bounds(), b.bounds());
        assert!((ba.min - bb.min).norm() < 1e-5 && (ba.max - bb.max).norm() < 1e-5);
        assert!((area(&a) - area(&b)).abs() < 1e-4 * area(&b));
        let Some(dec) = shared_data("fountain/scene/integrated_decimated_bin.ply") else {
            return;
        };
        // Has an extra vertex property and a second (texcoord) list on faces.
        let d = read_ply_file(&dec).unwrap();
        assert_eq!((d.num_vertices(), d.num_triangles()), (5_223, 9_999));
        let bd = d.bounds();
        assert!((bd.centre() - bb.centre()).norm() < 0.1 * bb.diagonal());
    }

    const SQUARE: &str = "4 0 1 2 3\n";

    fn ascii_square(extra_face: &str) -> Vec<u8> {
        format!(
            "ply\nformat ascii 1.0\ncomment hi\nobj_info x\nelement vertex 4\nproperty int x\nproperty uchar flag\n\
             property double y\nproperty list uchar float junk\nproperty short z\n\
             element face 1\nproperty uchar tag\nproperty list uint int vertex_index\n\
             element edge 2\nproperty list uchar int e\nproperty float w\nend_header\n\
             0 9 0 2 1.5 2.5 0\n1 9 0 0 0\n1 9 1 1 7.0 0\n0 9 1 0 1\n7 {SQUARE}{extra_face}1 0 1.0\n0 1.0\n"
        )
        .into_bytes()
    }

    #[test]
    fn ascii_with_odd_types_lists_and_other_elements() {
        let m = read_str(&ascii_square("")).unwrap();
        assert_eq!(m.num_vertices(), 4);
        assert_eq!(m.triangles(), &[[0, 1, 2], [0, 2, 3]]);
        assert_eq!(m.positions()[2], Point3::new(1.0, 1.0, 0.0));
        assert_eq!(m.positions()[3], Point3::new(0.0, 1.0, 1.0));
    }

    /// The same mesh in binary, every type, both endians.
    fn binary(big: bool, count_ty: &str) -> Vec<u8> {
        let mut out = format!(
            "ply\r\nformat {} 1.0\r\nelement vertex 3\r\nproperty char a\r\nproperty ushort x\r\n\
             property list uchar double n\r\nproperty float y\r\nproperty int z\r\n\
             element face 2\r\nproperty list {count_ty} uint vertex_indices\r\nproperty uint16 q\r\n\
             element other 1\r\nproperty double w\r\nend_header\r\n",
            if big {
                "binary_big_endian"
            } else {
                "binary_little_endian"
            }
        )
        .into_bytes();
        macro_rules! put {
            ($v:expr) => {
                if big {
                    out.extend_from_slice(&$v.to_be_bytes())
                } else {
                    out.extend_from_slice(&$v.to_le_bytes())
                }
            };
        }
        for (x, y, z) in [(0u16, 0f32, 0i32), (3, 0.5, -1), (0, 2.0, 5)] {
            put!(-3i8);
            put!(x);
            put!(2u8);
            put!(1.0f64);
            put!(2.0f64);
            put!(y);
            put!(z);
        }
        for corners in [&[0u32, 1, 2][..], &[2, 1, 0, 1]] {
            match count_ty {
                "uchar" => put!(corners.len() as u8),
                "int" => put!(corners.len() as i32),
                _ => put!(corners.len() as u16),
            }
            for c in corners {
                put!(*c);
            }
            put!(7u16);
        }
        put!(1.0f64);
        out
    }

    #[test]
    fn binary_both_endians_any_types() {
        for big in [false, true] {
            for count_ty in ["uchar", "int", "ushort"] {
                let m = read_str(&binary(big, count_ty)).unwrap();
                assert_eq!(m.positions()[1], Point3::new(3.0, 0.5, -1.0), "big {big}");
                assert_eq!(m.positions()[2], Point3::new(0.0, 2.0, 5.0));
                assert_eq!(m.triangles(), &[[0, 1, 2], [2, 1, 0], [2, 0, 1]]);
            }
        }
    }

    #[test]
    fn binary_fast_paths() {
        // float x y z LE, faces with only the index list; a pentagon and a degenerate face.
        let mut out = b"ply\nformat binary_little_endian 1.0\nelement vertex 5\nproperty float x\n\
            property float y\nproperty float z\nelement face 3\nproperty list uchar int vertex_indices\nend_header\n"
            .to_vec();
        for i in 0..5 {
            for c in [i as f32, 2.0 * i as f32, -(i as f32)] {
                out.extend_from_slice(&c.to_le_bytes());
            }
        }
        for f in [&[0i32, 1, 2][..], &[0, 1, 2, 3, 4], &[1, 2]] {
            out.push(f.len() as u8);
            for i in f {
                out.extend_from_slice(&i.to_le_bytes());
            }
        }
        let m = read_str(&out).unwrap();
        assert_eq!(m.positions()[4], Point3::new(4.0, 8.0, -4.0));
        assert_eq!(m.triangles(), &[[0, 1, 2], [0, 1, 2], [0, 2, 3], [0, 3, 4]]);
    }

    #[test]
    fn malformed_files_say_what_and_where() {
        let e = err_text(b"PK\x03\x04 not a ply");
        assert!(e.contains("test.ply") && e.contains("not a PLY"), "{e}");
        let e = err_text(b"ply\nformat binary_middle_endian 1.0\nend_header\n");
        assert!(e.contains("header line 2") && e.contains("unknown format"), "{e}");
        let e = err_text(
            b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n",
        );
        assert!(
            e.contains("header line 3") && e.contains("no property `z`"),
            "{e}"
        );
        let e = err_text(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n");
        assert!(e.contains("before `end_header`"), "{e}");
        let e = err_text(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty flot x\nend_header\n");
        assert!(e.contains("header line 4") && e.contains("unknown type"), "{e}");
        let e = err_text(b"ply\nformat ascii 1.0\nbogus\nend_header\n");
        assert!(e.contains("header line 3") && e.contains("bogus"), "{e}");
        // Index out of range (ASCII): names the face and the line.
        let e = err_text(
            &ascii_square("")
                .iter()
                .map(|&b| if b == b'3' { b'9' } else { b })
                .collect::<Vec<_>>(),
        );
        assert!(
            e.contains("face 0 (line 22)") && e.contains("out of range"),
            "{e}"
        );
        // Non-number in ASCII.
        let e = err_text(
            b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n\
            property float z\nend_header\n0 0 0\n1 abc 0\n",
        );
        assert!(e.contains("vertex 1 (line 9)") && e.contains("\"abc\""), "{e}");
        // Truncated ASCII body.
        let e = err_text(
            b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n\
            property float z\nend_header\n0.0 0.0 0.0\n1.0 0.0\n",
        );
        assert!(e.contains("vertex 1 (line 9)") && e.contains("truncated"), "{e}");
        let e = err_text(b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
            property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n");
        assert!(e.contains("face 0") && e.contains("truncated"), "{e}");
        // Non-finite coordinate.
        let e = err_text(
            b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
            property float z\nend_header\n0 nan 0\n",
        );
        assert!(e.contains("vertex 0") && e.contains("not finite"), "{e}");
    }

    #[test]
    fn truncated_binary_names_the_byte() {
        let full = binary(false, "uchar");
        let body_start = full.windows(10).position(|w| w == b"end_header").unwrap() + 12;
        // Cut in every place of the body: never a panic, always an error.
        for cut in body_start..full.len() {
            let e = read_str(&full[..cut]).unwrap_err().to_string();
            assert!(e.contains("truncated") || e.contains("claims"), "cut {cut}: {e}");
        }
        // Cut inside a face: byte offset named.
        let e = err_text(&full[..full.len() - 12]);
        assert!(e.contains("face 1 (byte"), "{e}");
        // Out-of-range index in binary.
        let mut bad = full.clone();
        let at = full.len() - 8 - 2 - 16; // second face's first index
        bad[at..at + 4].copy_from_slice(&77u32.to_le_bytes());
        let e = err_text(&bad);
        assert!(e.contains("face 1") && e.contains("77"), "{e}");
        // Cutting the header anywhere never panics either.
        for cut in 0..body_start {
            assert!(read_str(&full[..cut]).is_err());
        }
    }

    #[test]
    fn lying_header_allocates_nothing_unbounded() {
        for fmt in ["ascii", "binary_little_endian", "binary_big_endian"] {
            let s = format!(
                "ply\nformat {fmt} 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\n\
                 property float z\nend_header\n0 0 0\n"
            );
            let e = err_text(s.as_bytes());
            assert!(
                e.contains("claims 1000000000000") && e.contains("header line 3"),
                "{e}"
            );
            let s = format!(
                "ply\nformat {fmt} 1.0\nelement vertex 0\nproperty float x\nproperty float y\n\
                 property float z\nelement face 18446744073709551615\nproperty list uchar int vertex_indices\nend_header\n"
            );
            assert!(err_text(s.as_bytes()).contains("claims"));
        }
        // A list claiming 2^32 − 1 items.
        let mut s =
            b"ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\nproperty float y\n\
            property float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n"
                .to_vec();
        s.extend_from_slice(&u32::MAX.to_le_bytes());
        assert!(err_text(&s).contains("truncated"));
        let s = b"ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n\
            property float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n4000000000 1 2\n";
        assert!(err_text(s).contains("truncated"));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        #[test]
        fn write_read_round_trip(
            pts in prop::collection::vec(prop::array::uniform3(-1e7f64..1e7), 3..40),
            tris in prop::collection::vec(prop::array::uniform3(0u32..1000), 0..60),
            f32_precision in any::<bool>(),
        ) {
            let n = pts.len() as u32;
            let positions: Vec<_> = pts.iter().map(|p| Point3::new(p[0], p[1], p[2])).collect();
            let triangles: Vec<_> = tris.iter().map(|t| [t[0] % n, t[1] % n, t[2] % n]).collect();
            let mesh = Mesh::new(positions, triangles).unwrap();
            let precision = if f32_precision { PlyPrecision::F32 } else { PlyPrecision::F64 };
            let mut bytes = Vec::new();
            write_ply(&mesh, precision, &mut bytes).unwrap();
            let back = read_str(&bytes).unwrap();
            prop_assert_eq!(back.triangles(), mesh.triangles());
            for (a, b) in back.positions().iter().zip(mesh.positions()) {
                if f32_precision {
                    prop_assert!((a - b).norm() <= 1e-6 * b.coords.norm().max(1.0));
                } else {
                    prop_assert_eq!(a, b);
                }
            }
        }
    }
}
