//! Figures as SVG or PNG (plotters, pure Rust): line plots with markers and notes, and heat maps.
//!
//! A command builds a [`Figure`] or a [`HeatMap`] from its results and [`render`]s it into
//! its staged files; the file name's extension chooses the format.

use crate::Failure;
use image::ImageEncoder;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// A line plot: curves (solid, dashed or dotted), labelled markers and free-standing notes.
#[derive(Default)]
pub struct Figure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub curves: Vec<Curve>,
    pub markers: Vec<Marker>,
    /// Text placed at data coordinates, such as the names of stable and unstable regions.
    pub notes: Vec<(f64, f64, String)>,
}

/// One polyline; curves sharing a `colour` index are one family (as the stable and unstable
/// runs of a branch), and only the first labelled one enters the legend.
pub struct Curve {
    pub points: Vec<(f64, f64)>,
    pub line: Line,
    pub colour: usize,
    pub label: Option<String>,
}

/// A labelled point.
pub struct Marker {
    pub at: (f64, f64),
    pub label: String,
    pub shape: Shape,
}

/// How a curve is drawn: on branches, solid where stable, dashed where unstable and dotted
/// where neutral (eigenvalues on the imaginary axis).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Line {
    Solid,
    Dashed,
    Dotted,
}

impl Line {
    /// The line of a run of points of this stability.
    pub fn of(stability: bifurcation::Stability) -> Line {
        match stability {
            bifurcation::Stability::Stable => Line::Solid,
            bifurcation::Stability::Unstable => Line::Dashed,
            bifurcation::Stability::Neutral => Line::Dotted,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// A filled dot (a special point).
    Dot,
    /// An open circle (a start value, as the paper marks ε = 0 on its root loci).
    Ring,
}

/// A map of categories over a rectangular grid of cell centres.
pub struct HeatMap {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Row-major over (y, x): `cells[j * x.len() + i]` is the category index at (x[i], y[j]),
    /// or `None` where nothing could be computed.
    pub cells: Vec<Option<usize>>,
    /// The names of the categories, for the legend.
    pub categories: Vec<String>,
    /// The legend entry for `None` cells.
    pub missing: String,
}

pub enum Plot {
    Lines(Figure),
    Heat(HeatMap),
}

const SIZE: (u32, u32) = (900, 640);
const FONT: &str = "sans-serif";
/// Tableau 10: distinguishable, and readable in grey.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The file formats of figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    Svg,
    Png,
}

/// The format a figure's file name asks for: `.svg` or `.png`, or an error naming it.
pub fn image_format(path: &Path, option: &str) -> Result<ImageFormat, Failure> {
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("svg") => Ok(ImageFormat::Svg),
        Some("png") => Ok(ImageFormat::Png),
        _ => Err(Failure::input(format!(
            "{option} {}: the file name must end in .svg or .png",
            path.display()
        ))
        .at(option)),
    }
}

/// `plot` as the bytes of an SVG or PNG file.
pub fn render(plot: &Plot, format: ImageFormat) -> Result<Vec<u8>, String> {
    register_font();
    match format {
        ImageFormat::Svg => {
            let mut text = String::new();
            draw(
                SVGBackend::with_string(&mut text, SIZE).into_drawing_area(),
                plot,
            )?;
            Ok(text.into_bytes())
        }
        ImageFormat::Png => {
            let (width, height) = SIZE;
            let mut pixels = vec![0u8; width as usize * height as usize * 3];
            draw(
                BitMapBackend::with_buffer(&mut pixels, SIZE).into_drawing_area(),
                plot,
            )?;
            let mut bytes = Vec::new();
            image::codecs::png::PngEncoder::new(&mut bytes)
                .write_image(&pixels, width, height, image::ColorType::Rgb8)
                .map_err(|e| e.to_string())?;
            Ok(bytes)
        }
    }
}

/// Draws `plot` into each staged figure file.
pub fn save_all(
    plot: &Plot,
    files: &mut crate::files::Files,
    staged: &[(crate::files::FileId, ImageFormat)],
) -> Result<(), Failure> {
    for &(id, format) in staged {
        let bytes = render(plot, format).map_err(|e| {
            Failure::runtime(format!("cannot draw {}: {e}", files.target(id).display()))
        })?;
        files.write(id, &bytes)?;
    }
    Ok(())
}

/// The text of a figure must not depend on the fonts of the machine: the project ships one.
fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/DejaVuSans.ttf");
        for style in [FontStyle::Normal, FontStyle::Bold] {
            // The font is part of the binary; it parses or the build's asset is corrupt.
            plotters::style::register_font(FONT, style, bytes)
                .unwrap_or_else(|_| panic!("the shipped font assets/DejaVuSans.ttf is invalid"));
        }
    });
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, plot: &Plot) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    match plot {
        Plot::Lines(figure) => draw_lines(&root, figure),
        Plot::Heat(map) => draw_heat(&root, map),
    }
    .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// A padded range holding every finite value, never empty.
fn span(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return -1.0..1.0;
    }
    let pad = if hi > lo {
        0.04 * (hi - lo)
    } else {
        0.1 * lo.abs().max(1.0)
    };
    lo - pad..hi + pad
}

fn draw_lines<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figure: &Figure,
) -> DrawResult<DB> {
    let all = || {
        figure
            .curves
            .iter()
            .flat_map(|c| c.points.iter().copied())
            .chain(figure.markers.iter().map(|m| m.at))
    };
    let x_range = span(all().map(|p| p.0));
    let y_range = span(all().map(|p| p.1));
    let mut chart = ChartBuilder::on(root)
        .caption(&figure.title, (FONT, 22))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(x_range, y_range)?;
    chart
        .configure_mesh()
        .x_desc(&figure.x_label)
        .y_desc(&figure.y_label)
        .axis_desc_style((FONT, 18))
        .label_style((FONT, 14))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    let mut in_legend = std::collections::HashSet::new();
    for curve in &figure.curves {
        let colour = PALETTE[curve.colour % PALETTE.len()];
        let style = colour.stroke_width(2);
        let points = curve
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite());
        let drawn = match curve.line {
            Line::Dashed => chart.draw_series(DashedLineSeries::new(points, 8, 5, style))?,
            Line::Dotted => chart.draw_series(DashedLineSeries::new(points, 2, 4, style))?,
            Line::Solid => chart.draw_series(LineSeries::new(points, style))?,
        };
        if let Some(label) = &curve.label
            && in_legend.insert(curve.colour)
        {
            drawn
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
        }
    }
    for marker in &figure.markers {
        let style = match marker.shape {
            Shape::Dot => BLACK.filled(),
            Shape::Ring => BLACK.stroke_width(2),
        };
        // The label sits beside its point, not on it.
        let element = EmptyElement::at(marker.at)
            + Circle::new((0, 0), 5, style)
            + Text::new(marker.label.clone(), (7, -18), (FONT, 15).into_font());
        chart.draw_series(std::iter::once(element))?;
    }
    for (x, y, text) in &figure.notes {
        chart.draw_series(std::iter::once(Text::new(
            text.clone(),
            (*x, *y),
            (FONT, 17).into_font().color(&RGBColor(90, 90, 90)),
        )))?;
    }
    if !in_legend.is_empty() {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FONT, 15))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .draw()?;
    }
    Ok(())
}

fn draw_heat<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, map: &HeatMap) -> DrawResult<DB> {
    let half = |v: &[f64], i: usize| {
        if v.len() < 2 {
            0.5
        } else if i + 1 < v.len() {
            0.5 * (v[i + 1] - v[i])
        } else {
            0.5 * (v[i] - v[i - 1])
        }
    };
    let edges = |v: &[f64]| -> std::ops::Range<f64> {
        match (v.first(), v.last()) {
            (Some(&a), Some(&b)) => a - half(v, 0)..b + half(v, v.len() - 1),
            _ => 0.0..1.0,
        }
    };
    let (plot_area, legend) = root.split_horizontally(SIZE.0 - 190);
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(&map.title, (FONT, 22))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(edges(&map.x), edges(&map.y))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&map.x_label)
        .y_desc(&map.y_label)
        .axis_desc_style((FONT, 18))
        .label_style((FONT, 14))
        .draw()?;
    let colour = |cell: Option<usize>| match cell {
        None => RGBColor(200, 200, 200),
        Some(k) => category_colour(k),
    };
    // Runs of equal cells in a row are drawn as one rectangle: a map of a few regions stays
    // a small file.
    let nx = map.x.len();
    for (j, &y) in map.y.iter().enumerate() {
        let row = &map.cells[j * nx..(j + 1) * nx];
        let mut start = 0;
        while start < nx {
            let mut end = start;
            while end + 1 < nx && row[end + 1] == row[start] {
                end += 1;
            }
            let x0 = map.x[start] - half(&map.x, start);
            let x1 = map.x[end] + half(&map.x, end);
            let (y0, y1) = (y - half(&map.y, j), y + half(&map.y, j));
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x0, y0), (x1, y1)],
                colour(row[start]).filled(),
            )))?;
            start = end + 1;
        }
    }
    let present: Vec<Option<usize>> = {
        let mut seen: Vec<Option<usize>> = map.cells.clone();
        seen.sort();
        seen.dedup();
        seen
    };
    for (row, cell) in present.iter().enumerate() {
        let y = 70 + 28 * row as i32;
        let name = match cell {
            None => map.missing.clone(),
            Some(k) => map
                .categories
                .get(*k)
                .cloned()
                .unwrap_or_else(|| k.to_string()),
        };
        legend.draw(&Rectangle::new(
            [(10, y), (30, y + 18)],
            colour(*cell).filled(),
        ))?;
        legend.draw(&Text::new(name, (38, y + 2), (FONT, 15).into_font()))?;
    }
    Ok(())
}

/// Category 0 (stable) green; then warmer for more unstable eigenvalues.
fn category_colour(k: usize) -> RGBColor {
    const RAMP: [RGBColor; 6] = [
        RGBColor(120, 190, 120),
        RGBColor(250, 200, 90),
        RGBColor(240, 130, 60),
        RGBColor(210, 60, 50),
        RGBColor(150, 30, 60),
        RGBColor(90, 20, 70),
    ];
    RAMP[k.min(RAMP.len() - 1)]
}

/// A parameter or state name as the paper writes it: Greek letters by name, `bar` as an
/// overbar, `_dot` as a time derivative (`kbar` → k̄, `theta_dot` → θ̇, `eps` → ε).
pub fn symbol(name: &str) -> String {
    const GREEK: [(&str, &str); 20] = [
        ("alpha", "α"),
        ("beta", "β"),
        ("gamma", "γ"),
        ("delta", "δ"),
        ("epsilon", "ε"),
        ("eps", "ε"),
        ("zeta", "ζ"),
        ("eta", "η"),
        ("theta", "θ"),
        ("kappa", "κ"),
        ("lambda", "λ"),
        ("mu", "μ"),
        ("nu", "ν"),
        ("xi", "ξ"),
        ("rho", "ρ"),
        ("sigma", "σ"),
        ("tau", "τ"),
        ("phi", "φ"),
        ("psi", "ψ"),
        ("omega", "ω"),
    ];
    let (stem, dot) = match name.strip_suffix("_dot") {
        Some(stem) => (stem, true),
        None => (name, false),
    };
    let (stem, bar) = match stem.strip_suffix("bar") {
        Some(s) if !s.is_empty() => (s, true),
        _ => (stem, false),
    };
    let (head, subscript) = match stem.split_once('_') {
        Some((h, s)) => (h, Some(s)),
        None => (stem, None),
    };
    let mut out = GREEK
        .iter()
        .find(|(n, _)| *n == head)
        .map_or(head.to_string(), |(_, g)| g.to_string());
    if bar {
        out.push('\u{304}');
    }
    if dot {
        out.push('\u{307}');
    }
    if let Some(s) = subscript {
        let s = GREEK.iter().find(|(n, _)| *n == s).map_or(s, |(_, g)| g);
        out.push('_');
        out.push_str(s);
    }
    out
}

/// An axis label: the symbol, and the unit in brackets where there is one.
pub fn axis_label(name: &str, unit: &str) -> String {
    if unit.is_empty() {
        symbol(name)
    } else {
        format!("{} [{unit}]", symbol(name))
    }
}

/// The index of the state (of `ny`) whose values range widest over `states`: the one worth
/// drawing when none is named.
pub fn widest_state<'a>(ny: usize, states: impl Iterator<Item = &'a [f64]> + Clone) -> usize {
    let range = |i: usize| {
        let (lo, hi) = states
            .clone()
            .map(|y| y[i])
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        hi - lo
    };
    (0..ny)
        .max_by(|&a, &b| range(a).total_cmp(&range(b)))
        .unwrap_or(0)
}

/// Splits a sequence of points into runs of equal stability, as solid (stable), dashed
/// (unstable) and dotted (neutral) curves; neighbouring runs share their end point so the
/// line is unbroken.
pub fn stability_runs(
    points: &[((f64, f64), bifurcation::Stability)],
    colour: usize,
    label: Option<String>,
) -> Vec<Curve> {
    let mut curves: Vec<Curve> = Vec::new();
    for (k, &(p, stability)) in points.iter().enumerate() {
        let line = Line::of(stability);
        match curves.last_mut() {
            Some(c) if c.line == line => c.points.push(p),
            _ => {
                let mut start = Vec::new();
                if k > 0 {
                    start.push(points[k - 1].0);
                }
                start.push(p);
                curves.push(Curve {
                    points: start,
                    line,
                    colour,
                    label: label.clone(),
                });
            }
        }
    }
    curves
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symbols_follow_the_paper() {
        assert_eq!(symbol("eps"), "ε");
        assert_eq!(symbol("kbar"), "k\u{304}");
        assert_eq!(symbol("Mbar"), "M\u{304}");
        assert_eq!(symbol("theta_dot"), "θ\u{307}");
        assert_eq!(symbol("c_theta"), "c_θ");
        assert_eq!(symbol("bar"), "bar");
        assert_eq!(symbol("z"), "z");
    }

    #[test]
    fn stability_runs_share_their_ends() {
        use bifurcation::Stability::{Neutral, Stable, Unstable};
        let points = [
            ((0.0, 0.0), Stable),
            ((1.0, 0.0), Stable),
            ((2.0, 0.0), Unstable),
            ((3.0, 0.0), Unstable),
            ((4.0, 0.0), Stable),
            ((5.0, 0.0), Neutral),
        ];
        let runs = stability_runs(&points, 0, None);
        let shape: Vec<(Line, usize)> = runs.iter().map(|c| (c.line, c.points.len())).collect();
        assert_eq!(
            shape,
            vec![
                (Line::Solid, 2),
                (Line::Dashed, 3),
                (Line::Solid, 2),
                (Line::Dotted, 2)
            ]
        );
        assert_eq!(runs[1].points[0], (1.0, 0.0));
    }
}
