//! An animated SVG side view of a multibody run (SMIL animation, plays in any browser).
//!
//! The frame translates and pitches, the wheels turn by the distance rolled over their
//! radius, and the rotor arm turns at the excitation phase (or the plunger slides). Rotor and
//! plunger motions are drawn enlarged (×3) so that millimetres are visible, and so is the
//! body's rise above its resting height by the caller's factor ([`hop_exaggeration`] picks
//! one that shows a 1-mm hop); both are stated in the figure. Everything else is to scale.
//! World `y` points up, SVG `y` down, hence the signs below.

use std::fmt::Write;

use vibrobot_core::chassis::{AXLE_BELOW_CENTRE, FRAME_HEIGHT, FRAME_LENGTH};

use crate::params::{Exciter, MultibodyParams};
use crate::run::Frame;

/// Drawing scale, px per m.
const SCALE: f64 = 2500.0;
/// Enlargement of the exciter's motion.
const EXCITER_ZOOM: f64 = 3.0;

/// Enlargements of the body's rise above rest, smallest first.
const EXAGGERATIONS: [f64; 7] = [1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0];
/// A rise drawn this tall (px) reads as a hop.
const VISIBLE_RISE_PX: f64 = 20.0;
/// Rises below this (m) are contact compliance, not hops, and are not enlarged.
const HOP_M: f64 = 5e-5;

/// The smallest of 1, 2, 5, 10, 20, 50, 100 that draws the highest rise of the body above its
/// resting height (the first frame's) at least 20 px tall; 1 if the body never rises more
/// than 0.05 mm (it stays on its compliant contacts).
pub fn hop_exaggeration(frames: &[Frame]) -> f64 {
    let rest = frames.first().map_or(0.0, |f| f.height);
    let rise = frames.iter().map(|f| f.height - rest).fold(0.0, f64::max);
    if rise < HOP_M {
        return 1.0;
    }
    let fits = |k: &&f64| rise * SCALE * **k >= VISIBLE_RISE_PX;
    EXAGGERATIONS.iter().find(fits).copied().unwrap_or(EXAGGERATIONS[EXAGGERATIONS.len() - 1])
}

fn values(frames: &[Frame], f: impl Fn(&Frame) -> String) -> String {
    frames.iter().map(f).collect::<Vec<_>>().join(";")
}

/// The animated side view of `frames` (as recorded by [`crate::simulate`]), the body's rise
/// above its resting height drawn `rise_zoom` times enlarged (1: to scale).
pub fn side_view_svg(p: &MultibodyParams, frames: &[Frame], title: &str, rise_zoom: f64) -> String {
    let t_end = frames.last().map_or(1.0, |f| f.t).max(1e-9);
    let x_min = frames.iter().map(|f| f.x1).fold(f64::INFINITY, f64::min) - 0.12;
    let x_max = frames.iter().map(|f| f.x1).fold(f64::NEG_INFINITY, f64::max) + 0.12;
    let (width, height) = (((x_max - x_min) * SCALE).max(400.0), 320.0);
    let ground_y = height - 40.0;
    let px = |x: f64| (x - x_min) * SCALE;
    let py = |y: f64| ground_y - y * SCALE;
    let rest = frames.first().map_or(0.0, |f| f.height);
    let drawn_height = |h: f64| if h > rest { rest + rise_zoom * (h - rest) } else { h };
    let (hx, hy) = (0.5 * FRAME_LENGTH * SCALE, 0.5 * FRAME_HEIGHT * SCALE);
    let rw = p.wheel_radius_m * SCALE;
    let (dx, axle_y) = (0.5 * p.wheelbase_m * SCALE, AXLE_BELOW_CENTRE * SCALE);
    let exciter_y = -p.exciter_height_m * SCALE;
    let dur = format!("{t_end}s");
    let anim = |kind: &str, vals: String| {
        format!(
            "<animateTransform attributeName=\"transform\" type=\"{kind}\" dur=\"{dur}\" repeatCount=\"indefinite\" values=\"{vals}\"/>"
        )
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width:.0}\" height=\"{height:.0}\" viewBox=\"0 0 {width:.0} {height:.0}\" font-family=\"DejaVu Sans, sans-serif\">"
    );
    let _ = writeln!(s, "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>");
    let _ = writeln!(s, "<text x=\"12\" y=\"24\" font-size=\"16\">{title}</text>");
    let rise = if rise_zoom == 1.0 { String::new() } else { format!(", rise above rest ×{rise_zoom}") };
    let _ = writeln!(s, "<text x=\"12\" y=\"44\" font-size=\"12\" fill=\"#555\">side view, to scale ({:.0} px = 1 cm) but exciter motion ×{EXCITER_ZOOM}{rise}; {} keyframes, loops every {t_end:.3} s</text>", SCALE * 0.01, frames.len());
    let _ = writeln!(s, "<line x1=\"0\" y1=\"{ground_y}\" x2=\"{width:.0}\" y2=\"{ground_y}\" stroke=\"#333\" stroke-width=\"2\"/>");
    // Frame: translate to its centre, pitch about it.
    let _ = writeln!(
        s,
        "<g>{}",
        anim("translate", values(frames, |f| format!("{:.2} {:.2}", px(f.x1), py(drawn_height(f.height)))))
    );
    let _ = writeln!(s, "<g>{}", anim("rotate", values(frames, |f| format!("{:.3}", -f.pitch.to_degrees()))));
    let _ = writeln!(
        s,
        "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"#cfd8e3\" stroke=\"#345\" stroke-width=\"2\"/>",
        -hx,
        -hy,
        2.0 * hx,
        2.0 * hy
    );
    for sx in [-1.0, 1.0] {
        let _ = writeln!(
            s,
            "<g transform=\"translate({:.1} {:.1})\"><g>{}",
            sx * dx,
            axle_y,
            anim("rotate", values(frames, |f| format!("{:.2}", (f.x1 / p.wheel_radius_m).to_degrees())))
        );
        let _ = writeln!(s, "<circle r=\"{rw:.1}\" fill=\"#555\" stroke=\"#222\" stroke-width=\"2\"/><line x1=\"0\" y1=\"0\" x2=\"{rw:.1}\" y2=\"0\" stroke=\"#eee\" stroke-width=\"3\"/>");
        let _ = writeln!(s, "</g></g>");
    }
    match p.exciter {
        Exciter::Centrifugal { r, .. } => {
            let arm = r * SCALE;
            let _ = writeln!(
                s,
                "<g transform=\"translate(0 {exciter_y:.1})\"><circle r=\"4\" fill=\"#333\"/><g>{}",
                anim("rotate", values(frames, |f| format!("{:.2}", -f.exciter.to_degrees())))
            );
            let _ = writeln!(s, "<line x1=\"0\" y1=\"0\" x2=\"{arm:.1}\" y2=\"0\" stroke=\"#b33\" stroke-width=\"3\"/><circle cx=\"{arm:.1}\" cy=\"0\" r=\"9\" fill=\"#d55e00\"/>");
            let _ = writeln!(s, "</g></g>");
        }
        Exciter::Solenoid { delta0, .. } => {
            let gap = delta0 * SCALE * EXCITER_ZOOM;
            let _ = writeln!(
                s,
                "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"6\" height=\"24\" fill=\"#222\"/>",
                gap + 12.0,
                exciter_y - 12.0
            );
            let _ = writeln!(
                s,
                "<g>{}",
                anim(
                    "translate",
                    values(frames, |f| format!("{:.2} {exciter_y:.1}", f.exciter * SCALE * EXCITER_ZOOM))
                )
            );
            let _ = writeln!(s, "<rect x=\"-12\" y=\"-7\" width=\"24\" height=\"14\" fill=\"#0072b2\"/></g>");
        }
    }
    let _ = writeln!(s, "</g></g>\n</svg>");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames(heights: &[f64]) -> Vec<Frame> {
        let frame = |(k, &height): (usize, &f64)| Frame {
            t: k as f64 * 1e-3,
            x1: 0.0,
            height,
            pitch: 0.0,
            exciter: 0.0,
        };
        heights.iter().enumerate().map(frame).collect()
    }

    #[test]
    fn a_millimetre_hop_is_enlarged_and_labelled() {
        // At 2500 px/m a 1.1-mm hop is under 3 px: enlarged ×10 it is 27 px.
        let hop = frames(&[0.03, 0.0305, 0.0311, 0.0302, 0.0299]);
        assert_eq!(hop_exaggeration(&hop), 10.0);
        let p = MultibodyParams::new(
            Exciter::Centrifugal { m2: 0.1, r: 0.028, rotor: crate::RotorModel::Full },
            12.0,
        );
        let svg = side_view_svg(&p, &hop, "t", 10.0);
        assert!(svg.contains("rise above rest ×10"), "label");
        // The body's keyframes: the 1.1-mm rise is drawn 27.5 px high; the 0.1-mm dip is not enlarged.
        let ground_y = 280.0;
        assert!(svg.contains(&format!(" {:.2};", ground_y - 0.0410 * SCALE)), "{svg}");
        assert!(svg.contains(&format!(" {:.2}\"", ground_y - 0.0299 * SCALE)), "{svg}");
        // Compliance (no rise beyond 0.05 mm) stays to scale and unlabelled.
        let grounded = frames(&[0.03, 0.02906, 0.03002]);
        assert_eq!(hop_exaggeration(&grounded), 1.0);
        assert!(!side_view_svg(&p, &grounded, "t", 1.0).contains("rise above rest"));
    }
}
