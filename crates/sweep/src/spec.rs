use crate::SweepError;
use crate::apply::parse_path;
use serde::{Deserialize, Deserializer};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;

/// A sweep: a base document and the axes whose values are swept.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// The base document's path as written (the caller resolves it, e.g. relative to the spec file).
    pub base: String,
    /// How the axes combine into cases (default [`Combine::Product`]).
    #[serde(default)]
    pub combine: Combine,
    /// The swept parameters.
    pub axes: Vec<Axis>,
}

/// How the axes' values combine into cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Combine {
    /// Cartesian product, the last axis varying fastest.
    #[default]
    Product,
    /// The i-th values of all axes together; all axes have the same length.
    Zip,
}

/// One swept parameter.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// Dotted keys with `[i]` indices into the document's JSON form.
    pub path: String,
    /// The CSV column header (default the path).
    #[serde(default, deserialize_with = "some_string")]
    pub name: Option<String>,
    /// The values taken.
    pub values: Values,
}

fn some_string<'de, D: Deserializer<'de>>(d: D) -> Result<Option<String>, D::Error> {
    String::deserialize(d).map(Some)
}

/// The values of an axis.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Values {
    /// Explicit values: numbers, strings, bools or whole sub-documents.
    List(Vec<Value>),
    /// `n` evenly spaced numbers from `start` to `end`, both exact.
    Linspace(f64, f64, usize),
    /// `10^e` for `n` evenly spaced exponents `e` from `start_exp` to `end_exp`.
    Logspace(f64, f64, usize),
}

impl fmt::Display for Values {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Values::List(v) => write!(f, "list({})", Value::from(v.clone())),
            Values::Linspace(a, b, n) => write!(f, "linspace({a:?}, {b:?}, {n})"),
            Values::Logspace(a, b, n) => write!(f, "logspace({a:?}, {b:?}, {n})"),
        }
    }
}

fn linspace(start: f64, end: f64, n: usize) -> impl Iterator<Item = f64> {
    let last = n.saturating_sub(1);
    (0..n).map(move |i| match i {
        0 => start,
        i if i == last => end,
        // Weighted form: i/(n-1) of the way, correctly rounded once (0..1 in 10 steps gives 0.3, not 0.30000000000000004).
        i => (start * (last - i) as f64 + end * i as f64) / last as f64,
    })
}

/// `10^e`, correctly rounded (through the decimal parser) for integer `e`, so `1e-4` is exactly `0.0001`
/// on every machine; `powf` otherwise.
fn pow10(e: f64) -> f64 {
    if e.fract() == 0.0 && e.abs() < 1e4 {
        format!("1e{}", e as i64).parse().unwrap_or(f64::NAN)
    } else {
        10f64.powf(e)
    }
}

/// What a sweep larger than [`crate::MAX_CASES`] is told.
fn limit_text(requested: f64) -> String {
    format!(
        "{requested} values exceed the limit of {} cases (biped_sweep::MAX_CASES, fixed at build time): \
         split the sweep into several specs",
        crate::MAX_CASES
    )
}

impl Values {
    /// The values in order. Errors (field `values`) on an empty list, `n = 0`, or a non-finite number.
    pub fn expand(&self) -> Result<Vec<Value>, SweepError> {
        let invalid = |allowed: &str| SweepError::Invalid {
            field: "values".into(),
            value: self.to_string(),
            allowed: allowed.into(),
        };
        let numbers: Vec<f64> = match *self {
            Values::List(ref v) if v.is_empty() => return Err(invalid("a list needs at least one value")),
            Values::List(ref v) => return Ok(v.clone()),
            Values::Linspace(_, _, 0) | Values::Logspace(_, _, 0) => {
                return Err(invalid("the count n must be at least 1"));
            }
            Values::Linspace(_, _, n) | Values::Logspace(_, _, n) if n > crate::MAX_CASES => {
                return Err(invalid(&limit_text(n as f64)));
            }
            Values::Linspace(a, b, _) | Values::Logspace(a, b, _) if !(a.is_finite() && b.is_finite()) => {
                return Err(invalid("start and end must be finite numbers"));
            }
            Values::Linspace(a, b, n) => linspace(a, b, n).collect(),
            Values::Logspace(a, b, n) => linspace(a, b, n).map(pow10).collect(),
        };
        if numbers.iter().any(|x| !x.is_finite()) {
            return Err(invalid("every value must be a finite number (this range overflows)"));
        }
        Ok(numbers.into_iter().map(Value::from).collect())
    }
}

/// One case of a sweep: the values to set at each path.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Position in the sweep's case list, from 0.
    pub index: usize,
    /// [`case_id`] of the parameters.
    pub id: String,
    /// `(path, value)` per axis, in axis order.
    pub params: Vec<(String, Value)>,
}

impl Case {
    /// A case at `index` with its id computed from `params`.
    pub fn new(index: usize, params: Vec<(String, Value)>) -> Self {
        Case { index, id: case_id(&params), params }
    }
}

/// The canonical JSON of a case's parameters: `[["path",value],...]` in axis order, compact, object keys
/// sorted bytewise at every depth; numbers as serde_json writes them (`1`, `0.1`, `0.0001`, `1e-7`).
pub fn canonical_params(params: &[(String, Value)]) -> String {
    let pairs = params.iter().map(|(p, v)| Value::Array(vec![Value::String(p.clone()), canonical(v)]));
    Value::Array(pairs.collect()).to_string()
}

/// `v` with object keys sorted bytewise at every depth (whatever serde_json's map type).
pub(crate) fn canonical(v: &Value) -> Value {
    match v {
        Value::Object(m) => {
            let mut entries: Vec<(&String, &Value)> = m.iter().collect();
            entries.sort_by_key(|&(k, _)| k);
            Value::Object(entries.into_iter().map(|(k, v)| (k.clone(), canonical(v))).collect())
        }
        Value::Array(a) => Value::Array(a.iter().map(canonical).collect()),
        v => v.clone(),
    }
}

/// A case's id: the FNV-1a 64-bit hash of [`canonical_params`]'s UTF-8 bytes as 16 lowercase hex digits.
/// It depends on nothing but the parameters (not on the case index, the machine or the Rust version).
pub fn case_id(params: &[(String, Value)]) -> String {
    fnv1a_hex(canonical_params(params).as_bytes())
}

/// The FNV-1a 64-bit hash of `bytes` as 16 lowercase hex digits (stable across machines and Rust versions).
#[must_use]
pub fn fnv1a_hex(bytes: &[u8]) -> String {
    let hash = bytes
        .iter()
        .fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3));
    format!("{hash:016x}")
}

impl SweepSpec {
    /// Parses a spec from RON text.
    pub fn from_ron(text: &str) -> Result<Self, SweepError> {
        ron::from_str(text).map_err(|e| SweepError::Parse {
            line: e.span.start.line,
            column: e.span.start.col,
            message: e.code.to_string(),
        })
    }

    /// The CSV headers of the parameter columns: each axis's name, or its path.
    pub fn param_columns(&self) -> Vec<String> {
        self.axes.iter().map(|a| a.name.clone().unwrap_or_else(|| a.path.clone())).collect()
    }

    /// All cases, validated: product (last axis fastest) or zip; paths well formed and distinct, column
    /// names distinct, every case's parameters distinct.
    pub fn cases(&self) -> Result<Vec<Case>, SweepError> {
        if self.axes.is_empty() {
            return Err(SweepError::Invalid {
                field: "axes".into(),
                value: "[]".into(),
                allowed: "a sweep needs at least one axis".into(),
            });
        }
        let mut seen = BTreeMap::new();
        for (i, (axis, name)) in self.axes.iter().zip(self.param_columns()).enumerate() {
            parse_path(&axis.path)?;
            for (what, key) in [("path", &axis.path), ("name", &name)] {
                if let Some(j) = seen.insert((what, key.clone()), i) {
                    return Err(SweepError::Invalid {
                        field: format!("axes[{i}].{what}"),
                        value: format!("{key:?}"),
                        allowed: format!("each axis needs its own {what} (axes[{j}] has it too)"),
                    });
                }
            }
        }
        let values = self
            .axes
            .iter()
            .enumerate()
            .map(|(i, a)| {
                a.values.expand().map_err(|e| match e {
                    SweepError::Invalid { value, allowed, .. } => {
                        SweepError::Invalid { field: format!("axes[{i}].values"), value, allowed }
                    }
                    e => e,
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let lens: Vec<usize> = values.iter().map(Vec::len).collect();
        let picks: Vec<Vec<usize>> = match self.combine {
            Combine::Product => {
                // as a float: the product of a few axes can overflow any integer
                let requested: f64 = lens.iter().map(|&n| n as f64).product();
                if requested > crate::MAX_CASES as f64 {
                    return Err(SweepError::Invalid {
                        field: "axes".into(),
                        value: format!("{lens:?} values (product: {requested} cases)"),
                        allowed: limit_text(requested).replacen("values", "cases", 1),
                    });
                }
                let total: usize = lens.iter().product();
                (0..total)
                    .map(|mut k| {
                        let mut digits = vec![0; lens.len()];
                        for (d, &n) in digits.iter_mut().zip(&lens).rev() {
                            *d = k % n;
                            k /= n;
                        }
                        digits
                    })
                    .collect()
            }
            Combine::Zip => {
                if let Some(i) = lens.iter().position(|&n| n != lens[0]) {
                    return Err(SweepError::Invalid {
                        field: format!("axes[{i}].values"),
                        value: format!("{} ({} values)", self.axes[i].values, lens[i]),
                        allowed: format!(
                            "`combine: zip` needs every axis to have {} values, like axes[0]",
                            lens[0]
                        ),
                    });
                }
                (0..lens[0]).map(|k| vec![k; lens.len()]).collect()
            }
        };
        let mut ids = BTreeMap::new();
        picks
            .into_iter()
            .enumerate()
            .map(|(index, pick)| {
                let params = (self.axes.iter().zip(&values).zip(pick))
                    .map(|((axis, vals), k)| (axis.path.clone(), vals[k].clone()))
                    .collect();
                let case = Case::new(index, params);
                match ids.insert(case.id.clone(), index) {
                    Some(first) => Err(SweepError::DuplicateCase {
                        first,
                        second: index,
                        id: case.id.clone(),
                        params: canonical_params(&case.params),
                    }),
                    None => Ok(case),
                }
            })
            .collect()
    }
}

/// Shard `index` of `count`: the cases whose index is `index` modulo `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Shard {
    /// This shard, `0 ≤ index < count`.
    pub index: usize,
    /// The number of shards, `≥ 1`.
    pub count: usize,
}

impl Shard {
    /// Shard `index` of `count`, checked.
    pub fn new(index: usize, count: usize) -> Result<Self, SweepError> {
        let error =
            |reason: &str| SweepError::Shard { input: format!("{index}/{count}"), reason: reason.into() };
        match (index, count) {
            (_, 0) => Err(error("the shard count N must be at least 1")),
            (i, n) if i >= n => Err(error("the shard index i must be less than N (shards are 0..N-1)")),
            _ => Ok(Shard { index, count }),
        }
    }

    /// Whether the case with this index belongs to the shard.
    pub fn contains(&self, case_index: usize) -> bool {
        case_index % self.count == self.index
    }
}

impl FromStr for Shard {
    type Err = SweepError;

    /// Parses `i/N`, e.g. `3/10`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let error = |reason: &str| SweepError::Shard { input: s.into(), reason: reason.into() };
        let (i, n) = s.split_once('/').ok_or_else(|| error("expected `i/N`, e.g. `0/4`"))?;
        let num =
            |t: &str| t.trim().parse::<usize>().map_err(|_| error("i and N must be non-negative integers"));
        Shard::new(num(i)?, num(n)?).map_err(|e| match e {
            SweepError::Shard { reason, .. } => error(&reason),
            e => e,
        })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}
