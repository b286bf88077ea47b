//! PNG export of the figures (feature `png`): each SVG rendered by `resvg`
//! with the DejaVu Sans fonts embedded in the crate (`fonts/`, Bitstream
//! Vera licence, `fonts/LICENSE-DejaVu`) as the `sans-serif` family, so
//! the pixels do not depend on the fonts installed: the same SVG gives
//! the same PNG bytes.

use crate::StudyError;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const REGULAR: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");
const BOLD: &[u8] = include_bytes!("../fonts/DejaVuSans-Bold.ttf");

fn options() -> &'static resvg::usvg::Options<'static> {
    static OPTIONS: OnceLock<resvg::usvg::Options<'static>> = OnceLock::new();
    OPTIONS.get_or_init(|| {
        let mut o = resvg::usvg::Options::default();
        let db = o.fontdb_mut();
        db.load_font_data(REGULAR.to_vec());
        db.load_font_data(BOLD.to_vec());
        db.set_sans_serif_family("DejaVu Sans");
        o.font_family = String::from("DejaVu Sans");
        o
    })
}

/// The PNG bytes of `svg` at one pixel per SVG unit (`path` names the
/// figure in errors). SMIL animations show their first frame.
pub fn svg_to_png(svg: &str, path: &Path) -> Result<Vec<u8>, StudyError> {
    let bad = |what: String| StudyError::Render { path: path.to_owned(), what };
    let tree = resvg::usvg::Tree::from_str(svg, options()).map_err(|e| bad(e.to_string()))?;
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| bad(format!("cannot allocate {}×{} pixels", size.width(), size.height())))?;
    resvg::render(&tree, resvg::tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap.encode_png().map_err(|e| bad(e.to_string()))
}

/// Writes `<name>.png` beside each `.svg` of `files` (atomically, see
/// [`crate::write_atomic`]); returns the PNG files written.
pub fn write_pngs(files: &[PathBuf]) -> Result<Vec<PathBuf>, StudyError> {
    let mut out = Vec::new();
    for f in files.iter().filter(|f| f.extension().is_some_and(|e| e == "svg")) {
        let svg = std::fs::read_to_string(f)
            .map_err(|e| StudyError::Render { path: f.clone(), what: format!("cannot read: {e}") })?;
        let png = f.with_extension("png");
        crate::write_atomic(&png, &svg_to_png(&svg, f)?)?;
        out.push(png);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_plot::{Axes, Figure, Series};

    fn figure() -> String {
        let pts = (0..50).map(|i| (0.1 * f64::from(i), (0.1 * f64::from(i)).sin())).collect();
        let axes = Axes::new("(a) θ̇ panel", "time [s]", "angle [rad]").series(Series::new("sin", pts));
        Figure::new("Determinism").panel(axes).to_svg()
    }

    /// `svg` without its `<text>` elements.
    fn without_texts(svg: &str) -> String {
        svg.lines().filter(|l| !l.contains("<text")).collect::<Vec<_>>().join("\n")
    }

    #[test]
    fn the_same_svg_gives_the_same_png_bytes_twice_and_in_other_threads() {
        let svg = figure();
        let first = svg_to_png(&svg, Path::new("a.svg")).unwrap();
        assert!(first.starts_with(b"\x89PNG\r\n\x1a\n"));
        assert_eq!(first, svg_to_png(&svg, Path::new("b.svg")).unwrap());
        let threads: Vec<_> = (0..2)
            .map(|_| {
                let svg = svg.clone();
                std::thread::spawn(move || svg_to_png(&svg, Path::new("c.svg")).unwrap())
            })
            .collect();
        for t in threads {
            assert!(t.join().unwrap() == first, "a PNG rendered in another thread differs");
        }
        // The texts are drawn (the embedded fonts are found): without them
        // the pixels differ.
        assert!(
            svg.contains("<text") && svg_to_png(&without_texts(&svg), Path::new("d.svg")).unwrap() != first
        );
    }
}
