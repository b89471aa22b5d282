//! A `oneOf` whose item is a reference to another schema that is only a `oneOf` (a job's answer
//! of `POST /tvi`, which is a full or a summary answer; an unevenness given as a preset's name or
//! as one of two spectra) is written with the inner items in its place. The two mean the same,
//! but openapi-generator's typescript-fetch writes code for the nested form that does not
//! compile (`instanceOfTviAnswer` is called and never defined). For the same generator, an item
//! that refers to a string enum (`"identify"` beside a site's ground objects) is written inline,
//! titled by the component's name: referred to, it casts an object to the string type and does
//! not compile.

use serde_json::Value;

use super::ordered_json::OrderedJson;

const SCHEMAS: &str = "#/components/schemas/";

/// The items of the component `name` if it is a `oneOf` of references and nothing else but a
/// description.
fn pure_one_of(document: &mut OrderedJson, name: &str) -> Option<Vec<String>> {
    let schema = document.object_at(&format!("/components/schemas/{name}"))?;
    if schema
        .keys()
        .any(|key| key != "oneOf" && key != "description")
    {
        return None;
    }
    let Some(OrderedJson::Array(items)) = schema.get("oneOf") else {
        return None;
    };
    items.iter().map(reference).collect()
}

/// The component `name` if it is a string enum, with its name as its title.
fn string_enum(document: &mut OrderedJson, name: &str) -> Option<OrderedJson> {
    let schema = document.object_at(&format!("/components/schemas/{name}"))?;
    let is_string =
        matches!(schema.get("type"), Some(OrderedJson::Scalar(Value::String(t))) if t == "string");
    if !is_string || !schema.contains_key("enum") {
        return None;
    }
    let mut inline = schema.clone();
    inline.insert("title".into(), OrderedJson::Scalar(name.into()));
    Some(OrderedJson::Object(inline))
}

fn reference(item: &OrderedJson) -> Option<String> {
    let OrderedJson::Object(members) = item else {
        return None;
    };
    match (members.len(), members.get("$ref")) {
        (1, Some(OrderedJson::Scalar(Value::String(target)))) => Some(target.clone()),
        _ => None,
    }
}

/// Flattens every component schema's `oneOf` one level (the document's nesting is one deep).
pub(crate) fn declare(document: &mut OrderedJson) {
    let names: Vec<String> = match document.object_at("/components/schemas") {
        Some(schemas) => schemas.keys().cloned().collect(),
        None => return,
    };
    for name in names {
        let at = format!("/components/schemas/{name}");
        let Some(OrderedJson::Array(items)) = document.object_at(&at).and_then(|s| s.get("oneOf"))
        else {
            continue;
        };
        let items = items.clone();
        let mut flat = Vec::with_capacity(items.len());
        let mut changed = false;
        for item in items {
            let component = reference(&item)
                .and_then(|target| target.strip_prefix(SCHEMAS).map(str::to_string));
            let Some(component) = component else {
                flat.push(item);
                continue;
            };
            if let Some(targets) = pure_one_of(document, &component) {
                changed = true;
                flat.extend(targets.into_iter().map(|target| {
                    OrderedJson::Object(
                        [("$ref".to_string(), OrderedJson::Scalar(target.into()))].into(),
                    )
                }));
            } else if let Some(inline) = string_enum(document, &component) {
                changed = true;
                flat.push(inline);
            } else {
                flat.push(item);
            }
        }
        if changed {
            let schema = document.object_at(&at).expect("read above");
            schema.insert("oneOf".into(), OrderedJson::Array(flat));
        }
    }
}
