//! Text-level SVG helpers: colours, stable number formatting, escaping.

use crate::layout::Rect;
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

/// A conservative width in em of the character `c` in the sans-serif
/// fonts a viewer may pick (DejaVu Sans, Liberation Sans, Helvetica, Arial;
/// the widest of them per class, rounded up): combining marks take no room.
pub(crate) fn char_width(c: char) -> f64 {
    match c {
        '\u{300}'..='\u{36f}' => 0.0,
        ' ' | '.' | ',' | ':' | ';' | '\'' | '|' | '!' | 'i' | 'j' | 'l' | 'I' | '·' => 0.4,
        '(' | ')' | '[' | ']' | '/' | '\\' | 'f' | 'r' | 't' | '-' | '{' | '}' => 0.48,
        'm' | 'w' | 'M' | 'W' | '%' | '—' | '@' => 1.02,
        'A'..='Z' | '×' | '≤' | '≥' | '±' | '<' | '>' | '=' | '+' | '~' | '&' | '#' => 0.84,
        '0'..='9' | 'a'..='z' | '_' | '–' | '*' | '?' | '$' | '^' | '"' => 0.68,
        // Greek and other letters: as wide as a capital, to be safe.
        _ => 0.84,
    }
}

/// Estimated (conservative, see [`char_width`]) width in pixels of `s` at
/// font size `size`.
pub(crate) fn text_width(s: &str, size: f64) -> f64 {
    size * s.chars().map(char_width).sum::<f64>()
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

/// The box a `<text>` element written by this crate covers, in SVG pixels:
/// its width estimated conservatively per character (see
/// [`TextBox::estimate`]), its height from 0.8 em above the baseline to
/// 0.25 em below; a text rotated by −90° (a y label) covers the box turned.
#[derive(Debug, Clone, PartialEq)]
pub struct TextBox {
    /// The text, unescaped.
    pub text: String,
    /// The covered rectangle.
    pub rect: Rect,
    /// The animation frame (index of the frame group of
    /// [`crate::Scene::animated_svg`]) the text is shown in; `None`: always
    /// shown. Texts of different frames are never seen together.
    pub frame: Option<usize>,
}

impl TextBox {
    /// The box of `text` at font size `size` with its anchor point (on the
    /// baseline) at `(x, y)`, `anchor` one of `start`, `middle`, `end`, and
    /// turned by −90° about the anchor point if `rotated` (bold text is
    /// taken 10 % wider).
    #[must_use]
    pub fn estimate(
        text: &str,
        (x, y): (f64, f64),
        size: f64,
        anchor: &str,
        rotated: bool,
        bold: bool,
    ) -> Rect {
        let w = text_width(text, size) * if bold { 1.1 } else { 1.0 };
        let lead = match anchor {
            "middle" => 0.5 * w,
            "end" => w,
            _ => 0.0,
        };
        let (up, down) = (0.8 * size, 0.25 * size);
        if rotated {
            // reading upwards: the text runs from y + lead to y + lead − w,
            // its top towards −x
            Rect { x: x - up, y: y + lead - w, w: up + down, h: w }
        } else {
            Rect { x: x - lead, y: y - up, w, h: up + down }
        }
    }

    /// Whether the two boxes share more than `tolerance` pixels in both
    /// directions and can be seen at the same time.
    #[must_use]
    pub fn overlaps(&self, other: &TextBox, tolerance: f64) -> bool {
        let together = match (self.frame, other.frame) {
            (Some(a), Some(b)) => a == b,
            _ => true,
        };
        let (a, b) = (&self.rect, &other.rect);
        let dx = a.right().min(b.right()) - a.x.max(b.x);
        let dy = a.bottom().min(b.bottom()) - a.y.max(b.y);
        together && dx > tolerance && dy > tolerance && !self.text.is_empty() && !other.text.is_empty()
    }
}

/// The value of attribute `name` in the start tag `tag`.
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let from = tag.find(&key)? + key.len();
    tag[from..].find('"').map(|to| &tag[from..from + to])
}

fn unesc(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// The canvas size `(width, height)` of an SVG document written by this
/// crate, if it has one.
#[must_use]
pub fn canvas_size(svg: &str) -> Option<(f64, f64)> {
    let tag = &svg[svg.find("<svg")?..];
    let tag = &tag[..tag.find('>')?];
    Some((attr(tag, "width")?.parse().ok()?, attr(tag, "height")?.parse().ok()?))
}

/// The boxes of every `<text>` element of an SVG document written by this
/// crate ([`crate::Figure::to_svg`], [`crate::Scene::overlay_svg`],
/// [`crate::Scene::animated_svg`]), in document order; for layout checks:
/// every box inside the canvas, no two overlapping.
#[must_use]
pub fn text_boxes(svg: &str) -> Vec<TextBox> {
    let mut out = Vec::new();
    let (mut depth, mut frame, mut frames, mut frame_depth) = (0usize, None, 0usize, 0usize);
    let mut rest = svg;
    while let Some(i) = rest.find('<') {
        rest = &rest[i..];
        let end = rest.find('>').map_or(rest.len(), |e| e + 1);
        let tag = &rest[..end];
        if tag.starts_with("<g") {
            if !tag.ends_with("/>") {
                depth += 1;
                if attr(tag, "visibility").is_some() && frame.is_none() {
                    frame = Some(frames);
                    frames += 1;
                    frame_depth = depth;
                }
            }
        } else if tag.starts_with("</g") {
            if frame.is_some() && depth == frame_depth {
                frame = None;
            }
            depth = depth.saturating_sub(1);
        } else if tag.starts_with("<text") {
            let body = &rest[end..];
            let content = unesc(&body[..body.find("</text>").unwrap_or(body.len())]);
            let num = |n| attr(tag, n).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
            let rotated = attr(tag, "transform").is_some_and(|t| t.starts_with("rotate(-90"));
            let anchor = attr(tag, "text-anchor").unwrap_or("start");
            let bold = attr(tag, "font-weight") == Some("bold");
            let rect =
                TextBox::estimate(&content, (num("x"), num("y")), num("font-size"), anchor, rotated, bold);
            out.push(TextBox { text: content, rect, frame });
        }
        rest = &rest[end..];
    }
    out
}

/// What is wrong with the text layout of an SVG document written by this
/// crate: each text box (see [`text_boxes`]) that leaves the canvas, and
/// each pair of boxes that overlap by more than half a pixel. Empty when
/// the layout is clean.
#[must_use]
pub fn layout_problems(svg: &str) -> Vec<String> {
    let Some((w, h)) = canvas_size(svg) else { return vec![String::from("no canvas size")] };
    let boxes = text_boxes(svg);
    let mut out = Vec::new();
    for b in &boxes {
        let r = &b.rect;
        if !b.text.is_empty() && (r.x < -0.5 || r.y < -0.5 || r.right() > w + 0.5 || r.bottom() > h + 0.5) {
            out.push(format!("{:?} at {r:?} leaves the {w}×{h} canvas", b.text));
        }
    }
    for (i, a) in boxes.iter().enumerate() {
        for b in &boxes[i + 1..] {
            if a.overlaps(b, 0.5) {
                out.push(format!("{:?} at {:?} overlaps {:?} at {:?}", a.text, a.rect, b.text, b.rect));
            }
        }
    }
    out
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
    fn text_boxes_follow_the_written_texts() {
        let mut svg = String::new();
        open(&mut svg, 200.0, 100.0);
        text(&mut svg, (10.0, 20.0), 10.0, Anchor::Start, "", "ab");
        text(&mut svg, (100.0, 50.0), 10.0, Anchor::Middle, " transform=\"rotate(-90 100 50)\"", "x&y");
        svg.push_str("</svg>\n");
        let b = text_boxes(&svg);
        assert_eq!(b.len(), 2);
        assert_eq!(b[0].text, "ab");
        let r = b[0].rect;
        assert!((r.x - 10.0).abs() < 1e-12 && (r.w - 13.6).abs() < 1e-12 && (r.y - 12.0).abs() < 1e-12);
        assert_eq!(b[1].text, "x&y");
        assert!(b[1].rect.h > b[1].rect.w, "rotated: tall");
        assert_eq!(canvas_size(&svg), Some((200.0, 100.0)));
        assert!(layout_problems(&svg).is_empty(), "{:?}", layout_problems(&svg));
    }

    #[test]
    fn layout_problems_finds_overlaps_and_texts_off_the_canvas() {
        let mut svg = String::new();
        open(&mut svg, 200.0, 100.0);
        text(&mut svg, (10.0, 20.0), 10.0, Anchor::Start, "", "heel strike");
        text(&mut svg, (40.0, 24.0), 10.0, Anchor::Start, "", "DSP");
        text(&mut svg, (195.0, 90.0), 10.0, Anchor::Start, "", "P");
        svg.push_str("</svg>\n");
        let p = layout_problems(&svg);
        assert_eq!(p.len(), 2, "{p:?}");
        assert!(p[0].contains("\"P\"") && p[0].contains("leaves"), "{p:?}");
        assert!(p[1].contains("overlaps"), "{p:?}");
    }

    #[test]
    fn texts_of_different_animation_frames_do_not_collide() {
        let svg = "<svg width=\"100\" height=\"50\">\n<g visibility=\"visible\">\n<text x=\"5\" y=\"20\" font-size=\"10\">t = 0 s</text>\n</g>\n<g visibility=\"hidden\">\n<text x=\"5\" y=\"20\" font-size=\"10\">t = 1 s</text>\n</g>\n<text x=\"5\" y=\"22\" font-size=\"10\">title</text>\n</svg>\n";
        let b = text_boxes(svg);
        assert_eq!(b.iter().map(|b| b.frame).collect::<Vec<_>>(), [Some(0), Some(1), None]);
        assert_eq!(layout_problems(svg).len(), 2, "the title meets both frames' labels");
    }

    #[test]
    fn colours() {
        assert_eq!(Rgb(0, 0x72, 0xb2).to_string(), "#0072b2");
        assert_eq!(Rgb(0, 0, 0).lerp(Rgb(200, 100, 50), 0.5), Rgb(100, 50, 25));
        assert_eq!(Rgb(0, 0, 0).lerp(Rgb(200, 100, 50), 2.0), Rgb(200, 100, 50));
    }
}
