//! Text decoding (UTF-8 with or without BOM, UTF-16 LE/BE with BOM) and line splitting shared by
//! the text formats.

use std::borrow::Cow;

use crate::{FormatError, FormatErrorKind};

/// Decodes `bytes` as text. A UTF-8 BOM is stripped; a UTF-16 BOM (`FF FE` or `FE FF`) selects
/// UTF-16 LE or BE; anything else must be UTF-8. Errors name the byte offset and the line.
pub(crate) fn decode<'a>(bytes: &'a [u8], origin: &str) -> Result<Cow<'a, str>, FormatError> {
    if let Some(rest) = bytes.strip_prefix(&[0xEF, 0xBB, 0xBF]) {
        return decode_utf8(rest, 3, origin).map(Cow::Borrowed);
    }
    if let Some(rest) = bytes.strip_prefix(&[0xFF, 0xFE]) {
        return decode_utf16(rest, false, origin).map(Cow::Owned);
    }
    if let Some(rest) = bytes.strip_prefix(&[0xFE, 0xFF]) {
        return decode_utf16(rest, true, origin).map(Cow::Owned);
    }
    // UTF-16 without a BOM shows up as every other byte being NUL; Praat never writes that, so
    // say what it looks like instead of failing later on a confusing token.
    if bytes.len() >= 4 && bytes[0] != 0 && bytes[1] == 0 && bytes[2] != 0 && bytes[3] == 0 {
        return Err(encoding_error(
            origin,
            "UTF-8",
            1,
            1,
            "NUL byte: this looks like UTF-16LE without a byte-order mark",
        ));
    }
    if bytes.len() >= 4 && bytes[0] == 0 && bytes[1] != 0 && bytes[2] == 0 && bytes[3] != 0 {
        return Err(encoding_error(
            origin,
            "UTF-8",
            0,
            1,
            "NUL byte: this looks like UTF-16BE without a byte-order mark",
        ));
    }
    decode_utf8(bytes, 0, origin).map(Cow::Borrowed)
}

fn encoding_error(
    origin: &str,
    encoding: &'static str,
    byte_offset: usize,
    line: usize,
    detail: &str,
) -> FormatError {
    FormatError::new(
        origin,
        Some(line),
        FormatErrorKind::Encoding { encoding, byte_offset, detail: detail.to_owned() },
    )
}

fn decode_utf8<'a>(bytes: &'a [u8], skipped: usize, origin: &str) -> Result<&'a str, FormatError> {
    std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        let line = bytes[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        let detail = match e.error_len() {
            Some(n) => format!("invalid sequence {}", hex(&bytes[at..at + n])),
            None => format!("incomplete sequence {} at end of file", hex(&bytes[at..])),
        };
        encoding_error(origin, "UTF-8", skipped + at, line, &detail)
    })
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02X}")).collect::<Vec<_>>().join(" ")
}

fn decode_utf16(bytes: &[u8], big_endian: bool, origin: &str) -> Result<String, FormatError> {
    let encoding = if big_endian { "UTF-16BE" } else { "UTF-16LE" };
    let units = bytes.chunks_exact(2).map(|c| {
        if big_endian { u16::from_be_bytes([c[0], c[1]]) } else { u16::from_le_bytes([c[0], c[1]]) }
    });
    let mut out = String::with_capacity(bytes.len() / 2);
    let mut line = 1;
    let mut unit_index = 0usize;
    for ch in char::decode_utf16(units) {
        match ch {
            Ok(c) => {
                if c == '\n' {
                    line += 1;
                }
                unit_index += c.len_utf16();
                out.push(c);
            }
            Err(e) => {
                let detail = format!("unpaired surrogate {:04X}", e.unpaired_surrogate());
                return Err(encoding_error(origin, encoding, 2 + 2 * unit_index, line, &detail));
            }
        }
    }
    if bytes.len() % 2 == 1 {
        return Err(encoding_error(
            origin,
            encoding,
            2 + bytes.len() - 1,
            line,
            "odd number of bytes (truncated code unit)",
        ));
    }
    Ok(out)
}

/// Splits text into `(1-based line number, line)` pairs; `\n`, `\r\n` and a lone `\r` end a
/// line. A final line terminator does not start an empty extra line.
pub(crate) fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut rest = text;
    let mut number = 0;
    std::iter::from_fn(move || {
        if rest.is_empty() {
            return None;
        }
        number += 1;
        let (line, next) = match rest.find(['\n', '\r']) {
            Some(i) => {
                let skip = if rest[i..].starts_with("\r\n") { 2 } else { 1 };
                (&rest[..i], &rest[i + skip..])
            }
            None => (rest, ""),
        };
        rest = next;
        Some((number, line))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_endings() {
        let v: Vec<_> = lines("a\r\nb\rc\n\nd").collect();
        assert_eq!(v, vec![(1, "a"), (2, "b"), (3, "c"), (4, ""), (5, "d")]);
        assert_eq!(lines("a\n").count(), 1);
        assert_eq!(lines("").count(), 0);
    }

    #[test]
    fn utf16_both_orders() {
        let s = "é\nx";
        let le: Vec<u8> =
            [0xFF, 0xFE].into_iter().chain(s.encode_utf16().flat_map(u16::to_le_bytes)).collect();
        let be: Vec<u8> =
            [0xFE, 0xFF].into_iter().chain(s.encode_utf16().flat_map(u16::to_be_bytes)).collect();
        assert_eq!(decode(&le, "t").unwrap(), s);
        assert_eq!(decode(&be, "t").unwrap(), s);
        let mut bad = le.clone();
        bad.push(0);
        let e = decode(&bad, "t").unwrap_err();
        assert_eq!(e.line, Some(2));
        assert!(
            matches!(e.kind, FormatErrorKind::Encoding { encoding: "UTF-16LE", byte_offset: 8, .. }),
            "{e}"
        );
    }

    #[test]
    fn utf8_bom_and_error_offset() {
        assert_eq!(decode(b"\xEF\xBB\xBFabc", "t").unwrap(), "abc");
        let e = decode(b"ab\ncd\xFFe", "t").unwrap_err();
        assert_eq!(e.line, Some(2));
        assert!(matches!(e.kind, FormatErrorKind::Encoding { encoding: "UTF-8", byte_offset: 5, .. }), "{e}");
    }
}
