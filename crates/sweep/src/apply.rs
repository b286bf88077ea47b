use crate::{Case, SweepError};
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::Value;
use std::fmt;

#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Segment {
    Key(String),
    Index(usize),
    /// `[*]`: every element of the array.
    All,
}

impl fmt::Display for Segment {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Segment::Key(k) => f.write_str(k),
            Segment::Index(i) => write!(f, "[{i}]"),
            Segment::All => f.write_str("[*]"),
        }
    }
}

fn display(segments: &[Segment]) -> String {
    let mut s = String::new();
    for seg in segments {
        if matches!(seg, Segment::Key(_)) && !s.is_empty() {
            s.push('.');
        }
        s += &seg.to_string();
    }
    s
}

/// Parses `a.b[0][2].c` (keys are non-empty and contain no `.`, `[` or `]`; a path may start with an
/// index; `[*]` is every element).
pub(crate) fn parse_path(path: &str) -> Result<Vec<Segment>, SweepError> {
    let error = |segment: &str, reason: &str| SweepError::Path {
        path: path.into(),
        segment: segment.into(),
        reason: reason.into(),
    };
    let mut segments = Vec::new();
    for (n, part) in path.split('.').enumerate() {
        let (key, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        if key.contains(']') {
            return Err(error(key, "`]` without `[`"));
        }
        if !key.is_empty() {
            segments.push(Segment::Key(key.into()));
        } else if n > 0 || rest.is_empty() {
            return Err(error(part, "empty key (paths are `key.key[index]`, keys non-empty)"));
        }
        while !rest.is_empty() {
            let close = rest.find(']').ok_or_else(|| error(rest, "`[` without `]`"))?;
            let (index, tail) = (&rest[1..close], &rest[close + 1..]);
            if index == "*" {
                segments.push(Segment::All);
            } else {
                let i = index
                    .parse()
                    .map_err(|_| error(&rest[..=close], "an index must be a non-negative integer or `*`"))?;
                segments.push(Segment::Index(i));
            }
            if !(tail.is_empty() || tail.starts_with('[')) {
                return Err(error(tail, "expected `.` or `[` after `]`"));
            }
            rest = tail;
        }
    }
    Ok(segments)
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a bool",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// Sets the existing element at `path` of `doc` to `value` (every element an `[*]` stands for);
/// never creates keys or elements.
fn set_path(doc: &mut Value, path: &str, value: Value) -> Result<(), SweepError> {
    let segments = parse_path(path)?;
    set_from(doc, path, &segments, 0, &value)
}

/// Sets `value` at `segments[k..]` of `cur` (`segments[..k]` already walked) ([`set_path`]).
fn set_from(
    cur: &mut Value,
    path: &str,
    segments: &[Segment],
    k: usize,
    value: &Value,
) -> Result<(), SweepError> {
    let Some(seg) = segments.get(k) else {
        *cur = value.clone();
        return Ok(());
    };
    let at = match k {
        0 => "the document".to_string(),
        _ => format!("`{}`", display(&segments[..k])),
    };
    let error = |reason: String| SweepError::Path { path: path.into(), segment: seg.to_string(), reason };
    let next = match (seg, cur) {
        (Segment::Key(key), Value::Object(map)) => {
            if !map.contains_key(key) {
                let keys: Vec<&str> = map.keys().map(String::as_str).collect();
                return Err(error(format!("{at} has no key `{key}` (it has: {})", keys.join(", "))));
            }
            &mut map[key.as_str()]
        }
        (Segment::Index(i), Value::Array(items)) => {
            let len = items.len();
            items.get_mut(*i).ok_or_else(|| error(format!("{at} has {len} elements")))?
        }
        (Segment::All, Value::Array(items)) => {
            if items.is_empty() {
                return Err(error(format!("{at} has no elements")));
            }
            return items.iter_mut().try_for_each(|item| set_from(item, path, segments, k + 1, value));
        }
        (seg, v) => {
            let want = if matches!(seg, Segment::Key(_)) { "an object" } else { "an array" };
            return Err(error(format!("{at} is {}, not {want}", kind(v))));
        }
    };
    set_from(next, path, segments, k + 1, value)
}

/// The value at `path` (the paths of [`apply`]) in `doc`, if the path is well formed and exists
/// (through an `[*]`, the first element's).
#[must_use]
pub fn value_at<'a>(doc: &'a Value, path: &str) -> Option<&'a Value> {
    parse_path(path).ok()?.iter().try_fold(doc, |cur, seg| match seg {
        Segment::Key(k) => cur.get(k.as_str()),
        Segment::Index(i) => cur.get(*i),
        Segment::All => cur.get(0),
    })
}

/// `base` with the case's values set at their paths.
///
/// The paths address `serde_json::to_value(base)`: struct fields and map keys by name, sequence elements
/// by `[i]`, an externally tagged enum through its variant name (`eta_rule.fuzzy.phi`). Only existing
/// keys and elements can be set (a typo is an error naming the segment and the keys there); the
/// result is deserialized back into `T` (a type mismatch is an error naming the paths). `base` is not
/// changed. Non-finite floats in `base` become JSON `null` and do not deserialize back.
pub fn apply<T: Serialize + DeserializeOwned>(base: &T, case: &Case) -> Result<T, SweepError> {
    let mut doc = serde_json::to_value(base).map_err(|e| SweepError::Serialize(e.to_string()))?;
    for (path, value) in &case.params {
        set_path(&mut doc, path, value.clone())?;
    }
    serde_json::from_value(doc).map_err(|e| SweepError::Mismatch {
        paths: case.params.iter().map(|(p, _)| p.clone()).collect(),
        message: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_read_at_their_paths() {
        let doc = serde_json::json!({"a": {"b": [1.0, {"c": 2.5}]}});
        assert_eq!(value_at(&doc, "a.b[1].c"), Some(&serde_json::json!(2.5)));
        assert_eq!(value_at(&doc, "a.b[0]"), Some(&serde_json::json!(1.0)));
        assert_eq!(value_at(&doc, "a.b[2]"), None);
        assert_eq!(value_at(&doc, "a.x"), None);
        assert_eq!(value_at(&doc, "a..b"), None);
    }

    /// `[*]` sets every element, through nested keys too; it reads the first; an empty array, a
    /// non-array or a missing key behind it is an error naming the segment.
    #[test]
    fn a_star_sets_every_element() {
        let mut doc = serde_json::json!({"a": [1.0, 2.0, 3.0], "b": [{"c": 1}, {"c": 2}], "e": [], "n": 1});
        set_path(&mut doc, "a[*]", serde_json::json!(9.0)).unwrap();
        assert_eq!(doc["a"], serde_json::json!([9.0, 9.0, 9.0]));
        set_path(&mut doc, "b[*].c", serde_json::json!(5)).unwrap();
        assert_eq!(doc["b"], serde_json::json!([{"c": 5}, {"c": 5}]));
        assert_eq!(value_at(&doc, "b[*].c"), Some(&serde_json::json!(5)));
        for (path, segment) in [("e[*]", "[*]"), ("n[*]", "[*]"), ("b[*].x", "x")] {
            match set_path(&mut doc, path, serde_json::json!(0)) {
                Err(SweepError::Path { segment: s, .. }) => assert_eq!(s, segment, "{path}"),
                other => panic!("{path}: {other:?}"),
            }
        }
    }

    #[test]
    fn paths_parse_and_print_back() {
        for p in
            ["a", "a.b", "a[0]", "a[0][12].b_c", "[3].x", "disturbances[0].force[0]", "a[*]", "a[*].b[1]"]
        {
            assert_eq!(display(&parse_path(p).unwrap()), p);
        }
        for p in ["", "a.", ".a", "a..b", "a[", "a[x]", "a[-1]", "a]b", "a[0]b", "a.[0]", "a[**]", "a[*"] {
            assert!(parse_path(p).is_err(), "{p}");
        }
    }
}
