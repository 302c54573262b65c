//! NumPy `.npy` arrays: format versions 1.0, 2.0 and 3.0, little-endian float16/32/64, C
//! order, any rank (including 0-d).
//!
//! Memory bound: the data length the header claims is checked against the file's length
//! before anything is allocated, and the header itself is bounded by the file's length, so a
//! 128-byte file claiming a `(2**40,)` shape fails at once.

use std::fmt::Write as _;
use std::io::{BufReader, Read, Write};
use std::path::Path;

use half::f16;
use triseme_core::{LandmarkSeq, Matrix};

use crate::{FormatError, FormatErrorKind, MEMORY_ORIGIN, atomic};

const MAGIC: &[u8; 6] = b"\x93NUMPY";
/// numpy aligns the data to 64 bytes.
const ALIGN: usize = 64;
/// numpy leaves room after the dict to grow the first axis in place (`GROWTH_AXIS_MAX_DIGITS`).
const GROWTH_AXIS_MAX_DIGITS: usize = 21;
/// Python literals in a header nest no deeper than this (a shape tuple inside the dict).
const MAX_NESTING: usize = 8;

/// The element types read and written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NpyDtype {
    /// `<f2`, IEEE half precision.
    F16,
    /// `<f4`.
    F32,
    /// `<f8`.
    F64,
}

impl NpyDtype {
    /// Bytes per element.
    pub fn size(self) -> usize {
        match self {
            NpyDtype::F16 => 2,
            NpyDtype::F32 => 4,
            NpyDtype::F64 => 8,
        }
    }

    /// The `descr` string numpy writes for it.
    pub fn descr(self) -> &'static str {
        match self {
            NpyDtype::F16 => "<f2",
            NpyDtype::F32 => "<f4",
            NpyDtype::F64 => "<f8",
        }
    }
}

/// An array's elements, in C order.
#[derive(Debug, Clone, PartialEq)]
pub enum NpyData {
    /// float16 elements.
    F16(Vec<f16>),
    /// float32 elements.
    F32(Vec<f32>),
    /// float64 elements.
    F64(Vec<f64>),
}

impl NpyData {
    /// Number of elements.
    pub fn len(&self) -> usize {
        match self {
            NpyData::F16(v) => v.len(),
            NpyData::F32(v) => v.len(),
            NpyData::F64(v) => v.len(),
        }
    }

    /// True when there are no elements.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The element type.
    pub fn dtype(&self) -> NpyDtype {
        match self {
            NpyData::F16(_) => NpyDtype::F16,
            NpyData::F32(_) => NpyDtype::F32,
            NpyData::F64(_) => NpyDtype::F64,
        }
    }
}

/// An n-dimensional array as stored in an `.npy` file. `shape` is empty for a 0-d (scalar)
/// array, which has one element.
#[derive(Debug, Clone, PartialEq)]
pub struct NpyArray {
    /// The dimensions, outermost first.
    pub shape: Vec<usize>,
    /// The elements in C (row-major) order; `data.len()` is the product of `shape`.
    pub data: NpyData,
}

fn shape_error(shape: &[usize], detail: String) -> FormatError {
    FormatError::new(MEMORY_ORIGIN, None, FormatErrorKind::Shape { shape: shape.to_vec(), detail })
}

fn element_count(shape: &[usize]) -> Option<usize> {
    shape.iter().try_fold(1usize, |acc, &d| acc.checked_mul(d))
}

impl NpyArray {
    /// An array; `data.len()` must be the product of `shape`.
    pub fn new(shape: Vec<usize>, data: NpyData) -> Result<NpyArray, FormatError> {
        match element_count(&shape) {
            Some(n) if n == data.len() => Ok(NpyArray { shape, data }),
            Some(n) => Err(shape_error(&shape, format!("needs {n} elements, got {}", data.len()))),
            None => Err(FormatError::new(MEMORY_ORIGIN, None, FormatErrorKind::ShapeOverflow { shape })),
        }
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.data.len()
    }

    /// True when the array has no elements (some dimension is 0).
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// The element type.
    pub fn dtype(&self) -> NpyDtype {
        self.data.dtype()
    }

    /// The elements as `f32` (float64 values are rounded to the nearest `f32`).
    pub fn to_f32_vec(&self) -> Vec<f32> {
        match &self.data {
            NpyData::F16(v) => v.iter().map(|x| x.to_f32()).collect(),
            NpyData::F32(v) => v.clone(),
            NpyData::F64(v) => v.iter().map(|&x| x as f32).collect(),
        }
    }

    /// The elements as `f64` (exact for every dtype).
    pub fn to_f64_vec(&self) -> Vec<f64> {
        match &self.data {
            NpyData::F16(v) => v.iter().map(|x| x.to_f64()).collect(),
            NpyData::F32(v) => v.iter().map(|&x| f64::from(x)).collect(),
            NpyData::F64(v) => v.clone(),
        }
    }

    /// A `(T, P, 3)` array as a landmark sequence (values converted to `f32`; NaN stays NaN).
    pub fn into_landmarks(self) -> Result<LandmarkSeq, FormatError> {
        let &[frames, points, 3] = self.shape.as_slice() else {
            return Err(shape_error(&self.shape, "expected (frames, points, 3) landmarks".to_owned()));
        };
        let data = match self.data {
            NpyData::F32(v) => v,
            other => NpyArray { shape: self.shape.clone(), data: other }.to_f32_vec(),
        };
        LandmarkSeq::new(frames, points, data).map_err(|e| shape_error(&e.shape, e.to_string()))
    }

    /// A rank-2 array as a matrix (values converted to `f64`).
    pub fn into_matrix(self) -> Result<Matrix, FormatError> {
        let &[rows, cols] = self.shape.as_slice() else {
            return Err(shape_error(&self.shape, "expected a rank-2 array (rows, cols)".to_owned()));
        };
        let data = match self.data {
            NpyData::F64(v) => v,
            other => NpyArray { shape: self.shape.clone(), data: other }.to_f64_vec(),
        };
        Matrix::new(rows, cols, data).map_err(|e| shape_error(&e.shape, e.to_string()))
    }
}

/// Reads an `.npy` file. The file is read incrementally: the header first, then the data
/// straight into the element vector, after checking its length against the file's.
pub fn read_npy(path: &Path) -> Result<NpyArray, FormatError> {
    let origin = path.display().to_string();
    let (file, len) = crate::limits::open_regular(path, crate::limits::MAX_NPY_BYTES, "NPY")?;
    read_from(&mut BufReader::new(file), len, &origin)
}

/// Parses `.npy` bytes; `origin` names them in errors.
pub fn parse_npy(bytes: &[u8], origin: &str) -> Result<NpyArray, FormatError> {
    let mut reader = bytes;
    read_from(&mut reader, bytes.len() as u64, origin)
}

/// Reads a `(T, P, 3)` `.npy` file as landmarks; see [`NpyArray::into_landmarks`].
pub fn read_npy_landmarks(path: &Path) -> Result<LandmarkSeq, FormatError> {
    read_npy(path)?.into_landmarks().map_err(|e| e.with_origin(path.display().to_string()))
}

/// Parses `(T, P, 3)` `.npy` bytes as landmarks.
pub fn parse_npy_landmarks(bytes: &[u8], origin: &str) -> Result<LandmarkSeq, FormatError> {
    parse_npy(bytes, origin)?.into_landmarks().map_err(|e| e.with_origin(origin))
}

/// Reads a rank-2 `.npy` file as a matrix; see [`NpyArray::into_matrix`].
pub fn read_npy_matrix(path: &Path) -> Result<Matrix, FormatError> {
    read_npy(path)?.into_matrix().map_err(|e| e.with_origin(path.display().to_string()))
}

fn err(origin: &str, kind: FormatErrorKind) -> FormatError {
    FormatError::new(origin, None, kind)
}

fn header_err(origin: &str, detail: impl Into<String>) -> FormatError {
    err(origin, FormatErrorKind::NpyHeader { detail: detail.into() })
}

fn escape(bytes: &[u8]) -> String {
    bytes.escape_ascii().to_string()
}

fn read_exact(r: &mut dyn Read, buf: &mut [u8], origin: &str) -> Result<(), FormatError> {
    r.read_exact(buf).map_err(|e| err(origin, FormatErrorKind::Io(e)))
}

fn read_from(r: &mut dyn Read, total_len: u64, origin: &str) -> Result<NpyArray, FormatError> {
    // Preamble: magic, version, header length.
    let mut pre = [0u8; 8];
    let have = total_len.min(8) as usize;
    read_exact(r, &mut pre[..have], origin)?;
    if pre[..have.min(6)] != MAGIC[..have.min(6)] {
        return Err(err(origin, FormatErrorKind::NpyMagic { found: escape(&pre[..have.min(6)]) }));
    }
    if have < 8 {
        return Err(err(
            origin,
            FormatErrorKind::UnexpectedEof { expected: "the NPY magic and version".to_owned() },
        ));
    }
    let (major, minor) = (pre[6], pre[7]);
    let len_bytes = match (major, minor) {
        (1, 0) => 2,
        (2, 0) | (3, 0) => 4,
        _ => {
            return Err(err(
                origin,
                FormatErrorKind::UnsupportedVersion {
                    found: format!("{major}.{minor}"),
                    supported: "1.0, 2.0, 3.0",
                },
            ));
        }
    };
    if total_len < 8 + len_bytes as u64 {
        return Err(err(
            origin,
            FormatErrorKind::UnexpectedEof { expected: "the NPY header length".to_owned() },
        ));
    }
    let mut len_buf = [0u8; 4];
    read_exact(r, &mut len_buf[..len_bytes], origin)?;
    let header_len = u64::from(u32::from_le_bytes(len_buf));
    let header_end = 8 + len_bytes as u64 + header_len;
    if header_end > total_len {
        return Err(err(
            origin,
            FormatErrorKind::UnexpectedEof {
                expected: format!(
                    "an NPY header of {header_len} bytes (the file has {total_len} bytes in all)"
                ),
            },
        ));
    }
    // Bounded by the file's length, checked above.
    let mut header = vec![0u8; header_len as usize];
    read_exact(r, &mut header, origin)?;
    let header: String = if major == 3 {
        String::from_utf8(header).map_err(|e| header_err(origin, format!("not UTF-8: {e}")))?
    } else {
        header.iter().map(|&b| char::from(b)).collect() // latin-1
    };
    let (dtype, shape) = parse_header(&header, origin)?;
    let count = element_count(&shape)
        .filter(|n| n.checked_mul(dtype.size()).is_some())
        .ok_or_else(|| err(origin, FormatErrorKind::ShapeOverflow { shape: shape.clone() }))?;
    let expected = (count as u64).checked_mul(dtype.size() as u64);
    let actual = total_len - header_end;
    let Some(expected) = expected.filter(|&e| e == actual) else {
        let expected = expected.unwrap_or(u64::MAX);
        return Err(err(origin, FormatErrorKind::NpyDataLength { shape, expected, actual }));
    };
    debug_assert_eq!(expected, actual);
    let data = match dtype {
        NpyDtype::F16 => NpyData::F16(read_elements(r, count, origin, f16::from_le_bytes)?),
        NpyDtype::F32 => NpyData::F32(read_elements(r, count, origin, f32::from_le_bytes)?),
        NpyDtype::F64 => NpyData::F64(read_elements(r, count, origin, f64::from_le_bytes)?),
    };
    Ok(NpyArray { shape, data })
}

/// Reads `count` elements of `N` bytes each in chunks, converting as it goes.
fn read_elements<T, const N: usize>(
    r: &mut dyn Read,
    count: usize,
    origin: &str,
    convert: impl Fn([u8; N]) -> T,
) -> Result<Vec<T>, FormatError> {
    let mut out = Vec::with_capacity(count);
    let mut buf = vec![0u8; (64 * 1024 / N).max(1) * N];
    let mut left = count * N;
    while left > 0 {
        let n = left.min(buf.len());
        read_exact(r, &mut buf[..n], origin)?;
        out.extend(
            buf[..n].chunks_exact(N).map(|c| convert(c.try_into().expect("chunks_exact yields N bytes"))),
        );
        left -= n;
    }
    Ok(out)
}

// ---------------------------------------------------------------------------------------------
// Header: a Python dict literal such as {'descr': '<f2', 'fortran_order': False, 'shape': (75, 468, 3), }

#[derive(Debug)]
enum Py {
    Str(String),
    Bool(bool),
    Int(String),
    Tuple(Vec<Py>),
    List,
    Dict(Vec<(Py, Py)>),
    None,
}

struct PyParser<'a> {
    s: &'a [u8],
    pos: usize,
    origin: &'a str,
}

impl PyParser<'_> {
    fn ws(&mut self) {
        while self.s.get(self.pos).is_some_and(|b| b.is_ascii_whitespace()) {
            self.pos += 1;
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.ws();
        self.s.get(self.pos).copied()
    }

    fn context(&self) -> String {
        let end = (self.pos + 20).min(self.s.len());
        String::from_utf8_lossy(&self.s[self.pos.min(end)..end]).into_owned()
    }

    fn fail(&self, what: &str) -> FormatError {
        header_err(self.origin, format!("expected {what} at offset {}, found {:?}", self.pos, self.context()))
    }

    fn eat(&mut self, b: u8) -> bool {
        if self.peek() == Some(b) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn value(&mut self, depth: usize) -> Result<Py, FormatError> {
        if depth > MAX_NESTING {
            return Err(header_err(self.origin, "Python literal nested too deeply"));
        }
        match self.peek() {
            Some(q @ (b'\'' | b'"')) => {
                self.pos += 1;
                let start = self.pos;
                while self.s.get(self.pos).is_some_and(|&b| b != q) {
                    if self.s[self.pos] == b'\\' {
                        self.pos += 1;
                    }
                    self.pos += 1;
                }
                if self.pos >= self.s.len() {
                    return Err(header_err(self.origin, "unterminated string"));
                }
                let text = String::from_utf8_lossy(&self.s[start..self.pos]).into_owned();
                self.pos += 1;
                Ok(Py::Str(text))
            }
            Some(b'(') => {
                self.pos += 1;
                Ok(Py::Tuple(self.items(b')', depth)?))
            }
            Some(b'[') => {
                self.pos += 1;
                self.items(b']', depth)?;
                Ok(Py::List)
            }
            Some(b'{') => {
                self.pos += 1;
                let mut entries = Vec::new();
                loop {
                    if self.eat(b'}') {
                        return Ok(Py::Dict(entries));
                    }
                    let key = self.value(depth + 1)?;
                    if !self.eat(b':') {
                        return Err(self.fail("':'"));
                    }
                    let value = self.value(depth + 1)?;
                    entries.push((key, value));
                    if !self.eat(b',') {
                        if self.eat(b'}') {
                            return Ok(Py::Dict(entries));
                        }
                        return Err(self.fail("',' or '}'"));
                    }
                }
            }
            Some(b) if b.is_ascii_alphanumeric() || b == b'-' || b == b'+' => {
                let start = self.pos;
                while self
                    .s
                    .get(self.pos)
                    .is_some_and(|b| b.is_ascii_alphanumeric() || matches!(b, b'-' | b'+' | b'_'))
                {
                    self.pos += 1;
                }
                let word = String::from_utf8_lossy(&self.s[start..self.pos]).into_owned();
                Ok(match word.as_str() {
                    "True" => Py::Bool(true),
                    "False" => Py::Bool(false),
                    "None" => Py::None,
                    _ => Py::Int(word),
                })
            }
            _ => Err(self.fail("a Python literal")),
        }
    }

    fn items(&mut self, close: u8, depth: usize) -> Result<Vec<Py>, FormatError> {
        let mut items = Vec::new();
        loop {
            if self.eat(close) {
                return Ok(items);
            }
            items.push(self.value(depth + 1)?);
            if !self.eat(b',') {
                if self.eat(close) {
                    return Ok(items);
                }
                return Err(self.fail(&format!("',' or '{}'", char::from(close))));
            }
        }
    }
}

fn parse_header(header: &str, origin: &str) -> Result<(NpyDtype, Vec<usize>), FormatError> {
    let mut p = PyParser { s: header.as_bytes(), pos: 0, origin };
    if p.peek() != Some(b'{') {
        return Err(header_err(origin, format!("not a dict: {:?}", truncate(header))));
    }
    let Py::Dict(entries) = p.value(0)? else { unreachable!("a '{{' always parses as a dict") };
    p.ws();
    if p.pos != p.s.len() {
        return Err(header_err(origin, format!("unexpected text after the dict: {:?}", p.context())));
    }
    let (mut descr, mut fortran, mut shape) = (None, None, None);
    for (key, value) in entries {
        let Py::Str(key) = key else {
            return Err(header_err(origin, format!("dict key {key:?} is not a string")));
        };
        let slot = match key.as_str() {
            "descr" => &mut descr,
            "fortran_order" => &mut fortran,
            "shape" => &mut shape,
            other => return Err(header_err(origin, format!("unexpected key {other:?}"))),
        };
        if slot.replace(value).is_some() {
            return Err(header_err(origin, format!("duplicate key {key:?}")));
        }
    }
    let missing = |k: &str| header_err(origin, format!("missing key {k:?}"));
    let dtype = match descr.ok_or_else(|| missing("descr"))? {
        Py::Str(d) => parse_dtype(&d, origin)?,
        Py::List => {
            return Err(err(
                origin,
                FormatErrorKind::NpyDtype {
                    descr: "[...]".to_owned(),
                    detail: "structured dtypes are not supported",
                },
            ));
        }
        other => return Err(header_err(origin, format!("'descr' is {other:?}, expected a string"))),
    };
    match fortran.ok_or_else(|| missing("fortran_order"))? {
        Py::Bool(false) => {}
        Py::Bool(true) => return Err(err(origin, FormatErrorKind::NpyFortranOrder)),
        other => {
            return Err(header_err(origin, format!("'fortran_order' is {other:?}, expected True or False")));
        }
    }
    let Py::Tuple(dims) = shape.ok_or_else(|| missing("shape"))? else {
        return Err(header_err(origin, "'shape' is not a tuple of integers"));
    };
    let mut shape = Vec::with_capacity(dims.len());
    for d in dims {
        let Py::Int(text) = &d else {
            return Err(header_err(origin, format!("shape entry {d:?} is not an integer")));
        };
        // Python 2 wrote long integers with an `L` suffix.
        let digits = text.strip_suffix(['L', 'l']).unwrap_or(text);
        let value = digits.parse::<usize>().map_err(|_| {
            if digits.starts_with('-') {
                header_err(origin, format!("shape entry {text} is negative"))
            } else {
                header_err(
                    origin,
                    format!("shape entry {text:?} is not a non-negative integer that fits in usize"),
                )
            }
        })?;
        shape.push(value);
    }
    Ok((dtype, shape))
}

fn truncate(s: &str) -> String {
    s.chars().take(40).collect()
}

fn parse_dtype(descr: &str, origin: &str) -> Result<NpyDtype, FormatError> {
    let fail =
        |detail: &'static str| err(origin, FormatErrorKind::NpyDtype { descr: descr.to_owned(), detail });
    let (order, kind) = match descr.chars().next() {
        Some(c @ ('<' | '>' | '=' | '|')) => (c, &descr[1..]),
        _ => ('?', descr),
    };
    let dtype = match kind {
        "f2" => NpyDtype::F16,
        "f4" => NpyDtype::F32,
        "f8" => NpyDtype::F64,
        _ => return Err(fail("only float16, float32 and float64 (<f2, <f4, <f8) are read")),
    };
    match order {
        '<' => Ok(dtype),
        '=' if cfg!(target_endian = "little") => Ok(dtype),
        '=' => Err(fail("'=' (native order) is ambiguous on a big-endian host")),
        '>' => Err(fail("big-endian data is not supported; save it as little-endian (arr.astype('<f4'))")),
        '|' => Err(fail("'|' (no byte order) is ambiguous for a multi-byte float")),
        _ => Err(fail("no byte-order character ('<')")),
    }
}

// ---------------------------------------------------------------------------------------------
// Writers

/// The full header (preamble, dict, padding, newline) numpy 1.23+ writes for this dtype and
/// shape: version 1.0 unless the header is longer than 65535 bytes, then 2.0.
fn header_bytes(dtype: NpyDtype, shape: &[usize]) -> Vec<u8> {
    let mut dict = String::new();
    let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
    let tuple = match dims.len() {
        1 => format!("({},)", dims[0]),
        _ => format!("({})", dims.join(", ")),
    };
    let _ = write!(dict, "{{'descr': '{}', 'fortran_order': False, 'shape': {tuple}, }}", dtype.descr());
    if let Some(first) = dims.first() {
        dict.push_str(&" ".repeat(GROWTH_AXIS_MAX_DIGITS.saturating_sub(first.len())));
    }
    let hlen = dict.len() + 1;
    let padding = |len_bytes: usize| ALIGN - ((MAGIC.len() + 2 + len_bytes + hlen) % ALIGN);
    // Like numpy: version 1.0 when the (padded) header length fits its u16, else 2.0.
    let (version, len_bytes, padlen) = if hlen + padding(2) <= usize::from(u16::MAX) {
        (1u8, 2usize, padding(2))
    } else {
        (2u8, 4usize, padding(4))
    };
    let mut out = Vec::with_capacity(MAGIC.len() + 2 + len_bytes + hlen + padlen);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&[version, 0]);
    let total = (hlen + padlen) as u32;
    if len_bytes == 2 {
        out.extend_from_slice(&(total as u16).to_le_bytes());
    } else {
        out.extend_from_slice(&total.to_le_bytes());
    }
    out.extend_from_slice(dict.as_bytes());
    out.extend(std::iter::repeat_n(b' ', padlen));
    out.push(b'\n');
    out
}

fn check_len(shape: &[usize], len: usize) -> Result<(), FormatError> {
    match element_count(shape) {
        Some(n) if n == len => Ok(()),
        Some(n) => Err(shape_error(shape, format!("needs {n} elements, got {len}"))),
        None => Err(FormatError::new(
            MEMORY_ORIGIN,
            None,
            FormatErrorKind::ShapeOverflow { shape: shape.to_vec() },
        )),
    }
}

fn write_data<T: Copy, const N: usize>(
    w: &mut dyn Write,
    dtype: NpyDtype,
    shape: &[usize],
    data: &[T],
    to_bytes: impl Fn(T) -> [u8; N],
) -> Result<(), FormatError> {
    check_len(shape, data.len())?;
    let io = |e| FormatError::new(MEMORY_ORIGIN, None, FormatErrorKind::Io(e));
    w.write_all(&header_bytes(dtype, shape)).map_err(io)?;
    let mut buf = Vec::with_capacity(64 * 1024);
    for chunk in data.chunks(64 * 1024 / N) {
        buf.clear();
        buf.extend(chunk.iter().flat_map(|&x| to_bytes(x)));
        w.write_all(&buf).map_err(io)?;
    }
    Ok(())
}

/// Writes float16 `data` of `shape` as `.npy` to `w`.
pub fn write_npy_f16_to(w: &mut dyn Write, shape: &[usize], data: &[f16]) -> Result<(), FormatError> {
    write_data(w, NpyDtype::F16, shape, data, f16::to_le_bytes)
}

/// Writes float32 `data` of `shape` as `.npy` to `w`.
pub fn write_npy_f32_to(w: &mut dyn Write, shape: &[usize], data: &[f32]) -> Result<(), FormatError> {
    write_data(w, NpyDtype::F32, shape, data, f32::to_le_bytes)
}

/// Writes float64 `data` of `shape` as `.npy` to `w`.
pub fn write_npy_f64_to(w: &mut dyn Write, shape: &[usize], data: &[f64]) -> Result<(), FormatError> {
    write_data(w, NpyDtype::F64, shape, data, f64::to_le_bytes)
}

/// Writes `array` as `.npy` to `w`.
pub fn write_npy_to(w: &mut dyn Write, array: &NpyArray) -> Result<(), FormatError> {
    match &array.data {
        NpyData::F16(v) => write_npy_f16_to(w, &array.shape, v),
        NpyData::F32(v) => write_npy_f32_to(w, &array.shape, v),
        NpyData::F64(v) => write_npy_f64_to(w, &array.shape, v),
    }
}

/// Runs a `*_to` writer into `path` atomically, attributing errors to the path.
fn write_path(
    path: &Path,
    shape: &[usize],
    len: usize,
    write: impl FnOnce(&mut dyn Write) -> Result<(), FormatError>,
) -> Result<(), FormatError> {
    let origin = path.display().to_string();
    // Check before creating the temporary file, so a shape error never touches the disk.
    check_len(shape, len).map_err(|e| e.with_origin(&origin))?;
    atomic::try_write_with(path, write).map_err(|e| e.with_origin(&origin))
}

/// Writes float16 `data` of `shape` to `path` atomically.
pub fn write_npy_f16(path: &Path, shape: &[usize], data: &[f16]) -> Result<(), FormatError> {
    write_path(path, shape, data.len(), |w| write_npy_f16_to(w, shape, data))
}

/// Writes float32 `data` of `shape` to `path` atomically.
pub fn write_npy_f32(path: &Path, shape: &[usize], data: &[f32]) -> Result<(), FormatError> {
    write_path(path, shape, data.len(), |w| write_npy_f32_to(w, shape, data))
}

/// Writes float64 `data` of `shape` to `path` atomically.
pub fn write_npy_f64(path: &Path, shape: &[usize], data: &[f64]) -> Result<(), FormatError> {
    write_path(path, shape, data.len(), |w| write_npy_f64_to(w, shape, data))
}

/// Writes `array` to `path` atomically.
pub fn write_npy(path: &Path, array: &NpyArray) -> Result<(), FormatError> {
    write_path(path, &array.shape, array.len(), |w| write_npy_to(w, array))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_matches_numpy_layout() {
        let h = header_bytes(NpyDtype::F16, &[75, 468, 3]);
        assert_eq!(h.len(), 128);
        assert_eq!(&h[..10], b"\x93NUMPY\x01\x00\x76\x00");
        assert!(h.starts_with(
            b"\x93NUMPY\x01\x00\x76\x00{'descr': '<f2', 'fortran_order': False, 'shape': (75, 468, 3), }"
        ));
        assert_eq!(h[127], b'\n');
        let scalar = header_bytes(NpyDtype::F64, &[]);
        assert_eq!(scalar.len() % ALIGN, 0);
        assert!(String::from_utf8_lossy(&scalar).contains("'shape': (), }"));
        let one = header_bytes(NpyDtype::F32, &[5]);
        assert!(String::from_utf8_lossy(&one).contains("'shape': (5,), }"));
    }

    #[test]
    fn big_header_uses_version_2() {
        let shape = vec![1usize; 30_000];
        let h = header_bytes(NpyDtype::F32, &shape);
        assert_eq!(h[6], 2);
        assert_eq!(h.len() % ALIGN, 0);
        let (dtype, parsed) = parse_header(std::str::from_utf8(&h[12..]).unwrap(), "t").unwrap();
        assert_eq!((dtype, parsed), (NpyDtype::F32, shape));
    }
}
