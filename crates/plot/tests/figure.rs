//! Figures of line plots: well-formed, escaped, deterministic SVG; ticks;
//! the data→pixel transform; gaps and degenerate data.

use crate::common::{attr, check_svg, check_xml, elements, num};
use biped_plot::{Axes, Figure, PALETTE, Rgb, Series, Style, nice_ticks, pad_range};

fn close(a: (f64, f64, f64, f64), b: (f64, f64, f64, f64)) -> bool {
    [a.0 - b.0, a.1 - b.1, a.2 - b.2, a.3 - b.3].iter().all(|d| d.abs() < 1e-12)
}

fn sample() -> Figure {
    let t: Vec<f64> = (0..=100).map(|i| 0.01 * f64::from(i)).collect();
    let a = Axes::new("Hip <&> \"torque\"", "time [s]", "torque [N·m]")
        .series(Series::new("left <&>\"'", t.iter().map(|&t| (t, (6.0 * t).sin())).collect()))
        .series(Series::from_xy("right", &t, &t).style(Style::Dashed))
        .series(
            Series::new("command", t.iter().map(|&t| (t, (4.0 * t).floor() / 4.0)).collect())
                .style(Style::Step),
        )
        .series(
            Series::new("samples", vec![(0.1, 0.2), (0.5, 0.7)]).style(Style::Markers).color(Rgb(1, 2, 3)),
        )
        .span(0.2, 0.4, "DS <1>")
        .hline(0.9, "limit & more");
    let b = Axes::new("", "x [m]", "z [m]")
        .series(Series::new("", vec![(0.0, 0.0), (0.3, 0.8)]))
        .aspect_equal(true);
    Figure::new("Report & <figure>").columns(2).panel(a).panel(b)
}

#[test]
fn texts_stay_on_the_canvas_and_apart() {
    let svg = sample().to_svg();
    assert_eq!(biped_plot::layout_problems(&svg), Vec::<String>::new());
    // a span too narrow for its label (or cut by the frame) shows none,
    // and a reference line's label moves off a span label it would cross
    let a = Axes::new("", "t [s]", "y [-]")
        .series(Series::new("y", vec![(0.0, 0.0), (1.0, 1.0)]))
        .span(-0.5, 0.01, "double support")
        .span(0.3, 0.7, "double support")
        .hline(1.0, "upper limit, long label")
        .hline(1.0, "same line, other label")
        .legend(false);
    let svg = Figure::new("").panel(a).to_svg();
    assert_eq!(svg.matches(">double support</text>").count(), 1);
    assert_eq!(biped_plot::layout_problems(&svg), Vec::<String>::new());
}

#[test]
fn well_formed_with_escaped_text() {
    let svg = sample().to_svg();
    check_svg(&svg);
    assert!(svg.contains(">Report &amp; &lt;figure&gt;</text>"));
    assert!(svg.contains(">Hip &lt;&amp;&gt; &quot;torque&quot;</text>"));
    assert!(svg.contains(">left &lt;&amp;&gt;&quot;&apos;</text>"));
    assert!(svg.contains(">DS &lt;1&gt;</text>") && svg.contains(">limit &amp; more</text>"));
    assert!(svg.contains(">torque [N·m]</text>"));
    // Two panels side by side under the title.
    let root = elements(&svg, "svg")[0];
    assert_eq!((num(root, "width"), num(root, "height")), (960.0, 340.0));
    assert_eq!(attr(root, "viewBox"), Some("0 0 960 340"));
}

#[test]
fn deterministic() {
    let (a, b) = (sample().to_svg(), sample().to_svg());
    assert_eq!(a, b);
    assert_eq!(a, sample().clone().to_svg());
}

#[test]
fn styles_and_palette() {
    let svg = sample().to_svg();
    let paths = elements(&svg, "path");
    assert_eq!(attr(paths[0], "stroke"), Some(PALETTE[0].to_string().as_str()));
    assert!(attr(paths[1], "stroke-dasharray").is_some());
    assert_eq!(attr(paths[1], "stroke"), Some(PALETTE[1].to_string().as_str()));
    let step = attr(paths[2], "d").unwrap();
    assert!(step.contains('H') && step.contains('V') && !step.contains('L'));
    assert!(svg.contains("<g fill=\"#010203\">"), "colour override");
    // Legend: one entry per labelled series (the second panel's series has no label).
    assert!(svg.contains(">samples</text>") && svg.contains(">command</text>"));
}

#[test]
fn ticks_are_nice() {
    for (a, b) in
        [(0.0, 1.0), (-0.013, 0.042), (0.0, 3.5), (1e-6, 5e-6), (100.0, 100.0), (-7e8, 3e9), (1.0, 1.0001)]
    {
        let (lo, hi) = pad_range(a, b);
        assert!(lo < hi && lo <= a.min(b) && hi >= a.max(b));
        let t = nice_ticks(lo, hi);
        let n = t.values.len();
        assert!((3..=10).contains(&n), "{n} ticks for ({a}, {b}): {:?}", t.values);
        let mantissa = t.step / 10f64.powf(t.step.log10().floor());
        assert!([1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-9), "step {}", t.step);
        for (v, label) in t.values.iter().zip(&t.labels) {
            assert!((lo..=hi).contains(v), "{v} outside ({lo}, {hi})");
            let k = v / t.step;
            assert!((k - k.round()).abs() < 1e-9, "{v} is not a multiple of {}", t.step);
            let parsed: f64 = label.parse().unwrap_or_else(|_| panic!("label {label:?}"));
            assert!((parsed - v).abs() <= 1e-9 * t.step, "label {label} for {v}");
            assert!(label.len() <= 8, "noisy label {label:?}");
        }
        let mut sorted = t.labels.clone();
        sorted.dedup();
        assert_eq!(sorted.len(), n, "duplicate labels {:?}", t.labels);
    }
    assert!(nice_ticks(0.25, 0.35).labels.contains(&"0.30".to_string()));
    assert!(nice_ticks(-0.1, 1.0).labels.iter().all(|l| l != "0.30000000000000004"));
    assert_eq!(nice_ticks(-0.001, 0.5).labels[0], "0.0");
}

#[test]
fn transform_maps_into_the_plot_area() {
    let axes = Axes::new("t", "x [m]", "y [m]").series(Series::new("", vec![(0.0, 0.0), (10.0, 1.0)]));
    let ((x0, x1), (y0, y1)) = axes.ranges();
    assert!(close((x0, x1, y0, y1), (-0.5, 10.5, -0.05, 1.05)));
    let t = axes.transform(480.0, 300.0);
    let r = t.rect;
    assert!(r.x > 0.0 && r.y > 0.0 && r.right() < 480.0 && r.bottom() < 300.0);
    assert_eq!(t.map(x0, y0), (r.x, r.bottom()));
    let (px, py) = t.map(x1, y1);
    assert!((px - r.right()).abs() < 1e-9 && (py - r.y).abs() < 1e-9);
    let (cx, cy) = t.map(5.0, 0.5);
    assert!((cx - (r.x + 0.5 * r.w)).abs() < 1e-9 && (cy - (r.y + 0.5 * r.h)).abs() < 1e-9);

    // The rendered marker sits at the transform's pixel (a panel at the origin).
    let axes = axes.series(Series::new("", vec![(2.0, 0.25)]).style(Style::Markers));
    let t = axes.transform(480.0, 300.0);
    let svg = Figure::new("").panel(axes).to_svg();
    let dot = elements(&svg, "circle")[0];
    let (px, py) = t.map(2.0, 0.25);
    assert!((num(dot, "cx") - px).abs() <= 0.005 && (num(dot, "cy") - py).abs() <= 0.005);
}

#[test]
fn equal_aspect_has_equal_scales() {
    let axes = Axes::new("", "x [m]", "z [m]")
        .series(Series::new("", vec![(0.0, 0.0), (0.4, 1.0)]))
        .aspect_equal(true);
    let t = axes.transform(480.0, 300.0);
    assert!((t.x_scale() - t.y_scale()).abs() < 1e-9 * t.x_scale());
    let ((x0, x1), (y0, y1)) = axes.ranges();
    assert!(t.x_range.0 <= x0 && t.x_range.1 >= x1 && t.y_range.0 <= y0 + 1e-12 && t.y_range.1 >= y1 - 1e-12);
    let free = axes.clone().aspect_equal(false).transform(480.0, 300.0);
    assert!((free.x_scale() - free.y_scale()).abs() > 1.0);
}

#[test]
fn non_finite_points_make_gaps() {
    let pts = vec![
        (0.0, 0.0),
        (1.0, 1.0),
        (2.0, f64::NAN),
        (3.0, 1.0),
        (f64::INFINITY, 2.0),
        (4.0, 0.0),
        (5.0, 1.0),
    ];
    let axes = Axes::new("", "x", "y")
        .series(Series::new("a", pts.clone()))
        .series(Series::new("b", pts.clone()).style(Style::Step))
        .series(Series::new("c", pts).style(Style::Markers))
        .series(Series::new("all bad", vec![(f64::NAN, 1.0), (2.0, f64::NEG_INFINITY)]))
        .hline(f64::NAN, "nan line")
        .span(f64::NAN, 1.0, "nan span");
    let ((x0, x1), (y0, y1)) = axes.ranges();
    assert!(close((x0, x1, y0, y1), (-0.25, 5.25, -0.05, 1.05)));
    let svg = Figure::new("").panel(axes).to_svg();
    check_svg(&svg);
    let paths = elements(&svg, "path");
    assert_eq!(paths.len(), 2, "the all-non-finite series draws nothing");
    for p in paths {
        assert_eq!(attr(p, "d").unwrap().matches('M').count(), 3, "{p}");
    }
    assert_eq!(elements(&svg, "circle").len(), 5 + 1, "five finite dots and a legend dot");
}

#[test]
fn empty_and_degenerate_data_do_not_panic() {
    let cases = [
        Axes::new("", "", ""),
        Axes::new("empty", "x", "y").series(Series::new("none", vec![])),
        Axes::new("flat", "x", "y").series(Series::new("c", vec![(1.0, 100.0), (2.0, 100.0)])),
        Axes::new("point", "x", "y").series(Series::new("p", vec![(0.0, 0.0)])).aspect_equal(true),
        Axes::new("fixed", "x", "y").x_range(3.0, 3.0).y_range(f64::NAN, 1.0),
        Axes::new("swapped", "x", "y").x_range(1.0, -1.0),
        Axes::new("huge", "x", "y")
            .series(Series::new("h", vec![(-f64::MAX, f64::MAX), (f64::MAX, -f64::MAX)])),
        Axes::new("tiny", "x", "y").series(Series::new("t", vec![(0.0, 1e-300), (1e-300, 2e-300)])),
    ];
    for axes in cases {
        let svg = Figure::new(axes.title.clone()).panel(axes.clone()).to_svg();
        check_svg(&svg);
        let ((x0, x1), (y0, y1)) = axes.ranges();
        assert!(x0 < x1 && y0 < y1, "{}", axes.title);
    }
    assert_eq!(Axes::new("", "", "").x_range(1.0, -1.0).ranges().0, (-1.0, 1.0));
    check_svg(&Figure::new("").to_svg());
    check_svg(&Figure::new("no panels").columns(0).panel_size(f64::NAN, -5.0).to_svg());
}

#[test]
fn checker_rejects_broken_xml() {
    assert!(check_xml("<svg><g></svg>").is_err());
    assert!(check_xml("<svg><text>a < b</text></svg>").is_err());
    assert!(check_xml("<svg><text>a & b</text></svg>").is_err());
    assert!(check_xml("<svg a=\"1\" a=\"2\"/>").is_err());
    assert!(check_xml("<svg a=1/>").is_err());
    assert!(check_xml("<svg/><svg/>").is_err());
    assert!(check_xml("<svg><text x=\"1\">a &lt; b &amp; &#38;</text><g/></svg>").is_ok());
}
