//! Plot-area geometry, the data→pixel transform and the shared axis
//! decorations (grid, frame, ticks, labels, title).

use crate::svg::{Anchor, Num, line, max_width, text, text_width};
use crate::ticks::{Ticks, nice_ticks};

pub(crate) const TITLE_FONT: f64 = 16.0;
pub(crate) const LABEL_FONT: f64 = 14.0;
pub(crate) const TICK_FONT: f64 = 13.0;
pub(crate) const SMALL_FONT: f64 = 12.0;

/// The font size, at most `size`, at which `s` (`widen` times the
/// estimated width: 1.1 for bold) fits in `room` pixels (at least 8 px).
pub(crate) fn fit(s: &str, size: f64, widen: f64, room: f64) -> f64 {
    let w = widen * text_width(s, size);
    if w > room && w > 0.0 { (size * room / w).max(8.0) } else { size }
}

/// An axis-aligned rectangle in SVG pixels (origin top-left, y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Left edge.
    pub x: f64,
    /// Top edge.
    pub y: f64,
    /// Width.
    pub w: f64,
    /// Height.
    pub h: f64,
}

impl Rect {
    /// Right edge.
    pub fn right(&self) -> f64 {
        self.x + self.w
    }

    /// Bottom edge.
    pub fn bottom(&self) -> f64 {
        self.y + self.h
    }

    /// Whether the pixel `(px, py)` lies inside or on the border.
    pub fn contains(&self, (px, py): (f64, f64)) -> bool {
        (self.x..=self.right()).contains(&px) && (self.y..=self.bottom()).contains(&py)
    }
}

/// Maps data coordinates to SVG pixels: `x_range` onto `rect`'s width left
/// to right, `y_range` onto its height bottom to top.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// Data x at the left and right edges of `rect`.
    pub x_range: (f64, f64),
    /// Data y at the bottom and top edges of `rect`.
    pub y_range: (f64, f64),
    /// The plot area in pixels.
    pub rect: Rect,
}

/// The length of a range, or 1 if it is empty or not finite.
fn span((lo, hi): (f64, f64)) -> f64 {
    let d = hi - lo;
    if d > 0.0 && d.is_finite() { d } else { 1.0 }
}

impl Transform {
    /// The transform showing exactly `x_range` × `y_range` in `rect`.
    pub fn new(x_range: (f64, f64), y_range: (f64, f64), rect: Rect) -> Self {
        Transform { x_range, y_range, rect }
    }

    /// The transform with one scale on both axes: the ranges are widened
    /// about their centres (never narrowed) until they fill `rect`.
    pub fn equal_aspect(x_range: (f64, f64), y_range: (f64, f64), rect: Rect) -> Self {
        let s = (rect.w / span(x_range)).min(rect.h / span(y_range));
        let widen = |(lo, hi): (f64, f64), px: f64| {
            let (c, half) = (0.5 * (lo + hi), 0.5 * px / s);
            (c - half, c + half)
        };
        Transform { x_range: widen(x_range, rect.w), y_range: widen(y_range, rect.h), rect }
    }

    /// Pixels per data unit along x.
    pub fn x_scale(&self) -> f64 {
        self.rect.w / span(self.x_range)
    }

    /// Pixels per data unit along y.
    pub fn y_scale(&self) -> f64 {
        self.rect.h / span(self.y_range)
    }

    /// The pixel of the data point `(x, y)`.
    pub fn map(&self, x: f64, y: f64) -> (f64, f64) {
        (
            self.rect.x + (x - self.x_range.0) * self.x_scale(),
            self.rect.bottom() - (y - self.y_range.0) * self.y_scale(),
        )
    }
}

/// SVG path data through `pts`, a gap at every non-finite point; `step`
/// draws sample-and-hold (horizontal, then vertical) segments.
pub(crate) fn path_data(t: &Transform, pts: &[(f64, f64)], step: bool) -> String {
    let mut d = String::new();
    let mut pen_down = false;
    for &(x, y) in pts {
        if !(x.is_finite() && y.is_finite()) {
            pen_down = false;
            continue;
        }
        let (px, py) = t.map(x, y);
        match (pen_down, step) {
            (false, _) => w!(d, "M{} {}", Num(px), Num(py)),
            (true, true) => w!(d, "H{}V{}", Num(px), Num(py)),
            (true, false) => w!(d, "L{} {}", Num(px), Num(py)),
        }
        pen_down = true;
    }
    d
}

/// The smallest range holding every finite value, if any.
pub(crate) fn extent(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| Some(acc.map_or((v, v), |(lo, hi): (f64, f64)| (lo.min(v), hi.max(v)))))
}

/// Emits a clip path with id `id` for `r` and opens a group clipped by it.
pub(crate) fn open_clip(out: &mut String, id: &str, r: Rect) {
    w!(
        out,
        "<clipPath id=\"{id}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>\n\
         <g clip-path=\"url(#{id})\">\n",
        Num(r.x),
        Num(r.y),
        Num(r.w),
        Num(r.h)
    );
}

/// The texts around a plot area.
pub(crate) struct Chrome<'a> {
    pub(crate) title: &'a str,
    pub(crate) x_label: &'a str,
    pub(crate) y_label: &'a str,
}

/// A laid-out plot area with its ticks.
pub(crate) struct Layout {
    pub(crate) t: Transform,
    pub(crate) xt: Ticks,
    pub(crate) yt: Ticks,
}

impl Chrome<'_> {
    /// Places the plot area inside `outer`, leaving room for the texts and
    /// `right_extra` pixels on the right (a colour bar).
    pub(crate) fn layout(
        &self,
        outer: Rect,
        x_range: (f64, f64),
        y_range: (f64, f64),
        aspect_equal: bool,
        right_extra: f64,
    ) -> Layout {
        // The y tick labels' width sizes the left margin; with an equal
        // aspect the final range is wider, so leave two characters spare.
        let tick_w = max_width(&nice_ticks(y_range.0, y_range.1).labels, TICK_FONT)
            + if aspect_equal { 1.2 * TICK_FONT } else { 0.0 };
        let y_label = if self.y_label.is_empty() { 0.0 } else { LABEL_FONT + 6.0 };
        let x_label = if self.x_label.is_empty() { 0.0 } else { LABEL_FONT + 6.0 };
        let left = 8.0 + y_label + tick_w + 8.0;
        let top = if self.title.is_empty() { 12.0 } else { 14.0 + TITLE_FONT + 6.0 };
        let bottom = 10.0 + TICK_FONT + x_label + 6.0;
        let right = 16.0 + right_extra;
        let rect = Rect {
            x: outer.x + left,
            y: outer.y + top,
            w: (outer.w - left - right).max(20.0),
            h: (outer.h - top - bottom).max(20.0),
        };
        let t = if aspect_equal {
            Transform::equal_aspect(x_range, y_range, rect)
        } else {
            Transform::new(x_range, y_range, rect)
        };
        Layout { t, xt: nice_ticks(t.x_range.0, t.x_range.1), yt: nice_ticks(t.y_range.0, t.y_range.1) }
    }

    /// Light grid lines at the ticks.
    pub(crate) fn grid(&self, out: &mut String, l: &Layout) {
        let r = l.t.rect;
        out.push_str("<g stroke=\"#e6e6e6\" stroke-width=\"1\">\n");
        for &x in &l.xt.values {
            let px = l.t.map(x, 0.0).0;
            line(out, (px, r.y), (px, r.bottom()), "");
        }
        for &y in &l.yt.values {
            let py = l.t.map(0.0, y).1;
            line(out, (r.x, py), (r.right(), py), "");
        }
        out.push_str("</g>\n");
    }

    /// The frame, tick marks, tick labels, axis labels and title.
    pub(crate) fn frame(&self, out: &mut String, l: &Layout, outer: Rect) {
        let r = l.t.rect;
        w!(
            out,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#333333\"/>\n",
            Num(r.x),
            Num(r.y),
            Num(r.w),
            Num(r.h)
        );
        out.push_str("<g stroke=\"#333333\">\n");
        for &x in &l.xt.values {
            let px = l.t.map(x, 0.0).0;
            line(out, (px, r.bottom()), (px, r.bottom() + 4.0), "");
        }
        for &y in &l.yt.values {
            let py = l.t.map(0.0, y).1;
            line(out, (r.x - 4.0, py), (r.x, py), "");
        }
        out.push_str("</g>\n");
        // Every k-th x tick labelled, k the smallest that keeps them apart.
        let px: Vec<f64> = l.xt.values.iter().map(|&x| l.t.map(x, 0.0).0).collect();
        let gap = px.windows(2).map(|w| (w[1] - w[0]).abs()).fold(f64::INFINITY, f64::min);
        let need = max_width(&l.xt.labels, TICK_FONT) + 6.0;
        let every = if gap.is_finite() && gap > 0.0 { (need / gap).ceil().max(1.0) as usize } else { 1 };
        for (k, (&x, label)) in px.iter().zip(&l.xt.labels).enumerate() {
            if k % every == 0 {
                text(out, (x, r.bottom() + 6.0 + TICK_FONT), TICK_FONT, Anchor::Middle, "", label);
            }
        }
        for (&y, label) in l.yt.values.iter().zip(&l.yt.labels) {
            let py = l.t.map(0.0, y).1;
            text(out, (r.x - 6.0, py + 0.35 * TICK_FONT), TICK_FONT, Anchor::End, "", label);
        }
        let cx = r.x + 0.5 * r.w;
        if !self.x_label.is_empty() {
            let y = r.bottom() + 10.0 + TICK_FONT + LABEL_FONT;
            text(out, (cx, y), LABEL_FONT, Anchor::Middle, "", self.x_label);
        }
        if !self.y_label.is_empty() {
            let (x, y) = (outer.x + 8.0 + LABEL_FONT, r.y + 0.5 * r.h);
            let rotate = format!(" transform=\"rotate(-90 {} {})\"", Num(x), Num(y));
            text(out, (x, y), LABEL_FONT, Anchor::Middle, &rotate, self.y_label);
        }
        if !self.title.is_empty() {
            // over the panel, smaller if it would not fit
            let size = fit(self.title, TITLE_FONT, 1.1, outer.w - 8.0);
            let at = (outer.x + 0.5 * outer.w, outer.y + 8.0 + TITLE_FONT);
            text(out, at, size, Anchor::Middle, " font-weight=\"bold\"", self.title);
        }
    }
}

/// Height of a legend row \[px\].
pub(crate) const LEGEND_ROW: f64 = 19.0;
/// Padding inside a legend's frame \[px\].
pub(crate) const LEGEND_PAD: f64 = 6.0;
/// Width of a legend row's key (line, marker) \[px\].
pub(crate) const LEGEND_SWATCH: f64 = 22.0;

/// The size `(w, h)` of a legend with these labels, one row each (`None`
/// without any): axes and scenes lay their legends out alike.
pub(crate) fn legend_size(labels: &[String]) -> Option<(f64, f64)> {
    if labels.is_empty() {
        return None;
    }
    let w = LEGEND_PAD + LEGEND_SWATCH + 6.0 + max_width(labels, TICK_FONT) + LEGEND_PAD;
    Some((w, 2.0 * LEGEND_PAD + LEGEND_ROW * labels.len() as f64))
}

/// Draws a legend's frame of size `(w, h)` at `(x0, y0)` and, for each of
/// its `rows`, calls `key(out, k, cy, (a, b))` with the row's centre line
/// `cy` and the key's horizontal extent `a..b` (the label goes from
/// `b + 6`).
pub(crate) fn draw_legend_frame(
    out: &mut String,
    (x0, y0): (f64, f64),
    (w, h): (f64, f64),
    rows: usize,
    mut key: impl FnMut(&mut String, usize, f64, (f64, f64)),
) {
    w!(
        out,
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#ffffff\" fill-opacity=\"0.85\" \
         stroke=\"#bbbbbb\"/>\n",
        Num(x0),
        Num(y0),
        Num(w),
        Num(h)
    );
    for k in 0..rows {
        let cy = y0 + LEGEND_PAD + LEGEND_ROW * (k as f64 + 0.5);
        key(out, k, cy, (x0 + LEGEND_PAD, x0 + LEGEND_PAD + LEGEND_SWATCH));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: Rect = Rect { x: 50.0, y: 20.0, w: 400.0, h: 200.0 };

    #[test]
    fn transform_maps_corners_and_centre() {
        let t = Transform::new((0.0, 4.0), (-1.0, 1.0), R);
        assert_eq!(t.map(0.0, -1.0), (50.0, 220.0));
        assert_eq!(t.map(4.0, 1.0), (450.0, 20.0));
        assert_eq!(t.map(1.0, 0.0), (150.0, 120.0));
    }

    #[test]
    fn equal_aspect_widens_only() {
        let t = Transform::equal_aspect((0.0, 1.0), (0.0, 1.0), R);
        assert!((t.x_scale() - t.y_scale()).abs() < 1e-9 * t.x_scale());
        assert_eq!(t.y_range, (0.0, 1.0));
        assert!((t.x_range.0 + 0.5).abs() < 1e-12 && (t.x_range.1 - 1.5).abs() < 1e-12);
    }

    #[test]
    fn gaps_at_non_finite_points() {
        let t = Transform::new((0.0, 4.0), (0.0, 2.0), R);
        let d = path_data(&t, &[(0.0, 0.0), (1.0, 1.0), (f64::NAN, 1.0), (2.0, 2.0), (3.0, 0.0)], false);
        assert_eq!(d, "M50 220L150 120M250 20L350 220");
        let d = path_data(&t, &[(0.0, 0.0), (1.0, 1.0)], true);
        assert_eq!(d, "M50 220H150V120");
    }
}
