//! Series denser than the pixel grid, drawn as their envelope.
//!
//! A long run's oscillation, or the min/max decimation `vibrobot run` draws it from,
//! reverses direction several times within each pixel column. Drawn as a thick line its
//! strokes pile up within the column, and the rasteriser's polygons (one per segment, each
//! ending flush with its data point) leave notches and gaps along the band's edges. Such a
//! series is drawn as one filled band instead: the rows the polyline passes through in each
//! pixel column, widened by half the stroke to each side (as the line's pen would reach), so
//! the band is solid and every peak shows. A series that resolves in the pixel grid (fewer
//! reversals than columns) is drawn as a line, as before.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters_backend::BackendCoord;

use crate::msg;

/// Draws the curve through `points` on `chart`, `width` pixels wide: as a line, or as its
/// band where it is denser than the pixel grid (see the module doc).
pub(crate) fn curve<DB: DrawingBackend>(
    chart: &mut ChartContext<DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    points: impl Iterator<Item = (f64, f64)> + Clone,
    colour: RGBColor,
    width: u32,
) -> Result<(), String> {
    let pixels: Vec<BackendCoord> = (points.clone())
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|p| chart.backend_coord(&p))
        .collect();
    if !is_dense(&pixels) {
        return chart
            .draw_series(LineSeries::new(points, colour.stroke_width(width)))
            .map(|_| ())
            .map_err(msg);
    }
    let area = chart.plotting_area().strip_coord_spec();
    let (x0, y0) = area.get_base_pixel();
    let outline: Vec<BackendCoord> =
        band(&pixels, width as i32 / 2).into_iter().map(|(x, y)| (x - x0, y - y0)).collect();
    area.draw(&Polygon::new(outline, colour.filled())).map_err(msg)
}

/// Whether the polyline through `pixels` reverses its vertical direction more often than it
/// has pixel columns (more than half a period per column).
pub(crate) fn is_dense(pixels: &[BackendCoord]) -> bool {
    let Some(columns) = span(pixels) else { return false };
    let mut rising: Option<bool> = None;
    let mut reversals = 0;
    for w in pixels.windows(2) {
        if w[1].1 != w[0].1 {
            let up = w[1].1 > w[0].1;
            reversals += usize::from(rising.is_some_and(|r| r != up));
            rising = Some(up);
        }
    }
    reversals > columns
}

/// Pixel columns the polyline covers.
fn span(pixels: &[BackendCoord]) -> Option<usize> {
    let lo = pixels.iter().map(|p| p.0).min()?;
    let hi = pixels.iter().map(|p| p.0).max()?;
    Some((hi - lo) as usize + 1)
}

/// The outline of the band the polyline through `pixels` covers, drawn with a square pen
/// `2 half + 1` pixels wide: the upper edge left to right, then the lower edge back.
pub(crate) fn band(pixels: &[BackendCoord], half: i32) -> Vec<BackendCoord> {
    let Some(first) = pixels.iter().map(|p| p.0).min() else { return Vec::new() };
    // Per column from `first` on: the top and bottom row the polyline reaches in it.
    let mut rows = vec![(i32::MAX, i32::MIN); span(pixels).unwrap_or(0)];
    let mut reach = |x: i32, y: f64| {
        let (top, bottom) = &mut rows[(x - first) as usize];
        *top = (*top).min(y.floor() as i32);
        *bottom = (*bottom).max(y.ceil() as i32);
    };
    let segments = pixels.windows(2).map(|w| (w[0], w[1]));
    for (p, q) in segments.chain(pixels.first().map(|&p| (p, p))) {
        let ((x0, y0), (x1, y1)) = if p.0 <= q.0 { (p, q) } else { (q, p) };
        if x0 == x1 {
            reach(x0, f64::from(y0));
            reach(x0, f64::from(y1));
            continue;
        }
        // The part of the segment over column x, from x - 1/2 to x + 1/2.
        let at = |x: f64| f64::from(y0) + f64::from(y1 - y0) * (x - f64::from(x0)) / f64::from(x1 - x0);
        for x in x0..=x1 {
            let (a, b) = ((f64::from(x) - 0.5).max(f64::from(x0)), (f64::from(x) + 0.5).min(f64::from(x1)));
            reach(x, at(a));
            reach(x, at(b));
        }
    }
    // The pen reaches `half` columns and rows beyond the polyline.
    let n = rows.len() as i32;
    let pen = |x: i32| {
        let near = (x - half).max(0)..=(x + half).min(n - 1);
        let top = near.clone().map(|k| rows[k as usize].0).min().unwrap_or(i32::MAX);
        let bottom = near.map(|k| rows[k as usize].1).max().unwrap_or(i32::MIN);
        (first + x, top - half, bottom + half)
    };
    let columns: Vec<(i32, i32, i32)> = (-half..n + half).map(pen).collect();
    let upper = columns.iter().map(|&(x, top, _)| (x, top));
    let lower = columns.iter().rev().map(|&(x, _, bottom)| (x, bottom));
    upper.chain(lower).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_resolved_oscillation_is_not_dense() {
        // 18 periods over 940 columns (the paper's 3-s figures at 6 Hz), 6000 samples.
        let wave = |periods: f64, n: usize| -> Vec<BackendCoord> {
            (0..n)
                .map(|k| {
                    let u = k as f64 / n as f64;
                    (
                        (90.0 + 940.0 * u) as i32,
                        (170.0 + 110.0 * (std::f64::consts::TAU * periods * u).sin()) as i32,
                    )
                })
                .collect()
        };
        assert!(!is_dense(&wave(18.0, 6000)));
        assert!(!is_dense(&wave(300.0, 6000)));
        assert!(is_dense(&wave(600.0, 24000)));
        // A monotone line of many points is not an oscillation.
        let line: Vec<BackendCoord> = (0..20000).map(|k| (90 + k / 21, 300 - k / 80)).collect();
        assert!(!is_dense(&line));
        assert!(!is_dense(&[]));
    }

    #[test]
    fn the_band_covers_every_row_the_polyline_reaches() {
        // Up 10 rows within column 5, then a slope across three columns to row 40: the
        // polyline reaches rows 10..=20, 15..=25, 25..=35 and 35..=40 in columns 5 to 8.
        assert_eq!(
            band(&[(5, 20), (5, 10), (8, 40)], 0),
            [(5, 10), (6, 15), (7, 25), (8, 35), (8, 40), (7, 35), (6, 25), (5, 20)]
        );
        // A pen 3 px wide reaches one column and one row further.
        assert_eq!(
            band(&[(5, 20), (5, 10), (8, 40)], 1),
            [
                (4, 9),
                (5, 9),
                (6, 9),
                (7, 14),
                (8, 24),
                (9, 34),
                (9, 41),
                (8, 41),
                (7, 41),
                (6, 36),
                (5, 26),
                (4, 21)
            ]
        );
        assert_eq!(band(&[(3, 7)], 1), [(2, 6), (3, 6), (4, 6), (4, 8), (3, 8), (2, 8)]);
        assert!(band(&[], 1).is_empty());
    }
}
