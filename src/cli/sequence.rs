//! `velum probe --from … --to … --every … -o DIR`: one probe per step (EXR + JSON side-car),
//! parallel across steps, resumable (a step whose files are there and valid is skipped), with
//! `--shard i/n`, an index (JSON and CSV) and a tone-mapped contact sheet.

use std::path::{Path, PathBuf};

use super::progress::progress_bar;
use anyhow::{Context, Result, bail};
use chrono::{DateTime, Utc};
use rayon::prelude::*;
use serde_json::{Value, json};

use super::probe::{ProbeArgs, render_request, resolve_request};
use crate::hdr::preview::{Meter, preview};
use crate::hdr::tonemap::Operator;
use crate::io::atomic::write_bytes_atomically;
use crate::io::clobber::Outputs;
use crate::io::epw::EpwFile;
use crate::io::exr::read_rgb;
use crate::io::ldr::write_png_rgb8;
use crate::io::metadata::MetaValue;
use crate::sky::sequence::{Shard, contact_sheet, parse_every, step_stem, steps, thumbnail};
use crate::time::{format_utc_iso, parse_date, parse_time_of_day, parse_utc_iso};

/// Index columns, in order.
const COLUMNS: [&str; 12] = [
    "utc",
    "sun_utc",
    "sun_elevation_deg",
    "sun_azimuth_deg",
    "E_sun_lux",
    "E_sky_lux",
    "E_total_lux",
    "direct_normal_lux",
    "dhi_lux",
    "dni_lux",
    "file",
    "status",
];

/// Parses a `--from`/`--to` value: an ISO UTC instant (with Z or an offset), or a local
/// `YYYY-MM-DDTHH:MM[:SS]` in the EPW file's local standard time or the site's zone.
fn parse_bound(text: &str, args: &ProbeArgs, epw: Option<&EpwFile>) -> Result<DateTime<Utc>> {
    if let Ok(t) = parse_utc_iso(text) {
        return Ok(t);
    }
    let (d, t) = text.split_once(['T', ' ']).with_context(|| {
        format!("`{text}`: expected YYYY-MM-DDTHH:MM (local) or an ISO UTC instant")
    })?;
    let (date, time) = (parse_date(d)?, parse_time_of_day(t)?);
    Ok(match epw {
        Some(file) => file.from_local_standard(date.and_time(time)),
        None => {
            let zone = args.sky.place.request().resolve()?.zone();
            crate::time::local_to_utc(date, time, &zone, args.sky.when.fold)?
        }
    })
}

/// Whether a step's files are there, whole and made from the same inputs: the EXR reads, has
/// the width asked, the step's instant and the request's fingerprint (sun, weather, EPW record,
/// model, quality, size: see `ProbeRequest::fingerprint`), and the side-car parses and agrees.
fn valid_step(
    exr: &Path,
    json: &Path,
    width: usize,
    utc: &str,
    fingerprint: &str,
) -> Option<Value> {
    let value: Value = serde_json::from_slice(&std::fs::read(json).ok()?).ok()?;
    if value.get("utc").and_then(Value::as_str) != Some(utc)
        || value.get("inputs_fingerprint").and_then(Value::as_str) != Some(fingerprint)
    {
        return None;
    }
    let image = read_rgb(exr).ok()?;
    if image.width != width || image.height != width / 2 {
        return None;
    }
    let same = |key: &str, wanted: &str| matches!(image.metadata.get(key), Some(MetaValue::Text(t)) if t == wanted);
    (same("utc", utc) && same("inputs_fingerprint", fingerprint)).then_some(value)
}

fn row_of(value: &Value, utc: &str, file: &str, status: &str) -> Vec<String> {
    COLUMNS
        .iter()
        .map(|c| match *c {
            "utc" => utc.to_string(),
            "file" => file.to_string(),
            "status" => status.to_string(),
            key => match value.get(key) {
                Some(Value::Number(n)) => n.to_string(),
                Some(Value::String(s)) => s.clone(),
                _ => String::new(),
            },
        })
        .collect()
}

/// Runs the sequence mode of `velum probe`.
pub fn run_sequence(args: &ProbeArgs) -> Result<()> {
    let (Some(from), Some(to)) = (&args.from, &args.to) else {
        bail!("a sequence needs both --from and --to");
    };
    let epw = args.sky.request().read_epw()?;
    let from = parse_bound(from, args, epw.as_ref())?;
    let to = parse_bound(to, args, epw.as_ref())?;
    let every = parse_every(&args.every)?;
    let shard = match &args.shard {
        Some(s) => Shard::parse(s)?,
        None => Shard::ALL,
    };
    let all = steps(from, to, every)?;
    let mine: Vec<(usize, DateTime<Utc>)> = all
        .iter()
        .enumerate()
        .filter(|(k, _)| shard.owns(*k))
        .map(|(k, t)| (k, *t))
        .collect();
    let dir = args.output.clone();
    let suffix = shard.suffix();
    let mut planned = Outputs::new();
    planned.in_dir(
        "-o",
        &dir,
        [
            format!("index{suffix}.csv"),
            format!("index{suffix}.json"),
            format!("contact{suffix}.png"),
        ],
    );
    for (_, t) in &mine {
        let stem = step_stem(t);
        planned.in_dir("-o", &dir, [format!("{stem}.exr"), format!("{stem}.json")]);
    }
    planned.check(&super::probe::sky_inputs(&args.sky))?;
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let bar = progress_bar(
        args.quiet,
        mine.len() as u64,
        "{bar:40} {pos}/{len} probes, {elapsed} elapsed, ETA {eta} {msg}",
    );
    let results: Vec<(usize, Vec<String>, Option<String>)> = mine
        .par_iter()
        .map(|(k, t)| {
            let utc = format_utc_iso(t);
            let stem = step_stem(t);
            let exr = dir.join(format!("{stem}.exr"));
            let json = dir.join(format!("{stem}.json"));
            let file = format!("{stem}.exr");
            let mut step = args.clone();
            step.output = exr.clone();
            step.json = Some(json.clone());
            step.png = None;
            step.hdr = None;
            step.cube = None;
            step.quiet = true;
            let resolved = resolve_request(&step, epw.as_ref(), Some(*t));
            let fingerprint = resolved.as_ref().map(|(_, r)| r.fingerprint()).ok();
            let valid = fingerprint
                .as_deref()
                .and_then(|f| valid_step(&exr, &json, args.width, &utc, f));
            let out = if let Some(value) = valid {
                (*k, row_of(&value, &utc, &file, "skipped (valid)"), None)
            } else {
                match resolved
                    .and_then(|(sky, request)| render_request(&step, &sky, &request))
                    .and_then(|_| {
                        let bytes = std::fs::read(&json)
                            .with_context(|| format!("cannot read {}", json.display()))?;
                        Ok(serde_json::from_slice::<Value>(&bytes)?)
                    }) {
                    Ok(value) => (*k, row_of(&value, &utc, &file, "written"), None),
                    Err(e) => {
                        let msg = format!("{e:#}");
                        (
                            *k,
                            row_of(&Value::Null, &utc, "", &format!("error: {msg}")),
                            Some(msg),
                        )
                    }
                }
            };
            bar.inc(1);
            out
        })
        .collect();
    bar.finish_and_clear();
    let mut results = results;
    results.sort_by_key(|r| r.0);
    // Index: CSV and JSON.
    let mut csv_bytes = Vec::new();
    {
        let mut w = csv::Writer::from_writer(&mut csv_bytes);
        w.write_record(COLUMNS)?;
        for (_, row, _) in &results {
            w.write_record(row)?;
        }
        w.flush()?;
    }
    write_bytes_atomically(&dir.join(format!("index{suffix}.csv")), &csv_bytes)?;
    let rows: Vec<Value> = results
        .iter()
        .map(|(k, row, _)| {
            let mut m = serde_json::Map::new();
            m.insert("step".into(), json!(k));
            for (c, v) in COLUMNS.iter().zip(row) {
                let value = v
                    .parse::<f64>()
                    .map(|x| json!(x))
                    .unwrap_or_else(|_| json!(v));
                m.insert((*c).into(), value);
            }
            Value::Object(m)
        })
        .collect();
    let index = json!({
        "from": format_utc_iso(&from),
        "to": format_utc_iso(&to),
        "every_s": every.num_seconds(),
        "steps_total": all.len(),
        "shard": {"index": shard.index, "count": shard.count},
        "width": args.width,
        "epw": args.sky.epw.as_ref().map(|p| p.display().to_string()),
        "steps": rows,
    });
    write_bytes_atomically(
        &dir.join(format!("index{suffix}.json")),
        serde_json::to_string_pretty(&index)?.as_bytes(),
    )?;
    write_contact_sheet(&dir, &suffix, &results, every.num_seconds(), args.ev100)?;
    let failed: Vec<&String> = results.iter().filter_map(|r| r.2.as_ref()).collect();
    if !args.quiet {
        let skipped = results
            .iter()
            .filter(|r| r.1[11].starts_with("skipped"))
            .count();
        eprintln!(
            "{} steps of {} (shard {}/{}): {} written, {} skipped as already valid, {} failed → {}",
            results.len(),
            all.len(),
            shard.index,
            shard.count,
            results.len() - skipped - failed.len(),
            skipped,
            failed.len(),
            dir.display()
        );
    }
    if let Some(first) = failed.first() {
        bail!(
            "{} of {} steps failed; first: {first}",
            failed.len(),
            results.len()
        );
    }
    Ok(())
}

fn write_contact_sheet(
    dir: &Path,
    suffix: &str,
    results: &[(usize, Vec<String>, Option<String>)],
    every_s: i64,
    ev100: Option<f64>,
) -> Result<()> {
    let n = results.len();
    let tw = if n <= 48 {
        128
    } else if n <= 800 {
        64
    } else {
        32
    };
    let th = tw / 2;
    let tiles: Vec<Option<Vec<[f32; 3]>>> = results
        .par_iter()
        .map(|(_, row, _)| {
            if row[10].is_empty() {
                return None;
            }
            let image = read_rgb(&dir.join(&row[10])).ok()?;
            Some(thumbnail(&image.pixels, image.width, image.height, tw, th))
        })
        .collect();
    // One exposure for the sheet: metered on the brightest tile's upper half.
    let skies: Vec<&[[f32; 3]]> = tiles.iter().flatten().map(|t| &t[..tw * th / 2]).collect();
    let rule = match ev100 {
        Some(ev) => Meter::Ev100(ev),
        None => Meter::Brightest(&skies),
    };
    let per_day = (86_400 / every_s.max(1)) as usize;
    let columns = if every_s < 86_400 && (2..=96).contains(&per_day) {
        per_day
    } else {
        (n as f64).sqrt().ceil() as usize
    };
    let sheet = contact_sheet(&tiles, tw, th, columns);
    let mut picture = preview(&sheet.linear, sheet.width, &rule, Operator::Aces);
    picture.paint(&sheet.missing, [40, 40, 40]);
    let (w, h, bytes) = (picture.width, picture.height, picture.rgb8);
    let path: PathBuf = dir.join(format!("contact{suffix}.png"));
    write_png_rgb8(&path, w, h, &bytes)?;
    Ok(())
}
