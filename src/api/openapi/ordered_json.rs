//! JSON whose objects keep their members' order: the document as utoipa writes it (`openapi`,
//! `info`, `paths`, … and each schema's `type` before its `properties`), which a
//! `serde_json::Value` would sort, so that what is set on the serialised document changes only
//! where it is set.

use indexmap::IndexMap;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(untagged)]
pub enum OrderedJson {
    Object(IndexMap<String, OrderedJson>),
    Array(Vec<OrderedJson>),
    Scalar(serde_json::Value),
}

impl OrderedJson {
    /// The object at a JSON pointer (RFC 6901, without `~` escapes: the document's names have
    /// none), if there is one.
    pub(crate) fn object_at(
        &mut self,
        pointer: &str,
    ) -> Option<&mut IndexMap<String, OrderedJson>> {
        let mut node = self;
        for name in pointer.split('/').skip(1) {
            node = match node {
                OrderedJson::Object(members) => members.get_mut(name)?,
                _ => return None,
            };
        }
        match node {
            OrderedJson::Object(members) => Some(members),
            _ => None,
        }
    }
}

impl From<serde_json::Value> for OrderedJson {
    fn from(value: serde_json::Value) -> Self {
        match value {
            serde_json::Value::Object(members) => {
                OrderedJson::Object(members.into_iter().map(|(k, v)| (k, v.into())).collect())
            }
            serde_json::Value::Array(items) => {
                OrderedJson::Array(items.into_iter().map(Into::into).collect())
            }
            scalar => OrderedJson::Scalar(scalar),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn members_keep_their_order_and_numbers_their_value() {
        let text = r#"{"z":1,"a":{"y":[0.1,2,"x",null],"b":true},"m":-1.5e-8}"#;
        let mut json: OrderedJson = serde_json::from_str(text).unwrap();
        assert_eq!(serde_json::to_string(&json).unwrap(), text);
        let inner = json.object_at("/a").unwrap();
        inner.insert("c".into(), serde_json::json!({"k": 2, "e": 1}).into());
        assert_eq!(
            serde_json::to_string(&json).unwrap(),
            r#"{"z":1,"a":{"y":[0.1,2,"x",null],"b":true,"c":{"e":1,"k":2}},"m":-1.5e-8}"#
        );
        assert!(json.object_at("/a/y").is_none() && json.object_at("/q").is_none());
    }
}
