//! JSON has no NaN or infinity, but a recorder must not lose a sample because
//! a tracker produced one (and `validate` must be able to find it). Finite
//! numbers are written as JSON numbers; non-finite ones as the strings
//! `"NaN"`, `"Infinity"`, `"-Infinity"`. Reading also accepts `null` as NaN.

use serde::de::{self, Deserializer, Visitor};
use serde::ser::{SerializeSeq, Serializer};
use serde::Deserialize;

const NAN: &str = "NaN";
const INF: &str = "Infinity";
const NEG_INF: &str = "-Infinity";

fn tag(v: f64) -> &'static str {
    if v.is_nan() {
        NAN
    } else if v > 0.0 {
        INF
    } else {
        NEG_INF
    }
}

/// The JSON Schema fragment for such a number.
pub fn json_schema() -> serde_json::Value {
    serde_json::json!({"oneOf": [{"type": "number"}, {"enum": [NAN, INF, NEG_INF]}]})
}

struct F64Visitor;

impl<'de> Visitor<'de> for F64Visitor {
    type Value = f64;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a number, or \"NaN\", \"Infinity\", \"-Infinity\"")
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<f64, E> {
        Ok(v)
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<f64, E> {
        Ok(v as f64)
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<f64, E> {
        Ok(v as f64)
    }
    fn visit_unit<E: de::Error>(self) -> Result<f64, E> {
        Ok(f64::NAN)
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<f64, E> {
        match v {
            NAN => Ok(f64::NAN),
            INF => Ok(f64::INFINITY),
            NEG_INF => Ok(f64::NEG_INFINITY),
            _ => Err(E::invalid_value(de::Unexpected::Str(v), &self)),
        }
    }
}

/// `#[serde(with = "float::finite_or_tagged")]` for an `f64`.
pub mod finite_or_tagged {
    use super::*;

    /// A finite number as a JSON number, a non-finite one as its tag string.
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else {
            s.serialize_str(tag(*v))
        }
    }

    /// A number, a tag string, or `null` (NaN).
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        d.deserialize_any(F64Visitor)
    }
}

/// `#[serde(with = "float::option_finite_or_tagged")]` for an `Option<f64>`: `None` is `null`.
pub mod option_finite_or_tagged {
    use super::*;

    /// `None` as `null`, a value as in [`finite_or_tagged`](super::finite_or_tagged).
    pub fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(v) => finite_or_tagged::serialize(v, s),
            None => s.serialize_none(),
        }
    }

    /// `null` (or an absent field, with `#[serde(default)]`) as `None`.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        #[derive(Deserialize)]
        struct Wrap(#[serde(with = "finite_or_tagged")] f64);
        // An absent field is None (serde default); an explicit null is also None here.
        Ok(Option::<Wrap>::deserialize(d)?.map(|w| w.0))
    }
}

/// `#[serde(with = "float::option_raw")]` for the thermistor values of a
/// wind reading (up to [`crate::MAX_WIND_RAW`]).
pub mod option_raw {
    use super::*;

    /// `None` as `null`, the values as an array of tagged numbers; more
    /// than [`crate::MAX_WIND_RAW`] are refused (a run writer's typed
    /// encoding error names the file and the stream).
    pub fn serialize<S: Serializer>(v: &Option<Vec<f64>>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            None => s.serialize_none(),
            Some(values) if values.len() > crate::MAX_WIND_RAW => {
                Err(serde::ser::Error::custom(crate::TooManyRawValues {
                    values: values.len(),
                }))
            }
            Some(values) => {
                struct Item(f64);
                impl serde::Serialize for Item {
                    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                        finite_or_tagged::serialize(&self.0, s)
                    }
                }
                let mut seq = s.serialize_seq(Some(values.len()))?;
                for v in values {
                    seq.serialize_element(&Item(*v))?;
                }
                seq.end()
            }
        }
    }

    /// `null` as `None`, otherwise up to [`crate::MAX_WIND_RAW`] tagged numbers.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<f64>>, D::Error> {
        #[derive(Deserialize)]
        struct Item(#[serde(with = "finite_or_tagged")] f64);
        let values: Option<Vec<f64>> =
            Option::<Vec<Item>>::deserialize(d)?.map(|a| a.into_iter().map(|i| i.0).collect());
        match values {
            Some(v) if v.len() > crate::MAX_WIND_RAW => {
                Err(serde::de::Error::custom(crate::TooManyRawValues {
                    values: v.len(),
                }))
            }
            v => Ok(v),
        }
    }
}
