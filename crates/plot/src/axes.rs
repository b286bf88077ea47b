//! Line plots: series, shaded spans, reference lines and a legend.

use crate::layout::{
    Chrome, Rect, SMALL_FONT, TICK_FONT, Transform, draw_legend_frame, extent, legend_size, open_clip,
    path_data,
};
use crate::svg::{Anchor, Num, PALETTE, Rgb, TextBox, line, text, text_width};
use crate::ticks::pad_range;

/// How a [`Series`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Style {
    /// A solid line through the points.
    #[default]
    Line,
    /// A dashed line through the points.
    Dashed,
    /// Sample-and-hold: horizontal to the next point's x, then vertical.
    Step,
    /// A dot at every point, no line.
    Markers,
}

/// One data series of an [`Axes`]. Non-finite points break the line.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text; an empty label keeps the series out of the legend.
    pub label: String,
    /// `(x, y)` data points, drawn in order.
    pub points: Vec<(f64, f64)>,
    /// How the points are drawn.
    pub style: Style,
    /// Overrides the palette colour `PALETTE[index % 8]`.
    pub color: Option<Rgb>,
}

impl Series {
    /// A solid-line series in the palette colour of its index.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series { label: label.into(), points, style: Style::Line, color: None }
    }

    /// A series from separate coordinate slices (the shorter one decides the length).
    pub fn from_xy(label: impl Into<String>, x: &[f64], y: &[f64]) -> Self {
        Series::new(label, x.iter().copied().zip(y.iter().copied()).collect())
    }

    /// Sets the drawing style.
    pub fn style(mut self, style: Style) -> Self {
        self.style = style;
        self
    }

    /// Sets a fixed colour instead of the palette's.
    pub fn color(mut self, color: Rgb) -> Self {
        self.color = Some(color);
        self
    }
}

/// A shaded interval of x (e.g. a double-support phase) with a label at its top.
#[derive(Debug, Clone, PartialEq)]
pub struct Span {
    /// One end.
    pub x0: f64,
    /// The other end.
    pub x1: f64,
    /// Text drawn at the top of the span (may be empty).
    pub label: String,
}

/// Where an [`Axes`] draws its legend.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LegendPlace {
    /// Inside the plot area, in the corner that covers the fewest data
    /// points and labels (top right first on ties).
    #[default]
    Inside,
    /// Right of the plot area, which is narrowed to make room: never over the data.
    Right,
}

/// One plot panel: series on x/y axes with ticks, grid, frame and labels.
#[derive(Debug, Clone, PartialEq)]
pub struct Axes {
    /// Panel title (may be empty).
    pub title: String,
    /// x-axis label, with its unit, e.g. `time [s]`.
    pub x_label: String,
    /// y-axis label, with its unit.
    pub y_label: String,
    /// The data, drawn in order.
    pub series: Vec<Series>,
    /// Fixed x range; `None`: the data's extent padded by 5 %.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; `None`: the extent of the data and `hlines`, padded by 5 %.
    pub y_range: Option<(f64, f64)>,
    /// Shaded x-intervals, drawn under the data.
    pub spans: Vec<Span>,
    /// Dashed horizontal reference lines `(y, label)`, labelled at their left end.
    pub hlines: Vec<(f64, String)>,
    /// Whether to draw a legend of the labelled series.
    pub legend: bool,
    /// Where the legend goes.
    pub legend_place: LegendPlace,
    /// One scale on both axes (stick figures, paths); ranges are widened to fit.
    pub aspect_equal: bool,
}

impl Axes {
    /// Empty axes with a legend and independent scales.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Axes {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            x_range: None,
            y_range: None,
            spans: Vec::new(),
            hlines: Vec::new(),
            legend: true,
            legend_place: LegendPlace::Inside,
            aspect_equal: false,
        }
    }

    /// Adds a series.
    pub fn series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Fixes the x range.
    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }

    /// Fixes the y range.
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }

    /// Adds a shaded x-interval.
    pub fn span(mut self, x0: f64, x1: f64, label: impl Into<String>) -> Self {
        self.spans.push(Span { x0, x1, label: label.into() });
        self
    }

    /// Adds a horizontal reference line.
    pub fn hline(mut self, y: f64, label: impl Into<String>) -> Self {
        self.hlines.push((y, label.into()));
        self
    }

    /// Shows or hides the legend.
    pub fn legend(mut self, on: bool) -> Self {
        self.legend = on;
        self
    }

    /// Sets where the legend goes.
    pub fn legend_place(mut self, place: LegendPlace) -> Self {
        self.legend_place = place;
        self
    }

    /// Turns the equal-aspect scaling on or off.
    pub fn aspect_equal(mut self, on: bool) -> Self {
        self.aspect_equal = on;
        self
    }

    /// The x and y ranges before any equal-aspect widening: the fixed ones
    /// (sorted; padded if degenerate or non-finite), else the padded data extent.
    pub fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let finite =
            || self.series.iter().flat_map(|s| &s.points).filter(|p| p.0.is_finite() && p.1.is_finite());
        let xs = extent(finite().map(|p| p.0));
        let ys = extent(finite().map(|p| p.1).chain(self.hlines.iter().map(|h| h.0)));
        (resolve(self.x_range, xs), resolve(self.y_range, ys))
    }

    /// The data→pixel transform of this panel drawn at size `width`×`height`
    /// with its top-left corner at the origin.
    pub fn transform(&self, width: f64, height: f64) -> Transform {
        let (xr, yr) = self.ranges();
        let outer = Rect { x: 0.0, y: 0.0, w: width, h: height };
        self.chrome().layout(outer, xr, yr, self.aspect_equal, self.legend_margin(outer.w)).t
    }

    fn chrome(&self) -> Chrome<'_> {
        Chrome { title: &self.title, x_label: &self.x_label, y_label: &self.y_label }
    }

    /// The labelled series, with their index.
    fn entries(&self) -> Vec<(usize, &Series)> {
        if !self.legend {
            return Vec::new();
        }
        self.series.iter().enumerate().filter(|(_, s)| !s.label.is_empty()).collect()
    }

    /// The legend box's size `(w, h)` \[px\], if there is a legend.
    fn legend_size(&self) -> Option<(f64, f64)> {
        let labels: Vec<String> = self.entries().iter().map(|(_, s)| s.label.clone()).collect();
        legend_size(&labels)
    }

    /// Where the legend goes in a panel of width `outer_w`: `Right` is kept
    /// only if the legend takes less than 40 % of the panel (a wide legend
    /// beside a narrow panel would squeeze the data); otherwise the free
    /// inside corner.
    fn legend_side(&self, outer_w: f64) -> LegendPlace {
        match (self.legend_place, self.legend_size()) {
            (LegendPlace::Right, Some((w, _))) if w + 4.0 < 0.4 * outer_w => LegendPlace::Right,
            _ => LegendPlace::Inside,
        }
    }

    /// Room kept right of the plot area for an outside legend \[px\].
    fn legend_margin(&self, outer_w: f64) -> f64 {
        match (self.legend_side(outer_w), self.legend_size()) {
            (LegendPlace::Right, Some((w, _))) => w + 4.0,
            _ => 0.0,
        }
    }

    /// Draws the panel into `outer`; `id` prefixes the element ids.
    pub(crate) fn render(&self, out: &mut String, outer: Rect, id: &str) {
        let chrome = self.chrome();
        let (xr, yr) = self.ranges();
        let l = chrome.layout(outer, xr, yr, self.aspect_equal, self.legend_margin(outer.w));
        let (t, r) = (&l.t, l.t.rect);
        chrome.grid(out, &l);
        open_clip(out, &format!("{id}-clip"), r);
        // Labels inside the plot area, kept apart: span labels at the top
        // (or the bottom if a reference line crosses the top), each only
        // where its visible part is wide enough.
        let mut placed: Vec<Rect> = Vec::new();
        let line_ys: Vec<f64> =
            self.hlines.iter().map(|h| t.map(0.0, h.0).1).filter(|y| y.is_finite()).collect();
        let crosses = |b: &Rect| line_ys.iter().any(|&y| y >= b.y - 2.0 && y <= b.bottom() + 2.0);
        for s in &self.spans {
            let (a, b) = (t.map(s.x0, 0.0).0, t.map(s.x1, 0.0).0);
            if !(a.is_finite() && b.is_finite()) {
                continue;
            }
            w!(
                out,
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#000000\" fill-opacity=\"0.07\"/>\n",
                Num(a.min(b)),
                Num(r.y),
                Num((b - a).abs()),
                Num(r.h)
            );
            let (lo, hi) = (a.min(b).max(r.x), a.max(b).min(r.right()));
            if s.label.is_empty() || text_width(&s.label, SMALL_FONT) + 4.0 > hi - lo {
                continue;
            }
            let cx = 0.5 * (lo + hi);
            let at = [r.y + 4.0 + 0.8 * SMALL_FONT, r.bottom() - 4.0 - 0.25 * SMALL_FONT]
                .into_iter()
                .map(|y| (y, TextBox::estimate(&s.label, (cx, y), SMALL_FONT, "middle", false, false)))
                .find(|(_, b)| !crosses(b) && !placed.iter().any(|p| touch(p, b)));
            if let Some((y, b)) = at {
                text(out, (cx, y), SMALL_FONT, Anchor::Middle, " fill=\"#555555\"", &s.label);
                placed.push(b);
            }
        }
        for (y, label) in &self.hlines {
            let py = t.map(0.0, *y).1;
            if !py.is_finite() {
                continue;
            }
            line(out, (r.x, py), (r.right(), py), " stroke=\"#555555\" stroke-dasharray=\"4 3\"");
            // Above the line at the left, else at the right, else below.
            let (above, below) = (py - 4.0, py + 4.0 + 0.8 * SMALL_FONT);
            let options = [
                ((r.x + 4.0, above), Anchor::Start, "start"),
                ((r.right() - 4.0, above), Anchor::End, "end"),
                ((r.x + 4.0, below), Anchor::Start, "start"),
                ((r.right() - 4.0, below), Anchor::End, "end"),
            ];
            let fits = |b: &Rect| {
                b.y >= r.y && b.bottom() <= r.bottom() && !crosses(b) && !placed.iter().any(|p| touch(p, b))
            };
            let boxes = options
                .map(|(at, a, name)| (at, a, TextBox::estimate(label, at, SMALL_FONT, name, false, false)));
            if let Some((at, anchor, b)) = boxes.iter().find(|(_, _, b)| fits(b)).or(boxes.first()) {
                text(out, *at, SMALL_FONT, *anchor, " fill=\"#555555\"", label);
                placed.push(*b);
            }
        }
        for (i, s) in self.series.iter().enumerate() {
            draw_series(out, t, s, s.color.unwrap_or(PALETTE[i % PALETTE.len()]));
        }
        out.push_str("</g>\n");
        chrome.frame(out, &l, outer);
        if let Some(size) = self.legend_size() {
            let at = match self.legend_side(outer.w) {
                LegendPlace::Right => (r.right() + 8.0, r.y),
                LegendPlace::Inside => self.free_corner(t, size, &placed),
            };
            self.draw_legend(out, at, size);
        }
    }

    /// The top-left corner of the inside legend of `size`: the corner of
    /// the plot area whose box covers the fewest data points (a label
    /// counts as many), top right first on ties.
    fn free_corner(&self, t: &Transform, (w, h): (f64, f64), placed: &[Rect]) -> (f64, f64) {
        let r = t.rect;
        let (left, right, top, bottom) = (r.x + 6.0, r.right() - w - 6.0, r.y + 6.0, r.bottom() - h - 6.0);
        let corners = [(right, top), (left, top), (right, bottom), (left, bottom)];
        let pixels: Vec<(f64, f64)> = self
            .series
            .iter()
            .flat_map(|s| &s.points)
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .map(|&(x, y)| t.map(x, y))
            .collect();
        let cost = |&(x, y): &(f64, f64)| {
            let b = Rect { x, y, w, h };
            let data = pixels.iter().filter(|&&p| b.contains(p)).count();
            data + 1000 * placed.iter().filter(|p| touch(p, &b)).count()
        };
        corners.iter().fold(corners[0], |best, c| if cost(c) < cost(&best) { *c } else { best })
    }

    fn draw_legend(&self, out: &mut String, at: (f64, f64), size: (f64, f64)) {
        let entries = self.entries();
        draw_legend_frame(out, at, size, entries.len(), |out, k, cy, (a, b)| {
            let (i, s) = &entries[k];
            let color = s.color.unwrap_or(PALETTE[i % PALETTE.len()]);
            match s.style {
                Style::Markers => {
                    w!(
                        out,
                        "<circle cx=\"{}\" cy=\"{}\" r=\"3.5\" fill=\"{color}\"/>\n",
                        Num(0.5 * (a + b)),
                        Num(cy)
                    );
                }
                Style::Dashed => {
                    let attrs = format!(" stroke=\"{color}\" stroke-width=\"2\" stroke-dasharray=\"6 4\"");
                    line(out, (a, cy), (b, cy), &attrs);
                }
                Style::Line | Style::Step => {
                    line(out, (a, cy), (b, cy), &format!(" stroke=\"{color}\" stroke-width=\"2\""));
                }
            }
            text(out, (b + 6.0, cy + 0.35 * TICK_FONT), TICK_FONT, Anchor::Start, "", &s.label);
        });
    }
}

/// Whether two boxes touch (within 1 px).
fn touch(a: &Rect, b: &Rect) -> bool {
    a.x < b.right() + 1.0 && b.x < a.right() + 1.0 && a.y < b.bottom() + 1.0 && b.y < a.bottom() + 1.0
}

/// A fixed range if usable, else the padded data extent, else `(0, 1)`.
fn resolve(fixed: Option<(f64, f64)>, data: Option<(f64, f64)>) -> (f64, f64) {
    match (fixed, data) {
        (Some((a, b)), _) if a.is_finite() && b.is_finite() && a != b => (a.min(b), a.max(b)),
        (Some((a, b)), _) | (None, Some((a, b))) => pad_range(a, b),
        (None, None) => (0.0, 1.0),
    }
}

fn draw_series(out: &mut String, t: &Transform, s: &Series, color: Rgb) {
    if s.style == Style::Markers {
        w!(out, "<g fill=\"{color}\">\n");
        for &(x, y) in s.points.iter().filter(|p| p.0.is_finite() && p.1.is_finite()) {
            let (px, py) = t.map(x, y);
            w!(out, "<circle cx=\"{}\" cy=\"{}\" r=\"3.5\"/>\n", Num(px), Num(py));
        }
        out.push_str("</g>\n");
        return;
    }
    let d = path_data(t, &s.points, s.style == Style::Step);
    if d.is_empty() {
        return;
    }
    let dash = if s.style == Style::Dashed { " stroke-dasharray=\"6 4\"" } else { "" };
    w!(
        out,
        "<path d=\"{d}\" fill=\"none\" stroke=\"{color}\" stroke-width=\"1.5\" stroke-linejoin=\"round\"{dash}/>\n"
    );
}
