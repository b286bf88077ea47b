//! No non-finite number is printed as a result: every output is walked
//! (through `serde::Serialize`) before it is printed, and the first NaN or
//! infinity becomes an error naming where it is (`states[1].Cqd[3]`).
//!
//! serde_json turns a non-finite float into `null`, so values built as
//! `serde_json::Value` use [`num`], which keeps a non-finite number as a
//! marker string that the walk recognises.

use serde::ser::{self, Serialize};
use std::fmt;

/// The prefix of the marker [`num`] leaves for a non-finite number.
const MARK: &str = "\u{0}non-finite:";

/// A JSON number, or the marker of a non-finite one.
pub(crate) fn num(x: f64) -> serde_json::Value {
    serde_json::Number::from_f64(x)
        .map_or_else(|| serde_json::Value::String(format!("{MARK}{x}")), serde_json::Value::Number)
}

/// A non-finite number where a result was expected.
#[derive(Debug)]
pub(crate) struct NonFinite {
    /// Where, e.g. `states[0].qdd_forward[2]`.
    pub(crate) at: String,
    /// The value (`NaN`, `inf`, `-inf`).
    pub(crate) value: String,
}

impl fmt::Display for NonFinite {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "the result `{}` is {} (it overflowed or is undefined for this input); nothing was printed",
            self.at, self.value
        )
    }
}

impl std::error::Error for NonFinite {}

/// Checks every number of `value`; `what` names the root (`states`, `summary`).
pub(crate) fn check<T: Serialize + ?Sized>(what: &str, value: &T) -> Result<(), NonFinite> {
    let mut walker = Walker { path: vec![what.to_owned()] };
    match value.serialize(&mut walker) {
        Ok(()) => Ok(()),
        Err(Stop::Found(e)) => Err(e),
        // a serializer error of the value itself: its printing will report it
        Err(Stop::Custom(_)) => Ok(()),
    }
}

struct Walker {
    path: Vec<String>,
}

impl Walker {
    fn found(&self, value: String) -> Stop {
        let mut at = String::new();
        for (i, p) in self.path.iter().enumerate() {
            if i > 0 && !p.starts_with('[') {
                at.push('.');
            }
            at.push_str(p);
        }
        Stop::Found(NonFinite { at, value })
    }

    fn float(&self, x: f64) -> Result<(), Stop> {
        if x.is_finite() { Ok(()) } else { Err(self.found(x.to_string())) }
    }

    fn nested<T: Serialize + ?Sized>(&mut self, segment: String, value: &T) -> Result<(), Stop> {
        self.path.push(segment);
        let r = value.serialize(&mut *self);
        self.path.pop();
        r
    }
}

#[derive(Debug)]
enum Stop {
    Found(NonFinite),
    Custom(String),
}

impl fmt::Display for Stop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Stop::Found(e) => e.fmt(f),
            Stop::Custom(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for Stop {}

impl ser::Error for Stop {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        Stop::Custom(msg.to_string())
    }
}

/// Compound values: counts elements, or remembers the pending map key.
struct Compound<'a> {
    walker: &'a mut Walker,
    index: usize,
    key: String,
}

/// A map key as text (keys are strings or numbers here).
fn key_text<K: Serialize + ?Sized>(key: &K) -> String {
    match serde_json::to_value(key) {
        Ok(serde_json::Value::String(s)) => s,
        Ok(v) => v.to_string(),
        Err(_) => "?".into(),
    }
}

macro_rules! ok {
    ($($name:ident: $t:ty),*) => {
        $(fn $name(self, _: $t) -> Result<(), Stop> { Ok(()) })*
    };
}

impl<'a> ser::Serializer for &'a mut Walker {
    type Ok = ();
    type Error = Stop;
    type SerializeSeq = Compound<'a>;
    type SerializeTuple = Compound<'a>;
    type SerializeTupleStruct = Compound<'a>;
    type SerializeTupleVariant = Compound<'a>;
    type SerializeMap = Compound<'a>;
    type SerializeStruct = Compound<'a>;
    type SerializeStructVariant = Compound<'a>;

    ok!(serialize_bool: bool, serialize_i8: i8, serialize_i16: i16, serialize_i32: i32, serialize_i64: i64,
        serialize_u8: u8, serialize_u16: u16, serialize_u32: u32, serialize_u64: u64, serialize_char: char,
        serialize_bytes: &[u8]);

    fn serialize_f32(self, v: f32) -> Result<(), Stop> {
        self.float(f64::from(v))
    }

    fn serialize_f64(self, v: f64) -> Result<(), Stop> {
        self.float(v)
    }

    fn serialize_str(self, v: &str) -> Result<(), Stop> {
        match v.strip_prefix(MARK) {
            Some(value) => Err(self.found(value.to_owned())),
            None => Ok(()),
        }
    }

    fn serialize_none(self) -> Result<(), Stop> {
        Ok(())
    }

    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<(), Stop> {
        value.serialize(self)
    }

    fn serialize_unit(self) -> Result<(), Stop> {
        Ok(())
    }

    fn serialize_unit_struct(self, _: &'static str) -> Result<(), Stop> {
        Ok(())
    }

    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> Result<(), Stop> {
        Ok(())
    }

    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _: &'static str, value: &T) -> Result<(), Stop> {
        value.serialize(self)
    }

    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<(), Stop> {
        self.nested(variant.to_owned(), value)
    }

    fn serialize_seq(self, _: Option<usize>) -> Result<Compound<'a>, Stop> {
        Ok(Compound { walker: self, index: 0, key: String::new() })
    }

    fn serialize_tuple(self, _: usize) -> Result<Compound<'a>, Stop> {
        self.serialize_seq(None)
    }

    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Compound<'a>, Stop> {
        self.serialize_seq(None)
    }

    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Compound<'a>, Stop> {
        self.serialize_seq(None)
    }

    fn serialize_map(self, _: Option<usize>) -> Result<Compound<'a>, Stop> {
        self.serialize_seq(None)
    }

    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Compound<'a>, Stop> {
        self.serialize_seq(None)
    }

    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Compound<'a>, Stop> {
        self.serialize_seq(None)
    }
}

impl Compound<'_> {
    fn element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        let i = self.index;
        self.index += 1;
        self.walker.nested(format!("[{i}]"), value)
    }

    fn field<T: Serialize + ?Sized>(&mut self, key: &str, value: &T) -> Result<(), Stop> {
        self.walker.nested(key.to_owned(), value)
    }
}

impl ser::SerializeSeq for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        self.element(value)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

impl ser::SerializeTuple for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        self.element(value)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

impl ser::SerializeTupleStruct for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        self.element(value)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

impl ser::SerializeTupleVariant for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        self.element(value)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

impl ser::SerializeMap for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), Stop> {
        self.key = key_text(key);
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        let key = std::mem::take(&mut self.key);
        self.field(&key, value)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

impl ser::SerializeStruct for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, key: &'static str, value: &T) -> Result<(), Stop> {
        self.field(key, value)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

impl ser::SerializeStructVariant for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, key: &'static str, value: &T) -> Result<(), Stop> {
        self.field(key, value)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;
    use std::collections::BTreeMap;

    #[derive(serde::Serialize)]
    struct Report {
        name: String,
        values: Vec<f64>,
        nested: BTreeMap<String, [f64; 2]>,
        maybe: Option<f64>,
    }

    #[test]
    fn finite_values_pass_and_the_first_non_finite_is_located() {
        let mut r = Report {
            name: "x".into(),
            values: vec![1.0, 2.0],
            nested: BTreeMap::from([("a".into(), [0.0, 1.0])]),
            maybe: None,
        };
        assert!(check("report", &r).is_ok());
        r.nested.insert("b".into(), [0.0, f64::INFINITY]);
        let e = check("report", &r).unwrap_err();
        assert_eq!((e.at.as_str(), e.value.as_str()), ("report.nested.b[1]", "inf"));
        r.values[1] = f64::NAN;
        assert_eq!(check("report", &r).unwrap_err().at, "report.values[1]");
        r.values[1] = 0.0;
        r.nested.clear();
        r.maybe = Some(f64::NEG_INFINITY);
        let e = check("report", &r).unwrap_err();
        assert_eq!((e.at.as_str(), e.value.as_str()), ("report.maybe", "-inf"));
        assert!(e.to_string().contains("`report.maybe` is -inf"), "{e}");
    }

    #[test]
    fn json_values_keep_non_finite_numbers_as_markers() {
        let v = json!({"states": [{"M": [[num(1.0), num(2.0)]]}, {"Cqd": [num(0.0), num(f64::NAN)]}]});
        let e = check("output", &v).unwrap_err();
        assert_eq!((e.at.as_str(), e.value.as_str()), ("output.states[1].Cqd[1]", "NaN"));
        assert!(check("output", &json!({"Psi": null, "x": num(3.0)})).is_ok());
        assert_eq!(num(2.5), json!(2.5));
    }
}
