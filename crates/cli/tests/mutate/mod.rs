//! Text mutations of the shipped fixtures for the input property tests
//! (shared with crates/study/tests/sweep_input.rs): replace a number by an
//! extreme or ill-typed value, drop a line, or swap a word's type.

#![allow(dead_code, unreachable_pub)]

use proptest::prelude::*;

/// Replacements for a number: extreme magnitudes, non-finite values,
/// negatives and zeros, huge counts, and other types.
pub const VALUES: [&str; 24] = [
    "1e300",
    "-1e300",
    "1e-300",
    "-1e-300",
    "1e308",
    "1e200",
    "NaN",
    "inf",
    "-inf",
    "0",
    "0.0",
    "-0.0",
    "-1",
    "-0.5",
    "1e10",
    "1e11",
    "1000000",
    "4294967296",
    "18446744073709551616",
    "\"text\"",
    "true",
    "[]",
    "()",
    "[1.0, 2.0]",
];

/// One mutation: what, where (taken modulo the candidates) and with what.
#[derive(Debug, Clone)]
pub struct Mutation {
    kind: u8,
    at: usize,
    value: usize,
}

impl Mutation {
    /// A mutation of kind `kind` (0, 1: a number; 2: a word; 3: a line).
    pub fn new(kind: u8, at: usize, value: usize) -> Self {
        Mutation { kind, at, value }
    }
}

pub fn mutation() -> impl Strategy<Value = Mutation> {
    (0u8..4, any::<usize>(), 0..VALUES.len()).prop_map(|(kind, at, value)| Mutation { kind, at, value })
}

pub fn mutations() -> impl Strategy<Value = Vec<Mutation>> {
    prop::collection::vec(mutation(), 1..4)
}

/// Byte ranges `(start, end)` of tokens.
type Spans = Vec<(usize, usize)>;

/// Byte spans of the numeric literals and bare words outside comments and strings.
fn tokens(text: &str) -> (Spans, Spans) {
    let b = text.as_bytes();
    let (mut numbers, mut words) = (Vec::new(), Vec::new());
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if c == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
        } else if c.is_ascii_digit() || (c == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit)) {
            let start = i;
            i += 1;
            while i < b.len()
                && (b[i].is_ascii_alphanumeric() || b[i] == b'.' || (b[i] == b'-' && b[i - 1] == b'e'))
            {
                i += 1;
            }
            numbers.push((start, i));
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            words.push((start, i));
        } else {
            i += 1;
        }
    }
    (numbers, words)
}

/// `text` with the mutations applied in order.
pub fn apply(text: &str, muts: &[Mutation]) -> String {
    let mut t = text.to_owned();
    for m in muts {
        let (numbers, words) = tokens(&t);
        let value = VALUES[m.value];
        match m.kind {
            // a number replaced (the most likely mutation: twice the weight)
            0 | 1 if !numbers.is_empty() => {
                let (s, e) = numbers[m.at % numbers.len()];
                t.replace_range(s..e, value);
            }
            // a bare word (field name, enum variant, keyword) replaced
            2 if !words.is_empty() => {
                let (s, e) = words[m.at % words.len()];
                t.replace_range(s..e, value);
            }
            // a line dropped (a missing field, or broken syntax)
            _ => {
                let lines: Vec<&str> = t.lines().collect();
                let k = m.at % lines.len().max(1);
                t = lines
                    .iter()
                    .enumerate()
                    .filter(|&(i, _)| i != k)
                    .map(|(_, l)| *l)
                    .collect::<Vec<_>>()
                    .join("\n");
            }
        }
    }
    t
}
