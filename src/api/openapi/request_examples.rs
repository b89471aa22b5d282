//! A request body's long example (a recorded passage of thousands of samples, a CSV table of
//! 250 rows) is kept once under `components/examples` and referred to from the operation: a
//! generator that cannot read a media type (openapi-python-client and `text/csv` without the
//! project's configuration) prints the request body it skips, and printed whole the examples
//! made thousands of lines of its warnings.

use indexmap::IndexMap;
use serde_json::Value;

use super::ordered_json::OrderedJson;

/// Examples longer than this, serialised, are moved.
const LONGEST_INLINE_BYTES: usize = 2000;

fn text(value: &str) -> OrderedJson {
    OrderedJson::Scalar(Value::String(value.to_string()))
}

/// What a media type is called in an example's name.
fn media_name(media: &str) -> &str {
    match media {
        "application/json" => "json",
        "text/csv" => "csv",
        "audio/wav" => "wav",
        other => other.rsplit('/').next().unwrap_or(other),
    }
}

pub(crate) fn declare(document: &mut OrderedJson) {
    let mut moved: Vec<(String, OrderedJson)> = Vec::new();
    let Some(paths) = document.object_at("/paths") else {
        return;
    };
    for (path, operations) in paths.iter_mut() {
        let OrderedJson::Object(operations) = operations else {
            continue;
        };
        for (method, operation) in operations.iter_mut() {
            let OrderedJson::Object(operation) = operation else {
                continue;
            };
            let id = match operation.get("operationId") {
                Some(OrderedJson::Scalar(Value::String(id))) => id.clone(),
                _ => continue,
            };
            let Some(OrderedJson::Object(body)) = operation.get_mut("requestBody") else {
                continue;
            };
            let Some(OrderedJson::Object(content)) = body.get_mut("content") else {
                continue;
            };
            for (media, entry) in content.iter_mut() {
                let OrderedJson::Object(entry) = entry else {
                    continue;
                };
                let long = entry.get("example").is_some_and(|example| {
                    serde_json::to_string(example).map_or(0, |s| s.len()) > LONGEST_INLINE_BYTES
                });
                if !long {
                    continue;
                }
                let example = entry.shift_remove("example").expect("checked above");
                let name = format!("{id}_{}", media_name(media));
                let summary = format!(
                    "The example request of {} {path} ({media})",
                    method.to_uppercase()
                );
                moved.push((
                    name.clone(),
                    OrderedJson::Object(IndexMap::from([
                        ("summary".to_string(), text(&summary)),
                        ("value".to_string(), example),
                    ])),
                ));
                let reference = OrderedJson::Object(IndexMap::from([(
                    "$ref".to_string(),
                    text(&format!("#/components/examples/{name}")),
                )]));
                entry.insert(
                    "examples".into(),
                    OrderedJson::Object(IndexMap::from([(name, reference)])),
                );
            }
        }
    }
    if moved.is_empty() {
        return;
    }
    let components = document
        .object_at("/components")
        .expect("the document has components");
    let examples = components
        .entry("examples".to_string())
        .or_insert_with(|| OrderedJson::Object(IndexMap::new()));
    let OrderedJson::Object(examples) = examples else {
        panic!("components/examples is an object")
    };
    examples.extend(moved);
}
