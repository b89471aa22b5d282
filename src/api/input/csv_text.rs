//! The text of a CSV body as spreadsheets write it: UTF-8 (with or without Excel's byte-order
//! mark) or UTF-16 with its mark, cells separated by commas, semicolons or tabs, and numbers
//! with a decimal point or a decimal comma (what German, French and Dutch Excel exports give).
//! Shared by the CSV bodies of `POST /tvi` and `POST /spectra/time-history`; the query's
//! `delimiter` and `decimal` make a guess explicit.

use std::borrow::Cow;

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::api::http::problem::{ApiError, FieldError, MAX_EXCERPT_CHARS, excerpt};

/// The character between the cells of a row (`?delimiter=`); by default the one the header
/// line uses most of.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum Delimiter {
    Comma,
    Semicolon,
    Tab,
}

impl Delimiter {
    fn byte(self) -> u8 {
        match self {
            Delimiter::Comma => b',',
            Delimiter::Semicolon => b';',
            Delimiter::Tab => b'\t',
        }
    }
}

/// The decimal separator of the numbers (`?decimal=`); by default a point, and also a comma
/// when the cells are not separated by commas.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum Decimal {
    Point,
    Comma,
}

/// How a body's cells and numbers are written, as given or as guessed from its first line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Dialect {
    pub delimiter: u8,
    /// Whether `62,1` reads as 62.1.
    pub decimal_comma: bool,
}

impl Dialect {
    /// The dialect of `text` (its first line), with what the query makes explicit.
    pub fn of(text: &[u8], delimiter: Option<Delimiter>, decimal: Option<Decimal>) -> Self {
        if delimiter.is_none() && decimal.is_none() && is_one_column_of_decimal_commas(text) {
            return Dialect {
                delimiter: b';',
                decimal_comma: true,
            };
        }
        let delimiter = delimiter.map_or_else(|| sniff_delimiter(text, decimal), Delimiter::byte);
        let decimal_comma = match decimal {
            Some(Decimal::Comma) => true,
            Some(Decimal::Point) => false,
            None => delimiter != b',',
        };
        Dialect {
            delimiter,
            decimal_comma,
        }
    }

    /// A cell as a finite number: `62.1`, or `62,1` where a decimal comma is read.
    pub fn number(&self, cell: &str) -> Option<f64> {
        let value = if self.decimal_comma && cell.contains(',') {
            cell.replace(',', ".").parse::<f64>()
        } else {
            cell.parse::<f64>()
        };
        value.ok().filter(|v| v.is_finite())
    }
}

/// The candidate the first line holds most of (comma on a tie or none); a decimal comma rules
/// the comma out.
fn sniff_delimiter(text: &[u8], decimal: Option<Decimal>) -> u8 {
    let first_line = text.split(|&b| b == b'\n').next().unwrap_or_default();
    let count = |byte: u8| unquoted(first_line).filter(|&b| b == byte).count();
    let candidates: &[u8] = if decimal == Some(Decimal::Comma) {
        b";\t"
    } else {
        b",;\t"
    };
    candidates
        .iter()
        .copied()
        .map(|byte| (count(byte), byte))
        .filter(|&(n, _)| n > 0)
        // The first of the largest counts: `max_by_key` would take the last.
        .fold(None, |best: Option<(usize, u8)>, c| match best {
            Some(b) if b.0 >= c.0 => Some(b),
            _ => Some(c),
        })
        .map_or(
            if decimal == Some(Decimal::Comma) {
                b';'
            } else {
                b','
            },
            |(_, byte)| byte,
        )
}

/// A table of one column (a header without any candidate delimiter, e.g. `value`) whose first
/// rows are numbers, some with a decimal comma (`0,0014`; a `0` has none): in one column a comma
/// separates nothing, so it is the decimal comma of a European export, not a second cell.
fn is_one_column_of_decimal_commas(text: &[u8]) -> bool {
    let mut lines = text.split(|&b| b == b'\n').map(|line| line.trim_ascii());
    let header = lines.next().unwrap_or_default();
    if header.is_empty() || unquoted(header).any(|b| b",;\t".contains(&b)) {
        return false;
    }
    let rows: Vec<&[u8]> = lines.filter(|line| !line.is_empty()).take(20).collect();
    let is_number = |row: &[u8]| {
        std::str::from_utf8(row).is_ok_and(|row| {
            row.replacen(',', ".", 1)
                .parse::<f64>()
                .is_ok_and(f64::is_finite)
        })
    };
    rows.iter().any(|row| row.contains(&b','))
        && rows
            .iter()
            .all(|row| row.iter().filter(|&&b| b == b',').count() <= 1 && is_number(row))
}

/// The line a record starts on. The csv crate's `Position` of a record is where its reading
/// began: after the previous record's first terminator byte (the `\n` of a CRLF), before the
/// blank and comment lines it skipped (rust-csv issues #208 and #395), so its `line` pointed an
/// error at a line before the record's own. From there this skips line ends and comment lines
/// to the record's first byte and counts the newlines before it, once over the whole body
/// (offsets come in increasing order).
pub(crate) struct LineCounter<'t> {
    text: &'t [u8],
    comment: Option<u8>,
    counted_to: usize,
    line: usize,
}

impl<'t> LineCounter<'t> {
    /// For a reader of `text` that skips lines starting with `comment`.
    pub fn new(text: &'t [u8], comment: Option<u8>) -> Self {
        LineCounter {
            text,
            comment,
            counted_to: 0,
            line: 1,
        }
    }

    /// The line (from 1) of the record whose reading began at byte `offset`.
    pub(crate) fn line_at(&mut self, offset: u64) -> usize {
        let mut offset = (offset as usize).min(self.text.len());
        let at_line_start = |i: usize| i == 0 || self.text[i - 1] == b'\n';
        while offset < self.text.len() {
            match self.text[offset] {
                b'\r' | b'\n' => offset += 1,
                byte if Some(byte) == self.comment && at_line_start(offset) => {
                    offset = self.text[offset..]
                        .iter()
                        .position(|&b| b == b'\n')
                        .map_or(self.text.len(), |end| offset + end + 1);
                }
                _ => break,
            }
        }
        if offset < self.counted_to {
            // Not in order: counted afresh (never on the readers' path).
            self.counted_to = 0;
            self.line = 1;
        }
        let newlines = self.text[self.counted_to..offset]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        self.line += newlines;
        self.counted_to = offset;
        self.line
    }
}

/// The bytes of a line outside double quotes.
fn unquoted(line: &[u8]) -> impl Iterator<Item = u8> + '_ {
    let mut quoted = false;
    line.iter().copied().filter(move |&b| {
        if b == b'"' {
            quoted = !quoted;
        }
        !quoted && b != b'"'
    })
}

/// The body as UTF-8 without a byte-order mark: UTF-16 with its mark is decoded, anything else
/// that is not UTF-8 is refused with what to do.
pub(crate) fn utf8_text(body: &[u8]) -> Result<Cow<'_, [u8]>, ApiError> {
    let utf16 = |bytes: &[u8], unit: fn([u8; 2]) -> u16| {
        let units = bytes.chunks(2).map(|pair| match *pair {
            [a, b] => unit([a, b]),
            // An odd byte at the end is not a code unit: it decodes as a replacement, refused below.
            _ => 0xD800,
        });
        char::decode_utf16(units)
            .collect::<Result<String, _>>()
            .map(|text| Cow::Owned(text.into_bytes()))
            .map_err(|_| not_text("is marked as UTF-16 but is not valid UTF-16"))
    };
    if let Some(rest) = body.strip_prefix(b"\xFF\xFE") {
        return utf16(rest, u16::from_le_bytes);
    }
    if let Some(rest) = body.strip_prefix(b"\xFE\xFF") {
        return utf16(rest, u16::from_be_bytes);
    }
    let body = body.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(body);
    // ASCII text in UTF-16 has every other byte zero, which UTF-8 would accept as NUL.
    let head = &body[..body.len().min(64)];
    if head.iter().filter(|&&b| b == 0).count() * 3 >= head.len() && !head.is_empty() {
        return Err(not_text("looks like UTF-16 without a byte-order mark"));
    }
    match std::str::from_utf8(body) {
        Ok(_) => Ok(Cow::Borrowed(body)),
        Err(error) => {
            let at = error.valid_up_to();
            let line = 1 + body[..at].iter().filter(|&&b| b == b'\n').count();
            Err(ApiError::MalformedBody {
                detail: format!(
                    "the body is not UTF-8 text: byte {at} (line {line}) is not UTF-8; \
                     save the file as UTF-8 (Excel: \"CSV UTF-8\")"
                ),
                pointer: format!("/csv/line/{line}"),
            })
        }
    }
}

fn not_text(what: &str) -> ApiError {
    ApiError::MalformedBody {
        detail: format!(
            "the body {what}; save the file as UTF-8 (Excel: \"CSV UTF-8\"), or as UTF-16 with \
             its byte-order mark"
        ),
        pointer: "/csv".into(),
    }
}

/// A body of one line that holds more cells than a header of `columns` can have: what
/// `curl -d @file` sends, which strips the file's line breaks.
pub(crate) fn refuse_one_line(
    text: &[u8],
    dialect: Dialect,
    columns: usize,
) -> Result<(), ApiError> {
    let cells = 1 + unquoted(text).filter(|&b| b == dialect.delimiter).count();
    let line_breaks = text.iter().any(|&b| b == b'\n' || b == b'\r');
    if line_breaks || cells <= columns {
        return Ok(());
    }
    Err(ApiError::MalformedBody {
        detail: format!(
            "the body is one line of {cells} cells, where a row has at most {columns}: its line \
             breaks were lost (curl -d strips them); send the file with --data-binary @file"
        ),
        pointer: "/csv/line/1".into(),
    })
}

/// A header cell that names no column but holds another delimiter: the hint that the file's
/// cells are separated by something else.
pub(crate) fn delimiter_hint(cell: &str) -> Option<&'static str> {
    [(';', "semicolon"), ('\t', "tab"), (',', "comma")]
        .into_iter()
        .find(|&(c, _)| cell.contains(c))
        .map(|(_, name)| name)
}

/// A `FieldError` for a cell that should be a finite number, in the words of its dialect.
pub(crate) fn not_a_number(pointer: String, cell: &str, dialect: Dialect) -> FieldError {
    let hint = if !dialect.decimal_comma
        && cell.contains(',')
        && cell.replace(',', ".").parse::<f64>().is_ok()
    {
        " (a decimal comma? give ?decimal=comma)"
    } else {
        ""
    };
    FieldError::new(
        pointer,
        format!(
            "{:?} is not a finite number{hint}",
            excerpt(cell, MAX_EXCERPT_CHARS)
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_delimiter_is_the_one_the_header_uses() {
        let of = |text: &[u8]| Dialect::of(text, None, None);
        assert_eq!(of(b"a,b,c\n1,2,3").delimiter, b',');
        assert_eq!(of(b"a;b;c\n1,5;2;3").delimiter, b';');
        assert_eq!(of(b"a\tb\tc\n").delimiter, b'\t');
        // A quoted header cell's commas do not count.
        assert_eq!(of(b"\"a,b,c\";d;e\n").delimiter, b';');
        assert_eq!(of(b"value\n1\n").delimiter, b',');
    }

    #[test]
    fn a_records_line_counts_blank_and_comment_lines() {
        let text = b"a,b\r\n1,2\r\n\r\n# note\n3,4\n";
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .comment(Some(b'#'))
            .from_reader(&text[..]);
        let mut lines = LineCounter::new(text, Some(b'#'));
        let starts: Vec<usize> = reader
            .records()
            .map(|r| lines.line_at(r.unwrap().position().unwrap().byte()))
            .collect();
        assert_eq!(starts, [1, 2, 5]);
    }

    #[test]
    fn a_decimal_comma_is_read_where_commas_do_not_separate_cells() {
        let semicolon = Dialect::of(b"a;b", None, None);
        assert_eq!(semicolon.number("62,1"), Some(62.1));
        assert_eq!(semicolon.number("62.1"), Some(62.1));
        assert_eq!(semicolon.number("-141,25"), Some(-141.25));
        assert_eq!(semicolon.number("1.234,5"), None);
        let comma = Dialect::of(b"a,b", None, None);
        assert!(!comma.decimal_comma);
        assert_eq!(comma.number("62,1"), None);
        // A one-column table's commas are decimal commas; a two-column one's are not.
        let one_column = Dialect::of(b"value\r\n0\r\n0,0014\r\n-2e-3\r\n", None, None);
        assert!(one_column.decimal_comma && one_column.delimiter != b',');
        assert_eq!(one_column.number("-0,002"), Some(-0.002));
        assert!(!Dialect::of(b"value\n1,2,3\n", None, None).decimal_comma);
        assert!(!Dialect::of(b"time_s,value\n0,1\n", None, None).decimal_comma);
        assert!(!Dialect::of(b"value\n0.5\n", None, None).decimal_comma);
        // Explicit: one column of decimal-comma values.
        let explicit = Dialect::of(b"0,001\n0,002", None, Some(Decimal::Comma));
        assert_eq!(explicit.delimiter, b';');
        assert_eq!(explicit.number("0,001"), Some(0.001));
        assert_eq!(
            Dialect::of(b"a;b", None, Some(Decimal::Point)).number("1,5"),
            None
        );
        assert_eq!(
            Dialect::of(b"a;b", Some(Delimiter::Tab), None).delimiter,
            b'\t'
        );
        assert_eq!(semicolon.number("NaN"), None);
    }

    #[test]
    fn utf16_with_its_mark_is_read_and_without_it_refused() {
        let text = "a;b\n1;2\n";
        let le: Vec<u8> = [0xFF, 0xFE]
            .into_iter()
            .chain(text.encode_utf16().flat_map(u16::to_le_bytes))
            .collect();
        let be: Vec<u8> = [0xFE, 0xFF]
            .into_iter()
            .chain(text.encode_utf16().flat_map(u16::to_be_bytes))
            .collect();
        assert_eq!(&*utf8_text(&le).unwrap(), text.as_bytes());
        assert_eq!(&*utf8_text(&be).unwrap(), text.as_bytes());
        assert_eq!(&*utf8_text(b"\xEF\xBB\xBFa;b").unwrap(), b"a;b");
        let bare: Vec<u8> = le[2..].to_vec();
        let detail = |e: ApiError| match e {
            ApiError::MalformedBody { detail, .. } => detail,
            other => panic!("{other:?}"),
        };
        assert!(detail(utf8_text(&bare).unwrap_err()).contains("UTF-16 without a byte-order mark"));
        let latin1 = b"a;b\nM\xFCnchen;2\n";
        let refused = detail(utf8_text(latin1).unwrap_err());
        assert!(refused.contains("byte 5 (line 2)"), "{refused}");
    }

    #[test]
    fn one_line_of_many_cells_is_a_body_whose_line_breaks_were_lost() {
        let dialect = Dialect::of(b"a,b", None, None);
        assert!(refuse_one_line(b"a,b,c,d,e", dialect, 7).is_ok());
        assert!(refuse_one_line(b"a,b,c,d,eT1,x,p,10,60T1,x,p,12.5,61", dialect, 7).is_err());
        assert!(refuse_one_line(b"a,b\n1,2\n", dialect, 1).is_ok());
    }
}
