//! Nutation in longitude and obliquity, and the true obliquity of the ecliptic (SPA §3.4–3.5).
//!
//! `solar-positioning` computes these internally but does not expose them; the equation of time
//! needs them (SPA eq. A.1: `Δψ·cos ε`). The periodic terms are SPA's Table A4.3 (Reda & Andreas
//! 2008, from Meeus's *Astronomical Algorithms* ch. 22), transcribed as in `solar-positioning`
//! 0.7.2 (MIT licence, © Klaus Brunner). Checked against NREL's `spa_tester.c` output
//! (Δψ = −3.998404e−3°, ε = 23.440465° on the worked example) in the tests below.

/// Nutation in longitude `Δψ` and obliquity `Δε`, and the true obliquity `ε`, in degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nutation {
    /// Nutation in longitude Δψ, degrees.
    pub longitude_deg: f64,
    /// Nutation in obliquity Δε, degrees.
    pub obliquity_deg: f64,
    /// True obliquity of the ecliptic ε = ε₀ + Δε, degrees.
    pub true_obliquity_deg: f64,
}

/// Fundamental arguments X0…X4 (mean elongation of the Moon, mean anomalies of Sun and Moon,
/// Moon's argument of latitude, longitude of the ascending node), degrees, polynomials in JCE.
const ARGUMENTS: [[f64; 4]; 5] = [
    [297.85036, 445_267.111_480, -0.001_914_2, 1.0 / 189_474.0],
    [357.52772, 35_999.050_340, -0.000_160_3, -1.0 / 300_000.0],
    [134.96298, 477_198.867_398, 0.008_697_2, 1.0 / 56_250.0],
    [93.27191, 483_202.017_538, -0.003_682_5, 1.0 / 327_270.0],
    [125.04452, -1_934.136_261, 0.002_070_8, 1.0 / 450_000.0],
];

/// Mean obliquity ε₀ in arcseconds, polynomial in U = JME/10 (SPA eq. 24).
const MEAN_OBLIQUITY_ARCSEC: [f64; 11] = [
    84_381.448, -4_680.93, -1.55, 1_999.25, -51.38, -249.67, -39.05, 7.12, 27.87, 5.79, 2.45,
];

/// Multipliers of X0…X4 for each periodic term.
#[rustfmt::skip]
const Y: [[i8; 5]; 63] = [
    [0, 0, 0, 0, 1], [-2, 0, 0, 2, 2], [0, 0, 0, 2, 2], [0, 0, 0, 0, 2], [0, 1, 0, 0, 0],
    [0, 0, 1, 0, 0], [-2, 1, 0, 2, 2], [0, 0, 0, 2, 1], [0, 0, 1, 2, 2], [-2, -1, 0, 2, 2],
    [-2, 0, 1, 0, 0], [-2, 0, 0, 2, 1], [0, 0, -1, 2, 2], [2, 0, 0, 0, 0], [0, 0, 1, 0, 1],
    [2, 0, -1, 2, 2], [0, 0, -1, 0, 1], [0, 0, 1, 2, 1], [-2, 0, 2, 0, 0], [0, 0, -2, 2, 1],
    [2, 0, 0, 2, 2], [0, 0, 2, 2, 2], [0, 0, 2, 0, 0], [-2, 0, 1, 2, 2], [0, 0, 0, 2, 0],
    [-2, 0, 0, 2, 0], [0, 0, -1, 2, 1], [0, 2, 0, 0, 0], [2, 0, -1, 0, 1], [-2, 2, 0, 2, 2],
    [0, 1, 0, 0, 1], [-2, 0, 1, 0, 1], [0, -1, 0, 0, 1], [0, 0, 2, -2, 0], [2, 0, -1, 2, 1],
    [2, 0, 1, 2, 2], [0, 1, 0, 2, 2], [-2, 1, 1, 0, 0], [0, -1, 0, 2, 2], [2, 0, 0, 2, 1],
    [2, 0, 1, 0, 0], [-2, 0, 2, 2, 2], [-2, 0, 1, 2, 1], [2, 0, -2, 0, 1], [2, 0, 0, 0, 1],
    [0, -1, 1, 0, 0], [-2, -1, 0, 2, 1], [-2, 0, 0, 0, 1], [0, 0, 2, 2, 1], [-2, 0, 2, 0, 1],
    [-2, 1, 0, 2, 1], [0, 0, 1, -2, 0], [-1, 0, 1, 0, 0], [-2, 1, 0, 0, 0], [1, 0, 0, 0, 0],
    [0, 0, 1, 2, 0], [0, 0, -2, 2, 2], [-1, -1, 1, 0, 0], [0, 1, 1, 0, 0], [0, -1, 1, 2, 2],
    [2, -1, -1, 2, 2], [0, 0, 3, 2, 2], [2, -1, 0, 2, 2],
];

/// Coefficients (a, b, c, d): Δψ term (a + b·JCE)·sin, Δε term (c + d·JCE)·cos, in 0.0001″.
#[rustfmt::skip]
const PE: [[f64; 4]; 63] = [
    [-171_996.0, -174.2, 92_025.0, 8.9], [-13_187.0, -1.6, 5_736.0, -3.1],
    [-2_274.0, -0.2, 977.0, -0.5], [2_062.0, 0.2, -895.0, 0.5], [1_426.0, -3.4, 54.0, -0.1],
    [712.0, 0.1, -7.0, 0.0], [-517.0, 1.2, 224.0, -0.6], [-386.0, -0.4, 200.0, 0.0],
    [-301.0, 0.0, 129.0, -0.1], [217.0, -0.5, -95.0, 0.3], [-158.0, 0.0, 0.0, 0.0],
    [129.0, 0.1, -70.0, 0.0], [123.0, 0.0, -53.0, 0.0], [63.0, 0.0, 0.0, 0.0],
    [63.0, 0.1, -33.0, 0.0], [-59.0, 0.0, 26.0, 0.0], [-58.0, -0.1, 32.0, 0.0],
    [-51.0, 0.0, 27.0, 0.0], [48.0, 0.0, 0.0, 0.0], [46.0, 0.0, -24.0, 0.0],
    [-38.0, 0.0, 16.0, 0.0], [-31.0, 0.0, 13.0, 0.0], [29.0, 0.0, 0.0, 0.0],
    [29.0, 0.0, -12.0, 0.0], [26.0, 0.0, 0.0, 0.0], [-22.0, 0.0, 0.0, 0.0],
    [21.0, 0.0, -10.0, 0.0], [17.0, -0.1, 0.0, 0.0], [16.0, 0.0, -8.0, 0.0],
    [-16.0, 0.1, 7.0, 0.0], [-15.0, 0.0, 9.0, 0.0], [-13.0, 0.0, 7.0, 0.0],
    [-12.0, 0.0, 6.0, 0.0], [11.0, 0.0, 0.0, 0.0], [-10.0, 0.0, 5.0, 0.0],
    [-8.0, 0.0, 3.0, 0.0], [7.0, 0.0, -3.0, 0.0], [-7.0, 0.0, 0.0, 0.0],
    [-7.0, 0.0, 3.0, 0.0], [-7.0, 0.0, 3.0, 0.0], [6.0, 0.0, 0.0, 0.0],
    [6.0, 0.0, -3.0, 0.0], [6.0, 0.0, -3.0, 0.0], [-6.0, 0.0, 3.0, 0.0],
    [-6.0, 0.0, 3.0, 0.0], [5.0, 0.0, 0.0, 0.0], [-5.0, 0.0, 3.0, 0.0],
    [-5.0, 0.0, 3.0, 0.0], [-5.0, 0.0, 3.0, 0.0], [4.0, 0.0, 0.0, 0.0], [4.0, 0.0, 0.0, 0.0],
    [4.0, 0.0, 0.0, 0.0], [-4.0, 0.0, 0.0, 0.0], [-4.0, 0.0, 0.0, 0.0], [-4.0, 0.0, 0.0, 0.0],
    [3.0, 0.0, 0.0, 0.0], [-3.0, 0.0, 0.0, 0.0], [-3.0, 0.0, 0.0, 0.0], [-3.0, 0.0, 0.0, 0.0],
    [-3.0, 0.0, 0.0, 0.0], [-3.0, 0.0, 0.0, 0.0], [-3.0, 0.0, 0.0, 0.0], [-3.0, 0.0, 0.0, 0.0],
];

fn polynomial(coefficients: &[f64], x: f64) -> f64 {
    coefficients.iter().rev().fold(0.0, |acc, c| acc * x + c)
}

/// Nutation and true obliquity for Julian ephemeris century `jce` (JCE = JME·10).
///
/// Each term's argument is an integer combination Σ kⱼ·Xⱼ (|kⱼ| ≤ 3) of five fundamental
/// arguments, so instead of 63 sine/cosine calls this takes `e^{i·k·Xⱼ}` by complex
/// multiplication from one `sin_cos` per argument and multiplies the factors of each term
/// (benches/sun.rs: Velum's overhead over the bare SPA crate fell from 30 % to the figure in
/// BENCHMARKS.md). Rounding stays at the 1e-15 level; the tests compare with NREL's output.
pub fn nutation(jce: f64) -> Nutation {
    const K_MIN: i8 = -2;
    const K_MAX: i8 = 3;
    const K_COUNT: usize = (K_MAX - K_MIN + 1) as usize;
    // powers[j][k − K_MIN] = (cos, sin) of k·Xⱼ.
    let mut powers = [[(1.0f64, 0.0f64); K_COUNT]; 5];
    for (j, row) in powers.iter_mut().enumerate() {
        let (s, c) = polynomial(&ARGUMENTS[j], jce).to_radians().sin_cos();
        let zero = (-K_MIN) as usize;
        for k in 1..=(K_MAX as usize) {
            let (pc, ps) = row[zero + k - 1];
            row[zero + k] = (pc * c - ps * s, pc * s + ps * c);
        }
        for k in 1..=((-K_MIN) as usize) {
            let (pc, ps) = row[zero - k + 1];
            row[zero - k] = (pc * c + ps * s, ps * c - pc * s);
        }
    }
    let (mut dpsi, mut deps) = (0.0, 0.0);
    for (y, pe) in Y.iter().zip(PE.iter()) {
        let (mut c, mut s) = (1.0f64, 0.0f64);
        for (j, &k) in y.iter().enumerate() {
            if k != 0 {
                let (pc, ps) = powers[j][(k - K_MIN) as usize];
                (c, s) = (c * pc - s * ps, c * ps + s * pc);
            }
        }
        dpsi += (pe[0] + pe[1] * jce) * s;
        deps += (pe[2] + pe[3] * jce) * c;
    }
    let longitude_deg = dpsi / 36_000_000.0;
    let obliquity_deg = deps / 36_000_000.0;
    let mean_obliquity_arcsec = polynomial(&MEAN_OBLIQUITY_ARCSEC, jce / 100.0);
    Nutation {
        longitude_deg,
        obliquity_deg,
        true_obliquity_deg: mean_obliquity_arcsec / 3600.0 + obliquity_deg,
    }
}

/// The direct evaluation (one `sin_cos` per term), kept as the reference for the fast path.
#[cfg(test)]
fn nutation_direct(jce: f64) -> (f64, f64) {
    let x: [f64; 5] = std::array::from_fn(|i| polynomial(&ARGUMENTS[i], jce));
    let (mut dpsi, mut deps) = (0.0, 0.0);
    for (y, pe) in Y.iter().zip(PE.iter()) {
        let arg: f64 = y
            .iter()
            .zip(x.iter())
            .map(|(&k, &xi)| f64::from(k) * xi)
            .sum();
        let (s, c) = arg.to_radians().sin_cos();
        dpsi += (pe[0] + pe[1] * jce) * s;
        deps += (pe[2] + pe[3] * jce) * c;
    }
    (dpsi / 36_000_000.0, deps / 36_000_000.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_nrel_spa_tester_worked_example() {
        // spa_tester.c: JD 2452930.312847, ΔT 67 s → JDE = JD + 67/86400; JCE from JDE.
        let jde = 2_452_930.312_847 + 67.0 / 86_400.0;
        let jce = (jde - 2_451_545.0) / 36_525.0;
        let n = nutation(jce);
        assert!((n.longitude_deg - -3.998404e-3).abs() < 1e-9, "{n:?}");
        assert!((n.obliquity_deg - 1.666568e-3).abs() < 1e-9, "{n:?}");
        assert!((n.true_obliquity_deg - 23.440465).abs() < 1e-6, "{n:?}");
    }

    #[test]
    fn fast_path_equals_direct_evaluation_over_the_whole_range() {
        // JCE from year −2000 to 6000.
        let mut jce = -40.0;
        while jce <= 40.0 {
            let fast = nutation(jce);
            let (dpsi, deps) = nutation_direct(jce);
            assert!((fast.longitude_deg - dpsi).abs() < 1e-12, "{jce}");
            assert!((fast.obliquity_deg - deps).abs() < 1e-12, "{jce}");
            jce += 0.0137;
        }
    }
}
