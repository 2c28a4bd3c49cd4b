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

/// `log2` of a positive normal float to ≈ 1e-7 absolute: exponent from the bits, and the
/// mantissa `m` (taken into [√½, √2)) through the odd series of `ln((1 + t)/(1 − t))`,
/// `t = (m − 1)/(m + 1)`, to `t⁷`. AgX only needs its result to a small fraction of an 8-bit
/// step (its log range is 16.5 stops wide), and `f32::log2` is most of AgX's time.
#[inline]
fn fast_log2(x: f32) -> f32 {
    let bits = x.to_bits();
    let mut exponent = ((bits >> 23) & 0xFF) as i32 - 127;
    let mut m = f32::from_bits((bits & 0x007F_FFFF) | 0x3F80_0000);
    // A select, not a branch, so that loops over it vectorise.
    let high = m > std::f32::consts::SQRT_2;
    m = if high { m * 0.5 } else { m };
    exponent += i32::from(high);
    let t = (m - 1.0) / (m + 1.0);
    let t2 = t * t;
    let series = t * (2.0 + t2 * (2.0 / 3.0 + t2 * (2.0 / 5.0 + t2 * (2.0 / 7.0))));
    exponent as f32 + series * std::f32::consts::LOG2_E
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
        let e = fast_log2(x.max(1e-30)).clamp(AGX_MIN_EV, AGX_MAX_EV);
        agx_contrast((e - AGX_MIN_EV) / (AGX_MAX_EV - AGX_MIN_EV))
    });
    mat3(&AGX_OUTSET, v).map(|x| x.clamp(0.0, 1.0))
}

/// AgX's base-contrast sigmoid (Wrensch's 6th-order fit) of the normalised log value `t`.
#[inline]
fn agx_contrast(t: f32) -> f32 {
    let t2 = t * t;
    let t4 = t2 * t2;
    15.5 * t4 * t2 - 40.14 * t4 * t + 31.96 * t4 - 6.868 * t2 * t + 0.4298 * t2 + 0.1191 * t
        - 0.002_32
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
/// steps up, and a 2¹⁶-entry table indexed by the top 16 bits of the f32 (128 buckets per
/// octave) giving the code at each bucket's start. A bucket spans 0.54 % in value, less than the
/// closest two sRGB steps (0.94 % at the top, in display-linear terms; an operator with a
/// log-slope up to 1.7 keeps it under two steps), so a lookup is one table read and two
/// branch-free threshold compares instead of a `powf` and an operator per channel. Maps whose
/// thresholds crowd closer than that take a loop instead (still exact).
struct Quantiser {
    /// The 255 thresholds, then `+∞` so that two unconditional steps never read past the end.
    thresholds: [f32; 257],
    buckets: Vec<u8>,
    /// The largest number of thresholds inside one bucket.
    crowding: u8,
}

impl Quantiser {
    fn new(steps: [f32; 255]) -> Quantiser {
        let mut thresholds = [f32::INFINITY; 257];
        thresholds[..255].copy_from_slice(&steps);
        let start_code = |b: u32| -> u8 {
            let start = f32::from_bits(b << 16);
            // Negative values, −0 and NaNs (either sign) are black, as `Operator::apply`
            // makes them; +∞ is white.
            if start.is_nan() || start.is_sign_negative() || start == 0.0 {
                0
            } else {
                steps.partition_point(|t| *t <= start) as u8
            }
        };
        // Bucket 0x7F80 holds +∞ and some NaNs: `code` sorts those out itself.
        let buckets: Vec<u8> = (0u32..1 << 16).map(start_code).collect();
        let crowding = (0u32..(1 << 15) - 1)
            .map(|b| buckets[b as usize + 1].saturating_sub(buckets[b as usize]))
            .max()
            .unwrap_or(0);
        Quantiser {
            thresholds,
            buckets,
            crowding,
        }
    }

    #[inline]
    fn code(&self, v: f32) -> u8 {
        let bits = v.to_bits();
        let mut k = self.buckets[(bits >> 16) as usize];
        if self.crowding <= 2 && bits >> 31 == 0 && bits >> 16 != 0x7F80 {
            // A NaN compares false and keeps its bucket's code, 0.
            k += u8::from(v >= self.thresholds[usize::from(k)]);
            k += u8::from(v >= self.thresholds[usize::from(k)]);
            return k;
        }
        if v.is_nan() || v <= 0.0 {
            return 0;
        }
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
        .for_each_init(
            || vec![0.0f32; 3 * BLOCK],
            |scratch, (o, px)| {
                if agx_path {
                    agx_block(px, exposure_scale, &mut scratch[..3 * px.len()]);
                    for (o, d) in o.iter_mut().zip(scratch.iter()) {
                        *o = quantiser.code(*d);
                    }
                } else {
                    for (o, v) in o.iter_mut().zip(px.as_flattened()) {
                        *o = quantiser.code(*v);
                    }
                }
            },
        );
    out
}

/// AgX's display-encoded values for a block of pixels into `out` (interleaved RGB), as
/// [`agx_display_encoded`] computes them, but a stage at a time over the block so that each
/// stage is a straight loop the compiler vectorises.
fn agx_block(pixels: &[[f32; 3]], exposure_scale: f32, out: &mut [f32]) {
    let sanitise = |x: f32| {
        let x = x * exposure_scale;
        if x.is_finite() { x.max(0.0) } else { f32::MAX }
    };
    for (o, p) in out.chunks_exact_mut(3).zip(pixels) {
        let v = mat3(&AGX_INSET, p.map(sanitise));
        o.copy_from_slice(&v);
    }
    for x in out.iter_mut() {
        let e = fast_log2(x.max(1e-30)).clamp(AGX_MIN_EV, AGX_MAX_EV);
        *x = agx_contrast((e - AGX_MIN_EV) / (AGX_MAX_EV - AGX_MIN_EV));
    }
    for o in out.chunks_exact_mut(3) {
        let v = mat3(&AGX_OUTSET, [o[0], o[1], o[2]]);
        for c in 0..3 {
            o[c] = v[c].clamp(0.0, 1.0);
        }
    }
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
    fn fast_log2_matches_the_library() {
        // Within a few f32 ulps of the library's result over 200 octaves.
        let mut x = 1e-30f32;
        while x < 1e30 {
            let (got, want) = (fast_log2(x), x.log2());
            assert!(
                (got - want).abs() <= 2e-6 + 2e-7 * want.abs(),
                "{x}: {got} vs {want}"
            );
            x *= 1.000_37;
        }
    }

    #[test]
    fn quantiser_two_step_path_is_exact_and_guards_crowded_maps() {
        // Linear sRGB and ACES stay within two thresholds per bucket (the fast path)...
        for op in [Operator::Linear, Operator::Aces, Operator::Reinhard] {
            let q = Quantiser::for_operator(|x| op.apply(x), srgb8_thresholds(false));
            assert!(q.crowding <= 2, "{op:?}: {}", q.crowding);
        }
        // ... and a steep map (many steps per bucket) takes the loop and stays exact.
        let steep = Quantiser::for_operator(
            |x| ((x - 1.0) * 400.0).clamp(0.0, 1.0),
            srgb8_thresholds(false),
        );
        assert!(steep.crowding > 2);
        for k in 0..5000 {
            let x = 1.0 + k as f32 * 1e-6;
            let want = (crate::color::srgb_encode(((x - 1.0) * 400.0).clamp(0.0, 1.0)) * 255.0
                + 0.5) as u8;
            assert!(steep.code(x).abs_diff(want) <= 1, "{x}");
        }
        let q = Quantiser::new(*srgb8_thresholds(false));
        assert_eq!(q.code(f32::INFINITY), 255);
        assert_eq!(q.code(f32::NAN), 0);
        assert_eq!(q.code(f32::from_bits(0x7F80_0001)), 0);
        assert_eq!(q.code(-f32::NAN), 0);
        assert_eq!(q.code(-1.0), 0);
        assert_eq!(q.code(-0.0), 0);
        assert_eq!(q.code(f32::MIN_POSITIVE / 4.0), 0);
    }

    #[test]
    fn srgb8_output_has_three_bytes_per_pixel() {
        let px = vec![[0.0, 0.5, 1e9]; 5];
        let out = tonemap_to_srgb8(&px, 1.0, Operator::Linear);
        assert_eq!(out.len(), 15);
        assert_eq!(&out[0..3], &[0, 188, 255]);
    }
}
