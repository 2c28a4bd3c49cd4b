//! `velum sun` and `velum sites` as a user runs them: the documented keys, and bad input that
//! is refused with a message naming the value, a non-zero exit and no partial output file.

use std::path::Path;
use std::process::{Command, Output};

fn velum(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_velum"))
        .args(args)
        .output()
        .expect("run velum")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", stderr(o));
    serde_json::from_slice(&o.stdout).expect("JSON on stdout")
}

#[test]
fn readme_main_command_reports_the_day_at_aspendos() {
    let o = velum(&[
        "sun",
        "--site",
        "aspendos",
        "--date",
        "2025-06-21",
        "--rise-set",
        "--json",
    ]);
    let v = json(&o);
    for key in [
        "sunrise_utc",
        "transit_utc",
        "sunset_utc",
        "civil_dawn_utc",
        "astronomical_dusk_utc",
    ] {
        assert!(v[key].is_string(), "{key}: {v}");
    }
    assert_eq!(v["day_type"], "normal");
    // Solstice noon at 36.94° N: 90 − 36.94 + 23.44 ≈ 76.5°.
    let h = v["transit_elevation_deg"].as_f64().unwrap();
    assert!((h - 76.5).abs() < 0.1, "{h}");
    // Sunrise at Aspendos on the solstice is about 05:36 local (+03).
    assert!(
        v["sunrise_local"].as_str().unwrap().contains(" 05:3"),
        "{v}"
    );
    let text = velum(&[
        "sun",
        "--site",
        "aspendos",
        "--date",
        "2025-06-21",
        "--rise-set",
    ]);
    assert!(text.status.success());
    assert!(String::from_utf8_lossy(&text.stdout).contains("sunrise"));
}

#[test]
fn position_json_has_the_contract_keys() {
    let v = json(&velum(&[
        "sun",
        "--lat",
        "39.742476",
        "--lon",
        "-105.1786",
        "--elevation-m",
        "1830.14",
        "--utc",
        "2003-10-17T19:30:30Z",
        "--pressure-hpa",
        "820",
        "--temperature-c",
        "11",
        "--delta-t-s",
        "67",
        "--json",
    ]));
    for key in [
        "zenith_deg",
        "apparent_zenith_deg",
        "azimuth_deg",
        "elevation_deg",
        "apparent_elevation_deg",
        "equation_of_time_min",
        "earth_sun_distance_au",
    ] {
        assert!(v[key].is_f64(), "{key} in {v}");
    }
    assert!((v["apparent_zenith_deg"].as_f64().unwrap() - 50.111622).abs() < 1e-6);
    let geometric = json(&velum(&[
        "sun",
        "--lat",
        "39.742476",
        "--lon",
        "-105.1786",
        "--utc",
        "2003-10-17T19:30:30Z",
        "--no-refraction",
        "--json",
    ]));
    assert_eq!(geometric["zenith_deg"], geometric["apparent_zenith_deg"]);
}

#[test]
fn local_time_in_the_site_zone_and_dst_gap() {
    // 12:00 at Aspendos in June is 09:00 UTC (Europe/Istanbul is +03 since 2016).
    let v = json(&velum(&[
        "sun",
        "--site",
        "aspendos",
        "--date",
        "2025-06-21",
        "--time",
        "12:00",
        "--json",
    ]));
    assert_eq!(v["utc"], "2025-06-21T09:00:00Z");
    // In 2015 Istanbul still kept EU summer time (+03 in summer, +02 in winter).
    let v = json(&velum(&[
        "sun",
        "--site",
        "aspendos",
        "--date",
        "2015-01-10",
        "--time",
        "12:00",
        "--json",
    ]));
    assert_eq!(v["utc"], "2015-01-10T10:00:00Z");
    let o = velum(&[
        "sun",
        "--site",
        "pompeii",
        "--date",
        "2025-03-30",
        "--time",
        "02:30",
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("does not exist"), "{}", stderr(&o));
}

#[test]
fn sites_lists_the_presets() {
    let o = velum(&["sites", "--json"]);
    let v = json(&o);
    let names: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    for want in [
        "aspendos",
        "pompeii",
        "geneva",
        "quito",
        "longyearbyen",
        "mcmurdo",
        "kiritimati",
    ] {
        assert!(names.contains(&want), "{want} missing from {names:?}");
    }
}

#[test]
fn bad_arguments_are_refused_with_the_value_named() {
    let cases: [(&[&str], &str); 6] = [
        (
            &[
                "sun",
                "--lat",
                "91",
                "--lon",
                "0",
                "--utc",
                "2025-01-01T00:00:00Z",
            ],
            "--lat 91",
        ),
        (
            &[
                "sun",
                "--lat",
                "0",
                "--lon",
                "-181",
                "--utc",
                "2025-01-01T00:00:00Z",
            ],
            "--lon -181",
        ),
        (
            &[
                "sun",
                "--lat",
                "0",
                "--lon",
                "0",
                "--utc",
                "6001-01-01T00:00:00Z",
            ],
            "year 6001",
        ),
        (
            &[
                "sun",
                "--lat",
                "0",
                "--lon",
                "0",
                "--utc",
                "-2001-06-01T00:00:00Z",
            ],
            "year -2001",
        ),
        (
            &[
                "sun",
                "--lat",
                "0",
                "--lon",
                "0",
                "--utc",
                "2025-13-01T00:00:00Z",
            ],
            "2025-13-01",
        ),
        (
            &["sun", "--site", "atlantis", "--date", "2025-01-01"],
            "atlantis",
        ),
    ];
    for (args, needle) in cases {
        let o = velum(args);
        assert!(!o.status.success(), "{args:?} should fail");
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    }
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn batch_round_trip_and_bad_rows() {
    let dir = tempfile::tempdir().unwrap();
    let header =
        "id,utc_iso,latitude_deg,longitude_deg,elevation_m,pressure_hpa,temperature_c,delta_t_s\n";
    let good = write(
        dir.path(),
        "good.csv",
        &format!(
            "{header}a,2003-10-17T19:30:30Z,39.742476,-105.1786,1830.14,820,11,67\nb,-2000-03-20T09:00:00Z,36.9,31.2,40,1010,10,\nc,0000-06-21T12:00:00Z,90,180,0,0,10,10580\n"
        ),
    );
    let out = dir.path().join("out.csv");
    let o = velum(&["sun", "--batch", &good, "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "id,utc_iso,latitude_deg,longitude_deg,elevation_m,pressure_hpa,temperature_c,delta_t_s,zenith_deg,apparent_zenith_deg,azimuth_deg,apparent_elevation_deg,equation_of_time_min"
    );
    let first: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(first[0], "a");
    assert!((first[9].parse::<f64>().unwrap() - 50.111622).abs() < 1e-6);
    assert_eq!(lines.count(), 2);

    // Stdout when -o is absent.
    let o = velum(&["sun", "--batch", &good]);
    assert!(o.status.success());
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 4);

    // A bad row: named, non-zero exit, and the previous output left untouched.
    let bad = write(
        dir.path(),
        "bad.csv",
        &format!(
            "{header}a,2003-10-17T19:30:30Z,39.7,-105.2,1830,820,11,67\nb,2003-10-17T19:30:30Z,abc,-105.2,1830,820,11,67\n"
        ),
    );
    let o = velum(&["sun", "--batch", &bad, "-o", out.to_str().unwrap()]);
    assert!(!o.status.success());
    let msg = stderr(&o);
    assert!(
        msg.contains("row 2") && msg.contains("latitude_deg") && msg.contains("abc"),
        "{msg}"
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), text);
    let fresh = dir.path().join("fresh.csv");
    let o = velum(&["sun", "--batch", &bad, "-o", fresh.to_str().unwrap()]);
    assert!(!o.status.success() && !fresh.exists());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        3,
        "no temp file left"
    );

    // Missing columns are listed.
    let missing = write(
        dir.path(),
        "missing.csv",
        "utc_iso,latitude_deg\n2025-01-01T00:00:00Z,1\n",
    );
    let o = velum(&["sun", "--batch", &missing]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("longitude_deg") && stderr(&o).contains("delta_t_s"),
        "{}",
        stderr(&o)
    );

    // An unparsable time names row and value.
    let bad_time = write(
        dir.path(),
        "bad_time.csv",
        &format!("{header}x,yesterday,1,1,0,1010,10,69\n"),
    );
    let o = velum(&["sun", "--batch", &bad_time]);
    assert!(
        !o.status.success() && stderr(&o).contains("yesterday") && stderr(&o).contains("row 1")
    );
}
