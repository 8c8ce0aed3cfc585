//! An animated SVG side view of a multibody run (SMIL animation, plays in any browser).
//!
//! The frame translates and pitches, the wheels turn by the distance rolled over their
//! radius, and the rotor arm turns at the excitation phase (or the plunger slides). Rotor and
//! plunger motions are drawn enlarged (×3) so that millimetres are visible; everything else
//! is to scale. World `y` points up, SVG `y` down, hence the signs below.

use std::fmt::Write;

use crate::params::{Exciter, MultibodyParams};
use crate::run::Frame;

/// Drawing scale, px per m.
const SCALE: f64 = 2500.0;
/// Enlargement of the exciter's motion.
const EXCITER_ZOOM: f64 = 3.0;

fn values(frames: &[Frame], f: impl Fn(&Frame) -> String) -> String {
    frames.iter().map(f).collect::<Vec<_>>().join(";")
}

/// The animated side view of `frames` (as recorded by [`crate::simulate`]).
pub fn side_view_svg(p: &MultibodyParams, frames: &[Frame], title: &str) -> String {
    let t_end = frames.last().map_or(1.0, |f| f.t).max(1e-9);
    let x_min = frames.iter().map(|f| f.x1).fold(f64::INFINITY, f64::min) - 0.12;
    let x_max = frames.iter().map(|f| f.x1).fold(f64::NEG_INFINITY, f64::max) + 0.12;
    let (width, height) = (((x_max - x_min) * SCALE).max(400.0), 320.0);
    let ground_y = height - 40.0;
    let px = |x: f64| (x - x_min) * SCALE;
    let py = |y: f64| ground_y - y * SCALE;
    let (hx, hy) = (0.08 * SCALE, 0.02 * SCALE);
    let rw = p.wheel_radius_m * SCALE;
    let (dx, axle_y) = (0.5 * p.wheelbase_m * SCALE, 0.01 * SCALE);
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
    let _ = writeln!(s, "<text x=\"12\" y=\"44\" font-size=\"12\" fill=\"#555\">side view, to scale ({:.0} px = 1 cm); exciter motion ×{EXCITER_ZOOM}; loops every {t_end} s</text>", SCALE * 0.01);
    let _ = writeln!(s, "<line x1=\"0\" y1=\"{ground_y}\" x2=\"{width:.0}\" y2=\"{ground_y}\" stroke=\"#333\" stroke-width=\"2\"/>");
    // Frame: translate to its centre, pitch about it.
    let _ = writeln!(
        s,
        "<g>{}",
        anim("translate", values(frames, |f| format!("{:.2} {:.2}", px(f.x1), py(f.height))))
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
