//! Heatmaps: colour-map ends at the extreme cells, "n/a" cells, degenerate grids.

use crate::common::{attr, check_svg, elements};
use biped_plot::{Figure, Heatmap, viridis};

/// The fills of the cell rectangles, row by row.
fn cell_fills(svg: &str) -> Vec<String> {
    let start = svg.find("<g class=\"cells\"").expect("cells group");
    let group = &svg[start..start + svg[start..].find("</g>").expect("group end")];
    elements(group, "rect").iter().map(|r| attr(r, "fill").expect("fill").to_string()).collect()
}

#[test]
fn extreme_cells_get_the_colour_map_ends() {
    let map = Heatmap::new("cost <&>", "gain [-]", "speed [m/s]", "cost [J]").data(
        vec![1.0, 2.0, 3.0],
        vec![0.5, 1.0],
        vec![vec![4.0, -2.0, 1.0], vec![0.0, 9.0, 3.0]],
    );
    let svg = Figure::new("").panel(map.clone()).to_svg();
    check_svg(&svg);
    assert!(svg.contains(">cost &lt;&amp;&gt;</text>"));
    let fills = cell_fills(&svg);
    assert_eq!(fills.len(), 6);
    assert_eq!(fills[1], viridis(0.0).to_string(), "min cell");
    assert_eq!(fills[4], viridis(1.0).to_string(), "max cell");
    assert_eq!(fills[1], "#440154");
    assert_eq!(fills[4], "#fde725");
    assert_eq!(fills[3], viridis(2.0 / 11.0).to_string());
    assert!(!svg.contains("n/a"), "no n/a legend without n/a cells");
    assert_eq!(svg, Figure::new("").panel(map).to_svg(), "deterministic");
}

#[test]
fn fixed_z_range_clamps() {
    let map = Heatmap::new("", "x", "y", "z")
        .data(vec![0.0, 1.0], vec![0.0], vec![vec![-5.0, 5.0]])
        .z_range(1.0, 0.0);
    assert_eq!(map.z_extent(), (0.0, 1.0));
    assert_eq!(
        cell_fills(&Figure::new("").panel(map).to_svg()),
        [viridis(0.0).to_string(), viridis(1.0).to_string()]
    );
}

#[test]
fn non_finite_and_missing_cells_are_na() {
    let map = Heatmap::new("", "x", "y", "z").data(
        vec![0.0, 1.0, 2.0],
        vec![0.0, 1.0],
        vec![vec![1.0, f64::NAN, 2.0], vec![f64::INFINITY, 3.0]], // the second row is one short
    );
    assert_eq!(map.cell_color(f64::NAN), None);
    let svg = Figure::new("").panel(map).to_svg();
    check_svg(&svg);
    let fills = cell_fills(&svg);
    assert_eq!(fills.iter().filter(|f| *f == "url(#p0-na)").count(), 3);
    assert_eq!(fills[0], viridis(0.0).to_string());
    assert_eq!(fills[4], viridis(1.0).to_string());
    assert!(svg.contains("<pattern id=\"p0-na\"") && svg.contains(">n/a</text>"));
}

#[test]
fn degenerate_grids_do_not_panic() {
    let cases = [
        Heatmap::new("", "", "", ""),
        Heatmap::new("one", "x", "y", "z").data(vec![3.0], vec![3.0], vec![vec![7.0]]),
        Heatmap::new("flat", "x", "y", "z").data(vec![0.0, 1.0], vec![0.0, 1.0], vec![vec![2.0; 2]; 2]),
        Heatmap::new("all n/a", "x", "y", "z").data(vec![0.0, 1.0], vec![0.0], vec![vec![f64::NAN; 2]]),
        Heatmap::new("no z", "x", "y", "z").data(vec![0.0, 1.0], vec![0.0, 1.0], vec![]),
        Heatmap::new("bad axes", "x", "y", "z").data(
            vec![f64::NAN, 1.0],
            vec![1.0, 1.0],
            vec![vec![1.0, 2.0]; 2],
        ),
    ];
    for map in cases {
        let (lo, hi) = map.z_extent();
        assert!(lo < hi, "{}", map.title);
        let svg = Figure::new("").panel(map).to_svg();
        check_svg(&svg);
    }
}
