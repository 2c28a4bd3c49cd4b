//! ΔT = TT − UT, the default Velum uses when the user gives none.
//!
//! Within −500…3000 this is Espenak & Meeus's polynomial set (NASA eclipse pages, 2006, with
//! Espenak's 2014 update and solar-positioning's 2026 refit from 2015 on), taken from the
//! `solar-positioning` crate. Outside it Espenak & Meeus prescribe the long-term parabola of
//! Morrison & Stephenson (2004), ΔT = −20 + 32·u² s with u = (year − 1820)/100; Velum shifts the
//! parabola by a constant so that it joins the polynomial without a jump at −500 and at 3000
//! (a jump would move the sun in a time-lapse across those years). The uncertainty there is
//! hours, not seconds: ΔT is an input, and `--delta-t-s` overrides this estimate everywhere.

use chrono::{DateTime, Utc};

/// Where the polynomial fits end and the long-term parabola takes over.
const POLYNOMIAL_YEARS: (f64, f64) = (-500.0, 3000.0);

/// Morrison & Stephenson's long-term parabola, seconds.
fn parabola_s(year: f64) -> f64 {
    let u = (year - 1820.0) / 100.0;
    -20.0 + 32.0 * u * u
}

fn polynomial_s(year: f64) -> f64 {
    let clamped = year.clamp(POLYNOMIAL_YEARS.0, POLYNOMIAL_YEARS.1);
    // In range and finite, so the crate cannot fail; fall back to the parabola regardless.
    solar_positioning::delta_t::estimate(clamped).unwrap_or_else(|_| parabola_s(clamped))
}

/// ΔT in seconds for a decimal year. Finite for every finite input.
pub fn estimate_s(decimal_year: f64) -> f64 {
    let (first, last) = POLYNOMIAL_YEARS;
    if !decimal_year.is_finite() {
        return parabola_s(2000.0);
    }
    if decimal_year < first {
        parabola_s(decimal_year) + (polynomial_s(first) - parabola_s(first))
    } else if decimal_year > last {
        parabola_s(decimal_year) + (polynomial_s(last) - parabola_s(last))
    } else {
        polynomial_s(decimal_year)
    }
}

/// ΔT in seconds at an instant.
pub fn estimate_at(t: &DateTime<Utc>) -> f64 {
    estimate_s(crate::time::decimal_year(t))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modern_values_match_observation() {
        // IERS: ΔT was 63.8 s in 2000.0 and 69.2 s in 2020 (TT − UTC − (UT1 − UTC)).
        assert!((estimate_s(2000.0) - 63.8).abs() < 1.0);
        assert!((estimate_s(2020.0) - 69.4).abs() < 1.5);
    }

    #[test]
    fn historic_value_matches_espenak_meeus() {
        // Espenak & Meeus table: ΔT(year 0) ≈ 10 580 s, ΔT(−500) ≈ 17 190 s.
        assert!((estimate_s(0.0) - 10_580.0).abs() < 50.0);
        assert!((estimate_s(-500.0) - 17_190.0).abs() < 60.0);
    }

    #[test]
    fn continuous_at_the_joins() {
        for year in [-500.0, 3000.0] {
            let below = estimate_s(year - 1e-6);
            let above = estimate_s(year + 1e-6);
            assert!((below - above).abs() < 0.01, "{year}: {below} vs {above}");
        }
    }

    #[test]
    fn far_years_grow_like_the_parabola() {
        let at_minus_2000 = estimate_s(-2000.0);
        let at_6000 = estimate_s(6000.0);
        // Parabola alone: 47 508 s at −2000 and 55 874 s at 6000; the join shifts are small.
        assert!(at_minus_2000 > 40_000.0 && at_minus_2000 < 55_000.0);
        assert!(at_6000 > 40_000.0 && at_6000 < 65_000.0);
        assert!(estimate_s(f64::NAN).is_finite());
    }
}
