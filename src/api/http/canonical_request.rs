//! The canonical form of a request and its SHA-256, printed in reports so that anyone can tell
//! which request a report answers and reproduce it from the body they sent.
//!
//! A JSON body's canonical form is the JSON Canonicalization Scheme of RFC 8785 applied to the
//! body parsed as JSON: object members sorted by their names' UTF-16 code units, no whitespace,
//! strings escaped only where JSON requires it (`"`, `\`, control characters; `\b \t \n \f \r`,
//! others as `\u00xx`), every number as an IEEE double written as ECMAScript writes it (shortest
//! round-trip digits; `16.0` and `1.6e1` are `16`, `5e-8` is `5e-8`, `1e21` is `1e+21`). A
//! repeated member name keeps its last value, as Python's `json` does. In Python:
//! `hashlib.sha256(rfc8785.dumps(json.load(open(path, "rb")))).hexdigest()` (`pip install
//! rfc8785`).
//!
//! A CSV body (whose options come from the query) is canonicalised as the JSON object
//! `{"csv": <the body as text>, "query": {<each query parameter>: <its value as text>}}`.

use serde_json::Value;
use sha2::{Digest, Sha256};

use crate::api::http::problem::ApiError;

/// Which request a report answers.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CanonicalRequest {
    /// What was canonicalised, in words (JSON body, or CSV body and query).
    pub form: &'static str,
    /// SHA-256 of the canonical form's UTF-8 bytes, lower-case hex.
    pub sha256: String,
    /// The canonical form itself: the bytes hashed, which re-posted (a CSV body's `csv` as the
    /// body, its `query` as the query string) ask for the same answer.
    pub text: String,
}

pub(crate) const JSON_FORM: &str = "the JSON body in the JSON Canonicalization Scheme (RFC 8785)";
pub(crate) const CSV_FORM: &str = "{\"csv\": body as text, \"query\": {parameter: value}} in the JSON \
                            Canonicalization Scheme (RFC 8785)";

impl CanonicalRequest {
    /// The canonical request of a JSON body.
    pub(crate) fn of_json(body: &[u8]) -> Result<Self, ApiError> {
        let value: Value = crate::api::http::body::parse_json(body)?;
        Ok(Self::of_value(JSON_FORM, &value))
    }

    /// The canonical request of a CSV body and the query string its options came from.
    pub(crate) fn of_csv(body: &[u8], query: Option<&str>) -> Result<Self, ApiError> {
        let text = std::str::from_utf8(body).map_err(|e| ApiError::WrongType {
            detail: format!("the CSV body is not UTF-8: {e}"),
            pointer: "/csv".into(),
        })?;
        let pairs: Vec<(String, String)> = serde_urlencoded::from_str(query.unwrap_or(""))
            .map_err(|e| ApiError::WrongType {
                detail: format!("query string: {e}"),
                pointer: String::new(),
            })?;
        let query: serde_json::Map<String, Value> = pairs
            .into_iter()
            .map(|(name, value)| (name, Value::String(value)))
            .collect();
        let value = serde_json::json!({"csv": text, "query": query});
        Ok(Self::of_value(CSV_FORM, &value))
    }

    fn of_value(form: &'static str, value: &Value) -> Self {
        let text = canonical_json(value);
        Self {
            form,
            sha256: sha256_hex(text.as_bytes()),
            text,
        }
    }
}

/// Lower-case hex SHA-256 of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|byte| format!("{byte:02x}"))
        .collect()
}

/// `value` in the JSON Canonicalization Scheme (RFC 8785).
pub(crate) fn canonical_json(value: &Value) -> String {
    let mut out = String::new();
    write_value(&mut out, value);
    out
}

fn write_value(out: &mut String, value: &Value) {
    match value {
        Value::Null => out.push_str("null"),
        Value::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
        Value::Number(n) => out.push_str(&ecmascript_number(n.as_f64().unwrap_or(f64::NAN))),
        Value::String(s) => write_string(out, s),
        Value::Array(items) => {
            out.push('[');
            for (i, item) in items.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                write_value(out, item);
            }
            out.push(']');
        }
        Value::Object(members) => {
            // RFC 8785 §3.2.3: by the names' UTF-16 code units (not by UTF-8 bytes, which
            // order characters above U+FFFF differently).
            let mut sorted: Vec<(&String, &Value)> = members.iter().collect();
            sorted.sort_by(|(a, _), (b, _)| a.encode_utf16().cmp(b.encode_utf16()));
            out.push('{');
            for (i, (name, member)) in sorted.into_iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                write_string(out, name);
                out.push(':');
                write_value(out, member);
            }
            out.push('}');
        }
    }
}

/// A string as RFC 8785 §3.2.2.2 writes it (serde_json escapes exactly these characters, in
/// exactly this way).
fn write_string(out: &mut String, text: &str) {
    out.push_str(&serde_json::to_string(text).expect("a string serialises"));
}

/// A double as ECMAScript's `Number.prototype.toString` writes it (RFC 8785 §3.2.2.3): the
/// shortest digits that round-trip, in plain notation for decimal exponents from -6 to 20 and
/// in exponent notation (`1e+21`, `1.5e-7`) beyond.
pub(crate) fn ecmascript_number(x: f64) -> String {
    if x == 0.0 {
        return "0".into(); // also -0
    }
    if !x.is_finite() {
        // JSON has no such numbers: a parsed body never holds one.
        return "null".into();
    }
    // Rust's `{:e}` writes the shortest round-trip digits: "d.ddde±x".
    let scientific = format!("{:e}", x.abs());
    let (mantissa, exponent) = scientific.split_once('e').expect("{:e} has an exponent");
    let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    let exponent: i32 = exponent.parse().expect("an integer exponent");
    // The value is 0.digits × 10^n.
    let n = exponent + 1;
    let k = digits.len() as i32;
    let sign = if x < 0.0 { "-" } else { "" };
    let body = if k <= n && n <= 21 {
        format!("{digits}{}", "0".repeat((n - k) as usize))
    } else if 0 < n && n <= 21 {
        format!("{}.{}", &digits[..n as usize], &digits[n as usize..])
    } else if -6 < n && n <= 0 {
        format!("0.{}{digits}", "0".repeat((-n) as usize))
    } else {
        let e = n - 1;
        let e_sign = if e < 0 { "-" } else { "+" };
        match k {
            1 => format!("{digits}e{e_sign}{}", e.abs()),
            _ => format!("{}.{}e{e_sign}{}", &digits[..1], &digits[1..], e.abs()),
        }
    };
    format!("{sign}{body}")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hash(body: &str) -> String {
        CanonicalRequest::of_json(body.as_bytes()).unwrap().sha256
    }

    #[test]
    fn sha256_is_the_standard_digest() {
        // FIPS 180-2's test vector.
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    #[test]
    fn member_order_and_whitespace_do_not_change_the_hash() {
        let compact = r#"{"vehicles":[{"id":"T1","force_density":{"frequencies_hz":[1,1.25],"levels_db":[50,52]}}],"profile":"nominal"}"#;
        let reordered = r#"{
            "profile": "nominal",
            "vehicles": [ { "force_density": { "levels_db": [ 50, 52 ],
                                                "frequencies_hz": [ 1, 1.25 ] },
                            "id": "T1" } ]
        }"#;
        assert_eq!(hash(compact), hash(reordered));
        // Another way of writing the same numbers is the same request too.
        let renumbered = compact.replace("[50,52]", "[5.0e1,52.000]");
        assert_eq!(hash(compact), hash(&renumbered));
        // A changed value, or the order of an array, is another request.
        assert_ne!(hash(compact), hash(&compact.replace("52]", "52.1]")));
        assert_ne!(
            hash(compact),
            hash(&compact.replace("[1,1.25]", "[1.25,1]"))
        );
    }

    #[test]
    fn the_canonical_form_is_rfc_8785s() {
        // RFC 8785 §3.2.2 and Appendix B's numbers.
        let value: Value = serde_json::from_str(
            r#"{"numbers": [333333333.33333329, 1E30, 4.50, 2e-3, 0.000000000000000000000000001, -0.0, 100, 1e21, 1e20, 1e-6, 1e-7, 5e-8, -1.5e-7],
                "string": "\u20ac$\u000F\u000aA'\u0042\u0022\u005c\\\"\/",
                "literals": [null, true, false]}"#,
        )
        .unwrap();
        assert_eq!(
            canonical_json(&value),
            r#"{"literals":[null,true,false],"numbers":[333333333.3333333,1e+30,4.5,0.002,1e-27,0,100,1e+21,100000000000000000000,0.000001,1e-7,5e-8,-1.5e-7],"string":"€$\u000f\nA'B\"\\\\\"/"}"#
        );
        // Names sorted by UTF-16 code units: U+1F600 (a surrogate pair, 0xD83D…) before U+FB33.
        let value: Value =
            serde_json::from_str(r#"{"\uFB33": 1, "\uD83D\uDE00": 2, "a": 3}"#).unwrap();
        assert_eq!(
            canonical_json(&value),
            "{\"a\":3,\"\u{1F600}\":2,\"\u{FB33}\":1}"
        );
    }

    #[test]
    fn a_csv_body_is_canonical_with_its_query_in_any_order() {
        let body = b"vehicle_id,source\nT1,force_density\n";
        let one = CanonicalRequest::of_csv(body, Some("profile=nominal&reference_vehicle=T1"));
        let other = CanonicalRequest::of_csv(body, Some("reference_vehicle=T1&profile=nominal"));
        assert_eq!(one.unwrap(), other.unwrap());
        let expected = r#"{"csv":"vehicle_id,source\nT1,force_density\n","query":{"profile":"nominal","reference_vehicle":"T1"}}"#;
        assert_eq!(
            CanonicalRequest::of_csv(body, Some("profile=nominal&reference_vehicle=T1"))
                .unwrap()
                .sha256,
            sha256_hex(expected.as_bytes())
        );
    }
}
