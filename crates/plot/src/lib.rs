//! SVG figures for the `biped` reports, written by hand with `std` only.
//!
//! The output opens in any browser without plug-ins or installed fonts:
//! text is plain `<text>` in the generic `sans-serif` family (widths are
//! estimated conservatively per character where the layout needs them, and
//! [`text_boxes`] returns the box of every text for layout checks), every
//! coordinate is printed with at most two decimals, and all text is
//! XML-escaped, so the same input always gives byte-identical SVG. The crate
//! does no I/O: callers write the returned `String`.
//!
//! - [`Figure`]: a titled grid of [`Panel`]s, each an [`Axes`] (line,
//!   dashed, step or marker [`Series`]; shaded [`Span`]s; reference lines;
//!   legend; optional equal aspect) or a [`Heatmap`] (viridis, colour bar,
//!   hatched "n/a" cells).
//! - [`Scene`]: stick-figure [`Frame`]s drawn as an overlay strip
//!   ([`Scene::overlay_svg`]) or as a SMIL animation ([`Scene::animated_svg`]).
//!
//! Axes get 1-2-5 ticks ([`nice_ticks`]) over the 5 %-padded data range
//! ([`pad_range`]); non-finite points leave gaps, and empty or constant data
//! get a padded range rather than a panic.
//!
//! ```
//! use biped_plot::{Axes, Figure, Frame, Heatmap, Marker, MarkerShape, PALETTE, Scene, Series, Stroke, Style};
//!
//! let t: Vec<f64> = (0..=50).map(|i| 0.02 * f64::from(i)).collect();
//! let knee = Axes::new("Knee", "time [s]", "angle [rad]")
//!     .series(Series::new("measured", t.iter().map(|&t| (t, t.sin())).collect()))
//!     .series(Series::new("reference", t.iter().map(|&t| (t, 0.9 * t)).collect()).style(Style::Dashed))
//!     .span(0.4, 0.5, "double support")
//!     .hline(0.8, "limit");
//! let map = Heatmap::new("Sweep", "gain [-]", "speed [m/s]", "cost [J]")
//!     .data(vec![1.0, 2.0], vec![0.5, 1.0], vec![vec![3.0, 2.0], vec![f64::NAN, 1.0]]);
//! let svg = Figure::new("Walking").columns(2).panel(knee).panel(map).to_svg();
//! assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
//!
//! let link = Stroke::new(PALETTE[0], 2.0);
//! let zmp = Marker::new(MarkerShape::Cross, PALETTE[1], 4.0);
//! let scene = (0..10).fold(Scene::new("Gait", "x [m]", "z [m]"), |s, i| {
//!     let x = 0.05 * f64::from(i);
//!     s.frame(Frame::new(0.1 * f64::from(i))
//!         .polyline(vec![(x, 0.0), (x + 0.1, 0.5), (x + 0.2, 0.0)], link)
//!         .marker((x + 0.1, 0.0), zmp)
//!         .interval((x - 0.05, x + 0.05), 0.0, Stroke::new(PALETTE[2], 4.0)))
//! });
//! let strip = scene.overlay_svg();
//! let movie = scene.animated_svg(1.0);
//! assert!((scene.duration(1.0) - 1.0).abs() < 1e-12);
//! # let _ = (strip, movie);
//! ```

/// `write!` into a `String`, which cannot fail.
macro_rules! w {
    ($out:expr, $($arg:tt)*) => {{
        use std::fmt::Write as _;
        let _ = write!($out, $($arg)*);
    }};
}

mod axes;
mod figure;
mod heatmap;
mod layout;
mod scene;
mod svg;
mod ticks;

pub use axes::{Axes, LegendPlace, Series, Span, Style};
pub use figure::{Figure, Panel};
pub use heatmap::{Heatmap, viridis};
pub use layout::{Rect, Transform};
pub use scene::{Frame, LegendKey, MAX_ANIMATION_FRAMES, Marker, MarkerShape, Scene, Stroke};
pub use svg::{PALETTE, Rgb, TextBox, canvas_size, layout_problems, text_boxes};
pub use ticks::{Ticks, nice_ticks, pad_range};
