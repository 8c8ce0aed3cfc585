//! # vibrobot-plot
//!
//! Figures as PNG and SVG, text in DejaVu Sans bundled in `assets/` (its licence beside it),
//! so figures come out the same on a machine with no fonts:
//! - [`kinematics`]: the paper's Figs. 5–8, acceleration, speed and displacement against time
//!   in three stacked panels, several runs overlaid (Fig. 6);
//! - [`xy`]: curves and markers against a parameter (speed against frequency);
//! - [`heatmap`]: a value over a 2-D grid, with a colour bar (design maps), optionally a path
//!   drawn over it (an optimiser's);
//! - [`scatter`]: stroboscopic samples against a parameter (bifurcation diagrams);
//! - [`energy`]: a run's energy account: work, stacked losses, stored energy, residual.
//!
//! PNGs are drawn through the `raster` module, which sets text and thick lines itself (plotters
//! mis-spaces glyphs and lets spikes in thick lines shoot past the data). A time series
//! denser than the pixel columns (a long run) is drawn as its solid band by the `envelope` module. Legends
//! sit in a band of their own above the axes, so they never cover data; tick labels carry
//! only the decimals their spacing needs.

#![warn(missing_docs)]

mod energy;
mod envelope;
mod heatmap;
mod kinematics;
mod marker;
mod raster;
mod scatter;
mod smooth;
mod xy;

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{register_font, FontStyle};
use thiserror::Error;

pub use energy::{energy, Account};
pub use heatmap::{heatmap, heatmap_with_curves, heatmap_with_path, Map, Overlay};
pub use kinematics::{kinematics, Series};
pub use marker::Marker;
pub use scatter::{scatter, Panel};
pub use xy::{stacked_xy, xy, Axes, Curve, Scale, Style};

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();

/// A figure could not be drawn or written.
#[derive(Debug, Error)]
#[error("cannot draw figure {path}: {message}")]
pub struct PlotError {
    /// The figure's file (or its stem) that was being written.
    pub path: PathBuf,
    /// What went wrong.
    pub message: String,
}

/// Line colours, chosen to stay apart in print and for colour-blind readers (Okabe–Ito), then
/// two of ColorBrewer's Dark2 for a seventh and eighth series (a continuation's cascade).
pub(crate) const COLOURS: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(117, 112, 179),
    RGBColor(166, 118, 29),
];

/// Grid lines at labelled ticks, and the finer ones between them.
pub(crate) const GRID_MAJOR: RGBColor = RGBColor(215, 215, 215);
pub(crate) const GRID_MINOR: RGBColor = RGBColor(244, 244, 244);
/// Fine grid lines between two labelled ticks, at most.
pub(crate) const MINOR_LINES: usize = 4;

/// Registers the bundled font as `sans-serif` (once per process).
pub(crate) fn register() -> Result<(), String> {
    REGISTERED
        .get_or_init(|| {
            register_font("sans-serif", FontStyle::Normal, FONT)
                .map_err(|_| "bundled font rejected".to_string())
        })
        .clone()
}

/// A figure that can draw itself on any backend.
pub(crate) trait Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// Maps a plotters drawing error to its message.
pub(crate) fn msg<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}

/// Writes `STEM.png` and `STEM.svg` of `fig` (size in pixels).
pub(crate) fn both(stem: &Path, size: (u32, u32), fig: &impl Figure) -> Result<Vec<PathBuf>, PlotError> {
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let fail = |path: &Path, message: String| PlotError { path: path.to_path_buf(), message };
    register().map_err(|m| fail(&png, m))?;
    {
        let root = raster::Raster(BitMapBackend::new(&png, size)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&png, msg(e)))?;
        fig.draw(&root).map_err(|m| fail(&png, m))?;
        root.present().map_err(|e| fail(&png, msg(e)))?;
    }
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&svg, msg(e)))?;
        fig.draw(&root).map_err(|m| fail(&svg, m))?;
        root.present().map_err(|e| fail(&svg, msg(e)))?;
    }
    Ok(vec![png, svg])
}

/// Draws `title` centred at the top of `root` and returns the area below it: in 24 px, or
/// smaller down to 14 px where a long title would be wider than the figure (never clipped).
pub(crate) fn titled<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>, String> {
    let width = root.dim_in_pixel().0 as i64 - 24;
    let mut size = 24;
    while size > 14 {
        let (w, _) =
            root.estimate_text_size(title, &("sans-serif", size).into_text_style(root)).map_err(msg)?;
        if i64::from(w) <= width {
            break;
        }
        size -= 1;
    }
    root.titled(title, ("sans-serif", size)).map_err(msg)
}

/// Data range with a 5 % margin (and a non-empty span for constant data).
pub(crate) fn padded(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let span = (hi - lo).max(1e-12 * lo.abs().max(1.0));
    (lo - 0.05 * span)..(hi + 0.05 * span)
}

/// A tick label of `v` on an axis spanning `span`: the decimals the tick spacing needs and
/// no more (plotters' default prints `2.0`, `0.0` and keeps float noise), and `0`, never
/// `-0`, at zero.
pub(crate) fn tick(v: f64, span: f64) -> String {
    // Labelled ticks are 1, 2 or 5 times a power of ten apart, a few dozen at most over the
    // span: three digits below the span's leading digit show every one of them exactly.
    let lead = span.abs().log10().floor();
    if !(-3.0..7.0).contains(&lead) {
        // A tiny or huge span (residuals of 1e-12, energies of 1e9): in powers of ten, with
        // the mantissa digits the spacing needs, so that the labels fit the margin.
        if v.abs() <= 1e-6 * span.abs() {
            return "0".into();
        }
        let digits = (v.abs().log10().floor() - (lead - 3.0)).clamp(0.0, 15.0) as usize;
        let s = format!("{v:.digits$e}");
        let (mantissa, exponent) = s.split_once('e').expect("an e-format number has an exponent");
        let mantissa = if mantissa.contains('.') {
            mantissa.trim_end_matches('0').trim_end_matches('.')
        } else {
            mantissa
        };
        return format!("{mantissa}e{exponent}");
    }
    let decimals = (3.0 - lead).clamp(0.0, 15.0) as usize;
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { &s };
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

/// One entry of a legend: how its series is drawn.
pub(crate) struct Entry<'a> {
    pub label: &'a str,
    pub style: Style,
    pub colour: RGBAColor,
}

/// Height of a legend band, pixels.
pub(crate) const LEGEND_BAND: u32 = 30;

/// Sample, gap after it and space between entries of a legend, pixels.
const LEGEND_SAMPLE: i32 = 26;
const LEGEND_GAP: i32 = 6;
const LEGEND_SPACE: i32 = 28;

fn legend_font() -> TextStyle<'static> {
    ("sans-serif", 15).into_font().color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center))
}

/// The legend's entries in rows that fit `width` pixels: the index ranges of the rows, and
/// each entry's width.
fn legend_rows<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    width: i32,
) -> Result<(Vec<std::ops::Range<usize>>, Vec<i32>), String> {
    let font = legend_font();
    let widths: Vec<i32> = entries
        .iter()
        .map(|e| area.estimate_text_size(e.label, &font).map(|(w, _)| LEGEND_SAMPLE + LEGEND_GAP + w as i32))
        .collect::<Result<_, _>>()
        .map_err(msg)?;
    let mut rows = Vec::new();
    rows.push(0..0);
    let mut used = 0;
    for (i, w) in widths.iter().enumerate() {
        let row = rows.last_mut().expect("a row");
        if row.start < row.end && used + LEGEND_SPACE + w > width {
            rows.push(i..i + 1);
            used = *w;
        } else {
            used += if row.start == row.end { *w } else { LEGEND_SPACE + w };
            row.end = i + 1;
        }
    }
    Ok((rows, widths))
}

/// The height of the strip the legend of `entries` needs across `area`: [`LEGEND_BAND`] per
/// row, as many rows as its entries need to fit the width.
pub(crate) fn legend_height<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
) -> Result<u32, String> {
    let width = area.dim_in_pixel().0 as i32 - 2 * LEGEND_SPACE;
    Ok(LEGEND_BAND * legend_rows(area, entries, width)?.0.len() as u32)
}

/// Draws `entries` in centred rows across `band` (a strip above the axes, so the legend covers
/// no data; as many rows as fit its height, see [`legend_height`]), each with a sample of its
/// line, dashes or marker.
pub(crate) fn legend<DB: DrawingBackend>(
    band: &DrawingArea<DB, Shift>,
    entries: &[Entry],
) -> Result<(), String> {
    let font = legend_font();
    let (w, h) = band.dim_in_pixel();
    let (rows, widths) = legend_rows(band, entries, w as i32 - 2 * LEGEND_SPACE)?;
    let row_height = h as i32 / rows.len().max(1) as i32;
    for (r, row) in rows.iter().enumerate() {
        let total = widths[row.clone()].iter().sum::<i32>() + LEGEND_SPACE * (row.len() as i32 - 1).max(0);
        let (mut x, y) = ((w as i32 - total) / 2, row_height * r as i32 + row_height / 2);
        for (e, width) in entries[row.clone()].iter().zip(&widths[row.clone()]) {
            let c = e.colour;
            let centre = (x + LEGEND_SAMPLE / 2, y);
            match e.style {
                Style::Line => band
                    .draw(&PathElement::new(vec![(x, y), (x + LEGEND_SAMPLE, y)], c.stroke_width(3)))
                    .map_err(msg)?,
                Style::Reference | Style::Dashed => band
                    .draw(&PathElement::new(vec![(x, y), (x + 10, y)], c.stroke_width(2)))
                    .and(band.draw(&PathElement::new(
                        vec![(x + 16, y), (x + LEGEND_SAMPLE, y)],
                        c.stroke_width(2),
                    )))
                    .map_err(msg)?,
                Style::Markers => marker::draw(band, Marker::Circle, centre, c)?,
                Style::Underlay => band.draw(&Circle::new(centre, 2, c.filled())).map_err(msg)?,
                Style::Shape(m) | Style::Mark(m) => marker::draw(band, m, centre, c)?,
                Style::Reported => marker::draw(band, Marker::OpenDiamond, centre, c)?,
            }
            band.draw_text(e.label, &font, (x + LEGEND_SAMPLE + LEGEND_GAP, y)).map_err(msg)?;
            x += width + LEGEND_SPACE;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Dark pixels in the top `rows` rows of a PNG (the title band, above all axes).
    fn ink(png: &Path, rows: u32) -> usize {
        let img = image::open(png).unwrap().to_luma8();
        (0..img.width())
            .flat_map(|x| (0..rows).map(move |y| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y)[0] < 128)
            .count()
    }

    fn check(files: &[PathBuf], title: &str, label: &str) {
        assert_eq!(&std::fs::read(&files[0]).unwrap()[1..4], b"PNG");
        let svg = std::fs::read_to_string(&files[1]).unwrap();
        assert!(svg.contains(title) && svg.contains(label), "svg text");
        // Text was rasterised with the bundled font: the title band has ink.
        assert!(ink(&files[0], 30) > 200, "title band is blank");
    }

    #[test]
    fn tick_labels_carry_no_needless_decimals() {
        assert_eq!(tick(2.0, 10.0), "2");
        assert_eq!(tick(0.1 + 0.2, 1.0), "0.3");
        assert_eq!(tick(-1e-17, 0.2), "0");
        assert_eq!(tick(0.025, 0.1), "0.025");
        assert_eq!(tick(-150.0, 400.0), "-150");
        assert_eq!(tick(0.0005, 0.006), "0.0005");
        // Residuals of 1e-12 and energies of 1e9: powers of ten, the digits the spacing needs.
        assert_eq!(tick(4e-12, 1.6e-11), "4e-12");
        assert_eq!(tick(-2.5e-12, 1.6e-11), "-2.5e-12");
        assert_eq!(tick(1e-27, 1.6e-11), "0");
        assert_eq!(tick(0.0, 1.6e-11), "0");
        assert_eq!(tick(1.25e-4, 4e-4), "1.25e-4");
        assert_eq!(tick(3.5e9, 2e9), "3.5e9");
    }

    /// RGB pixels of a PNG.
    fn pixels(png: &Path) -> image::RgbImage {
        image::open(png).unwrap().to_rgb8()
    }

    /// Two runs overlaid: the legend is in the band under the title, above every panel, and
    /// no tick label ends in a needless ".0".
    #[test]
    fn kinematics_legend_stays_off_the_axes() {
        let dir = tempfile::tempdir().unwrap();
        let t: Vec<f64> = (0..400).map(|k| k as f64 * 0.0025).collect();
        let v: Vec<f64> =
            t.iter().map(|t| 0.05 * (1.0 + (12.0 * t).sin()) * (1.0 - (-10.0 * t).exp())).collect();
        let x: Vec<f64> = t.iter().map(|t| 0.05 * t).collect();
        let draw = |stem: &str, labels: [&str; 2]| {
            let s = |label: &str| Series { label: label.into(), t: &t, a: &v, v: &v, x: &x };
            kinematics(&dir.path().join(stem), "Legend", &[s(labels[0]), s(labels[1])]).unwrap()
        };
        let (with, without) = (draw("with", ["run one", "run two"]), draw("without", ["", ""]));
        let (a, b) = (pixels(&with[0]), pixels(&without[0]));
        let lowest =
            a.enumerate_pixels().filter(|(x, y, p)| b.get_pixel(*x, *y) != *p).map(|(_, y, _)| y).max();
        assert!(lowest.is_some_and(|y| y < 75), "legend text reaches row {lowest:?}, into the first panel");
        let svg = std::fs::read_to_string(&with[1]).unwrap();
        assert!(!svg.contains(".0</text>"), "a tick label ends in .0");
    }

    /// A marker series shows a marker in its legend, not a line.
    #[test]
    fn marker_legend_is_a_marker() {
        let dir = tempfile::tempdir().unwrap();
        let x = [3.0, 6.0, 9.0];
        let y = [0.014, 0.056, 0.126];
        let curves = [Curve { label: "paper".into(), x: &x, y: &y, style: Style::Markers }];
        let files = xy(&dir.path().join("m"), "Markers", "f, Hz", "x, m", &curves, Scale::default()).unwrap();
        let img = pixels(&files[0]);
        let colour = image::Rgb([COLOURS[0].0, COLOURS[0].1, COLOURS[0].2]);
        let longest = (0..img.height())
            .map(|y| {
                let row = (0..img.width()).map(|x| *img.get_pixel(x, y) == colour);
                row.fold((0, 0), |(run, best), c| if c { (run + 1, best.max(run + 1)) } else { (0, best) }).1
            })
            .max()
            .unwrap();
        assert!(longest <= 10, "a {longest}-px line of the series colour: the legend draws a line");
    }

    /// A title longer than the figure is wide is set smaller, not clipped: the title band's
    /// outermost columns stay white; series of the same label share a colour across panels; a
    /// reference is drawn over dense markers.
    #[test]
    fn long_titles_fit_and_labels_keep_their_colour() {
        let dir = tempfile::tempdir().unwrap();
        let x: Vec<f64> = (0..400).map(|i| i as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| 0.5 * v).collect();
        let title =
            "A title as long as a scenario's, its duration, its file name and what it stands beside, \
                     with more words than fit into eleven hundred pixels";
        let top = [
            Curve { label: "model".into(), x: &x, y: &y, style: Style::Markers },
            Curve { label: "closed form".into(), x: &x, y: &y, style: Style::Reference },
        ];
        let bottom = [Curve { label: "model".into(), x: &x, y: &y, style: Style::Markers }];
        let panels = [Axes { y_label: "a", curves: &top }, Axes { y_label: "b", curves: &bottom }];
        let files = stacked_xy(&dir.path().join("t"), title, "x", &panels, Scale::default()).unwrap();
        let img = pixels(&files[0]);
        let inked = |x: u32| (0..30).any(|y| img.get_pixel(x, y).0.iter().any(|c| *c < 128));
        let w = img.width();
        assert!(!(0..4).chain(w - 4..w).any(inked), "the title is clipped");
        // Both panels draw "model" in the first colour; the bottom panel has no second colour.
        let count = |c: RGBColor, rows: std::ops::Range<u32>| {
            rows.flat_map(|y| (0..w).map(move |x| (x, y)))
                .filter(|&(x, y)| img.get_pixel(x, y).0 == [c.0, c.1, c.2])
                .count()
        };
        let h = img.height();
        assert!(count(COLOURS[0], h / 2..h) > 100, "the bottom panel's model is in the first colour");
        assert_eq!(count(COLOURS[1], 0..h), 0, "no second colour for the same label");
        // The dashed reference lies on the markers and is drawn over them: its grey shows.
        let dark = (0..w).flat_map(|x| (0..h / 2).map(move |y| (x, y))).filter(|&(x, y)| {
            let p = img.get_pixel(x, y).0;
            p[0] < 100 && p[1] < 100 && p[2] < 100
        });
        assert!(dark.count() > 500, "the reference is hidden under the markers");
    }

    /// A long run as `vibrobot run` hands it over: per time interval the minimum and maximum
    /// of an oscillation between -1 and 1, as steps (each point held until the next), 2000
    /// intervals over 5000 s.
    fn decimated_run() -> (Vec<f64>, Vec<f64>) {
        let (mut t, mut y) = (Vec::new(), Vec::new());
        for k in 0..4000 {
            let (tk, yk) = (1.25 * k as f64 + 0.4, if k % 2 == 0 { -1.0 } else { 1.0 });
            if let Some(&prev) = y.last() {
                t.push(tk);
                y.push(prev);
            }
            t.push(tk);
            y.push(yk);
        }
        (t, y)
    }

    /// Per pixel column of `rows` of a PNG: the first and last row in colour `c`, and how
    /// many rows between them are not (columns without the colour are left out).
    fn columns(
        img: &image::RgbImage,
        rows: std::ops::Range<u32>,
        c: RGBColor,
    ) -> Vec<(u32, u32, u32, usize)> {
        let colour = image::Rgb([c.0, c.1, c.2]);
        (0..img.width())
            .filter_map(|x| {
                let hit: Vec<u32> = rows.clone().filter(|&y| *img.get_pixel(x, y) == colour).collect();
                let (&top, &bottom) = (hit.first()?, hit.last()?);
                Some((x, top, bottom, (bottom - top + 1) as usize - hit.len()))
            })
            .collect()
    }

    /// A dense series reads as a solid band: in every pixel column it reaches both extremes of
    /// the data, with no white gap inside and no notch in its edges.
    #[test]
    fn a_dense_series_is_a_solid_band() {
        let dir = tempfile::tempdir().unwrap();
        let (t, y) = decimated_run();
        let x: Vec<f64> = t.iter().map(|t| 0.09 * t).collect();
        // Labelled as `vibrobot run` labels a single run, by its title: no legend band.
        let s = Series { label: "Long run".into(), t: &t, a: &y, v: &y, x: &x };
        let files = kinematics(&dir.path().join("long"), "Long run", &[s]).unwrap();
        let img = pixels(&files[0]);
        // The acceleration panel: the top third, below the title.
        let cols = columns(&img, 0..img.height() / 3, COLOURS[0]);
        assert!(cols.len() > 900, "the band spans {} columns", cols.len());
        let (top, bottom) =
            (cols.iter().map(|c| c.1).min().unwrap(), cols.iter().map(|c| c.2).max().unwrap());
        // The band's first and last columns may round either way; every column between
        // holds the band whole.
        for &(x, t, b, gaps) in &cols[1..cols.len() - 1] {
            assert!(
                (t, b, gaps) == (top, bottom, 0),
                "column {x}: rows {t}..={b} with {gaps} white, the band spans rows {top}..={bottom}"
            );
        }
        // The band is one polygon per panel; the old polylines of 8000 points made 226 kB.
        let svg = std::fs::metadata(&files[1]).unwrap().len();
        assert!(svg < 150_000, "figure.svg is {svg} bytes");
    }

    #[test]
    fn kinematics_figure() {
        let dir = tempfile::tempdir().unwrap();
        let t: Vec<f64> = (0..200).map(|k| k as f64 * 0.005).collect();
        let v: Vec<f64> = t.iter().map(|t| (1.0 + (12.0 * t).sin()) * 0.05).collect();
        let a: Vec<f64> = t.iter().map(|t| 0.6 * (12.0 * t).cos()).collect();
        let x: Vec<f64> = t.iter().map(|t| 0.05 * t).collect();
        let s = |label: &str| Series { label: label.into(), t: &t, a: &a, v: &v, x: &x };
        let files = kinematics(&dir.path().join("fig"), "Test figure", &[s("one"), s("two")]).unwrap();
        check(&files, "Test figure", "speed v₁, m/s");
    }

    #[test]
    fn xy_heatmap_and_scatter_figures() {
        let dir = tempfile::tempdir().unwrap();
        let x: Vec<f64> = (1..=20).map(f64::from).collect();
        let y: Vec<f64> = x.iter().map(|f| 0.015 * f).collect();
        let curves = [
            Curve { label: "data".into(), x: &x, y: &y, style: Style::Markers },
            Curve { label: "closed form".into(), x: &x, y: &y, style: Style::Reference },
        ];
        for (log_x, log_y) in [(false, false), (true, false), (true, true)] {
            let scale = Scale { log_x, log_y };
            let stem = dir.path().join(format!("xy{log_x}{log_y}"));
            let files = xy(&stem, "Speed sweep", "f, Hz", "speed, m/s", &curves, scale).unwrap();
            check(&files, "Speed sweep", "closed form");
        }
        let ys = [0.1, 0.2, 0.3];
        let values: Vec<Option<f64>> = (0..60).map(|k| if k == 7 { None } else { Some(k as f64) }).collect();
        let map = Map {
            x_label: "f",
            y_label: "gap",
            value_label: "speed, m/s",
            missing: "failed",
            xs: &x,
            ys: &ys,
            values: &values,
        };
        check(&heatmap(&dir.path().join("map"), "Design map", &map).unwrap(), "Design map", "speed, m/s");
        let bad = Map { values: &values[..10], ..map };
        assert!(heatmap(&dir.path().join("bad"), "x", &bad).is_err());
        let panels = [Panel { y_label: "v1(kT)".into(), points: x.iter().map(|&f| (f, f.sin())).collect() }];
        check(
            &scatter(&dir.path().join("bif"), "Bifurcation", "f, Hz", &panels).unwrap(),
            "Bifurcation",
            "v1(kT)",
        );
    }
}
