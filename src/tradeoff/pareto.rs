//! The Pareto front of a set of (time, error) rows — the settings no other setting beats on both
//! — and the recommendation: the cheapest setting whose error is within a tolerance of the
//! reference (1 %, 5 %, 10 %).

use super::Row;

/// The tolerances of the recommendation line, as fractions.
pub const TOLERANCES: [f64; 3] = [0.01, 0.05, 0.10];

/// Indices of the rows on the Pareto front (no other row is at least as fast and at least as
/// accurate, and strictly better in one), sorted by time.
pub fn front(rows: &[&Row]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..rows.len()).collect();
    idx.sort_by(|&a, &b| {
        rows[a]
            .time_s
            .total_cmp(&rows[b].time_s)
            .then(rows[a].error.total_cmp(&rows[b].error))
    });
    let mut out = Vec::new();
    let mut best = f64::INFINITY;
    for i in idx {
        if rows[i].error < best {
            best = rows[i].error;
            out.push(i);
        }
    }
    out
}

/// The cheapest row with `error ≤ tolerance`, if any.
pub fn cheapest_within<'a>(rows: &[&'a Row], tolerance: f64) -> Option<&'a Row> {
    rows.iter()
        .filter(|r| r.error <= tolerance)
        .min_by(|a, b| a.time_s.total_cmp(&b.time_s))
        .copied()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(t: f64, e: f64) -> Row {
        Row {
            stage: "x",
            series: "s".into(),
            setting: format!("{t}/{e}"),
            knob_value: 0.0,
            time_s: t,
            error: e,
            metric: "m",
            extra: vec![],
        }
    }

    #[test]
    fn front_and_cheapest() {
        let rows = [
            row(1.0, 0.5),
            row(2.0, 0.6),
            row(3.0, 0.04),
            row(4.0, 0.005),
        ];
        let refs: Vec<&Row> = rows.iter().collect();
        // (2, 0.6) is beaten by (1, 0.5) on both.
        assert_eq!(front(&refs), vec![0, 2, 3]);
        assert_eq!(cheapest_within(&refs, 0.05).unwrap().time_s, 3.0);
        assert_eq!(cheapest_within(&refs, 0.01).unwrap().time_s, 4.0);
        assert!(cheapest_within(&refs, 0.001).is_none());
    }
}
