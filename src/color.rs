//! Colour spaces shared by every stage: CIE 1931 XYZ and scene-linear Rec.709 (sRGB primaries,
//! D65 white), with Y in cd/m² (docs/ARCHITECTURE.md, "Units"), and the sRGB transfer function for 8-bit output.

/// Rec.709 luminance weights: Y = 0.2126 R + 0.7152 G + 0.0722 B.
pub const LUMINANCE_WEIGHTS: [f32; 3] = [0.2126, 0.7152, 0.0722];

/// Luminous efficacy of radiation at 555 nm, lm/W (the 683 of docs/ARCHITECTURE.md, "Units").
pub const KM_LM_PER_W: f64 = 683.0;

/// CIE XYZ → linear Rec.709 (IEC 61966-2-1), row-major.
pub const XYZ_TO_REC709: [[f64; 3]; 3] = [
    [3.240_969_94, -1.537_383_18, -0.498_610_76],
    [-0.969_243_64, 1.875_967_50, 0.041_555_06],
    [0.055_630_08, -0.203_976_96, 1.056_971_51],
];

/// Linear Rec.709 → CIE XYZ, row-major.
pub const REC709_TO_XYZ: [[f64; 3]; 3] = [
    [0.412_390_80, 0.357_584_34, 0.180_480_79],
    [0.212_639_01, 0.715_168_68, 0.072_192_32],
    [0.019_330_82, 0.119_194_78, 0.950_532_15],
];

/// Luminance (CIE Y) of a linear Rec.709 colour.
#[inline]
pub fn luminance(rgb: [f32; 3]) -> f32 {
    LUMINANCE_WEIGHTS[0] * rgb[0] + LUMINANCE_WEIGHTS[1] * rgb[1] + LUMINANCE_WEIGHTS[2] * rgb[2]
}

/// Multiplies a 3×3 row-major matrix with a vector.
#[inline]
pub fn mul3(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

/// XYZ → linear Rec.709.
pub fn xyz_to_rec709(xyz: [f64; 3]) -> [f64; 3] {
    mul3(&XYZ_TO_REC709, xyz)
}

/// Linear Rec.709 → XYZ.
pub fn rec709_to_xyz(rgb: [f64; 3]) -> [f64; 3] {
    mul3(&REC709_TO_XYZ, rgb)
}

/// CIE 1976 u′v′ chromaticity of an XYZ colour (D65 white for black).
pub fn uv_prime(xyz: [f64; 3]) -> [f64; 2] {
    let d = xyz[0] + 15.0 * xyz[1] + 3.0 * xyz[2];
    if d <= 0.0 {
        return [0.197_8, 0.468_3];
    }
    [4.0 * xyz[0] / d, 9.0 * xyz[1] / d]
}

/// sRGB encoding (IEC 61966-2-1) of a linear value in [0, 1].
#[inline]
pub fn srgb_encode(linear: f32) -> f32 {
    let x = linear.clamp(0.0, 1.0);
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// sRGB decoding to linear.
#[inline]
pub fn srgb_decode(encoded: f32) -> f32 {
    let x = encoded.clamp(0.0, 1.0);
    if x <= 0.040_45 {
        x / 12.92
    } else {
        ((x + 0.055) / 1.055).powf(2.4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrices_are_inverse_and_white_maps_to_white() {
        let rgb = xyz_to_rec709(rec709_to_xyz([0.3, 0.6, 0.9]));
        for (a, b) in rgb.iter().zip([0.3, 0.6, 0.9]) {
            assert!((a - b).abs() < 1e-6);
        }
        // D65 white (x 0.3127, y 0.3290) at Y = 1 → RGB (1, 1, 1).
        let white = xyz_to_rec709([0.3127 / 0.3290, 1.0, (1.0 - 0.3127 - 0.3290) / 0.3290]);
        for c in white {
            assert!((c - 1.0).abs() < 1e-3, "{white:?}");
        }
        assert!((luminance([1.0, 1.0, 1.0]) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn srgb_round_trip() {
        for i in 0..=255 {
            let e = i as f32 / 255.0;
            assert!((srgb_encode(srgb_decode(e)) - e).abs() < 1e-5);
        }
    }
}
