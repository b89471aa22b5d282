//! Content negotiation: the answer format an `Accept` header asks for.

use crate::api::http::route_rules::media_ranges;

/// What a `POST /tvi` answer is written as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AnswerFormat {
    Json,
    /// The ranking table ([`tvi_ranking_csv`]).
    Csv,
    /// The figure of the weighted force densities ([`figure`]).
    Svg,
}

impl AnswerFormat {
    /// From an `Accept` header: CSV (`text/csv`) or SVG (`image/svg+xml`) when listed before any
    /// JSON or `*/*` (or without them); JSON otherwise. A range with `q=0` refuses its type.
    pub fn from_accept(accept: Option<&str>) -> Self {
        let ranges = accept.map(media_ranges).unwrap_or_default();
        for (media, _) in ranges.iter().filter(|(_, q)| *q > 0.0) {
            match media.as_str() {
                "text/csv" => return AnswerFormat::Csv,
                "image/svg+xml" => return AnswerFormat::Svg,
                "application/json" | "*/*" | "application/*" => return AnswerFormat::Json,
                _ => {}
            }
        }
        AnswerFormat::Json
    }

    pub fn content_type(self) -> &'static str {
        match self {
            AnswerFormat::Json => "application/json",
            AnswerFormat::Csv => "text/csv; charset=utf-8",
            AnswerFormat::Svg => "image/svg+xml",
        }
    }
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
    }
}
