//! Probe sequences: the instants of `--from … --to … --every …`, their split into shards for
//! batch systems (`--shard i/n`), the file each step writes, and the layout of a contact sheet
//! of the lot (linear radiance; its tone mapping is `hdr::preview`'s).
//!
//! Shard `i` of `n` (0-based, as Kubernetes' `JOB_COMPLETION_INDEX`; Slurm's
//! `SLURM_ARRAY_TASK_ID` with `--array=0-(n-1)`) takes the steps whose index `k` has
//! `k mod n = i`: the shards partition the steps exactly, and round-robin keeps day and night
//! hours evenly spread. Steps are named by their UTC instant, so any shard layout writes the
//! same files and a rerun skips what is already there.

use chrono::{DateTime, Duration, Utc};
use thiserror::Error;

/// Why a sequence could not be planned.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SequenceError {
    /// A bad `--every`.
    #[error("--every `{0}`: expected a positive duration such as 1h, 30m, 90s or 1d")]
    Every(String),
    /// A bad `--shard`.
    #[error("--shard `{0}`: expected i/n with 0 ≤ i < n (0-based)")]
    Shard(String),
    /// `--to` before `--from`, or too many steps.
    #[error("{0}")]
    Range(String),
}

/// Most steps one sequence may have (a leap year of minutes would be 527 040).
pub const MAX_STEPS: usize = 1_000_000;

/// Parses `30m`, `1h`, `90s`, `1d` (a number and a unit).
pub fn parse_every(text: &str) -> Result<Duration, SequenceError> {
    let t = text.trim();
    let bad = || SequenceError::Every(text.to_string());
    let split = t.find(|c: char| !c.is_ascii_digit()).ok_or_else(bad)?;
    let n: i64 = t[..split].parse().map_err(|_| bad())?;
    let seconds = match &t[split..] {
        "s" => n,
        "m" | "min" => n * 60,
        "h" => n * 3600,
        "d" => n * 86_400,
        _ => return Err(bad()),
    };
    if seconds <= 0 {
        return Err(bad());
    }
    Ok(Duration::seconds(seconds))
}

/// A shard: `index` of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0-based index.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole sequence.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parses `i/n`.
    pub fn parse(text: &str) -> Result<Shard, SequenceError> {
        let bad = || SequenceError::Shard(text.to_string());
        let (i, n) = text.trim().split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Whether step `k` is this shard's.
    pub fn owns(&self, k: usize) -> bool {
        k % self.count == self.index
    }

    /// A suffix for the shard's own index files (empty for the whole sequence).
    pub fn suffix(&self) -> String {
        if self.count == 1 {
            String::new()
        } else {
            format!("-shard-{}-of-{}", self.index, self.count)
        }
    }
}

/// Every instant from `from` to `to` inclusive, `every` apart.
pub fn steps(
    from: DateTime<Utc>,
    to: DateTime<Utc>,
    every: Duration,
) -> Result<Vec<DateTime<Utc>>, SequenceError> {
    if to < from {
        return Err(SequenceError::Range(format!(
            "--to {to} is before --from {from}"
        )));
    }
    let n = ((to - from).num_seconds() / every.num_seconds().max(1)) as usize + 1;
    if n > MAX_STEPS {
        return Err(SequenceError::Range(format!(
            "{n} steps is more than {MAX_STEPS}; use a coarser --every"
        )));
    }
    Ok((0..n).map(|k| from + every * k as i32).collect())
}

/// A step's file stem: `probe-YYYYMMDDTHHMMSSZ`.
pub fn step_stem(t: &DateTime<Utc>) -> String {
    format!("probe-{}", t.format("%Y%m%dT%H%M%SZ"))
}

/// Box-filters a panorama to `tw × th` (a whole-number factor or not: each thumbnail pixel
/// averages the source pixels whose centres fall in it).
pub fn thumbnail(pixels: &[[f32; 3]], w: usize, h: usize, tw: usize, th: usize) -> Vec<[f32; 3]> {
    let mut out = vec![[0.0f32; 3]; tw * th];
    let mut count = vec![0u32; tw * th];
    for j in 0..h {
        let tj = (j * th / h).min(th - 1);
        for i in 0..w {
            let ti = (i * tw / w).min(tw - 1);
            let k = tj * tw + ti;
            for c in 0..3 {
                out[k][c] += pixels[j * w + i][c];
            }
            count[k] += 1;
        }
    }
    for (px, n) in out.iter_mut().zip(count) {
        if n > 0 {
            *px = px.map(|c| c / n as f32);
        }
    }
    out
}

/// A contact sheet's linear pixels: the tiles in rows, a one-pixel gap between them.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSheet {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Row-major linear RGB, as the tiles.
    pub linear: Vec<[f32; 3]>,
    /// The pixels of missing tiles (to be shown dark grey).
    pub missing: Vec<bool>,
}

/// Lays thumbnails (`tw × th`, linear) out in rows of `columns` (tone-mapped with one
/// exposure for all, so the day's light changes show).
pub fn contact_sheet(
    tiles: &[Option<Vec<[f32; 3]>>],
    tw: usize,
    th: usize,
    columns: usize,
) -> ContactSheet {
    let columns = columns.max(1);
    let rows = tiles.len().div_ceil(columns).max(1);
    let (w, h) = (columns * (tw + 1), rows * (th + 1));
    let mut linear = vec![[0.0f32; 3]; w * h];
    let mut missing = vec![false; w * h];
    for (k, tile) in tiles.iter().enumerate() {
        let (x0, y0) = ((k % columns) * (tw + 1), (k / columns) * (th + 1));
        for j in 0..th {
            for i in 0..tw {
                let at = (y0 + j) * w + x0 + i;
                match tile {
                    Some(t) => linear[at] = t[j * tw + i],
                    None => missing[at] = true,
                }
            }
        }
    }
    ContactSheet {
        width: w,
        height: h,
        linear,
        missing,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_and_shard_parse() {
        assert_eq!(parse_every("1h").unwrap(), Duration::hours(1));
        assert_eq!(parse_every("30m").unwrap(), Duration::minutes(30));
        assert!(
            parse_every("0h").is_err() && parse_every("h").is_err() && parse_every("1y").is_err()
        );
        assert_eq!(Shard::parse("2/5").unwrap(), Shard { index: 2, count: 5 });
        assert!(
            Shard::parse("5/5").is_err()
                && Shard::parse("1/0").is_err()
                && Shard::parse("x").is_err()
        );
    }
}
