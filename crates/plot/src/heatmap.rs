//! Heatmaps of a grid `z[iy][ix]` with a viridis colour bar.

use crate::layout::{Chrome, LABEL_FONT, Rect, TICK_FONT, extent};
use crate::svg::{Anchor, Num, Rgb, fixed, line, max_width, text};
use crate::ticks::{nice_ticks, pad_range};

/// Viridis at eleven evenly spaced stops (matplotlib's values).
const VIRIDIS: [Rgb; 11] = [
    Rgb(0x44, 0x01, 0x54),
    Rgb(0x48, 0x24, 0x75),
    Rgb(0x41, 0x44, 0x87),
    Rgb(0x35, 0x5f, 0x8d),
    Rgb(0x2a, 0x78, 0x8e),
    Rgb(0x21, 0x91, 0x8c),
    Rgb(0x22, 0xa8, 0x84),
    Rgb(0x44, 0xbf, 0x70),
    Rgb(0x7a, 0xd1, 0x51),
    Rgb(0xbd, 0xdf, 0x26),
    Rgb(0xfd, 0xe7, 0x25),
];

/// The viridis colour map at `t` ∈ `0..=1` (clamped; NaN as 0), linearly
/// interpolated between eleven stops: dark purple at 0, yellow at 1.
pub fn viridis(t: f64) -> Rgb {
    let x = if t.is_nan() { 0.0 } else { 10.0 * t.clamp(0.0, 1.0) };
    let i = (x.floor() as usize).min(9);
    VIRIDIS[i].lerp(VIRIDIS[i + 1], x - i as f64)
}

/// A colour-coded grid: cell `(ix, iy)` is centred on `(x[ix], y[iy])` and
/// coloured by `z[iy][ix]`. Missing or non-finite cells are drawn hatched
/// grey and listed as "n/a" under the colour bar.
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    /// Panel title (may be empty).
    pub title: String,
    /// x-axis label, with its unit.
    pub x_label: String,
    /// y-axis label, with its unit.
    pub y_label: String,
    /// Cell centres along x (cell edges halfway between them).
    pub x: Vec<f64>,
    /// Cell centres along y.
    pub y: Vec<f64>,
    /// Values, row `iy` then column `ix`.
    pub z: Vec<Vec<f64>>,
    /// Colour-bar label, with its unit.
    pub z_label: String,
    /// Values mapped to the colour map's ends; `None`: the finite min and max of `z`.
    pub z_range: Option<(f64, f64)>,
    /// Cells `(ix, iy)` crossed out (e.g. runs that fell; say so in the
    /// title).
    pub marks: Vec<(usize, usize)>,
}

impl Heatmap {
    /// An empty heatmap; add the grid with [`Heatmap::data`].
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
        z_label: impl Into<String>,
    ) -> Self {
        Heatmap {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x: Vec::new(),
            y: Vec::new(),
            z: Vec::new(),
            z_label: z_label.into(),
            z_range: None,
            marks: Vec::new(),
        }
    }

    /// Crosses out the cells `cells` (`(ix, iy)`) with a white ×.
    pub fn marks(mut self, cells: Vec<(usize, usize)>) -> Self {
        self.marks = cells;
        self
    }

    /// Sets the cell centres and values (`z[iy][ix]`).
    pub fn data(mut self, x: Vec<f64>, y: Vec<f64>, z: Vec<Vec<f64>>) -> Self {
        (self.x, self.y, self.z) = (x, y, z);
        self
    }

    /// Fixes the values mapped to the colour map's ends.
    pub fn z_range(mut self, lo: f64, hi: f64) -> Self {
        self.z_range = Some((lo, hi));
        self
    }

    /// The values at the colour map's ends: the fixed range if usable, else
    /// the finite extent of `z` (padded if all equal), else `(0, 1)`.
    pub fn z_extent(&self) -> (f64, f64) {
        match self.z_range {
            Some((a, b)) if a.is_finite() && b.is_finite() && a != b => (a.min(b), a.max(b)),
            _ => match extent(self.z.iter().flatten().copied()) {
                Some((lo, hi)) if lo < hi => (lo, hi),
                Some((lo, hi)) => pad_range(lo, hi),
                None => (0.0, 1.0),
            },
        }
    }

    /// The fill of a cell with value `z`; `None` (drawn as "n/a") if not finite.
    pub fn cell_color(&self, z: f64) -> Option<Rgb> {
        let (lo, hi) = self.z_extent();
        z.is_finite().then(|| viridis((z - lo) / (hi - lo)))
    }

    fn value(&self, ix: usize, iy: usize) -> f64 {
        self.z.get(iy).and_then(|row| row.get(ix)).copied().unwrap_or(f64::NAN)
    }

    /// Draws the panel into `outer`; `id` prefixes the element ids.
    pub(crate) fn render(&self, out: &mut String, outer: Rect, id: &str) {
        let (ex, ey) = (edges(&self.x), edges(&self.y));
        let range = |e: &[f64]| extent(e.iter().copied()).map_or((0.0, 1.0), |(a, b)| pad_if_equal(a, b));
        let (zlo, zhi) = self.z_extent();
        let zt = nice_ticks(zlo, zhi);
        let z_tick_w = max_width(&zt.labels, TICK_FONT);
        let z_label_w = if self.z_label.is_empty() { 0.0 } else { 6.0 + LABEL_FONT };
        let (gap, bar_w) = (12.0, 12.0);
        let chrome = Chrome { title: &self.title, x_label: &self.x_label, y_label: &self.y_label };
        let l = chrome.layout(outer, range(&ex), range(&ey), false, gap + bar_w + 6.0 + z_tick_w + z_label_w);
        let (t, r) = (&l.t, l.t.rect);
        let cells = || (0..self.y.len()).flat_map(|iy| (0..self.x.len()).map(move |ix| (ix, iy)));
        let any_na = cells().any(|(ix, iy)| !self.value(ix, iy).is_finite());

        out.push_str("<defs>\n");
        w!(out, "<linearGradient id=\"{id}-cmap\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">");
        for (k, c) in VIRIDIS.iter().enumerate() {
            w!(out, "<stop offset=\"{}\" stop-color=\"{c}\"/>", fixed(k as f64 / 10.0, 2));
        }
        out.push_str("</linearGradient>\n");
        if any_na {
            w!(
                out,
                "<pattern id=\"{id}-na\" width=\"6\" height=\"6\" patternUnits=\"userSpaceOnUse\" \
                 patternTransform=\"rotate(45)\"><rect width=\"6\" height=\"6\" fill=\"#d9d9d9\"/>\
                 <line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"6\" stroke=\"#8c8c8c\" stroke-width=\"2\"/></pattern>\n"
            );
        }
        out.push_str("</defs>\n<g class=\"cells\" shape-rendering=\"crispEdges\">\n");
        for (ix, iy) in cells() {
            let (xa, ya) = t.map(ex[ix], ey[iy]);
            let (xb, yb) = t.map(ex[ix + 1], ey[iy + 1]);
            if ![xa, ya, xb, yb].iter().all(|v| v.is_finite()) {
                continue;
            }
            let fill = match self.cell_color(self.value(ix, iy)) {
                Some(c) => c.to_string(),
                None => format!("url(#{id}-na)"),
            };
            w!(
                out,
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{fill}\"/>\n",
                Num(xa.min(xb)),
                Num(ya.min(yb)),
                Num((xb - xa).abs()),
                Num((yb - ya).abs())
            );
        }
        out.push_str("</g>\n");
        if !self.marks.is_empty() {
            out.push_str("<g class=\"marks\" stroke=\"#ffffff\" stroke-width=\"1.5\" opacity=\"0.9\">\n");
            for &(ix, iy) in &self.marks {
                let (Some(x0), Some(x1), Some(y0), Some(y1)) =
                    (ex.get(ix), ex.get(ix + 1), ey.get(iy), ey.get(iy + 1))
                else {
                    continue;
                };
                let (xa, ya) = t.map(*x0, *y0);
                let (xb, yb) = t.map(*x1, *y1);
                let (cx, cy) = (0.5 * (xa + xb), 0.5 * (ya + yb));
                let d = 0.2 * (xb - xa).abs().min((yb - ya).abs()).min(20.0);
                if !(d.is_finite() && d > 0.0) {
                    continue;
                }
                line(out, (cx - d, cy - d), (cx + d, cy + d), "");
                line(out, (cx - d, cy + d), (cx + d, cy - d), "");
            }
            out.push_str("</g>\n");
        }
        chrome.frame(out, &l, outer);

        // Colour bar, with an "n/a" swatch below it when needed.
        let bx = r.right() + gap;
        let bh = if any_na { r.h - 20.0 } else { r.h };
        w!(
            out,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"url(#{id}-cmap)\" stroke=\"#333333\"/>\n",
            Num(bx),
            Num(r.y),
            Num(bar_w),
            Num(bh)
        );
        for (&v, label) in zt.values.iter().zip(&zt.labels) {
            let py = r.y + bh - (v - zlo) / (zhi - zlo) * bh;
            line(out, (bx + bar_w, py), (bx + bar_w + 4.0, py), " stroke=\"#333333\"");
            text(out, (bx + bar_w + 6.0, py + 0.35 * TICK_FONT), TICK_FONT, Anchor::Start, "", label);
        }
        if any_na {
            w!(
                out,
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"12\" fill=\"url(#{id}-na)\" stroke=\"#333333\"/>\n",
                Num(bx),
                Num(r.bottom() - 12.0),
                Num(bar_w)
            );
            text(out, (bx + bar_w + 6.0, r.bottom() - 2.0), TICK_FONT, Anchor::Start, "", "n/a");
        }
        if !self.z_label.is_empty() {
            let (x, y) = (bx + bar_w + 6.0 + z_tick_w + 6.0 + LABEL_FONT, r.y + 0.5 * bh);
            let rotate = format!(" transform=\"rotate(-90 {} {})\"", Num(x), Num(y));
            text(out, (x, y), LABEL_FONT, Anchor::Middle, &rotate, &self.z_label);
        }
    }
}

fn pad_if_equal(a: f64, b: f64) -> (f64, f64) {
    if a < b { (a, b) } else { pad_range(a, b) }
}

/// Cell edges around the centres `c`: halfway between neighbours, the outer
/// ones half a spacing beyond the end centres (±0.5 for a single centre).
fn edges(c: &[f64]) -> Vec<f64> {
    match c {
        [] => Vec::new(),
        [only] => vec![only - 0.5, only + 0.5],
        [first, second, ..] => {
            let (pen, fin) = (c[c.len() - 2], c[c.len() - 1]);
            let mut e = vec![first - 0.5 * (second - first)];
            e.extend(c.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            e.push(fin + 0.5 * (fin - pen));
            e
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_map_ends() {
        assert_eq!(viridis(0.0), Rgb(0x44, 0x01, 0x54));
        assert_eq!(viridis(1.0), Rgb(0xfd, 0xe7, 0x25));
        assert_eq!(viridis(-3.0), viridis(0.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        assert_eq!(viridis(0.5), VIRIDIS[5]);
    }

    #[test]
    fn marked_cells_are_crossed_out() {
        let h = Heatmap::new("t", "x", "y", "z").data(
            vec![0.0, 1.0],
            vec![0.0, 1.0],
            vec![vec![1.0, 2.0], vec![3.0, 4.0]],
        );
        let plain = crate::Figure::new("f").panel(h.clone()).to_svg();
        let marked = crate::Figure::new("f").panel(h.marks(vec![(1, 0), (0, 1)])).to_svg();
        assert!(!plain.contains("class=\"marks\""));
        let group = marked.split("class=\"marks\"").nth(1).unwrap().split("</g>").next().unwrap();
        assert_eq!(group.matches("<line").count(), 4, "two crosses of two strokes");
    }

    #[test]
    fn cell_edges() {
        assert_eq!(edges(&[]), Vec::<f64>::new());
        assert_eq!(edges(&[2.0]), [1.5, 2.5]);
        assert_eq!(edges(&[0.0, 1.0]), [-0.5, 0.5, 1.5]);
        assert_eq!(edges(&[0.0, 1.0, 3.0]), [-0.5, 0.5, 2.0, 4.0]);
    }
}
