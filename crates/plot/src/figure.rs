//! A titled grid of panels rendered to one SVG document.

use crate::axes::Axes;
use crate::heatmap::Heatmap;
use crate::layout::Rect;
use crate::svg::{self, Anchor, text};

/// One cell of a [`Figure`].
#[derive(Debug, Clone, PartialEq)]
pub enum Panel {
    /// A line plot.
    Axes(Axes),
    /// A heatmap with a colour bar.
    Heatmap(Heatmap),
}

impl From<Axes> for Panel {
    fn from(a: Axes) -> Self {
        Panel::Axes(a)
    }
}

impl From<Heatmap> for Panel {
    fn from(h: Heatmap) -> Self {
        Panel::Heatmap(h)
    }
}

/// Panels laid out row by row on a grid of `columns`, under a title.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Figure title, drawn on top (may be empty).
    pub title: String,
    /// Panels per row (0 counts as 1).
    pub columns: usize,
    /// The panels, filled in row by row.
    pub panels: Vec<Panel>,
    /// Size of each panel in pixels, `(width, height)`; default 480×300.
    pub panel_size: (f64, f64),
}

impl Figure {
    /// An empty one-column figure with 480×300 px panels.
    pub fn new(title: impl Into<String>) -> Self {
        Figure { title: title.into(), columns: 1, panels: Vec::new(), panel_size: (480.0, 300.0) }
    }

    /// Sets the number of panels per row.
    pub fn columns(mut self, columns: usize) -> Self {
        self.columns = columns;
        self
    }

    /// Sets the size of each panel (values outside 50..=10000 px are clamped; NaN gives the default).
    pub fn panel_size(mut self, width: f64, height: f64) -> Self {
        self.panel_size = (width, height);
        self
    }

    /// Appends a panel ([`Axes`] or [`Heatmap`]).
    pub fn panel(mut self, panel: impl Into<Panel>) -> Self {
        self.panels.push(panel.into());
        self
    }

    /// The whole figure as a standalone SVG document; identical figures
    /// give identical text.
    pub fn to_svg(&self) -> String {
        let size = |v: f64, default: f64| if v.is_nan() { default } else { v.clamp(50.0, 10_000.0) };
        let (pw, ph) = (size(self.panel_size.0, 480.0), size(self.panel_size.1, 300.0));
        let columns = self.columns.max(1);
        let rows = self.panels.len().div_ceil(columns);
        let title_h = if self.title.is_empty() { 0.0 } else { 40.0 };
        let (w, h) = (columns as f64 * pw, (title_h + rows as f64 * ph).max(40.0));
        let mut out = String::new();
        svg::open(&mut out, w, h);
        if !self.title.is_empty() {
            let size = crate::layout::fit(&self.title, 20.0, 1.1, w - 8.0);
            text(&mut out, (0.5 * w, 27.0), size, Anchor::Middle, " font-weight=\"bold\"", &self.title);
        }
        for (i, panel) in self.panels.iter().enumerate() {
            let outer =
                Rect { x: (i % columns) as f64 * pw, y: title_h + (i / columns) as f64 * ph, w: pw, h: ph };
            let id = format!("p{i}");
            match panel {
                Panel::Axes(a) => a.render(&mut out, outer, &id),
                Panel::Heatmap(m) => m.render(&mut out, outer, &id),
            }
        }
        out.push_str("</svg>\n");
        out
    }
}
