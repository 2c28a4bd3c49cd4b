//! What made a file: key/value metadata that travels with every exported probe and lightmap
//! (docs/ARCHITECTURE.md, "Metadata"), as EXR header attributes (`velum:<key>`) or a JSON side-car.

use serde_json::{Map, Value};

/// One metadata value.
#[derive(Debug, Clone, PartialEq)]
pub enum MetaValue {
    /// Free text.
    Text(String),
    /// A number.
    Number(f64),
}

/// Ordered metadata: keys in insertion order, later inserts replace earlier ones.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Metadata {
    entries: Vec<(String, MetaValue)>,
}

impl Metadata {
    /// Empty metadata with Velum's version and the units convention filled in.
    pub fn velum() -> Metadata {
        let mut m = Metadata::default();
        m.text("software", format!("Velum {}", env!("CARGO_PKG_VERSION")));
        m
    }

    /// Sets a text entry.
    pub fn text(&mut self, key: &str, value: impl Into<String>) -> &mut Self {
        self.set(key, MetaValue::Text(value.into()))
    }

    /// Sets a numeric entry.
    pub fn number(&mut self, key: &str, value: f64) -> &mut Self {
        self.set(key, MetaValue::Number(value))
    }

    fn set(&mut self, key: &str, value: MetaValue) -> &mut Self {
        if let Some(slot) = self.entries.iter_mut().find(|(k, _)| k == key) {
            slot.1 = value;
        } else {
            self.entries.push((key.to_string(), value));
        }
        self
    }

    /// Looks an entry up.
    pub fn get(&self, key: &str) -> Option<&MetaValue> {
        self.entries.iter().find(|(k, _)| k == key).map(|(_, v)| v)
    }

    /// Entries in order.
    pub fn entries(&self) -> &[(String, MetaValue)] {
        &self.entries
    }

    /// Adds every entry of `other`.
    pub fn extend(&mut self, other: &Metadata) {
        for (k, v) in &other.entries {
            self.set(k, v.clone());
        }
    }

    /// As a JSON object (numbers stay numbers).
    pub fn to_json(&self) -> Value {
        let mut map = Map::new();
        for (k, v) in &self.entries {
            let value = match v {
                MetaValue::Text(t) => Value::String(t.clone()),
                MetaValue::Number(x) => serde_json::Number::from_f64(*x)
                    .map(Value::Number)
                    .unwrap_or(Value::Null),
            };
            map.insert(k.clone(), value);
        }
        Value::Object(map)
    }
}
