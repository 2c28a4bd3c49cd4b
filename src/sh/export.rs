//! Adapters from Velum's coefficients to other libraries' layouts (3 bands).
//!
//! * **three.js** `SphericalHarmonics3` (and `LightProbe.sh`): the same basis, order and signs as
//!   Velum (no Condon–Shortley phase, its 6-digit constants are ours rounded), the same
//!   right-handed +Y-up frame (glTF's), and radiance coefficients — so the values are ours,
//!   flattened coefficient-major `[r0, g0, b0, r1, …]` (27 floats: `SphericalHarmonics3.fromArray`
//!   and the JSON `object.sh`). `getIrradianceAt` then applies π, 2π/3, π/4 itself.
//! * **Unity** `SphericalHarmonicsL2` (`sh[rgb, i]`, 3 × 9): Unity's frame is left-handed, +Y up;
//!   glTF importers (UnityGLTF, glTFast) map ours by negating X. Unity's basis carries the
//!   Condon–Shortley-like minus signs on indices 1, 3, 5, 7 (SRP `kSHBasisCoef`), and a light
//!   probe's coefficients are those of the diffuse exit radiance for white albedo, `E/π`
//!   (`AddAmbientLight(c)` makes `Evaluate` return `c`). So each coefficient is
//!   `L_i · A_l/π`, sign-flipped for the X mirror, sign-flipped for Unity's basis.

use super::{ShCoefficients, ShError, band_of, cosine_lobe_a};

/// Three.js `SphericalHarmonics3` array: 27 floats, coefficient-major.
pub fn to_threejs(c: &ShCoefficients) -> Result<Vec<f64>, ShError> {
    need3(c, "three.js SphericalHarmonics3")?;
    Ok(c.rgb.iter().flat_map(|v| v.iter().copied()).collect())
}

/// Sign of each of Velum's 9 basis functions under the mirror x → −x.
const MIRROR_X: [f64; 9] = [1.0, 1.0, 1.0, -1.0, -1.0, 1.0, 1.0, -1.0, 1.0];
/// Unity's basis signs relative to Velum's (SRP `kSHBasisCoef`).
const UNITY_SIGN: [f64; 9] = [1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0];

/// Unity `SphericalHarmonicsL2` values `sh[channel][i]` (3 × 9), E/π in Unity's basis and axes.
pub fn to_unity(c: &ShCoefficients) -> Result<[[f64; 9]; 3], ShError> {
    need3(c, "Unity SphericalHarmonicsL2")?;
    let mut out = [[0.0; 9]; 3];
    for i in 0..9 {
        let f = cosine_lobe_a(band_of(i)) / std::f64::consts::PI * MIRROR_X[i] * UNITY_SIGN[i];
        for k in 0..3 {
            out[k][i] = c.rgb[i][k] * f;
        }
    }
    Ok(out)
}

/// Evaluates Unity-layout coefficients the way Unity does, at a direction given in Unity's axes.
pub fn evaluate_unity(sh: &[[f64; 9]; 3], d: [f64; 3]) -> [f64; 3] {
    let (x, y, z) = (d[0], d[1], d[2]);
    let basis = [
        0.282095,
        -0.488603 * y,
        0.488603 * z,
        -0.488603 * x,
        1.092548 * x * y,
        -1.092548 * y * z,
        0.315392 * (3.0 * z * z - 1.0),
        -1.092548 * x * z,
        0.546274 * (x * x - y * y),
    ];
    let mut out = [0.0; 3];
    for k in 0..3 {
        out[k] = (0..9).map(|i| sh[k][i] * basis[i]).sum();
    }
    out
}

fn need3(c: &ShCoefficients, target: &'static str) -> Result<(), ShError> {
    if c.bands != 3 {
        return Err(ShError::ExportBands {
            target,
            bands: c.bands,
        });
    }
    Ok(())
}
