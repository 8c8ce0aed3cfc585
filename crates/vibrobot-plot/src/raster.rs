//! The PNG backend: plotters' bitmap backend with text and thick lines drawn right.
//!
//! **Text.** plotters' `ab_glyph` text renderer places each glyph's bitmap at the pen position with
//! the glyph's left side bearing dropped and the pen truncated to whole pixels, so letters
//! with a wide bearing crowd their left neighbour and those after them drift apart
//! ("time" reads "tim e": `i` and `m` are pulled left by their bearings, `e` less). The
//! [`Raster`] backend sets text itself: glyphs are positioned at fractional pen positions
//! (advance plus kerning) with their bearings, as the font intends, and rasterised with
//! coverage. All text is set in the bundled font. SVGs keep their `<text>` elements, which
//! the viewer sets.
//!
//! **Thick lines.** plotters turns a polyline wider than 1 px into one polygon with mitred
//! joins, and where the line doubles back within a pixel column (an impact spike: up, a
//! pixel down, back to the baseline) a join's mitre is not always capped and shoots a wedge
//! far past the data, across the axes and the title. [`Raster`] draws such a polyline segment by
//! segment, so there are no joins to mitre.

use std::sync::OnceLock;

use ab_glyph::{point, Font, FontRef, PxScaleFont, ScaleFont};
use plotters::prelude::*;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind};

use crate::FONT;

fn font() -> &'static FontRef<'static> {
    static PARSED: OnceLock<FontRef<'static>> = OnceLock::new();
    // The bundled font is a valid TrueType file; `register` has already accepted it.
    PARSED.get_or_init(|| FontRef::try_from_slice(FONT).expect("bundled font parses"))
}

/// Width of `text` (advances and kerning) and line height (ascent to descent), pixels.
fn extent(font: &PxScaleFont<&FontRef<'static>>, text: &str) -> (f32, f32) {
    let mut prev = None;
    let width = text.chars().fold(0.0, |w, c| {
        let id = font.glyph_id(c);
        let kern = prev.map_or(0.0, |p| font.kern(p, id));
        prev = Some(id);
        w + kern + font.h_advance(id)
    });
    (width, font.ascent() - font.descent())
}

/// A bitmap backend whose text is set glyph by glyph and whose thick polylines have no
/// mitred joins (see the module doc).
pub(crate) struct Raster<DB>(pub DB);

impl<DB: DrawingBackend> DrawingBackend for Raster<DB> {
    type ErrorType = DB::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.present()
    }

    fn draw_pixel(
        &mut self,
        p: BackendCoord,
        c: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_pixel(p, c)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if style.stroke_width() <= 1 {
            return self.0.draw_path(path, style);
        }
        let mut prev: Option<BackendCoord> = None;
        for p in path {
            match prev {
                Some(q) if q == p => continue,
                Some(q) => self.0.draw_path([q, p], style)?,
                None => {}
            }
            prev = Some(p);
        }
        Ok(())
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.fill_polygon(vert, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        (iw, ih): (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.blit_bitmap(pos, (iw, ih), src)
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        let (w, h) = extent(&font().as_scaled(style.size() as f32), text);
        Ok((w.ceil() as u32, h.ceil() as u32))
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let colour = style.color();
        if colour.alpha == 0.0 {
            return Ok(());
        }
        let font = font().as_scaled(style.size() as f32);
        let (width, height) = extent(&font, text);
        let anchor = style.anchor();
        let dx = match anchor.h_pos {
            HPos::Left => 0.0,
            HPos::Center => -0.5 * width,
            HPos::Right => -width,
        };
        let dy = match anchor.v_pos {
            VPos::Top => 0.0,
            VPos::Center => -0.5 * height,
            VPos::Bottom => -height,
        };
        let rotate = style.transform();
        let (w, h) = self.get_size();
        let mut caret = dx;
        let mut prev = None;
        for c in text.chars() {
            let id = font.glyph_id(c);
            caret += prev.map_or(0.0, |p| font.kern(p, id));
            prev = Some(id);
            let glyph = id.with_scale_and_position(font.scale(), point(caret, dy + font.ascent()));
            caret += font.h_advance(id);
            let Some(outline) = font.outline_glyph(glyph) else { continue };
            let corner = outline.px_bounds().min;
            let mut result = Ok(());
            outline.draw(|x, y, coverage| {
                let (x, y) = rotate.transform(corner.x as i32 + x as i32, corner.y as i32 + y as i32);
                let (x, y) = (pos.0 + x, pos.1 + y);
                if result.is_ok()
                    && coverage > 0.0
                    && (0..w as i32).contains(&x)
                    && (0..h as i32).contains(&y)
                {
                    let ink = BackendColor { alpha: colour.alpha * f64::from(coverage), rgb: colour.rgb };
                    result = self.0.draw_pixel((x, y), ink);
                }
            });
            result?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ink gaps between the letters of "time" set at 100 px are the font's: the right side
    /// bearing of one glyph plus the left side bearing of the next (plotters' renderer drops
    /// the left bearings: "ti" touches and "m e" gapes).
    #[test]
    fn glyphs_keep_the_fonts_spacing() {
        crate::register().unwrap();
        let (w, h, size) = (600u32, 160u32, 100.0);
        let mut buf = vec![255u8; (w * h * 3) as usize];
        {
            let root = Raster(BitMapBackend::with_buffer(&mut buf, (w, h))).into_drawing_area();
            root.draw_text("time", &("sans-serif", size).into_font().color(&BLACK), (20, 20)).unwrap();
            root.present().unwrap();
        }
        let inked = |x: u32| (0..h).any(|y| buf[((y * w + x) * 3) as usize] < 128);
        let mut runs: Vec<(u32, u32)> = Vec::new();
        for x in 0..w {
            match runs.last_mut() {
                Some(r) if inked(x) && r.1 == x => r.1 = x + 1,
                _ if inked(x) => runs.push((x, x + 1)),
                _ => {}
            }
        }
        assert_eq!(runs.len(), 4, "one ink run per letter: {runs:?}");
        let font = font().as_scaled(size as f32);
        let bounds = |c: char| {
            let glyph = font.glyph_id(c).with_scale_and_position(font.scale(), point(0.0, 0.0));
            let b = font.outline_glyph(glyph).unwrap().px_bounds();
            (b.min.x, b.max.x, font.h_advance(font.glyph_id(c)))
        };
        for (k, pair) in ["ti", "im", "me"].iter().enumerate() {
            let mut cs = pair.chars();
            let (a, b) = (cs.next().unwrap(), cs.next().unwrap());
            let ((_, a_max, a_adv), (b_min, _, _)) = (bounds(a), bounds(b));
            let expected = a_adv + font.kern(font.glyph_id(a), font.glyph_id(b)) - a_max + b_min;
            let measured = (runs[k + 1].0 - runs[k].1) as f32;
            assert!((measured - expected).abs() <= 1.5, "{pair}: gap {measured} px, font says {expected:.1}");
        }
    }

    /// A spike drawn 2 px wide (up 90 px in one pixel column, back down from the next) stays
    /// within a few pixels of its data.
    #[test]
    fn a_spike_stays_on_its_data() {
        let (w, h) = (200u32, 200u32);
        let mut buf = vec![255u8; (w * h * 3) as usize];
        {
            let root = Raster(BitMapBackend::with_buffer(&mut buf, (w, h))).into_drawing_area();
            let spike = [(60, 150), (100, 150), (101, 60), (101, 62), (102, 150), (140, 150)];
            root.draw(&PathElement::new(spike, ShapeStyle::from(&BLACK).stroke_width(2))).unwrap();
            root.present().unwrap();
        }
        let ink: Vec<(u32, u32)> =
            (0..w * h).filter(|k| buf[(k * 3) as usize] < 128).map(|k| (k % w, k / w)).collect();
        let top = ink.iter().map(|p| p.1).min().unwrap();
        let bottom = ink.iter().map(|p| p.1).max().unwrap();
        assert!(top >= 56 && bottom <= 154, "ink from row {top} to {bottom}; the data span rows 60 to 150");
    }
}
