//! `velum sites`: the bundled site presets.

use std::io::Write;

use anyhow::Result;
use clap::Args;
use serde_json::{Value, json};

use crate::site::bundled_sites;

/// `velum sites`.
#[derive(Debug, Args)]
pub struct SitesArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &SitesArgs) -> Result<()> {
    let all = bundled_sites();
    let mut out = super::stdout::stdout();
    if args.json {
        let list: Vec<Value> = all
            .iter()
            .map(|s| {
                json!({
                    "name": s.name, "title": s.title, "latitude_deg": s.latitude_deg,
                    "longitude_deg": s.longitude_deg, "elevation_m": s.elevation_m,
                    "time_zone": s.time_zone, "pressure_hpa": s.pressure_hpa(),
                    "temperature_c": s.temperature_c(),
                })
            })
            .collect();
        writeln!(out, "{}", serde_json::to_string_pretty(&list)?)?;
        return Ok(());
    }
    writeln!(
        out,
        "{:<14} {:>10} {:>11} {:>7}  {:<20} title",
        "name", "lat °", "lon °", "elev m", "time zone"
    )?;
    for s in &all {
        writeln!(
            out,
            "{:<14} {:>10.4} {:>11.4} {:>7.0}  {:<20} {}",
            s.name, s.latitude_deg, s.longitude_deg, s.elevation_m, s.time_zone, s.title
        )?;
    }
    Ok(())
}
