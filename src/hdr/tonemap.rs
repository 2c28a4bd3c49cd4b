//! Tone mapping: scene-linear RGB (cd/m²) → exposure → operator → sRGB 8-bit.
//!
//! The same operators run in the studio's shader (`shaders/`), so a PNG preview and the studio
//! agree. All operators take the exposed signal `x = L · exposure_scale(EV100)` (1.0 = sensor
//! saturation) per channel and return display-linear values in [0, 1]. AgX works on the RGB
//! triple (its inset matrix mixes channels); the others channel by channel.

use rayon::prelude::*;

/// A tone-mapping operator.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Operator {
    /// Clip at 1.
    Linear,
    /// Reinhard 2002, x / (1 + x).
    Reinhard,
    /// Reinhard 2002 with white point `white` (in exposed units) mapping to 1.
    ReinhardExtended { white: f32 },
    /// ACES filmic fit (Narkowicz 2015), applied to 0.6 × x as in the original fit.
    #[default]
    Aces,
    /// AgX (Troy Sobotka's, as in Blender 4), in Benjamin Wrensch's polynomial fit ("Minimal
    /// AgX", 2023): inset matrix, log2 encoding over [−12.47, +4.03] stops around middle grey
    /// 0.18, the base-contrast sigmoid, outset matrix, and a 2.2 display EOTF. Desaturates
    /// bright colours towards white instead of skewing their hue, so a sun stays white.
    Agx,
}

/// AgX inset matrix (rows), Rec.709 → AgX working space.
const AGX_INSET: [[f32; 3]; 3] = [
    [0.842_479_06, 0.078_433_6, 0.079_223_745],
    [0.042_328_242, 0.878_468_6, 0.079_166_13],
    [0.042_375_655, 0.078_433_6, 0.879_143],
];
/// AgX outset matrix (rows), the inverse of the inset.
const AGX_OUTSET: [[f32; 3]; 3] = [
    [1.196_879, -0.098_020_88, -0.099_029_74],
    [-0.052_896_85, 1.151_903_1, -0.098_961_18],
    [-0.052_971_635, -0.098_043_45, 1.151_073_7],
];
const AGX_MIN_EV: f32 = -12.473_93;
const AGX_MAX_EV: f32 = 4.026_069;

#[inline]
fn mat3(m: &[[f32; 3]; 3], v: [f32; 3]) -> [f32; 3] {
    std::array::from_fn(|r| m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2])
}

/// AgX of an exposed RGB triple → display-linear [0, 1].
fn agx(rgb: [f32; 3]) -> [f32; 3] {
    agx_display_encoded(rgb).map(|x| x.powf(2.2))
}

/// AgX up to (not including) its 2.2 display EOTF: display-encoded values in [0, 1].
fn agx_display_encoded(rgb: [f32; 3]) -> [f32; 3] {
    let v = mat3(
        &AGX_INSET,
        rgb.map(|x| if x.is_finite() { x.max(0.0) } else { f32::MAX }),
    );
    let v = v.map(|x| {
        let e = x.max(1e-30).log2().clamp(AGX_MIN_EV, AGX_MAX_EV);
        let t = (e - AGX_MIN_EV) / (AGX_MAX_EV - AGX_MIN_EV);
        let t2 = t * t;
        let t4 = t2 * t2;
        15.5 * t4 * t2 - 40.14 * t4 * t + 31.96 * t4 - 6.868 * t2 * t + 0.4298 * t2 + 0.1191 * t
            - 0.002_32
    });
    mat3(&AGX_OUTSET, v).map(|x| x.clamp(0.0, 1.0))
}

impl Operator {
    /// Maps one exposed channel value to display-linear [0, 1].
    #[inline]
    pub fn apply(self, x: f32) -> f32 {
        let x = x.max(0.0);
        let y = match self {
            Operator::Linear => x,
            Operator::Reinhard => x / (1.0 + x),
            Operator::ReinhardExtended { white } => {
                let w2 = (white * white).max(1e-12);
                x * (1.0 + x / w2) / (1.0 + x)
            }
            Operator::Aces => {
                let x = 0.6 * x;
                (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)
            }
            Operator::Agx => agx([x; 3])[1],
        };
        if y.is_finite() {
            y.clamp(0.0, 1.0)
        } else {
            1.0
        }
    }

    /// Maps one exposed RGB triple to display-linear [0, 1] (channel-mixing operators need it).
    #[inline]
    pub fn apply_rgb(self, rgb: [f32; 3]) -> [f32; 3] {
        match self {
            Operator::Agx => agx(rgb),
            op => rgb.map(|x| op.apply(x)),
        }
    }

    /// Short name, as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Operator::Linear => "linear",
            Operator::Reinhard => "reinhard",
            Operator::ReinhardExtended { .. } => "reinhard-extended",
            Operator::Aces => "aces",
            Operator::Agx => "agx",
        }
    }
}

/// For each 8-bit code k = 1..255, the smallest display-linear value that rounds to it,
/// `srgb_decode((k − ½)/255)`: encoding becomes a binary search instead of a `powf`. With
/// `pre_eotf`, the thresholds are taken to the 1/2.2 power, for AgX's display-encoded values.
fn srgb8_thresholds(pre_eotf: bool) -> &'static [f32; 255] {
    static LINEAR: std::sync::OnceLock<[f32; 255]> = std::sync::OnceLock::new();
    static AGX: std::sync::OnceLock<[f32; 255]> = std::sync::OnceLock::new();
    let make = move || {
        std::array::from_fn(|i| {
            let e = (i as f64 + 0.5) / 255.0;
            let lin = if e <= 0.040_45 {
                e / 12.92
            } else {
                ((e + 0.055) / 1.055).powf(2.4)
            };
            (if pre_eotf { lin.powf(1.0 / 2.2) } else { lin }) as f32
        })
    };
    if pre_eotf {
        AGX.get_or_init(make)
    } else {
        LINEAR.get_or_init(make)
    }
}

/// Exact quantiser of a monotonic map to 8-bit codes: the 255 input thresholds where the code
/// steps up, and a 2¹⁵-entry table indexed by the top bits of the f32 (64 buckets per octave)
/// giving the code at each bucket's start; a lookup is then one table read and a step or two
/// against the thresholds, instead of a `powf` and an operator per channel.
struct Quantiser {
    thresholds: [f32; 255],
    buckets: Vec<u8>,
}

impl Quantiser {
    fn new(thresholds: [f32; 255]) -> Quantiser {
        let buckets = (0u32..1 << 15)
            .map(|b| {
                let start = f32::from_bits(b << 17);
                if start.is_nan() {
                    255
                } else {
                    thresholds.partition_point(|t| *t <= start) as u8
                }
            })
            .collect();
        Quantiser {
            thresholds,
            buckets,
        }
    }

    #[inline]
    fn code(&self, v: f32) -> u8 {
        if v.is_nan() || v <= 0.0 {
            return 0;
        }
        let mut k = self.buckets[(v.to_bits() >> 17) as usize];
        while k < 255 && v >= self.thresholds[usize::from(k)] {
            k += 1;
        }
        k
    }

    /// Thresholds in the input of a non-decreasing `f` (display-linear output) where the sRGB
    /// code steps, by bisection over the positive floats.
    fn for_operator(f: impl Fn(f32) -> f32, display: &[f32; 255]) -> Quantiser {
        let thresholds = std::array::from_fn(|k| {
            let want = display[k];
            // Bisect on the bit pattern: positive floats order like their bits.
            let (mut lo, mut hi) = (0u32, f32::MAX.to_bits());
            if f(f32::MAX) < want {
                return f32::INFINITY;
            }
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if f(f32::from_bits(mid)) >= want {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            f32::from_bits(hi)
        });
        Quantiser::new(thresholds)
    }
}

/// Tone-maps linear RGB pixels to 8-bit sRGB (row-major RGB bytes), in parallel.
pub fn tonemap_to_srgb8(pixels: &[[f32; 3]], exposure_scale: f32, operator: Operator) -> Vec<u8> {
    const BLOCK: usize = 4096;
    let mut out = vec![0u8; pixels.len() * 3];
    let agx_path = operator == Operator::Agx;
    let display = srgb8_thresholds(agx_path);
    // Per-channel operators fold the exposure, the operator and sRGB into one quantiser.
    let quantiser = if agx_path {
        Quantiser::new(*display)
    } else {
        Quantiser::for_operator(|x| operator.apply(x * exposure_scale), display)
    };
    out.par_chunks_mut(3 * BLOCK)
        .zip(pixels.par_chunks(BLOCK))
        .for_each(|(o, px)| {
            for (o, p) in o.chunks_exact_mut(3).zip(px) {
                if agx_path {
                    let d = agx_display_encoded(p.map(|v| v * exposure_scale));
                    for c in 0..3 {
                        o[c] = quantiser.code(d[c]);
                    }
                } else {
                    for c in 0..3 {
                        o[c] = quantiser.code(p[c]);
                    }
                }
            }
        });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn operators_are_monotonic_bounded_and_black_at_zero() {
        for op in [
            Operator::Linear,
            Operator::Reinhard,
            Operator::ReinhardExtended { white: 4.0 },
            Operator::Aces,
            Operator::Agx,
        ] {
            assert_eq!(op.apply(0.0), 0.0, "{op:?}");
            let mut last = 0.0;
            for k in 0..2000 {
                let y = op.apply(k as f32 * 0.01);
                assert!((0.0..=1.0).contains(&y) && y >= last, "{op:?} at {k}");
                last = y;
            }
            assert!(op.apply(f32::INFINITY) <= 1.0 && op.apply(f32::NAN).is_finite());
        }
        assert!((Operator::ReinhardExtended { white: 4.0 }.apply(4.0) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn agx_keeps_grey_grey_and_desaturates_highlights() {
        // Middle grey lands mid-range; a bright saturated red tends to white, not to pure red.
        let g = Operator::Agx.apply_rgb([0.18; 3]);
        assert!(
            (g[0] - g[1]).abs() < 2e-3 && (g[1] - g[2]).abs() < 2e-3,
            "{g:?}"
        );
        assert!(g[1] > 0.1 && g[1] < 0.4, "{g:?}");
        let hot = Operator::Agx.apply_rgb([50.0, 1.0, 1.0]);
        assert!(hot[1] > 0.3 && hot[0] > 0.9, "{hot:?}");
        let out = tonemap_to_srgb8(
            &[[1e12, 1e12, 1e12], [f32::NAN, 0.0, f32::INFINITY]],
            1.0,
            Operator::Agx,
        );
        assert!(out[0] > 240 && out[1] > 240);
    }

    #[test]
    fn threshold_encoding_matches_the_formula() {
        let px: Vec<[f32; 3]> = (0..20_000)
            .map(|k| {
                let x = (k as f32 * 1e-3).powi(3) * 1e-2;
                [x, 0.5 * x, 2.0 * x]
            })
            .chain([[f32::NAN, -1.0, f32::INFINITY], [0.0, f32::MAX, 1e-30]])
            .collect();
        for op in [
            Operator::Linear,
            Operator::Reinhard,
            Operator::ReinhardExtended { white: 3.0 },
            Operator::Aces,
            Operator::Agx,
        ] {
            for scale in [1.0, 0.37, 20.0] {
                let got = tonemap_to_srgb8(&px, scale, op);
                for (k, p) in px.iter().enumerate() {
                    let d = op.apply_rgb(p.map(|v| v * scale));
                    for c in 0..3 {
                        let want = (crate::color::srgb_encode(d[c]) * 255.0 + 0.5) as u8;
                        let g = got[3 * k + c];
                        assert!(g.abs_diff(want) <= 1, "{op:?} {p:?} {c}: {g} vs {want}");
                    }
                }
            }
        }
    }

    #[test]
    fn srgb8_output_has_three_bytes_per_pixel() {
        let px = vec![[0.0, 0.5, 1e9]; 5];
        let out = tonemap_to_srgb8(&px, 1.0, Operator::Linear);
        assert_eq!(out.len(), 15);
        assert_eq!(&out[0..3], &[0, 188, 255]);
    }
}
