//! Content negotiation: the answer format an `Accept` header asks for.

use axum::extract::Request;
use axum::http::header;

use crate::api::http::route_rules::media_ranges;

/// What a `POST /tvi` answer is written as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum AnswerFormat {
    Json,
    /// The ranking table ([`tvi_ranking_csv`]).
    Csv,
    /// The figure of the weighted force densities ([`figure`]).
    Svg,
    /// The printable report (`src/api/http/html_report.rs`).
    Html,
}

/// Every format, in the order a `*/*` range is no reason to prefer: JSON first.
const ALL: [AnswerFormat; 4] = [
    AnswerFormat::Json,
    AnswerFormat::Csv,
    AnswerFormat::Svg,
    AnswerFormat::Html,
];

impl AnswerFormat {
    /// From an `Accept` header: CSV (`text/csv`), SVG (`image/svg+xml`) or HTML (`text/html`)
    /// when listed before any JSON or `*/*` (or without them); JSON otherwise. A range with
    /// `q=0` refuses its type.
    pub(crate) fn from_accept(accept: Option<&str>) -> Self {
        Self::from_accept_among(accept, &ALL)
    }

    /// [`AnswerFormat::from_accept`] for a route that answers only the formats `offered`
    /// (JSON among them): a range of another format is passed over, so that `image/svg+xml,
    /// text/html` asks a route without figures for HTML.
    pub(crate) fn from_accept_among(accept: Option<&str>, offered: &[AnswerFormat]) -> Self {
        let ranges = accept.map(media_ranges).unwrap_or_default();
        for (media, _) in ranges.iter().filter(|(_, q)| *q > 0.0) {
            let format = match media.as_str() {
                "text/csv" => AnswerFormat::Csv,
                "image/svg+xml" => AnswerFormat::Svg,
                "text/html" => AnswerFormat::Html,
                "application/json" | "*/*" | "application/*" => AnswerFormat::Json,
                _ => continue,
            };
            if offered.contains(&format) {
                return format;
            }
        }
        AnswerFormat::Json
    }

    pub fn content_type(self) -> &'static str {
        match self {
            AnswerFormat::Json => "application/json",
            AnswerFormat::Csv => "text/csv; charset=utf-8",
            AnswerFormat::Svg => "image/svg+xml",
            AnswerFormat::Html => "text/html; charset=utf-8",
        }
    }
}

/// Whether the client asks for a CSV answer (`Accept: text/csv` before any JSON).
pub(crate) fn wants_csv(request: &Request) -> bool {
    let accept = request
        .headers()
        .get(header::ACCEPT)
        .and_then(|v| v.to_str().ok());
    AnswerFormat::from_accept(accept) == AnswerFormat::Csv
}

#[cfg(test)]
mod tests {
    use super::AnswerFormat;

    #[test]
    fn the_answer_format_is_the_first_acceptable_range_of_accept() {
        let format = |accept| AnswerFormat::from_accept(Some(accept));
        assert_eq!(AnswerFormat::from_accept(None), AnswerFormat::Json);
        assert_eq!(format("Text/CSV; charset=utf-8"), AnswerFormat::Csv);
        assert_eq!(format("image/svg+xml, application/json"), AnswerFormat::Svg);
        assert_eq!(format("application/json, text/csv"), AnswerFormat::Json);
        // q=0 refuses a type (RFC 9110 §12.5.1): it is not the one answered.
        assert_eq!(format("text/csv;q=0, application/json"), AnswerFormat::Json);
        assert_eq!(format("image/svg+xml; q=0, text/csv"), AnswerFormat::Csv);
        assert_eq!(format("text/html, */*;q=0.8"), AnswerFormat::Html);
    }

    #[test]
    fn a_route_is_asked_for_the_first_format_it_offers() {
        let offered = [AnswerFormat::Json, AnswerFormat::Html];
        let format = |accept| AnswerFormat::from_accept_among(Some(accept), &offered);
        assert_eq!(format("image/svg+xml, text/html"), AnswerFormat::Html);
        assert_eq!(format("text/csv, application/json"), AnswerFormat::Json);
        assert_eq!(format("text/html;q=0, */*"), AnswerFormat::Json);
    }
}
