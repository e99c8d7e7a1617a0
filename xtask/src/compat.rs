//! The compatibility package FMU vendors publish beside the FMUs (`dist/compatibility/`): a
//! reference result of the native core (`BipedWalker_ref.csv`), its settings (`_ref.opt`), the
//! input it was made with (`_in.csv`, a step-down through `step_down_height`) and the hosts the
//! FMUs were tested with (`hosts.md`). Also the FMUs' icon.

use std::path::Path;

/// Settings of the reference run: start, stop and communication step, s; the input step-down.
const START: f64 = 0.0;
const STOP: f64 = 10.0;
const STEP: f64 = 0.01;
/// The input step-down: at this time, s, `step_down_height` becomes this height, m.
const DROP_AT: f64 = 2.0;
const DROP_HEIGHT: f64 = 0.01;

/// Writes the package into `dir`, the reference from the `native_trajectory` example's JSON.
pub fn write_package(dir: &Path, native_json: &str, hosts_md: &str, rtol: f64) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let cols: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(native_json).map_err(|e| format!("native_trajectory output is not JSON: {e}"))?;
    let series = |name: &str| -> Result<Vec<f64>, String> {
        cols.get(name)
            .and_then(|v| v.as_array())
            .ok_or_else(|| format!("native_trajectory output lacks `{name}`"))?
            .iter()
            .map(|x| x.as_f64().ok_or_else(|| format!("a non-number in `{name}`")))
            .collect()
    };
    let time = series("time")?;
    let names: Vec<&String> = cols.keys().filter(|k| k.as_str() != "time").collect();
    let data: Vec<Vec<f64>> = names.iter().map(|n| series(n)).collect::<Result<_, _>>()?;
    let mut csv = String::from("\"time\"");
    for n in &names {
        csv.push_str(&format!(",\"{n}\""));
    }
    csv.push('\n');
    for (i, t) in time.iter().enumerate() {
        // Shortest round-trip text: the file holds the exact bits.
        csv.push_str(&format!("{t:?}"));
        for d in &data {
            csv.push_str(&format!(",{:?}", d[i]));
        }
        csv.push('\n');
    }
    let write =
        |name: &str, text: &str| std::fs::write(dir.join(name), text).map_err(|e| format!("cannot write {name}: {e}"));
    write("BipedWalker_ref.csv", &csv)?;
    write(
        "BipedWalker_ref.opt",
        &format!("StartTime, {START:?}\nStopTime, {STOP:?}\nStepSize, {STEP:?}\nRelTol, {rtol:?}\n"),
    )?;
    write(
        "BipedWalker_in.csv",
        &format!(
            "\"time\",\"step_down_height\"\n{START:?},0.0\n{DROP_AT:?},0.0\n{DROP_AT:?},{DROP_HEIGHT:?}\n{STOP:?},{DROP_HEIGHT:?}\n"
        ),
    )?;
    write("hosts.md", hosts_md)?;
    Ok(())
}

/// Arguments of the `native_trajectory` example that make the reference.
pub fn native_args() -> Vec<String> {
    [
        "--stop",
        &format!("{STOP:?}"),
        "--h",
        &format!("{STEP:?}"),
        "--input-drop",
        &format!("{DROP_AT:?}"),
        &format!("{DROP_HEIGHT:?}"),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// A point of the icon, px.
type Point = (f64, f64);
/// An sRGB colour.
type Rgb = [u8; 3];

/// Distance from `p` to the segment `a`–`b`, px.
fn segment_distance(p: Point, a: Point, b: Point) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let s = if len2 == 0.0 { 0.0 } else { (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0) };
    let (x, y) = (a.0 + s * dx - p.0, a.1 + s * dy - p.1);
    (x * x + y * y).sqrt()
}

/// The icon: the walker mid-stride (two legs from the hip, round feet) above a floor with a
/// step-down, 128 × 128 RGBA PNG.
pub fn icon_png() -> Result<Vec<u8>, String> {
    const N: usize = 128;
    let hip = (64.0, 34.0);
    let (stance_foot, swing_foot) = ((46.0, 96.0), (86.0, 92.0));
    // (segment, half width px, colour)
    let strokes: [(Point, Point, f64, Rgb); 4] = [
        (hip, stance_foot, 5.0, [0x1f, 0x4e, 0x9a]),
        (hip, swing_foot, 5.0, [0xd0, 0x5a, 0x1c]),
        ((4.0, 110.0), (70.0, 110.0), 2.5, [0x30, 0x30, 0x30]),
        ((70.0, 118.0), (124.0, 118.0), 2.5, [0x30, 0x30, 0x30]),
    ];
    let discs =
        [(hip, 9.0, [0x20, 0x20, 0x20]), (stance_foot, 9.0, [0x1f, 0x4e, 0x9a]), (swing_foot, 9.0, [0xd0, 0x5a, 0x1c])];
    let mut rgba = vec![0u8; N * N * 4];
    for y in 0..N {
        for x in 0..N {
            let p = (x as f64 + 0.5, y as f64 + 0.5);
            let mut px = [255u8, 255, 255, 255];
            let mut paint = |coverage: f64, c: [u8; 3]| {
                let a = coverage.clamp(0.0, 1.0);
                for k in 0..3 {
                    px[k] = (f64::from(px[k]) * (1.0 - a) + f64::from(c[k]) * a).round() as u8;
                }
            };
            paint(if x == 70 && (110..=118).contains(&y) { 1.0 } else { 0.0 }, [0x30, 0x30, 0x30]);
            for (a, b, w, c) in strokes {
                paint(w + 0.5 - segment_distance(p, a, b), c);
            }
            for (c0, r, c) in discs {
                let d = ((p.0 - c0.0).powi(2) + (p.1 - c0.1).powi(2)).sqrt();
                paint(r + 0.5 - d, c);
            }
            rgba[(y * N + x) * 4..(y * N + x) * 4 + 4].copy_from_slice(&px);
        }
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, N as u32, N as u32);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(|e| format!("icon: {e}"))?;
        w.write_image_data(&rgba).map_err(|e| format!("icon: {e}"))?;
    }
    Ok(out)
}
