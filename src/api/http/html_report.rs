//! The frame of the printable HTML reports (`Accept: text/html` on `POST /tvi` and `POST
//! /levels`): one self-contained document, its style inline and nothing loaded from anywhere (a
//! Content-Security-Policy in the document itself forbids it, saved or served), with the
//! service's version and the SHA-256 of the canonical request at its end. Every text a caller
//! gave goes through [`escape`]; the figures are the service's own SVG.

use std::fmt::Write;

use crate::api::http::canonical_request::{CanonicalRequest, ecmascript_number};

/// `text` safe as HTML text and as a quoted attribute value.
pub(crate) fn escape(text: &str) -> String {
    let mut escaped = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => escaped.push_str("&amp;"),
            '<' => escaped.push_str("&lt;"),
            '>' => escaped.push_str("&gt;"),
            '"' => escaped.push_str("&quot;"),
            '\'' => escaped.push_str("&#39;"),
            c => escaped.push(c),
        }
    }
    escaped
}

/// A level rounded to 0.1 dB (the resolution the classes are read at), never "-0.0".
pub fn db(level: f64) -> String {
    let rounded = (level * 10.0).round() / 10.0;
    format!("{:.1}", if rounded == 0.0 { 0.0 } else { rounded })
}

/// A difference rounded to 0.1 dB with its sign ("+1.2", "−0.4", "0.0").
pub(crate) fn signed_db(difference: f64) -> String {
    let text = db(difference);
    match text.strip_prefix('-') {
        Some(magnitude) => format!("\u{2212}{magnitude}"),
        None if text == "0.0" => text,
        None => format!("+{text}"),
    }
}

/// A serde enum's name as a request writes it (`strict`, `nominal_site`).
pub(crate) fn serde_name(value: impl serde::Serialize) -> String {
    serde_json::to_value(value)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_default()
}

/// One cell of a table: text, or a number (right-aligned, in tabular figures).
pub enum Cell {
    Text(String),
    Number(String),
}

/// A table whose rows are never split across printed pages.
pub struct Table {
    pub head: Vec<String>,
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    pub(crate) fn to_html(&self) -> String {
        let mut html = String::from("<table>\n<thead><tr>");
        for name in &self.head {
            let _ = write!(html, "<th scope=\"col\">{}</th>", escape(name));
        }
        html.push_str("</tr></thead>\n<tbody>\n");
        for row in &self.rows {
            html.push_str("<tr>");
            for cell in row {
                let _ = match cell {
                    Cell::Text(text) => write!(html, "<td>{}</td>", escape(text)),
                    Cell::Number(text) => {
                        write!(html, "<td class=\"number\">{}</td>", escape(text))
                    }
                };
            }
            html.push_str("</tr>\n");
        }
        html.push_str("</tbody>\n</table>\n");
        html
    }
}

/// Terms and their descriptions, both text.
pub fn definitions<T: AsRef<str>>(items: &[(T, String)]) -> String {
    let mut html = String::from("<dl>\n");
    for (term, description) in items {
        let term = term.as_ref();
        let _ = writeln!(
            html,
            "<dt>{}</dt><dd>{}</dd>",
            escape(term),
            escape(description)
        );
    }
    html.push_str("</dl>\n");
    html
}

/// Parameters (a site with every default filled in) as terms and descriptions: one term per
/// member of `value`, an object member described as `name value` pairs (nested names joined
/// with `.`), numbers as ECMAScript writes them (`6400000`, not `6400000.0`).
pub fn parameters(value: &serde_json::Value) -> Vec<(String, String)> {
    fn scalar(value: &serde_json::Value) -> String {
        match value {
            serde_json::Value::String(text) => text.clone(),
            serde_json::Value::Number(n) => ecmascript_number(n.as_f64().unwrap_or(f64::NAN)),
            other => other.to_string(),
        }
    }
    fn pairs(prefix: &str, value: &serde_json::Value, out: &mut Vec<String>) {
        match value {
            serde_json::Value::Object(members) => {
                for (name, member) in members {
                    let name = match prefix {
                        "" => name.clone(),
                        _ => format!("{prefix}.{name}"),
                    };
                    pairs(&name, member, out);
                }
            }
            other => out.push(format!("{prefix} {}", scalar(other))),
        }
    }
    let Some(members) = value.as_object() else {
        return vec![(String::new(), scalar(value))];
    };
    (members.iter())
        .map(|(name, member)| {
            let description = match member {
                serde_json::Value::Object(_) => {
                    let mut out = Vec::new();
                    pairs("", member, &mut out);
                    out.join(", ")
                }
                other => scalar(other),
            };
            (name.clone(), description)
        })
        .collect()
}

/// A bulleted list of texts, or `empty` in words when there are none.
pub fn list(items: &[String], empty: &str) -> String {
    if items.is_empty() {
        return format!("<p>{}</p>\n", escape(empty));
    }
    let mut html = String::from("<ul>\n");
    for item in items {
        let _ = writeln!(html, "<li>{}</li>", escape(item));
    }
    html.push_str("</ul>\n");
    html
}

/// A paragraph of text.
pub(crate) fn paragraph(text: &str) -> String {
    format!("<p>{}</p>\n", escape(text))
}

/// Preformatted text (a command to run).
pub fn code(text: &str) -> String {
    format!("<pre><code>{}</code></pre>\n", escape(text))
}

/// One of the service's SVG figures inline, with its caption (text). The SVG is the service's
/// own drawing, whose texts (vehicle ids among them) its writer has escaped.
pub fn figure(svg: &str, caption: &str) -> String {
    format!(
        "<figure>\n{svg}\n<figcaption>{}</figcaption>\n</figure>\n",
        escape(caption)
    )
}

/// A section of the report: a heading (text) and its content (HTML made by this module's
/// functions).
pub fn section(id: &str, title: &str, content: &str) -> String {
    format!(
        "<section id=\"{}\">\n<h2>{}</h2>\n{content}</section>\n",
        escape(id),
        escape(title)
    )
}

/// A heading within a section.
pub(crate) fn subheading(title: &str) -> String {
    format!("<h3>{}</h3>\n", escape(title))
}

/// What every report needs besides its sections.
pub(crate) struct ReportPage<'a> {
    pub title: &'a str,
    /// One line under the title: what was computed.
    pub summary: &'a str,
    /// HTML from [`section`].
    pub sections: Vec<String>,
    pub canonical: &'a CanonicalRequest,
    /// When the answer was computed: under the title and in every printed page's header.
    pub computed_at: std::time::SystemTime,
    /// The caller's project fields (name in the report, text), shown under the title; the
    /// first is also the running header of the printed pages.
    pub project: Vec<(&'a str, &'a str)>,
}

/// No script, no frame, nothing fetched: styles inline only. Sent as a header with every HTML
/// answer, and in the document for a saved copy.
pub(crate) const POLICY: &str = "default-src 'none'; style-src 'unsafe-inline'; base-uri 'none'; \
                      form-action 'none'";

const STYLE: &str = include_str!("html_report.css");

/// The whole document.
pub(crate) fn render_page(page: &ReportPage<'_>) -> String {
    let mut html = String::with_capacity(64 * 1024);
    let computed_at = humantime::format_rfc3339_seconds(page.computed_at).to_string();
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta http-equiv=\"Content-Security-Policy\" content=\"{POLICY}\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <meta name=\"generator\" content=\"tvi-service {version}\">\n\
         <title>{title}</title>\n<style>\n{STYLE}{margins}</style>\n</head>\n<body>\n\
         <header>\n<h1>{title}</h1>\n<p class=\"summary\">{summary}</p>\n{document}</header>\n<main>\n",
        version = env!("CARGO_PKG_VERSION"),
        title = escape(page.title),
        summary = escape(page.summary),
        margins = page_margins(page, &computed_at),
        document = document_fields(page, &computed_at),
    );
    for section in &page.sections {
        html.push_str(section);
    }
    html.push_str(&reproduction(page.canonical));
    html.push_str("</main>\n</body>\n</html>\n");
    html
}

/// Under the title: when it was computed (UTC) and the caller's project fields.
fn document_fields(page: &ReportPage<'_>, computed_at: &str) -> String {
    let mut html = String::from("<dl class=\"document\">\n");
    let _ = writeln!(
        html,
        "<dt>Computed</dt><dd><time datetime=\"{computed_at}\">{}</time></dd>",
        computed_at.replace('T', " ").replace('Z', " UTC")
    );
    for (name, text) in &page.project {
        let _ = writeln!(html, "<dt>{}</dt><dd>{}</dd>", escape(name), escape(text));
    }
    html.push_str("</dl>\n");
    html
}

/// The printed pages' margins: the project (or the title) and the date at the top, the page
/// number of the whole and the request's hash at the bottom (CSS Paged Media margin boxes).
fn page_margins(page: &ReportPage<'_>, computed_at: &str) -> String {
    let top_left = match page.project.first() {
        Some((_, text)) => format!("{} \u{2014} {}", page.title, text),
        None => page.title.to_string(),
    };
    format!(
        "@page {{\n  @top-left {{ content: {}; font-size: 8pt; color: #444; }}\n  \
         @top-right {{ content: {}; font-size: 8pt; color: #444; }}\n  \
         @bottom-left {{ content: {}; font-size: 8pt; color: #444; }}\n  \
         @bottom-right {{ content: \"page \" counter(page) \" of \" counter(pages); \
         font-size: 8pt; color: #444; }}\n}}\n",
        css_string(&top_left),
        css_string(&computed_at.replace('T', " ").replace('Z', " UTC")),
        css_string(&format!(
            "SHA-256 {}",
            &page.canonical.sha256[..16.min(page.canonical.sha256.len())]
        )),
    )
}

/// `text` as a CSS string: every character but letters, digits, spaces and plain punctuation
/// escaped by its code point, so that no text a caller gave can end the string or the style.
pub(crate) fn css_string(text: &str) -> String {
    let mut quoted = String::with_capacity(text.len() + 2);
    quoted.push('"');
    for c in text.chars() {
        if c.is_alphanumeric() && !c.is_control() || " .,:;-_/()@+#%".contains(c) {
            quoted.push(c);
        } else {
            let _ = write!(quoted, "\\{:x} ", u32::from(c));
        }
    }
    quoted.push('"');
    quoted
}

/// The last section: which service answered which request, and how to check the hash.
fn reproduction(canonical: &CanonicalRequest) -> String {
    let content = definitions(&[
        (
            "Service",
            format!("tvi-service {}", env!("CARGO_PKG_VERSION")),
        ),
        ("Canonical request", canonical.form.to_string()),
        ("SHA-256 of the canonical request", canonical.sha256.clone()),
    ]) + &paragraph(
        "The canonical form sorts object members by name, removes all whitespace and writes \
         every number as ECMAScript does (RFC 8785), so the hash does not depend on how the \
         request was formatted. Sending the same request to the same version of the service \
         reproduces this report, but for its date. The request itself is below: its text is \
         the canonical form, whose SHA-256 is the one above. A JSON body can be posted as it \
         is; of a CSV body's, `csv` is the body and `query` its query string.",
    ) + &format!(
        "<details class=\"request\">\n<summary>The request ({} bytes)</summary>\n\
         <pre id=\"request\"><code>{}</code></pre>\n</details>\n",
        canonical.text.len(),
        escape(&canonical.text)
    ) + &paragraph("To check the hash of a JSON body (pip install rfc8785):")
        + &code(
            "python3 -c 'import hashlib, json, sys, rfc8785\n\
         print(hashlib.sha256(rfc8785.dumps(json.load(open(sys.argv[1], \"rb\")))).hexdigest())' \
         request.json",
        );
    section("reproduction", "Reproduction", &content)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn user_text_is_escaped_as_text_and_attribute() {
        assert_eq!(
            escape(r#"<script>alert("x" & 'y')</script>"#),
            "&lt;script&gt;alert(&quot;x&quot; &amp; &#39;y&#39;)&lt;/script&gt;"
        );
        let table = Table {
            head: vec!["<b>".into()],
            rows: vec![vec![Cell::Text("<img src=x>".into())]],
        };
        let html = table.to_html();
        assert!(html.contains("&lt;img src=x&gt;") && !html.contains("<img"));
        assert!(html.contains("<th scope=\"col\">&lt;b&gt;</th>"));
    }

    #[test]
    fn parameters_are_one_term_per_member_with_nested_names_joined() {
        let site = serde_json::json!({"track": {"type": "ballasted", "rail_mass_kg_m": 60.0,
            "pad": {"k": 1.5e8}}, "coupling": "rigid_strip", "frequencies_per_band": 5});
        let described = parameters(&site);
        let term = |name: &str| described.iter().find(|(t, _)| t == name).unwrap().1.clone();
        assert_eq!(term("coupling"), "rigid_strip");
        assert_eq!(term("frequencies_per_band"), "5");
        let track = term("track");
        assert!(track.contains("type ballasted") && track.contains("rail_mass_kg_m 60"));
        assert!(track.contains("pad.k 150000000"), "{track}");
    }

    #[test]
    fn levels_are_shown_to_a_tenth_of_a_decibel_without_negative_zero() {
        assert_eq!(db(27.912922705789363), "27.9");
        assert_eq!(db(-0.04), "0.0");
        assert_eq!(signed_db(-0.04), "0.0");
        assert_eq!(signed_db(0.71), "+0.7");
        assert_eq!(signed_db(-2.56), "\u{2212}2.6");
    }

    #[test]
    fn a_page_is_one_document_with_its_policy_and_its_hash() {
        let canonical = CanonicalRequest {
            form: "test",
            sha256: "ab".repeat(32),
            text: "{\"a\":\"</pre>\"}".into(),
        };
        let html = render_page(&ReportPage {
            title: "A & B",
            summary: "<none>",
            sections: vec![section("s", "S", &paragraph("text"))],
            canonical: &canonical,
            computed_at: std::time::UNIX_EPOCH + std::time::Duration::from_secs(1_798_000_000),
            project: vec![("Reference", "\"</style><b>x")],
        });
        assert!(html.contains("<time datetime=\"2026-12-23T"), "{html}");
        assert!(html.contains("&quot;&lt;/style&gt;&lt;b&gt;x"));
        // In the style, as a CSS string whose quotes and angle brackets are code points.
        assert!(
            html.contains(r#"content: "A \26  B \2014  \22 \3c /style\3e \3c b\3e x";"#),
            "{html}"
        );
        assert_eq!(html.matches("</style>").count(), 1);
        assert!(html.contains("counter(page)"));
        assert!(html.contains("{&quot;a&quot;:&quot;&lt;/pre&gt;&quot;}"));
        assert!(html.starts_with("<!DOCTYPE html>"));
        assert!(html.contains("<title>A &amp; B</title>"));
        assert!(html.contains("default-src 'none'"));
        assert!(html.contains("@media print"));
        assert!(html.contains(&"ab".repeat(32)));
        assert!(!html.contains("<script") && !html.contains("<none>"));
    }
}
