//! Text-level SVG helpers: colours, stable number formatting, escaping.

use std::fmt;

/// An sRGB colour; `Display` prints it as `#rrggbb`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// The colour a fraction `f` (clamped to `0..=1`, NaN as 0) of the way
    /// from `self` to `other`, channel by channel.
    pub fn lerp(self, other: Rgb, f: f64) -> Rgb {
        let f = if f.is_nan() { 0.0 } else { f.clamp(0.0, 1.0) };
        let mix = |a: u8, b: u8| (f64::from(a) + (f64::from(b) - f64::from(a)) * f).round() as u8;
        Rgb(mix(self.0, other.0), mix(self.1, other.1), mix(self.2, other.2))
    }
}

impl fmt::Display for Rgb {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
}

/// The Okabe–Ito colour-blind-safe palette; series `i` gets `PALETTE[i % 8]`.
/// Ordered for contrast on white (yellow last).
pub const PALETTE: [Rgb; 8] = [
    Rgb(0x00, 0x72, 0xb2), // blue
    Rgb(0xd5, 0x5e, 0x00), // vermillion
    Rgb(0x00, 0x9e, 0x73), // bluish green
    Rgb(0xe6, 0x9f, 0x00), // orange
    Rgb(0xcc, 0x79, 0xa7), // reddish purple
    Rgb(0x56, 0xb4, 0xe9), // sky blue
    Rgb(0x00, 0x00, 0x00), // black
    Rgb(0xf0, 0xe4, 0x42), // yellow
];

/// `v` with at most `decimals` decimals, trailing zeros trimmed; never
/// `NaN`, `inf` or `-0` (non-finite prints as `0`, magnitudes clamp at 1e9).
pub(crate) fn fixed(v: f64, decimals: usize) -> String {
    let v = if v.is_finite() { v.clamp(-1e9, 1e9) } else { 0.0 };
    let mut s = format!("{v:.decimals$}");
    if s.contains('.') {
        let len = s.trim_end_matches('0').trim_end_matches('.').len();
        s.truncate(len);
    }
    if s == "-0" {
        s.remove(0);
    }
    s
}

/// A pixel coordinate, printed with [`fixed`] at 2 decimals.
pub(crate) struct Num(pub(crate) f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&fixed(self.0, 2))
    }
}

/// `s` escaped for XML text and attribute values; characters XML 1.0
/// cannot represent are dropped, tabs and newlines become spaces.
pub(crate) fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' | '\n' | '\r' => out.push(' '),
            c if c < ' ' || c == '\u{fffe}' || c == '\u{ffff}' => {}
            c => out.push(c),
        }
    }
    out
}

/// Estimated width in pixels of `s` at font size `size` (0.6 em per char).
pub(crate) fn text_width(s: &str, size: f64) -> f64 {
    0.6 * size * s.chars().count() as f64
}

/// The widest of `labels` at font size `size`.
pub(crate) fn max_width(labels: &[String], size: f64) -> f64 {
    labels.iter().map(|l| text_width(l, size)).fold(0.0, f64::max)
}

/// Horizontal text alignment.
#[derive(Clone, Copy)]
pub(crate) enum Anchor {
    Start,
    Middle,
    End,
}

/// Appends a `<text>` element; `attrs` are extra, already valid, attributes.
pub(crate) fn text(out: &mut String, (x, y): (f64, f64), size: f64, anchor: Anchor, attrs: &str, s: &str) {
    let anchor = match anchor {
        Anchor::Start => "start",
        Anchor::Middle => "middle",
        Anchor::End => "end",
    };
    w!(
        out,
        "<text x=\"{}\" y=\"{}\" font-size=\"{}\" text-anchor=\"{anchor}\"{attrs}>{}</text>\n",
        Num(x),
        Num(y),
        Num(size),
        esc(s)
    );
}

/// Appends a `<line>` element with extra attributes.
pub(crate) fn line(out: &mut String, (x1, y1): (f64, f64), (x2, y2): (f64, f64), attrs: &str) {
    w!(out, "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\"{attrs}/>\n", Num(x1), Num(y1), Num(x2), Num(y2));
}

/// Opens the root element (with a white background) of a `w`×`h` document.
pub(crate) fn open(out: &mut String, w: f64, h: f64) {
    let (w, h) = (Num(w), Num(h));
    w!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" \
         font-family=\"sans-serif\">\n<rect width=\"{w}\" height=\"{h}\" fill=\"#ffffff\"/>\n"
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_clean() {
        assert_eq!(fixed(12.5, 2), "12.5");
        assert_eq!(fixed(3.0, 2), "3");
        assert_eq!(fixed(-0.001, 2), "0");
        assert_eq!(fixed(f64::NAN, 2), "0");
        assert_eq!(fixed(f64::INFINITY, 2), "0");
        assert_eq!(fixed(1e300, 2), "1000000000");
        assert_eq!(fixed(0.1 + 0.2, 6), "0.3");
    }

    #[test]
    fn escaping() {
        assert_eq!(esc("a<b & \"c\" > 'd'\u{1}"), "a&lt;b &amp; &quot;c&quot; &gt; &apos;d&apos;");
    }

    #[test]
    fn colours() {
        assert_eq!(Rgb(0, 0x72, 0xb2).to_string(), "#0072b2");
        assert_eq!(Rgb(0, 0, 0).lerp(Rgb(200, 100, 50), 0.5), Rgb(100, 50, 25));
        assert_eq!(Rgb(0, 0, 0).lerp(Rgb(200, 100, 50), 2.0), Rgb(200, 100, 50));
    }
}
