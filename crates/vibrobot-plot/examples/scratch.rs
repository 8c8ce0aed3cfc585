use vibrobot_plot::*;
fn main() {
    let dir = std::path::Path::new("/tmp/figscratch");
    std::fs::create_dir_all(dir).unwrap();
    let t: Vec<f64> = (0..2000).map(|k| k as f64 * 0.0005).collect();
    let mk = |f: f64| -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let w = std::f64::consts::TAU * f;
        let v: Vec<f64> =
            t.iter().map(|t| 0.01 * f * (1.0 + (w * t).sin()) * (1.0 - (-t * 10.0f64).exp())).collect();
        let a: Vec<f64> = t.iter().map(|t| 0.2 * f * (w * t).cos()).collect();
        let x: Vec<f64> = t.iter().map(|t| 0.01 * f * t).collect();
        (a, v, x)
    };
    let d: Vec<_> = [3.0, 6.0, 9.0].iter().map(|&f| mk(f)).collect();
    let s: Vec<Series> = d
        .iter()
        .zip([3, 6, 9])
        .map(|((a, v, x), f)| Series { label: format!("f = {f} Hz"), t: &t, a, v, x })
        .collect();
    kinematics(&dir.join("kin"), "Centrifugal robot at 3, 6 and 9 Hz (paper Fig. 6) time", &s).unwrap();
    let a: Vec<String> = std::env::args().collect();
    if a.len() == 7 {
        crop(
            &a[1],
            a[2].parse().unwrap(),
            a[3].parse().unwrap(),
            a[4].parse().unwrap(),
            a[5].parse().unwrap(),
            &a[6],
        );
    }
}
#[allow(dead_code)]
pub fn crop(src: &str, x: u32, y: u32, w: u32, h: u32, dst: &str) {
    let img = image::open(src).unwrap();
    img.crop_imm(x, y, w, h).save(dst).unwrap();
}
