//! Rows: silent nonsense that must be refused — values that used to give a black, white,
//! all-zero or overflowing output (or a file of another format than its name) with exit 0.

use std::path::Path;

use velum::io::exr::{ExrPrecision, write_rgb};
use velum::io::metadata::Metadata;

use super::fixtures::{bake_with, brackets, merge_with, png, points, probe, scene, scene_with};
use super::{Row, args, at};

/// `velum prt` of the fixture scene with `extra` appended to its part.
fn prt_scene_with(dir: &Path, extra: &str) -> Vec<String> {
    let s = scene_with(dir, extra);
    args(["prt", &s, "-o", &at(dir, "out.prt")])
}

/// A one-triangle OBJ `tri.obj` whose material's diffuse colour is `kd`, with its `tri.mtl`.
fn obj_with_kd(dir: &Path, kd: &str) -> String {
    std::fs::write(dir.join("tri.mtl"), format!("newmtl stone\nKd {kd}\n")).unwrap();
    std::fs::write(
        dir.join("tri.obj"),
        "mtllib tri.mtl\no slab\nv 0 0 0\nv 1 0 0\nv 0 0 -1\nusemtl stone\nf 1 2 3\n",
    )
    .unwrap();
    at(dir, "tri.obj")
}

/// A one-triangle glTF `tri.gltf` (buffer `tri.bin`) whose material's base colour is `rgb`.
fn gltf_with_base_colour(dir: &Path, rgb: &str) -> String {
    let mut bin = Vec::new();
    for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0] {
        bin.extend_from_slice(&v.to_le_bytes());
    }
    std::fs::write(dir.join("tri.bin"), &bin).unwrap();
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
"nodes":[{{"mesh":0,"name":"slab"}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"material":0}}]}}],
"materials":[{{"pbrMetallicRoughness":{{"baseColorFactor":[{rgb},1.0]}}}}],
"buffers":[{{"uri":"tri.bin","byteLength":36}}],
"bufferViews":[{{"buffer":0,"byteLength":36}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,-1],"max":[1,0,0]}}]}}"#
    );
    std::fs::write(dir.join("tri.gltf"), json).unwrap();
    at(dir, "tri.gltf")
}

/// A side-car `brackets.json` for the fixture brackets with `entries` as its bracket list
/// (`{n}` in each is the bracket's index).
fn sidecar(dir: &Path, entry: fn(usize) -> String) -> String {
    brackets(dir);
    let list: Vec<String> = (0..3).map(entry).collect();
    std::fs::write(
        dir.join("brackets.json"),
        format!(
            "{{\"format\": \"velum-brackets/1\", \"brackets\": [{}]}}",
            list.join(", ")
        ),
    )
    .unwrap();
    at(dir, "brackets.json")
}

/// `velum illuminance` of the fixture scene and points with `extra` flags.
fn illuminance_with(dir: &Path, extra: &[&str]) -> Vec<String> {
    let mut a = args(["illuminance", &scene(dir), "--points", &points(dir)]);
    a.extend(args(extra.iter().copied()));
    a
}

/// `velum probe` for Aspendos at noon with `extra` flags (which give -o).
fn probe_with(extra: &[&str]) -> Vec<String> {
    let mut a = args([
        "probe",
        "--site",
        "aspendos",
        "--date",
        "2025-06-21",
        "--time",
        "12:00",
        "--width",
        "64",
    ]);
    a.extend(args(extra.iter().copied()));
    a
}

/// A 16 × 8 probe `bad.exr` of sky 100 cd/m² with `value` at pixel (5, 3).
fn probe_with_pixel(dir: &Path, value: f32) -> String {
    let mut px = vec![[100.0f32; 3]; 16 * 8];
    px[3 * 16 + 5] = [value, 100.0, 100.0];
    write_rgb(
        &dir.join("bad.exr"),
        16,
        8,
        &px,
        &Metadata::velum(),
        ExrPrecision::F32,
        true,
    )
    .unwrap();
    at(dir, "bad.exr")
}

pub const ROWS: &[Row] = &[
    // Albedo from a scene TOML, an OBJ material and a glTF material.
    Row::refused(
        "scene TOML albedo = [nan, 0.5, 0.5]",
        |d| prt_scene_with(d, "albedo = [nan, 0.5, 0.5]"),
        &["scene.toml", "part 0", "albedo [NaN, 0.5, 0.5]", "[0, 1]"],
    ),
    Row::refused(
        "scene TOML albedo = [-1, 5, 0.5]",
        |d| prt_scene_with(d, "albedo = [-1, 5, 0.5]"),
        &["scene.toml", "part 0", "albedo [-1.0, 5.0, 0.5]", "[0, 1]"],
    ),
    Row::refused(
        "scene TOML albedo = [0.5, 0.5, 1.5]",
        |d| prt_scene_with(d, "albedo = [0.5, 0.5, 1.5]"),
        &["scene.toml", "albedo [0.5, 0.5, 1.5]", "[0, 1]"],
    ),
    Row::refused(
        "scene TOML albedo = [inf, 0.5, 0.5] (bake)",
        |d| {
            let s = scene_with(d, "albedo = [inf, 0.5, 0.5]");
            args(["bake", &s, "-o", &at(d, "out"), "--sky-width", "16"])
        },
        &["scene.toml", "albedo [inf, 0.5, 0.5]", "[0, 1]"],
    ),
    Row::refused(
        "OBJ material Kd -1 0.5 0.5",
        |d| {
            let o = obj_with_kd(d, "-1 0.5 0.5");
            args(["prt", &o, "-o", &at(d, "out.prt")])
        },
        &["tri.obj", "slab", "albedo [-1.0, 0.5, 0.5]", "[0, 1]"],
    ),
    Row::refused(
        "OBJ material Kd 2 0.5 0.5",
        |d| {
            let o = obj_with_kd(d, "2 0.5 0.5");
            args(["prt", &o, "-o", &at(d, "out.prt")])
        },
        &["tri.obj", "slab", "albedo [2.0, 0.5, 0.5]", "[0, 1]"],
    ),
    Row::refused(
        "OBJ through a scene TOML: material Kd -1 0.5 0.5",
        |d| {
            obj_with_kd(d, "-1 0.5 0.5");
            std::fs::write(d.join("s.toml"), "[[part]]\nfile = \"tri.obj\"\n").unwrap();
            args(["prt", &at(d, "s.toml"), "-o", &at(d, "out.prt")])
        },
        &["tri.obj", "albedo [-1.0, 0.5, 0.5]", "[0, 1]"],
    ),
    Row::refused(
        "glTF baseColorFactor [-1, 0.5, 0.5]",
        |d| {
            let g = gltf_with_base_colour(d, "-1.0, 0.5, 0.5");
            args(["prt", &g, "-o", &at(d, "out.prt")])
        },
        &["tri.gltf", "slab", "albedo [-1.0, 0.5, 0.5]", "[0, 1]"],
    ),
    Row::refused(
        "glTF baseColorFactor [0.5, 3, 0.5]",
        |d| {
            let g = gltf_with_base_colour(d, "0.5, 3.0, 0.5");
            args(["prt", &g, "-o", &at(d, "out.prt")])
        },
        &["tri.gltf", "albedo [0.5, 3.0, 0.5]", "[0, 1]"],
    ),
    // Absolute calibration of merge.
    Row::refused(
        "merge --absolute-ev100 NaN",
        |d| merge_with(d, &["--absolute-ev100", "NaN"]),
        &["--absolute-ev100 NaN", "[-20, 40]"],
    ),
    Row::refused(
        "merge --absolute-ev100 1e6",
        |d| merge_with(d, &["--absolute-ev100", "1e6"]),
        &["--absolute-ev100 1000000", "[-20, 40]"],
    ),
    Row::refused(
        "merge --absolute-ev100 -1e6",
        |d| merge_with(d, &["--absolute-ev100=-1e6"]),
        &["--absolute-ev100 -1000000", "[-20, 40]"],
    ),
    Row::refused(
        "merge --absolute-ev100 inf",
        |d| merge_with(d, &["--absolute-ev100", "inf"]),
        &["--absolute-ev100 inf", "[-20, 40]"],
    ),
    Row::refused(
        "merge --absolute-ref-cdm2 0",
        |d| merge_with(d, &["--absolute-ref-cdm2", "0"]),
        &["--absolute-ref-cdm2 0", "> 0"],
    ),
    Row::refused(
        "merge --absolute-ref-cdm2 -5",
        |d| merge_with(d, &["--absolute-ref-cdm2=-5"]),
        &["--absolute-ref-cdm2 -5", "> 0"],
    ),
    Row::refused(
        "merge --absolute-ref-cdm2 NaN",
        |d| merge_with(d, &["--absolute-ref-cdm2", "NaN"]),
        &["--absolute-ref-cdm2 NaN", "> 0"],
    ),
    Row::refused(
        "merge --exposures with 1e-300 s",
        |d| {
            let mut a = vec!["merge".to_string()];
            a.extend(brackets(d));
            a.extend(args(["--exposures", "1e-300,0.004,0.016", "-o"]));
            a.push(at(d, "out.exr"));
            a
        },
        &["1e-300", "1e-12"],
    ),
    Row::refused(
        "merge side-car exposure_time_s 1e-300",
        |d| {
            let sc = sidecar(d, |k| {
                let t = if k == 0 { "1e-300" } else { "0.004" };
                format!("{{\"file\": \"b{k}.png\", \"exposure_time_s\": {t}}}")
            });
            args(["merge", "--sidecar", &sc, "-o", &at(d, "out.exr")])
        },
        &["brackets.json", "b0.png", "exposure_time_s 1e-300", "1e-12"],
    ),
    Row::refused(
        "merge side-car exposure_time_s 1e300",
        |d| {
            let sc = sidecar(d, |k| {
                let t = if k == 1 { "1e300" } else { "0.004" };
                format!("{{\"file\": \"b{k}.png\", \"exposure_time_s\": {t}}}")
            });
            args(["merge", "--sidecar", &sc, "-o", &at(d, "out.exr")])
        },
        &["brackets.json", "b1.png", "exposure_time_s 1e300"],
    ),
    Row::refused(
        "merge side-car ev100 1e6",
        |d| {
            let sc = sidecar(d, |k| {
                format!(
                    "{{\"file\": \"b{k}.png\", \"exposure_time_s\": 0.00{}, \"ev100\": 1e6}}",
                    k + 1
                )
            });
            args(["merge", "--sidecar", &sc, "-o", &at(d, "out.exr")])
        },
        &["brackets.json", "b0.png", "ev100 1000000", "[-20, 40]"],
    ),
    Row::refused(
        "merge side-car f_number -8",
        |d| {
            brackets(d);
            std::fs::write(
                d.join("brackets.json"),
                "{\"format\": \"velum-brackets/1\", \"f_number\": -8, \"brackets\": [\
                 {\"file\": \"b0.png\", \"exposure_time_s\": 0.001},\
                 {\"file\": \"b1.png\", \"exposure_time_s\": 0.004},\
                 {\"file\": \"b2.png\", \"exposure_time_s\": 0.016}]}",
            )
            .unwrap();
            args([
                "merge",
                "--sidecar",
                &at(d, "brackets.json"),
                "-o",
                &at(d, "out.exr"),
            ])
        },
        &["brackets.json", "f_number -8"],
    ),
    // Response recovery and alignment.
    Row::refused(
        "merge --samples 0",
        |d| merge_with(d, &["--samples", "0"]),
        &["--samples 0", "at least 16"],
    ),
    Row::refused(
        "merge --samples 5 (below the solve's minimum)",
        |d| merge_with(d, &["--samples", "5"]),
        &["--samples 5", "at least 16"],
    ),
    Row::refused(
        "merge --align on 1×1 images",
        |d| {
            let mut a = vec!["merge".to_string()];
            for (k, v) in [20u8, 80, 200].iter().enumerate() {
                a.push(png(d, &format!("p{k}.png"), 1, 1, *v));
            }
            a.extend(args([
                "--exposures",
                "0.001,0.004,0.016",
                "--response-in",
                "srgb",
                "--align",
                "-o",
            ]));
            a.push(at(d, "out.exr"));
            a
        },
        &["--align", "p0.png", "1×1", "at least 8×8"],
    ),
    Row::refused(
        "merge --align on 16×4 images",
        |d| {
            let mut a = vec!["merge".to_string()];
            for (k, v) in [20u8, 80, 200].iter().enumerate() {
                a.push(png(d, &format!("p{k}.png"), 16, 4, *v));
            }
            a.extend(args(["--exposures", "0.001,0.004,0.016", "--align", "-o"]));
            a.push(at(d, "out.exr"));
            a
        },
        &["--align", "16×4", "at least 8×8"],
    ),
    // Output names whose extension says another format.
    Row::refused(
        "merge -o out.png (writes EXR)",
        |d| {
            let mut a = merge_with(d, &[]);
            let n = a.len();
            a[n - 1] = at(d, "out.png");
            a
        },
        &["-o", "out.png", ".exr"],
    ),
    Row::refused(
        "merge --png preview.exr",
        |d| merge_with(d, &["--png", &at(d, "preview.exr")]),
        &["--png", "preview.exr", ".png"],
    ),
    Row::refused(
        "merge --mask mask.jpg",
        |d| merge_with(d, &["--mask", &at(d, "mask.jpg")]),
        &["--mask", "mask.jpg", ".png"],
    ),
    Row::refused(
        "merge --response-out curve.json",
        |d| merge_with(d, &["--response-out", &at(d, "curve.json")]),
        &["--response-out", "curve.json", ".csv"],
    ),
    Row::refused(
        "probe -o x.png (writes EXR)",
        |d| probe_with(&["-o", &at(d, "x.png")]),
        &["-o", "x.png", ".exr", "--png", "--hdr", "--cube"],
    ),
    Row::refused(
        "probe -o x (no extension)",
        |d| probe_with(&["-o", &at(d, "x")]),
        &["-o", "no extension", ".exr"],
    ),
    Row::refused(
        "probe --hdr x.exr",
        |d| probe_with(&["-o", &at(d, "p.exr"), "--hdr", &at(d, "x.exr")]),
        &["--hdr", "x.exr", ".hdr"],
    ),
    Row::refused(
        "probe --png x.jpg",
        |d| probe_with(&["-o", &at(d, "p.exr"), "--png", &at(d, "x.jpg")]),
        &["--png", "x.jpg", ".png"],
    ),
    Row::refused(
        "relight -o out.txt",
        |d| {
            std::fs::write(d.join("s.prt"), b"not read").unwrap();
            std::fs::write(d.join("sky.json"), "{}").unwrap();
            args([
                "relight",
                &at(d, "s.prt"),
                "--sh",
                &at(d, "sky.json"),
                "-o",
                &at(d, "out.txt"),
            ])
        },
        &["-o", "out.txt", ".ply", ".csv"],
    ),
    Row::refused(
        "tonemap -o t.exr (writes PNG)",
        |d| args(["tonemap", &probe(d), "-o", &at(d, "t.exr")]),
        &["-o", "t.exr", ".png"],
    ),
    Row::refused(
        "sh project --json sh.txt",
        |d| args(["sh", "project", &probe(d), "--json", &at(d, "sh.txt")]),
        &["--json", "sh.txt", ".json"],
    ),
    Row::refused(
        "render -o r.jpg (writes PNG)",
        |d| {
            let s = scene(d);
            args(["render", &s, "-o", &at(d, "r.jpg")])
        },
        &["-o", "r.jpg", ".png"],
    ),
    // Exposure values.
    Row::refused(
        "probe --png --ev100 NaN",
        |d| {
            probe_with(&[
                "-o",
                &at(d, "p.exr"),
                "--png",
                &at(d, "p.png"),
                "--ev100",
                "NaN",
            ])
        },
        &["--ev100 NaN", "[-20, 40]"],
    ),
    Row::refused(
        "probe --ev100 1e6",
        |d| {
            probe_with(&[
                "-o",
                &at(d, "p.exr"),
                "--png",
                &at(d, "p.png"),
                "--ev100",
                "1e6",
            ])
        },
        &["--ev100 1000000", "[-20, 40]"],
    ),
    Row::refused(
        "render --ev100 NaN",
        |d| {
            let s = scene(d);
            args(["render", &s, "--ev100", "NaN", "-o", &at(d, "r.png")])
        },
        &["--ev100 NaN", "[-20, 40]"],
    ),
    Row::refused(
        "render --ev100 -1e6",
        |d| {
            let s = scene(d);
            args(["render", &s, "--ev100=-1e6", "-o", &at(d, "r.png")])
        },
        &["--ev100 -1000000", "[-20, 40]"],
    ),
    Row::refused(
        "tonemap --ev100 NaN",
        |d| {
            args([
                "tonemap",
                &probe(d),
                "--ev100",
                "NaN",
                "-o",
                &at(d, "t.png"),
            ])
        },
        &["--ev100 NaN", "[-20, 40]"],
    ),
    Row::refused(
        "tonemap --ev100 100",
        |d| {
            args([
                "tonemap",
                &probe(d),
                "--ev100",
                "100",
                "-o",
                &at(d, "t.png"),
            ])
        },
        &["--ev100 100", "[-20, 40]"],
    ),
    Row::refused(
        "brackets --base-ev100 NaN",
        |d| {
            args([
                "brackets",
                &probe(d),
                "--base-ev100",
                "NaN",
                "-o",
                &at(d, "out"),
            ])
        },
        &["--base-ev100 NaN", "[-20, 40]"],
    ),
    Row::refused(
        "brackets --base-ev100 1e6",
        |d| {
            args([
                "brackets",
                &probe(d),
                "--base-ev100",
                "1e6",
                "-o",
                &at(d, "out"),
            ])
        },
        &["--base-ev100 1000000", "[-20, 40]"],
    ),
    Row::refused(
        "brackets --ev 1e6",
        |d| args(["brackets", &probe(d), "--ev", "1e6", "-o", &at(d, "out")]),
        &["--ev 1e6", "EV100", "[-20, 40]"],
    ),
    Row::refused(
        "brackets --ev -1e6:0:1e6",
        |d| {
            args([
                "brackets",
                &probe(d),
                "--ev=-1e6:0:1e6",
                "-o",
                &at(d, "out"),
            ])
        },
        &["--ev -1e6:0:1e6", "[-20, 40]"],
    ),
    Row::refused(
        "brackets --f-number 1e300",
        |d| {
            args([
                "brackets",
                &probe(d),
                "--f-number",
                "1e300",
                "-o",
                &at(d, "out"),
            ])
        },
        &["--f-number", "10000"],
    ),
    // Sample counts, strides, noise and widths of the baker (bake, illuminance, shade-study).
    Row::refused(
        "bake --sun-samples 0",
        |d| bake_with(d, &["--sun-samples", "0"]),
        &["--sun-samples 0", "all-zero"],
    ),
    Row::refused(
        "bake --sky-samples 0",
        |d| bake_with(d, &["--sky-samples", "0"]),
        &["--sky-samples 0", "all-zero"],
    ),
    Row::refused(
        "bake --bounce-samples 0",
        |d| bake_with(d, &["--bounce-samples", "0"]),
        &["--bounce-samples 0", "all-zero"],
    ),
    Row::refused(
        "bake --sky-stride 0",
        |d| bake_with(d, &["--sky-stride", "0"]),
        &["--sky-stride 0", "1 (every texel)"],
    ),
    Row::refused(
        "bake --bounce-stride 0",
        |d| bake_with(d, &["--bounce-stride", "0"]),
        &["--bounce-stride 0", "1 (every texel)"],
    ),
    Row::refused(
        "bake --sky-noise NaN",
        |d| bake_with(d, &["--sky-noise", "NaN"]),
        &["--sky-noise NaN", "≥ 0"],
    ),
    Row::refused(
        "bake --sky-noise -1",
        |d| bake_with(d, &["--sky-noise=-1"]),
        &["--sky-noise -1", "≥ 0"],
    ),
    Row::refused(
        "bake --bounce-noise inf",
        |d| bake_with(d, &["--bounce-noise", "inf"]),
        &["--bounce-noise inf", "≥ 0"],
    ),
    Row::refused(
        "bake --sky-width 0",
        |d| bake_with(d, &["--sky-width", "0"]),
        &["--sky-width 0", "from 8"],
    ),
    Row::refused(
        "bake --sky-width 7 (odd)",
        |d| bake_with(d, &["--sky-width", "7"]),
        &["--sky-width 7", "even"],
    ),
    Row::refused(
        "bake --bounce-resolution NaN",
        |d| bake_with(d, &["--bounce-resolution", "NaN"]),
        &["--bounce-resolution NaN", "positive"],
    ),
    Row::refused(
        "illuminance --sun-samples 0",
        |d| illuminance_with(d, &["--sun-samples", "0"]),
        &["--sun-samples 0", "all-zero"],
    ),
    Row::refused(
        "illuminance --sky-noise NaN",
        |d| illuminance_with(d, &["--sky-noise", "NaN"]),
        &["--sky-noise NaN", "≥ 0"],
    ),
    Row::refused(
        "illuminance --sky-width 0",
        |d| illuminance_with(d, &["--sky-width", "0"]),
        &["--sky-width 0"],
    ),
    Row::refused(
        "illuminance --source-samples 0",
        |d| illuminance_with(d, &["--source-samples", "0"]),
        &["--source-samples 0"],
    ),
    Row::refused(
        "shade-study --sky-samples 0",
        |d| {
            let s = scene(d);
            args([
                "shade-study",
                &s,
                "--sky-samples",
                "0",
                "-o",
                &at(d, "shade.csv"),
            ])
        },
        &["--sky-samples 0", "all-zero"],
    ),
    Row::refused(
        "shade-study --sky-stride 0",
        |d| {
            let s = scene(d);
            args([
                "shade-study",
                &s,
                "--sky-stride",
                "0",
                "-o",
                &at(d, "shade.csv"),
            ])
        },
        &["--sky-stride 0"],
    ),
    Row::refused(
        "bake --bounces 1000",
        |d| bake_with(d, &["--bounces", "1000"]),
        &["--bounces 1000", "0 to 64"],
    ),
    Row::refused(
        "bake --texels-per-m NaN",
        |d| bake_with(d, &["--texels-per-m", "NaN"]),
        &["--texels-per-m NaN", "positive"],
    ),
    Row::refused(
        "prt --rays 0",
        |d| args(["prt", &scene(d), "--rays", "0", "-o", &at(d, "out.prt")]),
        &["--rays 0", "1 to 1048576"],
    ),
    // Radiance maps with negative or non-finite pixels.
    Row::refused(
        "sh project: a negative pixel",
        |d| args(["sh", "project", &probe_with_pixel(d, -3.0)]),
        &["bad.exr", "pixel (5, 3)", "-3.0", "non-negative"],
    ),
    Row::refused(
        "sh project: a NaN pixel",
        |d| args(["sh", "project", &probe_with_pixel(d, f32::NAN)]),
        &["bad.exr", "(5, 3)", "NaN"],
    ),
    Row::refused(
        "sh project: an infinite pixel",
        |d| args(["sh", "project", &probe_with_pixel(d, f32::INFINITY)]),
        &["bad.exr", "(5, 3)", "inf"],
    ),
];
