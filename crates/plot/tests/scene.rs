//! Stick-figure scenes: the overlay strip and the SMIL animation's timing.

use crate::common::{attr, check_svg, elements, num};
use biped_plot::{Frame, MAX_ANIMATION_FRAMES, Marker, MarkerShape, PALETTE, Scene, Stroke};

fn walker(n: usize, dt: f64) -> Scene {
    let link = Stroke::new(PALETTE[0], 2.0);
    let zmp = Marker::new(MarkerShape::Cross, PALETTE[1], 4.0);
    (0..n).fold(Scene::new("Gait <&>", "x [m]", "z [m]"), |s, i| {
        let x = 0.01 * i as f64;
        s.frame(
            Frame::new(dt * i as f64)
                .polyline(vec![(x, 0.0), (x + 0.1, 0.5), (f64::NAN, 0.0), (x + 0.2, 0.0)], link)
                .marker((x + 0.1, 0.0), zmp)
                .marker((x + 0.1, 0.5), Marker::new(MarkerShape::Circle, PALETTE[2], 3.0))
                .interval((x - 0.05, x + 0.05), 0.0, Stroke::new(PALETTE[2], 4.0)),
        )
    })
}

/// Per frame group: `(start, end)` as fractions of the loop, and the loop length.
fn timing(svg: &str) -> (Vec<(f64, f64)>, f64) {
    let anims = elements(svg, "animate");
    let dur = attr(anims[0], "dur").unwrap().strip_suffix('s').unwrap().parse().unwrap();
    let n = anims.len();
    let spans = anims
        .iter()
        .enumerate()
        .map(|(k, a)| {
            assert_eq!(attr(a, "dur").unwrap(), attr(anims[0], "dur").unwrap());
            assert_eq!(attr(a, "repeatCount"), Some("indefinite"));
            assert_eq!(attr(a, "calcMode"), Some("discrete"));
            let keys: Vec<f64> =
                attr(a, "keyTimes").unwrap().split(';').map(|k| k.parse().unwrap()).collect();
            let values = attr(a, "values").unwrap();
            assert!(keys.windows(2).all(|w| w[0] <= w[1]) && keys[0] == 0.0);
            match (k, keys.as_slice()) {
                (0, [_, end]) => {
                    assert_eq!(values, "visible;hidden");
                    (0.0, *end)
                }
                (k, [_, start]) if k + 1 == n => {
                    assert_eq!(values, "hidden;visible");
                    (*start, 1.0)
                }
                (_, [_, start, end]) => {
                    assert_eq!(values, "hidden;visible;hidden");
                    (*start, *end)
                }
                _ => panic!("unexpected keyTimes {keys:?}"),
            }
        })
        .collect();
    (spans, dur)
}

#[test]
fn animation_has_one_group_per_frame_and_timing_adds_up() {
    let scene = walker(30, 0.05);
    for speed in [1.0, 0.5, 4.0] {
        let svg = scene.animated_svg(speed);
        check_svg(&svg);
        assert!(svg.contains(">Gait &lt;&amp;&gt;</text>"));
        assert_eq!(svg.matches("<g visibility=").count(), 30);
        assert_eq!(svg.matches("<g visibility=\"visible\">").count(), 1);
        let (spans, dur) = timing(&svg);
        assert_eq!(spans.len(), 30);
        let expected = 30.0 * 0.05 / speed; // (t_last − t_first + dt) / speed
        assert!((scene.duration(speed) - expected).abs() < 1e-9);
        assert!((dur - expected).abs() < 1e-6, "dur {dur} vs {expected}");
        for w in spans.windows(2) {
            assert_eq!(w[0].1, w[1].0, "frames follow each other without gap or overlap");
        }
        let shown: f64 = spans.iter().map(|(a, b)| (b - a) * dur).sum();
        assert!((shown - expected).abs() < 1e-4, "frames add up to {shown}, not {expected}");
        for (a, b) in &spans {
            assert!(((b - a) * dur - 0.05 / speed).abs() < 1e-4);
        }
    }
    let svg = scene.animated_svg(1.0);
    assert!(svg.contains(">t = 0.00 s</text>") && svg.contains(">t = 1.45 s</text>"));
    assert_eq!(svg, scene.animated_svg(1.0), "deterministic");
    assert_eq!(scene.animated_svg(f64::NAN), scene.animated_svg(-1.0));
}

#[test]
fn long_scenes_are_subsampled() {
    let scene = walker(1000, 0.01);
    let svg = scene.animated_svg(1.0);
    check_svg(&svg);
    assert_eq!(svg.matches("<g visibility=").count(), MAX_ANIMATION_FRAMES);
    assert!(svg.contains(">t = 0.00 s</text>") && svg.contains(">t = 9.99 s</text>"));
    let (spans, dur) = timing(&svg);
    assert!((dur - 10.0).abs() < 1e-6 && (scene.duration(1.0) - 10.0).abs() < 1e-9);
    let shown: f64 = spans.iter().map(|(a, b)| (b - a) * dur).sum();
    assert!((shown - 10.0).abs() < 1e-3);
    assert!(svg.len() < 400_000, "{} bytes", svg.len());
}

#[test]
fn single_empty_and_untimed_scenes() {
    let one = walker(1, 0.1);
    let svg = one.animated_svg(1.0);
    check_svg(&svg);
    assert_eq!(svg.matches("<g visibility=\"visible\">").count(), 1);
    assert!(!svg.contains("<animate"));
    assert_eq!(one.duration(1.0), 1.0);

    let empty = Scene::new("", "", "");
    check_svg(&empty.animated_svg(1.0));
    check_svg(&empty.overlay_svg());
    assert_eq!(empty.duration(1.0), 0.0);

    // Unusable times fall back to 25 frames per second.
    let mut untimed = walker(5, 0.1);
    untimed.frames[2].t = f64::NAN;
    let svg = untimed.animated_svg(1.0);
    check_svg(&svg);
    assert!((untimed.duration(1.0) - 0.2).abs() < 1e-12);
    let mut backwards = walker(5, 0.1);
    backwards.frames.reverse();
    assert!((backwards.duration(3.0) - 0.2).abs() < 1e-12);
    let same = (0..4).fold(Scene::new("", "", ""), |s, _| s.frame(Frame::new(1.0)));
    assert!((same.duration(1.0) - 0.16).abs() < 1e-12);
    check_svg(&same.animated_svg(1.0));
}

#[test]
fn overlay_fades_older_frames_on_equal_axes() {
    let scene = walker(6, 0.1);
    let svg = scene.overlay_svg();
    check_svg(&svg);
    let groups = elements(&svg, "g");
    let opacities: Vec<f64> =
        groups.iter().filter_map(|g| attr(g, "opacity")).map(|o| o.parse().unwrap()).collect();
    assert_eq!(opacities.len(), 6);
    assert!(opacities.windows(2).all(|w| w[0] < w[1]) && opacities[5] == 1.0 && opacities[0] < 0.5);
    // Polylines break at the NaN point: two sub-paths each.
    let paths = elements(&svg, "path");
    assert!(
        paths.iter().filter(|p| attr(p, "fill") == Some("none")).all(|p| attr(p, "d")
            .unwrap()
            .matches('M')
            .count()
            == 2)
    );

    // One scale on both axes: a unit square stays square in pixels.
    let square = Scene::new("", "x [m]", "z [m]").frame(
        Frame::new(0.0)
            .marker((0.0, 0.0), Marker::new(MarkerShape::Circle, PALETTE[0], 2.0))
            .marker((3.0, 0.0), Marker::new(MarkerShape::Circle, PALETTE[0], 2.0))
            .marker((0.0, 1.0), Marker::new(MarkerShape::Circle, PALETTE[0], 2.0)),
    );
    let svg = square.overlay_svg();
    let c = elements(&svg, "circle");
    let dx = num(c[1], "cx") - num(c[0], "cx");
    let dy = num(c[0], "cy") - num(c[2], "cy");
    assert!(dx > 0.0 && dy > 0.0 && (dx / 3.0 - dy).abs() < 0.02, "dx {dx} dy {dy}");
    assert_eq!(num(c[0], "cy"), num(c[1], "cy"));
}

#[test]
fn the_legend_sits_right_of_the_data_and_names_every_key() {
    use biped_plot::{LegendKey, layout_problems, text_boxes};
    let keys = [
        ("leg", LegendKey::Line(Stroke::new(PALETTE[0], 2.0))),
        ("ZMP", LegendKey::Marker(Marker::new(MarkerShape::Cross, PALETTE[1], 4.0))),
        ("support", LegendKey::Interval(Stroke::new(PALETTE[2], 4.0))),
        ("older frames lighter", LegendKey::Note),
    ];
    let plain = walker(6, 0.1).size(900.0, 320.0);
    let scene = keys.iter().fold(plain.clone(), |s, (l, k)| s.legend(*l, *k));
    for svg in [scene.overlay_svg(), scene.animated_svg(1.0)] {
        check_svg(&svg);
        assert!(layout_problems(&svg).is_empty(), "{:?}", layout_problems(&svg));
        let clip = elements(&svg, "rect").into_iter().find(|r| attr(r, "x").is_some()).unwrap();
        let right = num(clip, "x") + num(clip, "width");
        let boxes = text_boxes(&svg);
        for (label, _) in keys {
            let b = boxes.iter().find(|b| b.text == label).unwrap_or_else(|| panic!("{label} drawn"));
            assert!(
                b.rect.x > right,
                "{label} at {:?} is right of the plot area (right edge {right})",
                b.rect
            );
        }
    }
    // The plot area is narrowed by the legend; without one the data get it all.
    let (w, _) = scene.legend_size().unwrap();
    assert!(w > 100.0 && plain.legend_size().is_none());
    let clip_w = |s: &Scene| {
        let svg = s.overlay_svg();
        num(elements(&svg, "rect").into_iter().find(|r| attr(r, "x").is_some()).unwrap(), "width")
    };
    assert!((clip_w(&plain) - clip_w(&scene) - (w + 10.0)).abs() < 0.02);
    // Too narrow a scene keeps its data area and puts the legend inside.
    let narrow = keys.iter().fold(walker(6, 0.1).size(300.0, 320.0), |s, (l, k)| s.legend(*l, *k));
    let svg = narrow.overlay_svg();
    assert!(text_boxes(&svg).iter().any(|b| b.text == "support"));
    assert_eq!(clip_w(&narrow), clip_w(&walker(6, 0.1).size(300.0, 320.0)));
}
