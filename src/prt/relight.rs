//! Relighting: per-vertex exit radiance `albedo · Σ_i T_i L_i` (RGB) from a sky's radiance SH
//! coefficients, and vertex-colour output as PLY (ASCII, float colours, with faces) or CSV.

use std::io::Write;
use std::path::Path;

use rayon::prelude::*;

use super::format::PrtFile;
use crate::io::atomic::write_atomically;
use crate::sh::ShCoefficients;

/// Exit radiance per vertex. Bands beyond the shorter of transfer and sky are ignored.
pub fn relight(prt: &PrtFile, sky: &ShCoefficients) -> Vec<[f32; 3]> {
    let n = prt.bands * prt.bands;
    let used = n.min(sky.rgb.len());
    let stride = prt.channels * n;
    (0..prt.positions.len())
        .into_par_iter()
        .map(|v| {
            let t = &prt.coefficients[v * stride..(v + 1) * stride];
            let mut out = [0.0f32; 3];
            for c in 0..3 {
                let tc = &t[(c.min(prt.channels - 1)) * n..];
                let mut s = 0.0f64;
                for i in 0..used {
                    s += f64::from(tc[i]) * sky.rgb[i][c];
                }
                out[c] = (f64::from(prt.albedo[v][c]) * s) as f32;
            }
            out
        })
        .collect()
}

/// Writes vertex colours as PLY (by extension `.ply`) or CSV (anything else), atomically.
pub fn write_colours(path: &Path, prt: &PrtFile, colours: &[[f32; 3]]) -> std::io::Result<()> {
    let ply = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ply"));
    write_atomically(path, |w| {
        if ply {
            writeln!(
                w,
                "ply\nformat ascii 1.0\ncomment Velum relight: linear RGB exit radiance (Y in cd/m2), albedo * sum T_i L_i"
            )?;
            writeln!(w, "element vertex {}", prt.positions.len())?;
            for p in ["x", "y", "z", "nx", "ny", "nz", "red", "green", "blue"] {
                writeln!(w, "property float {p}")?;
            }
            writeln!(
                w,
                "element face {}\nproperty list uchar uint vertex_indices\nend_header",
                prt.triangles.len()
            )?;
            for ((p, n), c) in prt.positions.iter().zip(&prt.normals).zip(colours) {
                writeln!(
                    w,
                    "{} {} {} {} {} {} {} {} {}",
                    p.x, p.y, p.z, n.x, n.y, n.z, c[0], c[1], c[2]
                )?;
            }
            for t in &prt.triangles {
                writeln!(w, "3 {} {} {}", t[0], t[1], t[2])?;
            }
        } else {
            writeln!(w, "vertex,x,y,z,r,g,b")?;
            for (k, (p, c)) in prt.positions.iter().zip(colours).enumerate() {
                writeln!(w, "{k},{},{},{},{},{},{}", p.x, p.y, p.z, c[0], c[1], c[2])?;
            }
        }
        Ok(())
    })
}
