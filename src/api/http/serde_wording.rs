//! serde's messages in the words of a request's author: a number sent as a string is said to be
//! one, a misspelt variant or field gets the closest valid one, a NaN gets what JSON allows
//! instead. The pointer already names the field; these say what to write there.

/// `detail` (a serde or serde_json message) reworded; `at` is the body from the error's
/// position on, when known.
pub fn reworded(detail: &str, at: Option<&[u8]>) -> String {
    if let Some(rest) = at
        && detail.starts_with("expected value")
    {
        let rest = std::str::from_utf8(&rest[..rest.len().min(12)]).unwrap_or("");
        if ["NaN", "Infinity", "-Infinity", "nan", "inf"]
            .iter()
            .any(|word| rest.starts_with(word))
        {
            return format!(
                "{detail}: JSON has no NaN or Infinity; leave the band out, or give a finite number"
            );
        }
    }
    if let Some(quoted) = string_for_number(detail) {
        return match quoted.trim().parse::<f64>() {
            Ok(number) => format!(
                "a number is expected here and \"{quoted}\" is a string: write {number} without \
                 the quotes ({detail})"
            ),
            Err(_) => format!("a number is expected here, not the string \"{quoted}\" ({detail})"),
        };
    }
    for kind in ["variant", "field"] {
        if let Some(suggestion) = closest(detail, kind) {
            return format!("{detail}; did you mean `{suggestion}`?");
        }
    }
    detail.to_string()
}

/// The string of "invalid type: string "…", expected f64" (or another number type).
fn string_for_number(detail: &str) -> Option<&str> {
    let rest = detail.strip_prefix("invalid type: string \"")?;
    let (quoted, after) = rest.split_once("\", expected ")?;
    let numeric = [
        "f64", "f32", "u8", "u16", "u32", "u64", "usize", "i32", "i64", "a number",
    ];
    numeric
        .iter()
        .any(|n| after.starts_with(n))
        .then_some(quoted)
}

/// The valid name closest to the unknown one of "unknown variant `x`, expected one of `a`, `b`"
/// (or "expected `a` or `b`"), when it is close enough to be a slip: at most a third of its
/// letters differ.
fn closest<'a>(detail: &'a str, kind: &str) -> Option<&'a str> {
    let rest = detail.strip_prefix(&format!("unknown {kind} `"))?;
    let (unknown, expected) = rest.split_once("`, expected ")?;
    let names: Vec<&str> = expected
        .split('`')
        .skip(1)
        .step_by(2)
        .filter(|name| !name.is_empty())
        .collect();
    let (best, distance) = names
        .iter()
        .map(|name| (*name, strsim::damerau_levenshtein(unknown, name)))
        .min_by_key(|(_, d)| *d)?;
    (distance > 0 && distance * 3 <= unknown.chars().count().max(3)).then_some(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serde_messages_say_what_to_write() {
        let quoted = reworded(
            "invalid type: string \"8.0\", expected f64 at line 1 column 926",
            None,
        );
        assert!(
            quoted.starts_with(
                "a number is expected here and \"8.0\" is a string: write 8 without the quotes"
            ),
            "{quoted}"
        );
        let variant = reworded(
            "unknown variant `sumary`, expected one of `summary`, `standard`, `full`",
            None,
        );
        assert!(variant.ends_with("; did you mean `summary`?"), "{variant}");
        let two = reworded("unknown variant `wran`, expected `refuse` or `warn`", None);
        assert!(two.ends_with("did you mean `warn`?"), "{two}");
        let field = reworded(
            "unknown field `refrence_vehicle`, expected one of `vehicles`, `reference_vehicle`",
            None,
        );
        assert!(
            field.ends_with("did you mean `reference_vehicle`?"),
            "{field}"
        );
        // Nothing close: no guess.
        let far = reworded(
            "unknown variant `xyz`, expected one of `summary`, `full`",
            None,
        );
        assert!(!far.contains("did you mean"), "{far}");
        let nan = reworded("expected value at line 1 column 40", Some(b"NaN, 3]}"));
        assert!(nan.contains("JSON has no NaN"), "{nan}");
    }
}
