//! Figures as SVG or PNG (pure Rust): line plots with markers and notes, and heat maps.
//!
//! A command builds a [`Figure`] or a [`HeatMap`] from its results and [`render`]s it into
//! its staged files; the file name's extension chooses the format. plotters draws the SVG;
//! the PNG is that SVG rasterized by resvg, its text shaped in the shipped DejaVu Sans (so
//! combining marks such as the bar of k̄ sit over their letter), never a second drawing.

use crate::Failure;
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
    /// Legend entries for markers: each drawn as its shape, after the curves' entries.
    pub keys: Vec<(Shape, String)>,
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

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// A filled dot (a special point).
    Dot,
    /// An open circle (a zero of a transfer function).
    Ring,
    /// A cross × (a pole, or an eigenvalue).
    Cross,
    /// A filled diamond (a point singled out, such as the paper's example).
    Diamond,
}

/// The element of a shape centred at `at` (data coordinates in a chart, pixels in a
/// legend), in black (the example point in red); a macro, as each shape's type differs.
macro_rules! shape_element {
    (Dot, $at:expr) => {
        EmptyElement::at($at) + Circle::new((0, 0), 5, BLACK.filled())
    };
    (Ring, $at:expr) => {
        EmptyElement::at($at) + Circle::new((0, 0), 5, BLACK.stroke_width(2))
    };
    (Cross, $at:expr) => {
        EmptyElement::at($at)
            + PathElement::new(vec![(-5, -5), (5, 5)], BLACK.stroke_width(2))
            + PathElement::new(vec![(-5, 5), (5, -5)], BLACK.stroke_width(2))
    };
    (Diamond, $at:expr) => {
        EmptyElement::at($at)
            + Polygon::new(
                vec![(0, -7), (7, 0), (0, 7), (-7, 0)],
                RGBColor(200, 0, 0).filled(),
            )
    };
}

/// Calls `$then` with the element of `$shape` at `$at`.
macro_rules! with_shape {
    ($shape:expr, $at:expr, $then:ident) => {
        match $shape {
            Shape::Dot => $then!(shape_element!(Dot, $at)),
            Shape::Ring => $then!(shape_element!(Ring, $at)),
            Shape::Cross => $then!(shape_element!(Cross, $at)),
            Shape::Diamond => $then!(shape_element!(Diamond, $at)),
        }
    };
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

impl Plot {
    /// The same plot with `suffix` after its title (the parameters the run fixed:
    /// [`fixed_text`]).
    pub fn titled(mut self, suffix: &str) -> Plot {
        match &mut self {
            Plot::Lines(f) => f.title.push_str(suffix),
            Plot::Heat(m) => m.title.push_str(suffix),
        }
        self
    }
}

const SIZE: (u32, u32) = (900, 640);
/// The family every text of a figure names: the font the project ships, and a generic
/// fallback for a viewer of the SVG that has neither it nor its metrics.
pub const FONT: &str = "DejaVu Sans, sans-serif";
/// The shipped font (Bitstream Vera licence, `assets/DejaVuSans-LICENSE.txt`).
pub const FONT_DATA: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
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
    register_font()?;
    let mut text = String::new();
    draw(
        SVGBackend::with_string(&mut text, SIZE).into_drawing_area(),
        plot,
    )?;
    match format {
        ImageFormat::Svg => Ok(text.into_bytes()),
        ImageFormat::Png => rasterize(&text),
    }
}

/// An SVG as the bytes of a PNG file of its size, drawn by resvg with the shipped font (the
/// machine's fonts are never consulted).
pub fn rasterize(svg: &str) -> Result<Vec<u8>, String> {
    use resvg::{tiny_skia, usvg};
    static FONTS: std::sync::OnceLock<std::sync::Arc<usvg::fontdb::Database>> =
        std::sync::OnceLock::new();
    let fonts = FONTS.get_or_init(|| {
        let mut fonts = usvg::fontdb::Database::new();
        fonts.load_font_data(FONT_DATA.to_vec());
        fonts.set_sans_serif_family("DejaVu Sans");
        std::sync::Arc::new(fonts)
    });
    let options = usvg::Options {
        font_family: "DejaVu Sans".into(),
        fontdb: fonts.clone(),
        ..Default::default()
    };
    let tree = usvg::Tree::from_str(svg, &options)
        .map_err(|e| format!("the SVG could not be read back for the PNG: {e}"))?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| format!("a {}×{} image is empty", size.width(), size.height()))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap
        .encode_png()
        .map_err(|e| format!("the PNG could not be encoded: {e}"))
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

/// The text of a figure must not depend on the fonts of the machine: the project ships one,
/// and plotters lays the text out with its metrics.
fn register_font() -> Result<(), String> {
    static DONE: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    DONE.get_or_init(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            plotters::style::register_font(FONT, style, FONT_DATA).map_err(|_| {
                "the font built into slosh (crates/cli/assets/DejaVuSans.ttf) is not a valid font"
                    .to_string()
            })?;
        }
        Ok(())
    })
    .clone()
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

/// A tick label as numbers are shown (`--digits`), 0 where the tick is rounding noise next
/// to the axis (a tick at 1e-17 on an axis from −1 to 1), never `-0.0`.
fn tick(value: f64, axis: &std::ops::Range<f64>) -> String {
    crate::numbers::shown_beside(value, 1e3 * (axis.end - axis.start).abs())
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
    let (x_ticks, y_ticks) = (x_range.clone(), y_range.clone());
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
        .x_label_formatter(&|v| tick(*v, &x_ticks))
        .y_label_formatter(&|v| tick(*v, &y_ticks))
        .axis_desc_style((FONT, 18))
        .label_style((FONT, 14))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    // What the legend must not cover: every curve (sampled every few pixels along its
    // segments), marker and note, in pixels.
    let mut occupied: Vec<(i32, i32)> = Vec::new();
    let coord = chart.as_coord_spec().clone();
    let pixel = |p: (f64, f64)| coord.translate(&p);
    let mut in_legend = std::collections::HashSet::new();
    let mut entries: Vec<String> = Vec::new();
    for curve in &figure.curves {
        let colour = PALETTE[curve.colour % PALETTE.len()];
        let style = colour.stroke_width(2);
        let finite: Vec<(f64, f64)> = curve
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect();
        let pixels: Vec<(i32, i32)> = finite.iter().map(|&p| pixel(p)).collect();
        for pair in pixels.windows(2) {
            let ((x0, y0), (x1, y1)) = (pair[0], pair[1]);
            let steps = ((x1 - x0).abs().max((y1 - y0).abs()) / 3).max(1);
            occupied.extend(
                (0..=steps).map(|k| (x0 + (x1 - x0) * k / steps, y0 + (y1 - y0) * k / steps)),
            );
        }
        // A curve whose points all fall on one pixel draws nothing to name.
        let visible = pixels.iter().any(|p| *p != pixels[0]);
        let points = finite.into_iter();
        let drawn = match curve.line {
            Line::Dashed => chart.draw_series(DashedLineSeries::new(points, 8, 5, style))?,
            Line::Dotted => chart.draw_series(DashedLineSeries::new(points, 2, 4, style))?,
            Line::Solid => chart.draw_series(LineSeries::new(points, style))?,
        };
        if let Some(label) = &curve.label
            && visible
            && in_legend.insert(curve.colour)
        {
            entries.push(label.clone());
            // The entry drawn as the line is: solid, dashed (8 pixels on, 5 off) or dotted
            // (2 on, 4 off).
            let dash = move |from: i32, to: i32| PathElement::new(vec![(from, 0), (to, 0)], style);
            let entry = drawn.label(label);
            match curve.line {
                Line::Solid => entry.legend(move |at| EmptyElement::at(at) + dash(0, 24)),
                Line::Dashed => {
                    entry.legend(move |at| EmptyElement::at(at) + dash(0, 8) + dash(13, 21))
                }
                Line::Dotted => entry.legend(move |at| {
                    EmptyElement::at(at) + dash(0, 2) + dash(6, 8) + dash(12, 14) + dash(18, 20)
                }),
            };
        }
    }
    let label_style: TextStyle = (FONT, 15).into_font().into();
    for marker in &figure.markers {
        macro_rules! draw_it {
            ($element:expr) => {
                chart.draw_series(std::iter::once($element)).map(|_| ())
            };
        }
        with_shape!(marker.shape, marker.at, draw_it)?;
        let (x, y) = pixel(marker.at);
        occupied.extend([(x, y), (x - 5, y - 5), (x + 5, y + 5)]);
        if !marker.label.is_empty() {
            // The label sits beside its point, not on it.
            chart.draw_series(std::iter::once(
                EmptyElement::at(marker.at)
                    + Text::new(marker.label.clone(), (7, -18), label_style.clone()),
            ))?;
            let (w, h) = root
                .estimate_text_size(&marker.label, &label_style)
                .unwrap_or((0, 0));
            occupied.extend(text_box((x + 7, y - 18), (w, h)));
        }
    }
    let note_style = (FONT, 17).into_font().color(&RGBColor(90, 90, 90));
    for (x, y, text) in &figure.notes {
        chart.draw_series(std::iter::once(Text::new(
            text.clone(),
            (*x, *y),
            note_style.clone(),
        )))?;
        let (w, h) = root.estimate_text_size(text, &note_style).unwrap_or((0, 0));
        occupied.extend(text_box(pixel((*x, *y)), (w, h)));
    }
    for (shape, label) in &figure.keys {
        let shape = *shape;
        entries.push(label.clone());
        let entry = chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label(label);
        macro_rules! key {
            ($shape:ident) => {
                entry.legend(move |(x, y)| shape_element!($shape, (x + 12, y)))
            };
        }
        match shape {
            Shape::Dot => key!(Dot),
            Shape::Ring => key!(Ring),
            Shape::Cross => key!(Cross),
            Shape::Diamond => key!(Diamond),
        };
    }
    if !entries.is_empty() {
        let corner = legend_corner(root, &chart, &entries, &label_style, &occupied);
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::Coordinate(corner.0, corner.1))
            .label_font(label_style)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .draw()?;
    }
    Ok(())
}

/// Points spread over a text's box (upper left corner `at`, size `(w, h)`), in pixels.
fn text_box((x, y): (i32, i32), (w, h): (u32, u32)) -> Vec<(i32, i32)> {
    let (w, h) = (w as i32, h as i32);
    (0..=w / 4)
        .flat_map(|i| (0..=h / 4).map(move |j| (x + 4 * i, y + 4 * j)))
        .collect()
}

/// The upper left corner (relative to the plotting area) of the legend's box: the corner,
/// or the middle of a side, where it covers the fewest of the `occupied` pixels, upper
/// right when several are as good.
fn legend_corner<DB: DrawingBackend, X: Ranged, Y: Ranged>(
    root: &DrawingArea<DB, Shift>,
    chart: &ChartContext<DB, Cartesian2d<X, Y>>,
    entries: &[String],
    font: &TextStyle,
    occupied: &[(i32, i32)],
) -> (i32, i32) {
    // The size plotters gives the box: the lines, the 30-pixel samples and 10-pixel margins.
    let mut lines = MultiLineText::<(i32, i32), &str>::new((0, 0), font.clone());
    for entry in entries {
        lines.push_line(entry.as_str());
    }
    let (w, h) = lines
        .estimate_dimension()
        .unwrap_or((200, 20 * entries.len() as i32));
    let (w, h) = (w + 30 + 20, h + 20);
    let (x_range, y_range) = chart.plotting_area().get_pixel_range();
    let (area_w, area_h) = (x_range.end - x_range.start, y_range.end - y_range.start);
    let (left, right) = (5, area_w - w - 5);
    let (top, bottom, middle) = (5, area_h - h - 5, (area_h - h) / 2);
    let candidates = [
        (right, top),
        (left, top),
        (right, bottom),
        (left, bottom),
        ((area_w - w) / 2, top),
        ((area_w - w) / 2, bottom),
        (right, middle),
        (left, middle),
    ];
    let _ = root;
    let covered = |&(x, y): &(i32, i32)| {
        let (x, y) = (x + x_range.start, y + y_range.start);
        occupied
            .iter()
            .filter(|(px, py)| *px >= x - 3 && *px <= x + w + 3 && *py >= y - 3 && *py <= y + h + 3)
            .count()
    };
    candidates
        .iter()
        .min_by_key(|c| covered(c))
        .copied()
        .unwrap_or((right, top))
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
    // Greek by name, trailing digits as subscripts (`phi1` → φ₁).
    let letters = |name: &str| {
        let digits = name.len() - name.trim_end_matches(|c: char| c.is_ascii_digit()).len();
        let (word, number) = name.split_at(name.len() - digits);
        let word = if word.is_empty() { number } else { word };
        let mut out = GREEK
            .iter()
            .find(|(n, _)| *n == word)
            .map_or(word.to_string(), |(_, g)| g.to_string());
        if word != number {
            out.extend(number.chars().map(subscript_digit));
        }
        out
    };
    let mut out = letters(head);
    // The marks go on the letter, before its subscript digits.
    let at = out
        .char_indices()
        .find(|(_, c)| ('₀'..='₉').contains(c))
        .map_or(out.len(), |(i, _)| i);
    let mut marks = String::new();
    if bar {
        marks.push('\u{304}');
    }
    if dot {
        marks.push('\u{307}');
    }
    out.insert_str(at, &marks);
    if let Some(s) = subscript {
        out.push('_');
        out.push_str(&letters(s));
    }
    out
}

fn subscript_digit(c: char) -> char {
    char::from_u32('₀' as u32 + c.to_digit(10).unwrap_or(0)).unwrap_or(c)
}

/// A unit as it is printed: integer powers as superscripts (`1/s^2` → 1/s², `m^-1` → m⁻¹;
/// `x^2.5` stays as written, superscripts have no decimal point).
pub fn unit_text(unit: &str) -> String {
    const SUPERSCRIPTS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut out = String::new();
    let mut chars = unit.chars().peekable();
    while let Some(c) = chars.next() {
        let rest: String = chars.clone().collect();
        let exponent = rest.strip_prefix('-').unwrap_or(&rest);
        let digits = exponent.chars().take_while(char::is_ascii_digit).count();
        let integer = digits > 0 && !exponent[digits..].starts_with('.');
        if c != '^' || !integer {
            out.push(c);
            continue;
        }
        if chars.next_if_eq(&'-').is_some() {
            out.push('⁻');
        }
        while let Some(d) = chars.next_if(char::is_ascii_digit) {
            out.push(SUPERSCRIPTS[d.to_digit(10).unwrap_or(0) as usize]);
        }
    }
    out
}

/// An axis label: the symbol, and the unit in brackets where there is one.
pub fn axis_label(name: &str, unit: &str) -> String {
    if unit.is_empty() {
        symbol(name)
    } else {
        format!("{} [{}]", symbol(name), unit_text(unit))
    }
}

/// The unit of a state: its coordinate's, per second for a velocity (`theta_dot` in rad/s);
/// empty where the coordinate is dimensionless and not a velocity.
pub fn state_unit(info: &slosh_model::ModelInfo, state: &str) -> String {
    let (coordinate, velocity) = match state.strip_suffix("_dot") {
        Some(c) => (c, true),
        None => (state, false),
    };
    let unit = info
        .coordinates
        .iter()
        .find(|c| c.name == coordinate)
        .map_or("", |c| c.unit);
    match (unit, velocity) {
        (u, false) => u.to_string(),
        ("", true) => "1/s".into(),
        (u, true) => format!("{u}/s"),
    }
}

/// The axis label of states: `θ [rad]`, or `θ, φ [rad]` when they share a unit, else each
/// with its own (`θ [rad], ż [m/s]`).
pub fn states_label(info: &slosh_model::ModelInfo, states: &[usize]) -> String {
    let names: Vec<&str> = states.iter().map(|&i| info.state_names[i]).collect();
    let units: Vec<String> = names.iter().map(|n| state_unit(info, n)).collect();
    if units.windows(2).all(|w| w[0] == w[1]) {
        let symbols: Vec<String> = names.iter().map(|n| symbol(n)).collect();
        return axis_label_of(&symbols.join(", "), units.first().map_or("", |u| u));
    }
    names
        .iter()
        .zip(&units)
        .map(|(n, u)| axis_label_of(&symbol(n), u))
        .collect::<Vec<_>>()
        .join(", ")
}

fn axis_label_of(symbols: &str, unit: &str) -> String {
    if unit.is_empty() {
        symbols.to_string()
    } else {
        format!("{symbols} [{}]", unit_text(unit))
    }
}

/// The parameters fixed by `--set`, for a title: ` (k̄ = 15, β = 2)`, or nothing.
pub fn fixed_text(info: &slosh_model::ModelInfo, fixed: &[(usize, f64)]) -> String {
    if fixed.is_empty() {
        return String::new();
    }
    let parts: Vec<String> = fixed
        .iter()
        .map(|&(i, v)| {
            format!(
                "{} = {}",
                symbol(info.parameters[i].name),
                crate::numbers::shown(v)
            )
        })
        .collect();
    format!(" ({})", parts.join(", "))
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
    fn ticks_are_shown_as_numbers_with_noise_as_zero() {
        assert_eq!(tick(2e-7, &(-1e-6..1e-6)), "2e-7");
        assert_eq!(tick(-0.0, &(-1.0..1.0)), "0");
        assert_eq!(tick(1e-17, &(-1.0..1.0)), "0");
        assert_eq!(tick(0.30000000000000004, &(0.0..1.0)), "0.3");
        assert_eq!(tick(-2e-7, &(-1e-6..1e-6)), "-2e-7");
    }

    #[test]
    fn symbols_follow_the_paper() {
        assert_eq!(symbol("eps"), "ε");
        assert_eq!(symbol("kbar"), "k\u{304}");
        assert_eq!(symbol("Mbar"), "M\u{304}");
        assert_eq!(symbol("theta_dot"), "θ\u{307}");
        assert_eq!(symbol("c_theta"), "c_θ");
        assert_eq!(symbol("bar"), "bar");
        assert_eq!(symbol("z"), "z");
        assert_eq!(symbol("phi1"), "φ₁");
        assert_eq!(symbol("phi2_dot"), "φ\u{307}₂");
        assert_eq!(symbol("c_phi1"), "c_φ₁");
        assert_eq!(symbol("m0"), "m₀");
    }

    #[test]
    fn units_are_printed_with_superscript_powers() {
        assert_eq!(unit_text("1/s^2"), "1/s²");
        assert_eq!(unit_text("m/s^2"), "m/s²");
        assert_eq!(unit_text("kg m^2"), "kg m²");
        assert_eq!(unit_text("m^-1"), "m⁻¹");
        assert_eq!(unit_text("N m/rad"), "N m/rad");
        assert_eq!(unit_text("x^2.5"), "x^2.5");
        assert_eq!(unit_text("1/(m^2 s^2)"), "1/(m² s²)");
        assert_eq!(unit_text("a^b"), "a^b");
        assert_eq!(axis_label("kbar", "1/s^2"), "k\u{304} [1/s²]");
    }

    #[test]
    fn state_units_follow_their_coordinates() {
        let info = slosh_model::find("slosh_vehicle")
            .expect("the paper's model")
            .info();
        let unit = |s: &str| state_unit(info, s);
        assert_eq!(unit("theta"), "rad");
        assert_eq!(unit("theta_dot"), "rad/s");
        // Lengths in units of l: h_z is dimensionless, its rate per second.
        assert_eq!(unit("z_dot"), "1/s");
        let dimensional = slosh_model::find("slosh_vehicle.dimensional")
            .expect("the dimensional model")
            .info();
        assert_eq!(state_unit(dimensional, "z_dot"), "m/s");
        let index = |s: &str| info.state_index(s).expect("a state");
        assert_eq!(
            states_label(info, &[index("theta"), index("phi")]),
            "θ, φ [rad]"
        );
        assert_eq!(
            states_label(info, &[index("theta"), index("theta_dot")]),
            "θ [rad], θ\u{307} [rad/s]"
        );
    }

    /// The columns holding ink (dark pixels) in a PNG.
    fn inked_columns(png: &[u8]) -> (std::ops::RangeInclusive<u32>, u32) {
        let image = resvg::tiny_skia::Pixmap::decode_png(png).expect("a PNG");
        let (mut columns, mut top) = (None::<(u32, u32)>, u32::MAX);
        for (k, p) in image.pixels().iter().enumerate() {
            if p.red() < 128 {
                let (x, y) = (k as u32 % image.width(), k as u32 / image.width());
                columns = Some(columns.map_or((x, x), |(a, b)| (a.min(x), b.max(x))));
                top = top.min(y);
            }
        }
        let (a, b) = columns.expect("some ink");
        (a..=b, top)
    }

    #[test]
    fn the_png_shapes_combining_marks_over_their_letter() {
        let text = |t: &str| {
            format!(
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"120\" height=\"120\">\
                 <text x=\"20\" y=\"90\" font-family=\"{FONT}\" font-size=\"60\">{t}</text></svg>"
            )
        };
        let (k, k_top) = inked_columns(&rasterize(&text("k")).expect("drawn"));
        let (bar, bar_top) = inked_columns(&rasterize(&text("k\u{304}")).expect("drawn"));
        // The bar lies over the letter: within its advance from the origin at x = 20 (not
        // after it, where a renderer without shaping puts it), no further right than the
        // letter's ink (1 pixel of anti-aliasing aside), and above its top.
        assert!(
            *bar.start() + 1 >= 20 && *bar.end() <= k.end() + 1,
            "k {k:?}, k̄ {bar:?}"
        );
        assert!(
            bar_top < k_top,
            "the bar (top {bar_top}) is not above k (top {k_top})"
        );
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
