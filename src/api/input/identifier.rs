//! What an id (of a vehicle, a site, a situation) may be: a name a person reads in a report, so
//! two ids that look the same must be the same id. Control and invisible characters (Unicode
//! general category Cc and Cf, and the Default_Ignorable_Code_Point property: U+200B zero-width
//! space, U+202E right-to-left override, U+FEFF, variation selectors, U+034F, Hangul fillers,
//! tags, …), whitespace other than the plain space, spaces at either end, and combining marks
//! on anything but a letter are refused; ids are compared in Unicode normalisation form C
//! (UAX #15), so that "é" and "e" + U+0301 are one id.

use unicode_normalization::UnicodeNormalization;
use unicode_normalization::char::is_combining_mark;

/// Why an id is refused, if it is.
pub(crate) fn refusal(id: &str) -> Option<String> {
    if id.starts_with(' ') || id.ends_with(' ') {
        return Some("must not begin or end with a space".into());
    }
    let mut previous: Option<char> = None;
    for c in id.chars() {
        let code = c as u32;
        if c.is_control() {
            return Some("must not contain control characters (line breaks, tabs, escapes)".into());
        }
        if is_format_character(c) || is_default_ignorable(c) {
            return Some(format!(
                "must not contain invisible formatting characters (U+{code:04X}): it would print \
                 like an id without it"
            ));
        }
        if c.is_whitespace() && c != ' ' {
            return Some(format!(
                "must not contain whitespace other than the plain space (U+{code:04X})"
            ));
        }
        if is_combining_mark(c)
            && !previous.is_some_and(|p| p.is_alphabetic() || is_combining_mark(p))
        {
            return Some(format!(
                "must not put a combining mark (U+{code:04X}) on anything but a letter: it \
                 would print like the id without it"
            ));
        }
        previous = Some(c);
    }
    None
}

/// The form ids are compared in (NFC). ASCII text is its own NFC: copied, not normalised.
pub fn canonical(id: &str) -> String {
    if id.is_ascii() {
        return id.to_owned();
    }
    id.nfc().collect()
}

/// The Default_Ignorable_Code_Point property (DerivedCoreProperties.txt of Unicode 16.0): what
/// renders as nothing, whatever its category (variation selectors are combining marks, Hangul
/// fillers letters).
fn is_default_ignorable(c: char) -> bool {
    matches!(c as u32,
        0x00AD | 0x034F | 0x061C | 0x115F..=0x1160 | 0x17B4..=0x17B5 | 0x180B..=0x180F
        | 0x200B..=0x200F | 0x202A..=0x202E | 0x2060..=0x206F | 0x3164 | 0xFE00..=0xFE0F
        | 0xFEFF | 0xFFA0 | 0xFFF0..=0xFFF8 | 0x1BCA0..=0x1BCA3 | 0x1D173..=0x1D17A
        | 0xE0000..=0xE0FFF)
}

/// Unicode general category Cf (format), from UnicodeData.txt of Unicode 16.0.
fn is_format_character(c: char) -> bool {
    matches!(c as u32,
        0x00AD | 0x0600..=0x0605 | 0x061C | 0x06DD | 0x070F | 0x0890..=0x0891 | 0x08E2
        | 0x180E | 0x200B..=0x200F | 0x202A..=0x202E | 0x2060..=0x2064 | 0x2066..=0x206F
        | 0xFEFF | 0xFFF9..=0xFFFB | 0x110BD | 0x110CD | 0x13430..=0x1343F | 0x1BCA0..=0x1BCA3
        | 0x1D173..=0x1D17A | 0xE0001 | 0xE0020..=0xE007F)
}

#[cfg(test)]
mod tests {
    use super::*;

    // The look-alikes of the third audit: each printed like "T1".
    #[test]
    fn look_alikes_of_an_id_are_refused() {
        for id in [
            "T1\u{200B}",
            "\u{202E}T1",
            "T1\u{0301}",
            "T1\u{00A0}",
            "T1 ",
            " T1",
            "T\u{FEFF}1",
            "T\u{FE0F}1",
            "T\u{034F}1",
            "T1\u{3164}",
            "T1\u{E0041}",
        ] {
            assert!(refusal(id).is_some(), "{id:?} accepted");
        }
        for id in [
            "T1",
            "ICE 4",
            "Zürich S-Bahn",
            "e\u{0301}t\u{00E9}",
            "Ελληνικά",
            "東海道",
        ] {
            assert_eq!(refusal(id), None, "{id:?}");
        }
    }

    #[test]
    fn canonically_equal_ids_are_one() {
        assert_eq!(canonical("e\u{0301}"), canonical("\u{00E9}"));
        assert_ne!(canonical("T1"), canonical("T2"));
    }
}
