//! Figures: the PNG is its SVG drawn by a real SVG renderer in the shipped font, and the
//! labels, legends and markers say what the figure shows.

use crate::common::{self, arg, scratch, succeeds};
use std::path::Path;

/// The figure's SVG, parsed.
fn svg(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Every text of the figure, in order.
fn texts(doc: &roxmltree::Document) -> Vec<String> {
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .collect()
}

fn number(node: roxmltree::Node, attribute: &str) -> f64 {
    node.attribute(attribute)
        .and_then(|v| v.parse().ok())
        .unwrap_or(f64::NAN)
}

fn points(node: roxmltree::Node) -> Vec<(f64, f64)> {
    node.attribute("points")
        .unwrap_or("")
        .split_whitespace()
        .filter_map(|p| p.split_once(','))
        .map(|(x, y)| (x.parse().unwrap(), y.parse().unwrap()))
        .collect()
}

/// What the legend draws beside the entry `label`: the elements lying wholly in the
/// 40 pixels left of its text, at its height, as (tag, stroke or fill colour).
fn legend_sample(doc: &roxmltree::Document, label: &str) -> Vec<(String, String)> {
    let text = doc
        .descendants()
        .find(|n| n.has_tag_name("text") && n.text().unwrap_or("").trim() == label)
        .unwrap_or_else(|| panic!("no legend entry `{label}` in {:?}", texts(doc)));
    let (tx, ty) = (number(text, "x"), number(text, "y"));
    let inside = |(x, y): (f64, f64)| x >= tx - 40.0 && x < tx && y >= ty - 2.0 && y <= ty + 16.0;
    doc.descendants()
        .filter(|n| {
            let at = match n.tag_name().name() {
                "polyline" | "polygon" => points(*n),
                "circle" => vec![(number(*n, "cx"), number(*n, "cy"))],
                _ => return false,
            };
            !at.is_empty() && at.into_iter().all(inside)
        })
        .map(|n| {
            let colour = match n.attribute("fill") {
                Some(fill) if fill != "none" => fill,
                _ => n.attribute("stroke").unwrap_or(""),
            };
            (n.tag_name().name().to_string(), colour.to_string())
        })
        .collect()
}

fn sample(items: &[(&str, &str)]) -> Vec<(String, String)> {
    items
        .iter()
        .map(|(t, c)| (t.to_string(), c.to_string()))
        .collect()
}

#[test]
fn png_figures_are_their_svg_drawn_by_resvg_in_the_shipped_font() {
    let dir = scratch("png-is-svg");
    let (svg_path, png_path) = (dir.join("pz.svg"), dir.join("pz.png"));
    succeeds(&[
        "tf",
        "slosh_vehicle",
        "--input",
        "Mbar",
        "--output",
        "theta",
        "--plot",
        &arg(&svg_path),
        "--plot",
        &arg(&png_path),
    ]);
    let text = svg(&svg_path);
    let doc = roxmltree::Document::parse(&text).expect("XML");
    // Every text names the shipped font first, with a generic fallback.
    let families: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.attribute("font-family").unwrap_or(""))
        .collect();
    assert!(families.len() > 5);
    assert!(
        families.iter().all(|f| *f == "DejaVu Sans, sans-serif"),
        "{families:?}"
    );
    let root = doc.root_element();
    let size = (number(root, "width") as u32, number(root, "height") as u32);
    let png = common::read_png(&png_path);
    assert_eq!((png.width(), png.height()), size);
    // The PNG equals the SVG drawn here by resvg with the shipped font as the only font:
    // no channel of any pixel more than 2 levels (of 255) apart.
    let expected = common::rasterize_svg(&svg_path);
    assert_eq!((expected.width(), expected.height()), size);
    let worst = png
        .pixels()
        .iter()
        .zip(expected.pixels())
        .map(|(a, b)| {
            [
                a.red().abs_diff(b.red()),
                a.green().abs_diff(b.green()),
                a.blue().abs_diff(b.blue()),
            ]
            .into_iter()
            .max()
            .unwrap_or(0)
        })
        .max()
        .unwrap_or(0);
    assert!(worst <= 2, "the PNG differs from its SVG by {worst} levels");
    // And it is not blank: the text and markers are drawn.
    let dark = png.pixels().iter().filter(|p| p.red() < 100).count();
    assert!(dark > 1000, "{dark} dark pixels");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn pole_zero_plots_mark_poles_with_crosses_and_zeros_with_rings_in_the_legend_too() {
    let dir = scratch("pole-zero");
    let path = dir.join("pz.svg");
    succeeds(&[
        "tf",
        "slosh_vehicle",
        "--input",
        "Mbar",
        "--output",
        "theta",
        "--plot",
        &arg(&path),
    ]);
    let text = svg(&path);
    let doc = roxmltree::Document::parse(&text).expect("XML");
    let black = "#000000";
    assert_eq!(
        legend_sample(&doc, "poles (roots of D)"),
        sample(&[("polyline", black), ("polyline", black)]),
        "a pole is a cross"
    );
    assert_eq!(
        legend_sample(&doc, "zeros (roots of N)"),
        sample(&[("circle", black)]),
        "a zero is a ring"
    );
    // Five poles (two crosses each, besides the legend's) and three zeros (rings).
    let rings = doc
        .descendants()
        .filter(|n| n.has_tag_name("circle") && n.attribute("fill") == Some("none"))
        .count();
    assert_eq!(rings, 3 + 1);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn root_locus_legends_draw_lines_as_drawn_and_only_what_is_visible() {
    let dir = scratch("locus-legend");
    let locus = |vary: &str, to: &str, name: &str| {
        let path = dir.join(name);
        succeeds(&[
            "rootlocus",
            "slosh_vehicle",
            "--input",
            "Mbar",
            "--vary",
            vary,
            "--from",
            "0",
            "--to",
            to,
            "--points",
            "241",
            "--plot",
            &arg(&path),
        ]);
        svg(&path)
    };
    let (blue, orange, black) = ("#1F77B4", "#FF7F0E", "#000000");
    // Fig. 6: poles solid (one stroke), zeros dashed (two strokes), the start values marked
    // × and ○, and the crossing labelled to six digits.
    let fig6 = locus("eps", "0.6", "fig6.svg");
    let doc = roxmltree::Document::parse(&fig6).expect("XML");
    assert_eq!(
        legend_sample(&doc, "poles (roots of D)"),
        sample(&[("polyline", blue)])
    );
    assert_eq!(
        legend_sample(&doc, "zeros (roots of N)"),
        sample(&[("polyline", orange), ("polyline", orange)])
    );
    assert_eq!(
        legend_sample(&doc, "poles at ε = 0"),
        sample(&[("polyline", black), ("polyline", black)])
    );
    assert_eq!(
        legend_sample(&doc, "zeros at ε = 0"),
        sample(&[("circle", black)])
    );
    let labels = texts(&doc);
    assert!(labels.contains(&"ε = 0.253807".to_string()), "{labels:?}");
    // Fig. 7: the zeros do not move with β, so no line of zeros is drawn or named.
    let fig7 = locus("beta", "3", "fig7.svg");
    let doc = roxmltree::Document::parse(&fig7).expect("XML");
    let labels = texts(&doc);
    assert!(labels.contains(&"poles (roots of D)".to_string()));
    assert!(
        !labels.contains(&"zeros (roots of N)".to_string()),
        "{labels:?}"
    );
    assert!(labels.contains(&"β = 1.19048".to_string()), "{labels:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn labels_carry_units_as_printed_and_symbols_and_titles_name_what_is_fixed() {
    let dir = scratch("labels");
    // The k̄ continuation: 1/s² on the x axis, rad on the y axis, and the legend clear of
    // both branches.
    let path = dir.join("kbar.svg");
    succeeds(&[
        "continue",
        "slosh_vehicle",
        "--vary",
        "kbar",
        "--from",
        "20",
        "--to",
        "0",
        "--switch",
        "--plot-state",
        "theta",
        "--plot",
        &arg(&path),
    ]);
    let text = svg(&path);
    let doc = roxmltree::Document::parse(&text).expect("XML");
    let labels = texts(&doc);
    assert!(labels.contains(&"k̄ [1/s²]".to_string()), "{labels:?}");
    assert!(labels.contains(&"θ [rad]".to_string()), "{labels:?}");
    assert!(!text.contains("s^2"));
    let legend = doc
        .descendants()
        .rfind(|n| n.has_tag_name("rect") && n.attribute("stroke") == Some("#B4B4B4"))
        .expect("a legend box");
    let (x, y) = (number(legend, "x"), number(legend, "y"));
    let (w, h) = (number(legend, "width"), number(legend, "height"));
    let inside = |&(px, py): &(f64, f64)| px > x && px < x + w && py > y && py < y + h;
    // The branches' points (the legend's own samples, wholly inside it, aside).
    let covered = doc
        .descendants()
        .filter(|n| {
            n.has_tag_name("polyline")
                && matches!(n.attribute("stroke"), Some("#1F77B4" | "#FF7F0E"))
        })
        .map(points)
        .filter(|p| !p.iter().all(inside))
        .flatten()
        .filter(inside)
        .count();
    assert_eq!(
        covered, 0,
        "the legend covers {covered} points of the branches"
    );
    // A time plot of the 4-mode model: φ₁ and φ₂, with their unit.
    let path = dir.join("modes.svg");
    succeeds(&[
        "simulate",
        "slosh_vehicle_4modes",
        "--init",
        "theta=1e-3",
        "--t-end",
        "5",
        "--plot-state",
        "phi1,phi2",
        "--plot",
        &arg(&path),
    ]);
    let labels = texts(&roxmltree::Document::parse(&svg(&path)).expect("XML"));
    assert!(labels.contains(&"φ₁, φ₂ [rad]".to_string()), "{labels:?}");
    assert!(labels.contains(&"φ₁".to_string()), "{labels:?}");
    // A heat map's title names what --set fixed.
    let path = dir.join("map.svg");
    succeeds(&[
        "sweep",
        "slosh_vehicle",
        "--grid",
        "eps=0.1:0.4:4",
        "--grid",
        "beta=0.5:2:4",
        "--set",
        "kbar=15",
        "--plot",
        &arg(&path),
    ]);
    let labels = texts(&roxmltree::Document::parse(&svg(&path)).expect("XML"));
    assert!(
        labels.contains(&"slosh_vehicle (k̄ = 15): stability map".to_string()),
        "{labels:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_marked_point_is_drawn_on_the_boundary_with_a_legend_entry() {
    let dir = scratch("mark");
    let path = dir.join("fig3.svg");
    let args = |mark: &str, path: &str| {
        vec![
            "boundary".to_string(),
            "slosh_vehicle".into(),
            "--vary".into(),
            "eps,beta".into(),
            "--range".into(),
            "beta=0.05:4".into(),
            "--set".into(),
            "kbar=10".into(),
            "--mark".into(),
            mark.into(),
            "--plot".into(),
            path.into(),
        ]
    };
    let run = |a: &[String]| common::slosh(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let o = run(&args("kbar=10,eps=0.253,beta=1.5", &arg(&path)));
    assert!(o.status.success(), "{}", common::stderr(&o));
    let text = svg(&path);
    let doc = roxmltree::Document::parse(&text).expect("XML");
    // The title names what --set fixed.
    assert!(
        texts(&doc).contains(&"slosh_vehicle: stability boundaries (k̄ = 10)".to_string()),
        "{:?}",
        texts(&doc)
    );
    let red = "#C80000";
    assert_eq!(
        legend_sample(&doc, "k̄ = 10, ε = 0.253, β = 1.5"),
        sample(&[("polygon", red)])
    );
    // The marker in the plot lies on the boundary (within 3 pixels of it).
    let diamonds: Vec<Vec<(f64, f64)>> = doc
        .descendants()
        .filter(|n| n.has_tag_name("polygon") && n.attribute("fill") == Some(red))
        .map(points)
        .collect();
    assert_eq!(diamonds.len(), 2, "the marker and its legend sample");
    let centre = |p: &[(f64, f64)]| {
        let n = p.len() as f64;
        (
            p.iter().map(|q| q.0).sum::<f64>() / n,
            p.iter().map(|q| q.1).sum::<f64>() / n,
        )
    };
    let (cx, cy) = centre(&diamonds[0]);
    let curve: Vec<(f64, f64)> = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke") == Some("#1F77B4"))
        .flat_map(points)
        .collect();
    let nearest = curve
        .iter()
        .map(|(x, y)| (x - cx).hypot(y - cy))
        .fold(f64::INFINITY, f64::min);
    assert!(
        nearest <= 3.0,
        "the marker is {nearest} pixels off the curve"
    );
    // Both varied parameters are needed, and --plot.
    common::fails(
        &args("kbar=10,eps=0.253", &arg(&path))
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
        2,
        "--mark needs the values of both varied parameters, eps and beta",
    );
    let mut no_plot = args("eps=0.253,beta=1.5", "");
    no_plot.truncate(no_plot.len() - 2);
    common::fails(
        &no_plot.iter().map(String::as_str).collect::<Vec<_>>(),
        2,
        "give --plot too",
    );
    let _ = std::fs::remove_dir_all(&dir);
}
