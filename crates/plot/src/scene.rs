//! Stick-figure scenes: an overlay strip of frames, or a SMIL animation.

use crate::layout::{
    Chrome, Layout, Rect, TICK_FONT, Transform, draw_legend_frame, extent, legend_size, open_clip, path_data,
};
use crate::svg::{self, Anchor, Num, Rgb, fixed, line, text};
use crate::ticks::pad_range;

/// The most frames [`Scene::animated_svg`] draws; longer scenes are subsampled evenly.
pub const MAX_ANIMATION_FRAMES: usize = 400;

/// Frame spacing used when the frames' times are unusable (non-finite,
/// decreasing, or all equal): 25 frames per second.
const FALLBACK_DT: f64 = 0.04;

/// Colour and width (pixels) of a drawn line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroke {
    /// Line colour.
    pub color: Rgb,
    /// Line width in pixels.
    pub width: f64,
}

impl Stroke {
    /// A stroke of `color`, `width` pixels wide.
    pub fn new(color: Rgb, width: f64) -> Self {
        Stroke { color, width }
    }
}

/// The shape of a [`Marker`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarkerShape {
    /// A filled disc (e.g. a joint or the centre of mass).
    Circle,
    /// A diagonal cross (e.g. the ZMP).
    Cross,
}

/// A point symbol of a [`Frame`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Marker {
    /// The symbol.
    pub shape: MarkerShape,
    /// Its colour.
    pub color: Rgb,
    /// Radius (half the cross's width) in pixels.
    pub size: f64,
}

impl Marker {
    /// A marker of `shape` and `color`, `size` pixels in radius.
    pub fn new(shape: MarkerShape, color: Rgb, size: f64) -> Self {
        Marker { shape, color, size }
    }
}

/// What a [`Scene`] legend entry shows beside its label.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LegendKey {
    /// A link drawn with this stroke (round caps).
    Line(Stroke),
    /// A point symbol.
    Marker(Marker),
    /// A ground interval drawn with this stroke (square ends).
    Interval(Stroke),
    /// No symbol: a note such as "older frames lighter".
    Note,
}

/// What the scene shows at time `t`, in data units (e.g. metres).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Frame {
    /// Time in seconds.
    pub t: f64,
    /// Open polylines (robot links); non-finite points break them.
    pub polylines: Vec<(Vec<(f64, f64)>, Stroke)>,
    /// Point symbols (ZMP, centre of mass).
    pub markers: Vec<((f64, f64), Marker)>,
    /// Horizontal segments `((x0, x1), y, stroke)`, e.g. the support polygon on the ground.
    pub intervals: Vec<((f64, f64), f64, Stroke)>,
}

impl Frame {
    /// An empty frame at time `t`.
    pub fn new(t: f64) -> Self {
        Frame { t, ..Frame::default() }
    }

    /// Adds a polyline.
    pub fn polyline(mut self, points: Vec<(f64, f64)>, stroke: Stroke) -> Self {
        self.polylines.push((points, stroke));
        self
    }

    /// Adds a marker at `at`.
    pub fn marker(mut self, at: (f64, f64), marker: Marker) -> Self {
        self.markers.push((at, marker));
        self
    }

    /// Adds the horizontal segment from `(x.0, y)` to `(x.1, y)`.
    pub fn interval(mut self, x: (f64, f64), y: f64, stroke: Stroke) -> Self {
        self.intervals.push((x, y, stroke));
        self
    }

    fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        let lines = self.polylines.iter().flat_map(|(p, _)| p.iter().copied());
        let marks = self.markers.iter().map(|m| m.0);
        let ints = self.intervals.iter().flat_map(|&((a, b), y, _)| [(a, y), (b, y)]);
        lines.chain(marks).chain(ints).filter(|p| p.0.is_finite() && p.1.is_finite())
    }

    fn draw(&self, out: &mut String, t: &Transform) {
        for &((a, b), y, s) in &self.intervals {
            let (p, q) = (t.map(a, y), t.map(b, y));
            if [p.0, p.1, q.0, q.1].iter().all(|v| v.is_finite()) {
                line(out, p, q, &format!(" stroke=\"{}\" stroke-width=\"{}\"", s.color, Num(s.width)));
            }
        }
        for (pts, s) in &self.polylines {
            let d = path_data(t, pts, false);
            if !d.is_empty() {
                w!(
                    out,
                    "<path d=\"{d}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-linecap=\"round\" \
                     stroke-linejoin=\"round\"/>\n",
                    s.color,
                    Num(s.width)
                );
            }
        }
        for &((x, y), m) in &self.markers {
            draw_marker(out, t.map(x, y), m);
        }
    }
}

/// Draws `m` centred on the pixel `(px, py)` (nothing if it is not finite).
fn draw_marker(out: &mut String, (px, py): (f64, f64), m: Marker) {
    if !(px.is_finite() && py.is_finite()) {
        return;
    }
    let r = m.size;
    match m.shape {
        MarkerShape::Circle => {
            w!(
                out,
                "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{}\"/>\n",
                Num(px),
                Num(py),
                Num(r),
                m.color
            );
        }
        MarkerShape::Cross => w!(
            out,
            "<path d=\"M{} {}L{} {}M{} {}L{} {}\" stroke=\"{}\" stroke-width=\"2\"/>\n",
            Num(px - r),
            Num(py - r),
            Num(px + r),
            Num(py + r),
            Num(px - r),
            Num(py + r),
            Num(px + r),
            Num(py - r),
            m.color
        ),
    }
}

/// One animation slot: which frame, its (effective) time, and when it shows.
struct Slot {
    frame: usize,
    t: f64,
    start: f64,
    end: f64,
}

/// A sequence of frames on equal-aspect axes with a ground line at y = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Title (may be empty).
    pub title: String,
    /// x-axis label, with its unit.
    pub x_label: String,
    /// y-axis label, with its unit.
    pub y_label: String,
    /// The frames, in time order.
    pub frames: Vec<Frame>,
    /// Document size in pixels, `(width, height)`; default 720×320.
    pub size: (f64, f64),
    /// Legend entries `(label, key)`, in order; none: no legend. The legend
    /// is drawn right of the plot area, which is narrowed to make room (never
    /// over the data) unless it would take 45 % of the width or more, in
    /// which case it goes in the plot area's top-right corner.
    pub legend: Vec<(String, LegendKey)>,
}

impl Scene {
    /// An empty 720×320 px scene.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Scene {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            frames: Vec::new(),
            size: (720.0, 320.0),
            legend: Vec::new(),
        }
    }

    /// Appends a legend entry.
    pub fn legend(mut self, label: impl Into<String>, key: LegendKey) -> Self {
        self.legend.push((label.into(), key));
        self
    }

    /// The legend box's size `(w, h)` \[px\], if there is a legend.
    pub fn legend_size(&self) -> Option<(f64, f64)> {
        let labels: Vec<String> = self.legend.iter().map(|e| e.0.clone()).collect();
        legend_size(&labels)
    }

    /// Room kept right of the plot area for the legend \[px\]: its width and
    /// a gap, 0 without a legend or when it goes inside.
    fn legend_margin(&self, outer_w: f64) -> f64 {
        match self.legend_size() {
            Some((w, _)) if w + LEGEND_GAP < 0.45 * outer_w => w + LEGEND_GAP,
            _ => 0.0,
        }
    }

    fn draw_legend(&self, out: &mut String, r: Rect, outside: bool) {
        let Some((w, h)) = self.legend_size() else { return };
        let (x0, y0) = if outside { (r.right() + LEGEND_GAP, r.y) } else { (r.right() - w - 6.0, r.y + 6.0) };
        draw_legend_frame(out, (x0, y0), (w, h), self.legend.len(), |out, k, cy, (a, b)| {
            let (label, key) = &self.legend[k];
            match *key {
                LegendKey::Line(s) => line(
                    out,
                    (a + 2.0, cy),
                    (b - 2.0, cy),
                    &format!(
                        " stroke=\"{}\" stroke-width=\"{}\" stroke-linecap=\"round\"",
                        s.color,
                        Num(s.width)
                    ),
                ),
                LegendKey::Interval(s) => {
                    line(
                        out,
                        (a, cy),
                        (b, cy),
                        &format!(" stroke=\"{}\" stroke-width=\"{}\"", s.color, Num(s.width)),
                    );
                }
                LegendKey::Marker(m) => draw_marker(out, (0.5 * (a + b), cy), m),
                LegendKey::Note => {}
            }
            let x = if *key == LegendKey::Note { a } else { b + 6.0 };
            let attrs = if *key == LegendKey::Note { " fill=\"#555555\"" } else { "" };
            text(out, (x, cy + 0.35 * TICK_FONT), TICK_FONT, Anchor::Start, attrs, label);
        });
    }

    /// Appends a frame.
    pub fn frame(mut self, frame: Frame) -> Self {
        self.frames.push(frame);
        self
    }

    /// Sets the document size (values outside 50..=10000 px are clamped; NaN gives the default).
    pub fn size(mut self, width: f64, height: f64) -> Self {
        self.size = (width, height);
        self
    }

    /// All frames drawn on one equal-aspect axes, older frames lighter (a
    /// classic gait strip); draws every frame, so pass a subsampled scene.
    pub fn overlay_svg(&self) -> String {
        let (mut out, l) = self.begin();
        let n = self.frames.len();
        for (i, f) in self.frames.iter().enumerate() {
            let opacity = if n < 2 { 1.0 } else { 0.2 + 0.8 * i as f64 / (n - 1) as f64 };
            w!(out, "<g opacity=\"{}\">\n", fixed(opacity, 3));
            f.draw(&mut out, &l.t);
            out.push_str("</g>\n");
        }
        self.finish(out, &l)
    }

    /// An animated SVG (SMIL, no script) looping the frames, each shown
    /// from its `t` to the next frame's, the last for the mean frame
    /// interval, all `speed` times faster than real time (non-positive or
    /// non-finite: 1; clamped to 0.001..=1000); a single frame is shown
    /// statically. At most [`MAX_ANIMATION_FRAMES`] are drawn. Each frame is a
    /// `<g>` whose `visibility` is switched by an `<animate>` with discrete
    /// `keyTimes` over [`Scene::duration`], and carries a `t = … s` label.
    /// Viewers without SMIL show the first frame.
    pub fn animated_svg(&self, speed: f64) -> String {
        let (mut out, l) = self.begin();
        let slots = self.timeline(speed);
        let total = slots.last().map_or(0.0, |s| s.end);
        let r = l.t.rect;
        for (k, s) in slots.iter().enumerate() {
            w!(out, "<g visibility=\"{}\">\n", if k == 0 { "visible" } else { "hidden" });
            if slots.len() > 1 {
                let (a, b) = (fixed(s.start / total, 6), fixed(s.end / total, 6));
                let (values, key_times) = if k == 0 {
                    ("visible;hidden", format!("0;{b}"))
                } else if k + 1 == slots.len() {
                    ("hidden;visible", format!("0;{a}"))
                } else {
                    ("hidden;visible;hidden", format!("0;{a};{b}"))
                };
                w!(
                    out,
                    "<animate attributeName=\"visibility\" values=\"{values}\" keyTimes=\"{key_times}\" \
                     dur=\"{}s\" calcMode=\"discrete\" repeatCount=\"indefinite\"/>\n",
                    fixed(total, 6)
                );
            }
            self.frames[s.frame].draw(&mut out, &l.t);
            let label = format!("t = {} s", two_decimals(s.t));
            text(&mut out, (r.x + 6.0, r.y + 6.0 + TICK_FONT), TICK_FONT, Anchor::Start, "", &label);
            out.push_str("</g>\n");
        }
        self.finish(out, &l)
    }

    /// Length in seconds of one loop of [`Scene::animated_svg`] at `speed`:
    /// `(t_last − t_first + mean frame interval) / speed`; 1 s for a single
    /// frame, 0 for none.
    pub fn duration(&self, speed: f64) -> f64 {
        self.timeline(speed).last().map_or(0.0, |s| s.end)
    }

    fn timeline(&self, speed: f64) -> Vec<Slot> {
        let n = self.frames.len();
        if n == 0 {
            return Vec::new();
        }
        let mut speed = if speed.is_finite() && speed > 0.0 { speed.clamp(1e-3, 1e3) } else { 1.0 };
        let mut ts: Vec<f64> = self.frames.iter().map(|f| f.t).collect();
        let usable = ts.iter().all(|t| t.is_finite())
            && ts.windows(2).all(|w| w[1] >= w[0])
            && (ts[n - 1] - ts[0]) / speed >= 1e-3;
        if n > 1 && !usable {
            ts = (0..n).map(|i| i as f64 * FALLBACK_DT).collect();
            speed = 1.0;
        }
        let hold = if n == 1 { 1.0 } else { (ts[n - 1] - ts[0]) / (n - 1) as f64 / speed };
        let m = n.min(MAX_ANIMATION_FRAMES);
        let idx: Vec<usize> = if m == n {
            (0..n).collect()
        } else {
            (0..m).map(|k| (k * (n - 1) + (m - 1) / 2) / (m - 1)).collect()
        };
        let at = |i: usize| (ts[i] - ts[0]) / speed;
        (0..m)
            .map(|k| {
                let i = idx[k];
                let end = idx.get(k + 1).map_or(at(i) + hold, |&j| at(j));
                Slot {
                    frame: i,
                    t: if self.frames[i].t.is_finite() { self.frames[i].t } else { ts[i] },
                    start: at(i),
                    end,
                }
            })
            .collect()
    }

    /// The document head, axes grid, ground and an open clipped group.
    fn begin(&self) -> (String, Layout) {
        let outer = self.outer();
        let pts = || self.frames.iter().flat_map(Frame::points);
        let xr = extent(pts().map(|p| p.0)).map_or((-1.0, 1.0), |(a, b)| pad_range(a, b));
        let yr = extent(pts().map(|p| p.1).chain([0.0])).map_or((0.0, 1.0), |(a, b)| pad_range(a, b));
        let l = self.chrome().layout(outer, xr, yr, true, self.legend_margin(outer.w));
        let mut out = String::new();
        svg::open(&mut out, outer.w, outer.h);
        self.chrome().grid(&mut out, &l);
        let r = l.t.rect;
        open_clip(&mut out, "scene-clip", r);
        let ground = l.t.map(0.0, 0.0).1;
        if ground < r.bottom() {
            w!(
                out,
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#eeeeee\"/>\n",
                Num(r.x),
                Num(ground),
                Num(r.w),
                Num(r.bottom() - ground)
            );
        }
        line(&mut out, (r.x, ground), (r.right(), ground), " stroke=\"#444444\"");
        (out, l)
    }

    fn finish(&self, mut out: String, l: &Layout) -> String {
        out.push_str("</g>\n");
        let outer = self.outer();
        self.chrome().frame(&mut out, l, outer);
        self.draw_legend(&mut out, l.t.rect, self.legend_margin(outer.w) > 0.0);
        out.push_str("</svg>\n");
        out
    }

    /// The whole document's rectangle.
    fn outer(&self) -> Rect {
        let size = |v: f64, default: f64| if v.is_nan() { default } else { v.clamp(50.0, 10_000.0) };
        Rect { x: 0.0, y: 0.0, w: size(self.size.0, 720.0), h: size(self.size.1, 320.0) }
    }

    fn chrome(&self) -> Chrome<'_> {
        Chrome { title: &self.title, x_label: &self.x_label, y_label: &self.y_label }
    }
}

/// Gap between the plot area and an outside legend \[px\].
const LEGEND_GAP: f64 = 10.0;

/// A time with two decimals (`0.50`), never `NaN` or `-0.00`.
fn two_decimals(t: f64) -> String {
    let t = if t.is_finite() { t + 0.0 } else { 0.0 };
    let s = format!("{t:.2}");
    if s == "-0.00" { "0.00".to_string() } else { s }
}
