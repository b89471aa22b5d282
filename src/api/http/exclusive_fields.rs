//! "Exactly one of these fields" in the OpenAPI document.
//!
//! A DTO with alternative sources (a vehicle's `measurements`, `force_density` or `model`) stays
//! one struct with optional fields in Rust, so that serde reports a wrong field at its own
//! pointer. In the document it becomes a `oneOf` of one variant per source: each variant is the
//! struct's schema with only its own source, required and not nullable. With
//! `additionalProperties: false` on every variant, a body with two sources or none matches no
//! variant, and generators make one typed class per variant (openapi-python-client: a `Union`),
//! which a `oneOf` of bare `required` lists would reduce to `Any`.

use utoipa::openapi::schema::{OneOf, Schema, SchemaType, Type};
use utoipa::openapi::{OpenApi, Ref, RefOr};

/// Fields of the schema `schema` of which a body gives exactly one.
pub(crate) struct ExclusiveFields {
    pub schema: &'static str,
    /// What the `oneOf` says about the alternatives.
    pub description: &'static str,
    pub variants: &'static [Variant],
}

/// One alternative: the schema named `name` is `schema` with `fields` as its only sources, each
/// required (one per group of alternatives when a schema has several, e.g. a measurement's
/// velocity and its transfer mobility).
pub(crate) struct Variant {
    pub name: &'static str,
    pub fields: &'static [&'static str],
    pub description: &'static str,
}

/// Replaces each group's schema by the `oneOf` of its variants, added as schemas of their own.
///
/// # Panics
/// When a group names a schema or field the document does not have: a renamed field must rename
/// its group too (the OpenAPI tests run this on every build of the document).
pub(crate) fn declare(document: &mut OpenApi, groups: &[&ExclusiveFields]) {
    let components = document.components.get_or_insert_with(Default::default);
    for group in groups {
        let Some(RefOr::T(Schema::Object(all_sources))) = components.schemas.get(group.schema)
        else {
            panic!("schema {} is not an object of the document", group.schema);
        };
        let all_sources = all_sources.clone();
        let mut one_of = OneOf::new();
        one_of.description = Some(group.description.to_owned());
        let sources: Vec<&str> = group
            .variants
            .iter()
            .flat_map(|v| v.fields.iter().copied())
            .collect();
        for variant in group.variants {
            let mut schema = all_sources.clone();
            for other in sources.iter().filter(|f| !variant.fields.contains(f)) {
                schema.properties.remove(*other);
            }
            for name in variant.fields {
                let field = schema
                    .properties
                    .get_mut(*name)
                    .unwrap_or_else(|| panic!("{} has no field {name}", group.schema));
                *field = not_null(field.clone());
                if !schema.required.iter().any(|r| r == name) {
                    schema.required.push((*name).to_owned());
                }
            }
            schema.description = Some(variant.description.to_owned());
            schema.title = None;
            let names_other_source = |example: &serde_json::Value| {
                sources
                    .iter()
                    .any(|f| !variant.fields.contains(f) && example.get(*f).is_some())
            };
            if schema.example.as_ref().is_some_and(names_other_source) {
                schema.example = None;
            }
            components
                .schemas
                .insert(variant.name.to_owned(), RefOr::T(Schema::Object(schema)));
            one_of
                .items
                .push(RefOr::Ref(Ref::from_schema_name(variant.name)));
        }
        components
            .schemas
            .insert(group.schema.to_owned(), RefOr::T(Schema::OneOf(one_of)));
    }
}

/// The schema of an optional field without its `null`: utoipa writes an `Option<T>` as
/// `oneOf: [T, null]` for a referenced `T` and as `type: [t, null]` otherwise.
fn not_null(schema: RefOr<Schema>) -> RefOr<Schema> {
    match schema {
        RefOr::T(Schema::OneOf(one_of)) => {
            let mut items: Vec<RefOr<Schema>> = one_of
                .items
                .into_iter()
                .filter(|item| !is_null(item))
                .collect();
            if items.len() == 1 {
                items.remove(0)
            } else {
                RefOr::T(Schema::OneOf(OneOf {
                    items,
                    ..OneOf::new()
                }))
            }
        }
        RefOr::T(Schema::Object(mut object)) => {
            object.schema_type = without_null(object.schema_type);
            RefOr::T(Schema::Object(object))
        }
        RefOr::T(Schema::Array(mut array)) => {
            array.schema_type = without_null(array.schema_type);
            RefOr::T(Schema::Array(array))
        }
        other => other,
    }
}

fn is_null(schema: &RefOr<Schema>) -> bool {
    matches!(schema, RefOr::T(Schema::Object(o)) if o.schema_type == SchemaType::Type(Type::Null))
}

fn without_null(schema_type: SchemaType) -> SchemaType {
    match schema_type {
        SchemaType::Array(types) => {
            let mut types: Vec<Type> = types.into_iter().filter(|t| *t != Type::Null).collect();
            if types.len() == 1 {
                SchemaType::Type(types.remove(0))
            } else {
                SchemaType::Array(types)
            }
        }
        other => other,
    }
}

#[cfg(test)]
mod tests {
    fn document() -> serde_json::Value {
        serde_json::from_str(&crate::api::openapi::document_json()).unwrap()
    }

    /// Every variant of the vehicle has `id` and exactly its own source, required and not null.
    #[test]
    fn a_vehicle_is_one_of_its_sources() {
        let document = document();
        let schemas = &document["components"]["schemas"];
        let refs: Vec<&str> = schemas["Vehicle"]["oneOf"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["$ref"].as_str().unwrap())
            .collect();
        assert_eq!(
            refs,
            [
                "#/components/schemas/MeasuredVehicle",
                "#/components/schemas/ForceDensityVehicle",
                "#/components/schemas/ModelledVehicle"
            ]
        );
        for (name, source) in [
            ("MeasuredVehicle", "measurements"),
            ("ForceDensityVehicle", "force_density"),
            ("ModelledVehicle", "model"),
        ] {
            let variant = &schemas[name];
            assert_eq!(
                variant["required"],
                serde_json::json!(["id", source]),
                "{name}"
            );
            assert_eq!(variant["additionalProperties"], false);
            let sources: Vec<&String> = variant["properties"]
                .as_object()
                .unwrap()
                .keys()
                .filter(|k| ["measurements", "force_density", "model"].contains(&k.as_str()))
                .collect();
            assert_eq!(sources, [source], "{name}");
            let text = variant["properties"][source].to_string();
            assert!(
                !text.contains("null"),
                "{name}.{source} is nullable: {text}"
            );
        }
    }
}
