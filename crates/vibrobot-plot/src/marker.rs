//! Marker shapes, drawn in pixels on an area, so that the chart and the legend draw the same.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::msg;

/// The shape of a point marker.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// A filled circle.
    Circle,
    /// A filled square.
    Square,
    /// A filled triangle, point up.
    Triangle,
    /// A filled diamond.
    Diamond,
    /// An open diamond: a reported (measured or published) value, not a computed one.
    OpenDiamond,
}

/// Draws `marker` centred on pixel `at` of `area` in `colour`.
pub(crate) fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    marker: Marker,
    at: (i32, i32),
    colour: RGBAColor,
) -> Result<(), String> {
    let (x, y) = at;
    let filled = colour.filled();
    match marker {
        Marker::Circle => area.draw(&Circle::new(at, 4, filled)),
        Marker::Square => area.draw(&Rectangle::new([(x - 4, y - 4), (x + 4, y + 4)], filled)),
        Marker::Triangle => {
            area.draw(&Polygon::new(vec![(x, y - 6), (x + 5, y + 4), (x - 5, y + 4)], filled))
        }
        Marker::Diamond => {
            area.draw(&Polygon::new(vec![(x, y - 6), (x + 6, y), (x, y + 6), (x - 6, y)], filled))
        }
        Marker::OpenDiamond => area.draw(&PathElement::new(
            vec![(x, y - 7), (x + 7, y), (x, y + 7), (x - 7, y), (x, y - 7)],
            colour.stroke_width(2),
        )),
    }
    .map_err(msg)
}
