//! Diffuse unshadowed transfer in closed form: the clamped-cosine lobe rotated to the normal,
//! `T_lm = (A_l / π) Y_lm(n)` (Funk–Hecke; `A_l` from [`crate::sh::cosine_lobe_a`]). No rays.

use glam::Vec3;
use rayon::prelude::*;

use super::Transfer;
use crate::sh::{ShBasis, band_of, cosine_lobe_a};

/// DUO transfer of every normal (scalar channel).
pub fn duo_transfer(normals: &[Vec3], bands: usize) -> Transfer {
    let n = bands * bands;
    let basis = ShBasis::new(bands.max(1)).expect("bands ≥ 1");
    let scale: Vec<f64> = (0..n)
        .map(|i| cosine_lobe_a(band_of(i)) / std::f64::consts::PI)
        .collect();
    let mut coefficients = vec![0.0f32; normals.len() * n];
    coefficients
        .par_chunks_mut(n * 256)
        .enumerate()
        .for_each(|(chunk, out)| {
            let mut y = vec![0.0f64; n];
            for (k, t) in out.chunks_mut(n).enumerate() {
                let nv = normals[chunk * 256 + k];
                basis.eval([f64::from(nv.x), f64::from(nv.y), f64::from(nv.z)], &mut y);
                for i in 0..n {
                    t[i] = (scale[i] * y[i]) as f32;
                }
            }
        });
    Transfer {
        bands,
        channels: 1,
        coefficients,
        kind_per_vertex: vec![0; normals.len()],
    }
}
