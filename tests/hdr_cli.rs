//! `velum brackets`, `velum merge` and `velum tonemap` as a user runs them: the round trip
//! probe → brackets → merge, camera-like JPEGs with EXIF merged without flags, 16-bit input, and
//! every bad input refused with a message naming the file, a non-zero exit, no NaN and no
//! partial output.

mod hdr_common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use hdr_common::*;
use velum::hdr::ldr::LdrImage;
use velum::io::exr::{ExrPrecision, read_rgb, write_rgb};
use velum::io::metadata::Metadata;

const W: usize = 128;

fn velum(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_velum"))
        .args(args)
        .output()
        .expect("run velum")
}

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn fails(o: &Output) -> String {
    assert!(
        !o.status.success(),
        "expected failure, stdout: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn write_probe(dir: &Path) -> (PathBuf, Vec<[f32; 3]>) {
    let probe = sky_probe(W);
    let path = dir.join("probe.exr");
    write_rgb(
        &path,
        W,
        W / 2,
        &probe,
        &Metadata::velum(),
        ExrPrecision::F32,
        true,
    )
    .unwrap();
    (path, probe)
}

fn read_brackets(dir: &Path, ext: &str) -> Vec<LdrImage> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    paths.sort();
    paths.iter().map(|p| LdrImage::read(p).unwrap()).collect()
}

/// The round trip the issue asks for. With the sRGB response the brackets were made with, the
/// merge is absolute (cd/m², from the side-car's EV100) with no fit at all; with the response
/// recovered from the brackets alone, after a per-channel scale fit.
#[test]
fn probe_brackets_merge_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let (probe_path, probe) = write_probe(dir.path());
    let bdir = dir.path().join("brackets");
    let out = ok(&velum(&[
        "brackets",
        s(&probe_path),
        "--ev",
        "-18:+4:2",
        "-o",
        s(&bdir),
    ]));
    assert!(out.contains("12 brackets"), "{out}");
    let sidecar = bdir.join("brackets.json");
    assert!(sidecar.exists());
    let brackets = read_brackets(&bdir, "png");
    assert_eq!(brackets.len(), 12);

    let known = dir.path().join("known.exr");
    let preview = dir.path().join("known.png");
    let out = ok(&velum(&[
        "merge",
        "--sidecar",
        s(&sidecar),
        "--response-in",
        "srgb",
        "-o",
        s(&known),
        "--png",
        s(&preview),
    ]));
    assert!(out.contains("cd/m2") && out.contains("side-car"), "{out}");
    let merged = read_rgb(&known).unwrap();
    assert!(
        matches!(merged.metadata.get("units"), Some(velum::io::metadata::MetaValue::Text(u)) if u.starts_with("cd/m2")),
        "{:?}",
        merged.metadata
    );
    let abs = log_error(&merged.pixels, &probe, &brackets, false);
    let fit = log_error(&merged.pixels, &probe, &brackets, true);
    eprintln!(
        "round trip, sRGB response given: absolute median {:.4} p99 {:.4} stop; scale {:?}",
        abs.median_stop, abs.p99_stop, fit.scale
    );
    assert!(abs.median_stop < 0.01 && abs.p99_stop < 0.05, "{abs:?}");
    assert!(preview.exists());

    let rec = dir.path().join("recovered.exr");
    let curve = dir.path().join("curve.csv");
    let out = ok(&velum(&[
        "merge",
        "--sidecar",
        s(&sidecar),
        "-o",
        s(&rec),
        "--response-out",
        s(&curve),
    ]));
    assert!(out.contains("recovered"), "{out}");
    let merged = read_rgb(&rec).unwrap();
    let fit = log_error(&merged.pixels, &probe, &brackets, true);
    let abs = log_error(&merged.pixels, &probe, &brackets, false);
    eprintln!(
        "round trip, recovered response: fitted median {:.4} p99 {:.4} stop; absolute (EV100 calibration) median {:.4} p99 {:.4}",
        fit.median_stop, fit.p99_stop, abs.median_stop, abs.p99_stop
    );
    assert!(fit.median_stop < 0.03 && fit.p99_stop < 0.16, "{fit:?}");
    // Absolute without any fit: the EV100 calibration on the measured top knot.
    assert!(abs.median_stop < 0.03 && abs.p99_stop < 0.1, "{abs:?}");
    // The second recovery method on the same brackets.
    let rob = dir.path().join("robertson.exr");
    let out = ok(&velum(&[
        "merge",
        "--sidecar",
        s(&sidecar),
        "--method",
        "robertson",
        "-o",
        s(&rob),
    ]));
    assert!(out.contains("Robertson"), "{out}");
    let fit_rob = log_error(&read_rgb(&rob).unwrap().pixels, &probe, &brackets, true);
    eprintln!(
        "round trip, Robertson: fitted median {:.4} p99 {:.4} stop",
        fit_rob.median_stop, fit_rob.p99_stop
    );
    // Measured 0.057 / 0.26 stop (Debevec–Malik above: 0.005 / 0.015): no smoothness term.
    assert!(
        fit_rob.median_stop < 0.08 && fit_rob.p99_stop < 0.35,
        "{fit_rob:?}"
    );
    // A known reference luminance sets the scale instead: the region's mean lands on it.
    let reff = dir.path().join("ref.exr");
    ok(&velum(&[
        "merge",
        "--sidecar",
        s(&sidecar),
        "--response-in",
        "srgb",
        "--absolute-ref-cdm2",
        "5000",
        "--ref-region",
        "0,40,128,24",
        "-o",
        s(&reff),
    ]));
    let m = read_rgb(&reff).unwrap();
    let mean: f64 = m.pixels[40 * W..]
        .iter()
        .map(|p| f64::from(velum::color::luminance(*p)))
        .sum::<f64>()
        / (24 * W) as f64;
    assert!((mean / 5000.0 - 1.0).abs() < 1e-3, "{mean}");
    // The curve written is reusable.
    let again = dir.path().join("again.exr");
    ok(&velum(&[
        "merge",
        "--sidecar",
        s(&sidecar),
        "--response-in",
        s(&curve),
        "-o",
        s(&again),
    ]));
    assert_eq!(read_rgb(&again).unwrap().pixels, merged.pixels);
}

/// Camera-like JPEGs (filmic response, JPEG compression, EXIF ExposureTime/FNumber/ISO) merge
/// with no flag at all, in cd/m².
#[test]
fn jpegs_with_exif_merge_without_flags() {
    let dir = tempfile::tempdir().unwrap();
    let (probe_path, probe) = write_probe(dir.path());
    // The same filmic camera writing PNGs (exposures from the side-car) separates what JPEG
    // compression costs the calibration from what the recovery costs.
    for format in ["png", "jpeg"] {
        let bdir = dir.path().join(format);
        ok(&velum(&[
            "brackets",
            s(&probe_path),
            "--ev=-18:+4:2",
            "--response",
            "filmic",
            "--format",
            format,
            "-o",
            s(&bdir),
        ]));
        let ext = if format == "jpeg" { "jpg" } else { "png" };
        let mut files: Vec<PathBuf> = std::fs::read_dir(&bdir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == ext))
            .collect();
        files.sort();
        let out_path = dir.path().join(format!("m-{format}.exr"));
        let sidecar = bdir.join("brackets.json");
        let mut args = vec!["merge"];
        if format == "jpeg" {
            args.extend(files.iter().map(|p| s(p)));
        } else {
            args.extend(["--sidecar", s(&sidecar)]);
        }
        args.extend(["-o", s(&out_path)]);
        let out = ok(&velum(&args));
        assert!(out.contains("cd/m2"), "{out}");
        if format == "jpeg" {
            assert!(out.contains("EXIF"), "{out}");
        }
        let merged = read_rgb(&out_path).unwrap();
        let brackets: Vec<LdrImage> = files.iter().map(|p| LdrImage::read(p).unwrap()).collect();
        let fit = log_error(&merged.pixels, &probe, &brackets, true);
        let abs = log_error(&merged.pixels, &probe, &brackets, false);
        let cast_stop = fit.scale.map(|s| -s.log2());
        eprintln!(
            "{format}, recovered filmic: fitted median {:.4} p99 {:.4} stop; absolute median {:.4} stop, \
             per-channel calibration error R/G/B {:+.3} {:+.3} {:+.3} stop",
            fit.median_stop,
            fit.p99_stop,
            abs.median_stop,
            cast_stop[0],
            cast_stop[1],
            cast_stop[2]
        );
        assert!(fit.median_stop < 0.06 && fit.p99_stop < 0.3, "{fit:?}");
        // The EV100 calibration of a recovered curve rests on where clipping starts (measured
        // from the brackets).
        let tol = if format == "jpeg" { 0.2 } else { 0.08 };
        for (c, e) in cast_stop.iter().enumerate() {
            assert!(
                e.abs() < tol,
                "{format}, channel {c}: calibration off by {e:+.3} stop"
            );
        }
    }
}

/// 16-bit brackets (PNG and TIFF) merge through the interpolated curve, more accurately than
/// 8-bit.
#[test]
fn sixteen_bit_brackets() {
    let dir = tempfile::tempdir().unwrap();
    let probe = sky_probe(W);
    let evs: Vec<f64> = (0..8).map(|k| 10.0 + 3.0 * k as f64).collect();
    let t = times(&evs);
    let mut paths = Vec::new();
    for (k, ev) in evs.iter().enumerate() {
        let scale = 1.0 / velum::hdr::exposure::saturation_luminance(*ev);
        let raw: Vec<u16> = probe
            .iter()
            .flat_map(|p| {
                p.map(|v| {
                    (65535.0 * velum::color::srgb_encode((f64::from(v) * scale) as f32)).round()
                        as u16
                })
            })
            .collect();
        let img = image::ImageBuffer::<image::Rgb<u16>, _>::from_raw(W as u32, (W / 2) as u32, raw)
            .unwrap();
        let ext = if k % 2 == 0 { "png" } else { "tiff" };
        let p = dir.path().join(format!("b{k}.{ext}"));
        img.save(&p).unwrap();
        paths.push(p);
    }
    let exposures: Vec<String> = t.iter().map(|t| format!("{t}")).collect();
    let out_path = dir.path().join("m16.exr");
    let mut args = vec!["merge".to_string()];
    args.extend(paths.iter().map(|p| s(p).to_string()));
    args.extend([
        "--exposures".into(),
        exposures.join(","),
        "--response-in".into(),
        "srgb".into(),
    ]);
    args.extend([
        "--absolute-ev100".into(),
        format!("{}", evs[0]),
        "-o".into(),
        s(&out_path).into(),
    ]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = ok(&velum(&args));
    assert!(out.contains("16-bit"), "{out}");
    let merged = read_rgb(&out_path).unwrap();
    let brackets: Vec<LdrImage> = paths.iter().map(|p| LdrImage::read(p).unwrap()).collect();
    let abs = log_error(&merged.pixels, &probe, &brackets, false);
    eprintln!(
        "16-bit sRGB, 3 EV: absolute median {:.5} p99 {:.5} stop",
        abs.median_stop, abs.p99_stop
    );
    assert!(abs.median_stop < 0.005 && abs.p99_stop < 0.02, "{abs:?}");
}

fn png(path: &Path, w: u32, h: u32, v: u8) {
    image::RgbImage::from_pixel(w, h, image::Rgb([v, v, v]))
        .save(path)
        .unwrap();
}

#[test]
fn bad_inputs_are_refused_with_the_file_named_and_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (a, b, c) = (d.join("a.png"), d.join("b.png"), d.join("c.png"));
    png(&a, 8, 4, 60);
    png(&b, 8, 4, 120);
    png(&c, 6, 4, 120);
    let out = d.join("out.exr");
    let o = s(&out);

    // No exposure anywhere.
    let e = fails(&velum(&["merge", s(&a), s(&b), "-o", o]));
    assert!(e.contains("a.png") && e.contains("no exposure time"), "{e}");
    // One bracket: needs a response; with one it works.
    let e = fails(&velum(&["merge", s(&a), "--exposures", "1/100", "-o", o]));
    assert!(e.contains("one bracket") && e.contains("a.png"), "{e}");
    assert!(!out.exists());
    ok(&velum(&[
        "merge",
        s(&a),
        "--exposures",
        "1/100",
        "--response-in",
        "srgb",
        "-o",
        o,
    ]));
    std::fs::remove_file(&out).unwrap();
    // Duplicate exposure times only.
    let e = fails(&velum(&[
        "merge",
        s(&a),
        s(&b),
        "--exposures",
        "1/100,1/100",
        "-o",
        o,
    ]));
    assert!(e.contains("same exposure time"), "{e}");
    // Wrong count, bad value.
    let e = fails(&velum(&[
        "merge",
        s(&a),
        s(&b),
        "--exposures",
        "1/100",
        "-o",
        o,
    ]));
    assert!(e.contains("1 times for 2 images"), "{e}");
    let e = fails(&velum(&[
        "merge",
        s(&a),
        s(&b),
        "--exposures",
        "1/100,fast",
        "-o",
        o,
    ]));
    assert!(e.contains("\"fast\""), "{e}");
    // Mismatched sizes.
    let e = fails(&velum(&[
        "merge",
        s(&a),
        s(&c),
        "--exposures",
        "1/100,1/25",
        "-o",
        o,
    ]));
    assert!(
        e.contains("c.png") && e.contains("6×4") && e.contains("8×4"),
        "{e}"
    );
    // Mismatched channel counts (a grey image among RGB).
    let grey = d.join("grey.png");
    image::GrayImage::from_pixel(8, 4, image::Luma([90]))
        .save(&grey)
        .unwrap();
    let e = fails(&velum(&[
        "merge",
        s(&a),
        s(&grey),
        "--exposures",
        "1/100,1/25",
        "-o",
        o,
    ]));
    assert!(e.contains("grey.png") && e.contains("1 channel"), "{e}");
    // Mixed 8- and 16-bit.
    let deep = d.join("deep.png");
    image::ImageBuffer::<image::Rgb<u16>, _>::from_pixel(8, 4, image::Rgb([9000u16; 3]))
        .save(&deep)
        .unwrap();
    let e = fails(&velum(&[
        "merge",
        s(&a),
        s(&deep),
        "--exposures",
        "1/100,1/25",
        "-o",
        o,
    ]));
    assert!(e.contains("deep.png") && e.contains("16-bit"), "{e}");
    // Corrupt and missing files.
    let bad = d.join("bad.jpg");
    std::fs::write(&bad, b"\xFF\xD8\xFFnot really a jpeg").unwrap();
    let e = fails(&velum(&[
        "merge",
        s(&a),
        s(&bad),
        "--exposures",
        "1/100,1/25",
        "-o",
        o,
    ]));
    assert!(e.contains("bad.jpg"), "{e}");
    let e = fails(&velum(&[
        "merge",
        s(&a),
        s(&d.join("nope.png")),
        "--exposures",
        "1/100,1/25",
        "-o",
        o,
    ]));
    assert!(e.contains("nope.png"), "{e}");
    // A float image is not a bracket.
    let hdr = d.join("f.hdr");
    velum::io::ldr::write_radiance_hdr(&hdr, 8, 4, &[[1.0; 3]; 32]).unwrap();
    let e = fails(&velum(&[
        "merge",
        s(&a),
        s(&hdr),
        "--exposures",
        "1/100,1/25",
        "-o",
        o,
    ]));
    assert!(e.contains("f.hdr") && e.contains("8- or 16-bit"), "{e}");
    // Flat images carry no response information.
    let e = fails(&velum(&[
        "merge",
        s(&a),
        s(&b),
        "--exposures",
        "1/100,1/25",
        "-o",
        o,
    ]));
    assert!(e.contains("channel"), "{e}");
    assert!(!out.exists());
    // Bad side-car.
    let sc = d.join("brackets.json");
    std::fs::write(
        &sc,
        r#"{"format":"velum-brackets/1","brackets":[{"file":"a.png","exposure_time_s":-1}]}"#,
    )
    .unwrap();
    let e = fails(&velum(&["merge", "--sidecar", s(&sc), "-o", o]));
    assert!(e.contains("brackets.json") && e.contains("-1"), "{e}");
    // No temporary files left behind.
    let leftovers: Vec<_> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn saturated_and_black_regions_are_flagged_not_nan() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Left half saturated in both, right quarter black in both, the rest a ramp.
    let mk = |gain: f64, path: &Path| {
        let img = image::RgbImage::from_fn(16, 8, |x, _| {
            let v = if x < 8 {
                255
            } else if x >= 12 {
                0
            } else {
                ((x - 7) as f64 * 40.0 * gain).min(255.0) as u8
            };
            image::Rgb([v, v, v])
        });
        img.save(path).unwrap();
    };
    let (a, b) = (d.join("a.png"), d.join("b.png"));
    mk(1.0, &a);
    mk(1.5, &b);
    let out = d.join("o.exr");
    let mask = d.join("mask.png");
    let text = ok(&velum(&[
        "merge",
        s(&a),
        s(&b),
        "--exposures",
        "1/100,1/50",
        "--response-in",
        "srgb",
        "-o",
        s(&out),
        "--mask",
        s(&mask),
    ]));
    assert!(
        text.contains("saturated in every bracket: 64 pixels")
            && text.contains("black in every bracket: 32 pixels"),
        "{text}"
    );
    let m = read_rgb(&out).unwrap();
    assert!(
        m.pixels
            .iter()
            .flatten()
            .all(|v| v.is_finite() && *v >= 0.0)
    );
    let mk = image::open(&mask).unwrap().to_rgb8();
    assert_eq!(mk.get_pixel(0, 0).0, [255, 0, 0]);
    assert_eq!(mk.get_pixel(15, 0).0, [0, 0, 255]);
    assert_eq!(mk.get_pixel(9, 0).0, [0, 0, 0]);
}

#[test]
fn non_finite_exr_is_refused_and_tonemap_works() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let nan = d.join("nan.exr");
    let mut px = vec![[1.0f32; 3]; 8];
    px[5] = [f32::INFINITY, 0.0, 0.0];
    write_rgb(&nan, 4, 2, &px, &Metadata::velum(), ExrPrecision::F32, true).unwrap();
    let e = fails(&velum(&["brackets", s(&nan), "-o", s(&d.join("b"))]));
    assert!(e.contains("nan.exr") && e.contains("(1, 1)"), "{e}");
    let png = d.join("t.png");
    let e = fails(&velum(&["tonemap", s(&nan), "-o", s(&png)]));
    assert!(e.contains("nan.exr"), "{e}");
    assert!(!png.exists());

    let (probe_path, _) = write_probe(d);
    for op in ["linear", "reinhard", "reinhard-extended", "aces", "agx"] {
        let out = ok(&velum(&[
            "tonemap",
            s(&probe_path),
            "--auto",
            "--operator",
            op,
            "-o",
            s(&png),
        ]));
        assert!(out.contains("EV100"), "{out}");
        let img = image::open(&png).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (W as u32, (W / 2) as u32));
    }
    // Exposure matching: a camera at EV100 14 with the sRGB response records exactly a bracket.
    ok(&velum(&[
        "tonemap",
        s(&probe_path),
        "--ev100",
        "14",
        "--operator",
        "camera",
        "-o",
        s(&png),
    ]));
    let bdir = d.join("b14");
    ok(&velum(&[
        "brackets",
        s(&probe_path),
        "--base-ev100",
        "14",
        "--ev",
        "0",
        "-o",
        s(&bdir),
    ]));
    let a = image::open(&png).unwrap().to_rgb8();
    let b = image::open(bdir.join("ev+0.png")).unwrap().to_rgb8();
    assert_eq!(a, b);
    // A photo without EXIF cannot give its exposure.
    let e = fails(&velum(&[
        "tonemap",
        s(&probe_path),
        "--exif",
        s(&bdir.join("ev+0.png")),
        "-o",
        s(&png),
    ]));
    assert!(e.contains("ev+0.png") && e.contains("ExposureTime"), "{e}");
}

/// Hand-held brackets: one exposure shifted by a few pixels is put back by `--align` (Ward's
/// median threshold bitmaps) and the merge is better for it.
#[test]
fn align_puts_back_a_shifted_bracket() {
    let dir = tempfile::tempdir().unwrap();
    let probe = sky_probe(W);
    let h = W / 2;
    let evs = [12.0, 14.0, 16.0];
    let mut paths = Vec::new();
    for (k, ev) in evs.iter().enumerate() {
        let mut codes = velum::hdr::brackets::render_bracket(
            &probe,
            *ev,
            &velum::hdr::response::Response::Srgb,
        );
        if k == 2 {
            // Camera moved: content 3 px right and 2 px up.
            let src = codes.clone();
            for y in 0..h {
                for x in 0..W {
                    let (xs, ys) = (
                        (x as i64 - 3).clamp(0, W as i64 - 1) as usize,
                        (y + 2).min(h - 1),
                    );
                    codes[3 * (y * W + x)..3 * (y * W + x) + 3]
                        .copy_from_slice(&src[3 * (ys * W + xs)..3 * (ys * W + xs) + 3]);
                }
            }
        }
        let p = dir.path().join(format!("h{k}.png"));
        velum::io::ldr::write_png_rgb8(&p, W, h, &codes).unwrap();
        paths.push(p);
    }
    let t: Vec<String> = times(&evs).iter().map(|t| format!("{t}")).collect();
    let run = |align: bool, out: &Path| -> Output {
        let mut args: Vec<String> = vec!["merge".into()];
        args.extend(paths.iter().map(|p| s(p).to_string()));
        args.extend([
            "--exposures".into(),
            t.join(","),
            "--response-in".into(),
            "srgb".into(),
            "-o".into(),
            s(out).into(),
        ]);
        if align {
            args.push("--align".into());
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        velum(&args)
    };
    let (a, b) = (dir.path().join("aligned.exr"), dir.path().join("raw.exr"));
    let o = run(true, &a);
    ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("h2.png: shifted by (-3, 2) px"), "{err}");
    ok(&run(false, &b));
    let brackets: Vec<LdrImage> = paths.iter().map(|p| LdrImage::read(p).unwrap()).collect();
    let ea = log_error(&read_rgb(&a).unwrap().pixels, &probe, &brackets[..2], true);
    let eb = log_error(&read_rgb(&b).unwrap().pixels, &probe, &brackets[..2], true);
    eprintln!(
        "align: p99 {:.4} stop aligned vs {:.4} not",
        ea.p99_stop, eb.p99_stop
    );
    assert!(ea.p99_stop < 0.1 && eb.p99_stop > 0.5, "{ea:?} {eb:?}");
}
