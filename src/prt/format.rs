//! The `.prt` file the studio loads: little-endian, versioned, self-describing.
//!
//! ```text
//! offset  size  field
//! 0       8     magic "VELUMPRT"
//! 8       4     u32 version (1)
//! 12      4     u32 bands (coefficients n = bands²)
//! 16      4     u32 vertex count V
//! 20      4     u32 triangle count F
//! 24      4     u32 channels C (1: scalar transfer; 3: RGB, interreflected)
//! 28      4     u32 rays per vertex (0 for DUO only)
//! 32      4     u32 bounces
//! 36      4     u32 length L of the convention text
//! 40      L     UTF-8 convention (sh::CONVENTION + the lighting-term formula)
//! then, each array tightly packed:
//!         V×3 f32 positions (m, world frame) · V×3 f32 normals · V×3 f32 albedo (linear RGB)
//!         V   u8  transfer kind per vertex (0 DUO, 1 DSR, 2 DSI) · V u8 role (0 receiver, 1 occluder)
//!         F×3 u32 triangle indices
//!         V×C×n f32 transfer coefficients (vertex-major, then channel, then i = l(l+1)+m)
//! ```
//! Exit radiance of vertex v: `albedo_v · Σ_i T_v,c,i L_c,i` (c = channel, or the scalar one).
//! Written through `write_atomically`; the reader checks every size against the file length.

use std::io::Write;
use std::path::Path;

use glam::Vec3;

use super::Transfer;
use crate::io::atomic::write_atomically;

/// Magic bytes.
pub const MAGIC: &[u8; 8] = b"VELUMPRT";
/// Format version.
pub const VERSION: u32 = 1;

/// Everything a `.prt` file holds.
#[derive(Debug, Clone, PartialEq)]
pub struct PrtFile {
    pub bands: usize,
    pub channels: usize,
    pub rays: u32,
    pub bounces: u32,
    pub convention: String,
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub albedo: Vec<[f32; 3]>,
    pub kind: Vec<u8>,
    pub role: Vec<u8>,
    pub triangles: Vec<[u32; 3]>,
    pub coefficients: Vec<f32>,
}

/// Why a `.prt` file could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum PrtFileError {
    #[error("{file}: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    #[error("{file}: {what}")]
    Format { file: String, what: String },
}

impl PrtFile {
    /// Transfer view of the coefficients.
    pub fn transfer(&self) -> Transfer {
        Transfer {
            bands: self.bands,
            channels: self.channels,
            coefficients: self.coefficients.clone(),
            kind_per_vertex: self.kind.clone(),
        }
    }

    /// Serialises to bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut b =
            Vec::with_capacity(64 + self.coefficients.len() * 4 + self.positions.len() * 40);
        b.extend_from_slice(MAGIC);
        for x in [
            VERSION,
            self.bands as u32,
            self.positions.len() as u32,
            self.triangles.len() as u32,
            self.channels as u32,
            self.rays,
            self.bounces,
            self.convention.len() as u32,
        ] {
            b.extend_from_slice(&x.to_le_bytes());
        }
        b.extend_from_slice(self.convention.as_bytes());
        for arr in [&self.positions, &self.normals] {
            for v in arr.iter() {
                for c in v.to_array() {
                    b.extend_from_slice(&c.to_le_bytes());
                }
            }
        }
        for a in &self.albedo {
            for c in a {
                b.extend_from_slice(&c.to_le_bytes());
            }
        }
        b.extend_from_slice(&self.kind);
        b.extend_from_slice(&self.role);
        for t in &self.triangles {
            for i in t {
                b.extend_from_slice(&i.to_le_bytes());
            }
        }
        for c in &self.coefficients {
            b.extend_from_slice(&c.to_le_bytes());
        }
        b
    }

    /// Writes atomically.
    pub fn write(&self, path: &Path) -> Result<(), PrtFileError> {
        let bytes = self.to_bytes();
        write_atomically(path, |w| w.write_all(&bytes)).map_err(|source| PrtFileError::Io {
            file: path.display().to_string(),
            source,
        })
    }

    /// Parses bytes (`file` names the source in errors).
    pub fn from_bytes(b: &[u8], file: &str) -> Result<PrtFile, PrtFileError> {
        let bad = |what: String| PrtFileError::Format {
            file: file.into(),
            what,
        };
        if b.len() < 40 || &b[..8] != MAGIC {
            return Err(bad(
                "not a Velum .prt file (magic \"VELUMPRT\" missing)".into()
            ));
        }
        let u = |k: usize| u32::from_le_bytes(b[8 + 4 * k..12 + 4 * k].try_into().unwrap());
        let (version, bands, nv, nf, channels, rays, bounces, clen) = (
            u(0),
            u(1) as usize,
            u(2) as usize,
            u(3) as usize,
            u(4) as usize,
            u(5),
            u(6),
            u(7) as usize,
        );
        if version != VERSION {
            return Err(bad(format!("version {version}: expected {VERSION}")));
        }
        if !(1..=64).contains(&bands) || !(channels == 1 || channels == 3) {
            return Err(bad(format!(
                "bands {bands}, channels {channels}: expected 1–64 bands and 1 or 3 channels"
            )));
        }
        let n = bands * bands;
        let need = 40usize
            .checked_add(clen)
            .and_then(|x| x.checked_add(nv.checked_mul(36 + 2)?))
            .and_then(|x| x.checked_add(nf.checked_mul(12)?))
            .and_then(|x| x.checked_add(nv.checked_mul(channels * n * 4)?))
            .ok_or_else(|| bad("sizes overflow".into()))?;
        if b.len() != need {
            return Err(bad(format!(
                "{} bytes: expected {need} for {nv} vertices, {nf} triangles, {bands} bands, {channels} channels",
                b.len()
            )));
        }
        let mut at = 40;
        let convention = String::from_utf8(b[at..at + clen].to_vec())
            .map_err(|_| bad("convention text is not UTF-8".into()))?;
        at += clen;
        let mut f32s = |count: usize| {
            let v: Vec<f32> = b[at..at + 4 * count]
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
                .collect();
            at += 4 * count;
            v
        };
        let vec3 = |v: Vec<f32>| {
            v.chunks_exact(3)
                .map(|c| Vec3::new(c[0], c[1], c[2]))
                .collect::<Vec<_>>()
        };
        let positions = vec3(f32s(3 * nv));
        let normals = vec3(f32s(3 * nv));
        let albedo = f32s(3 * nv)
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        let kind = b[at..at + nv].to_vec();
        let role = b[at + nv..at + 2 * nv].to_vec();
        at += 2 * nv;
        let triangles: Vec<[u32; 3]> = b[at..at + 12 * nf]
            .chunks_exact(12)
            .map(|c| [0, 1, 2].map(|k| u32::from_le_bytes(c[4 * k..4 * k + 4].try_into().unwrap())))
            .collect();
        at += 12 * nf;
        if let Some((k, t)) = triangles
            .iter()
            .enumerate()
            .find(|(_, t)| t.iter().any(|&i| i as usize >= nv))
        {
            return Err(bad(format!(
                "triangle {k} has indices {t:?}: expected < {nv}"
            )));
        }
        let coefficients: Vec<f32> = b[at..]
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        if let Some(k) = coefficients.iter().position(|c| !c.is_finite()) {
            return Err(bad(format!("coefficient {k} is not finite")));
        }
        Ok(PrtFile {
            bands,
            channels,
            rays,
            bounces,
            convention,
            positions,
            normals,
            albedo,
            kind,
            role,
            triangles,
            coefficients,
        })
    }

    /// Reads a file.
    pub fn read(path: &Path) -> Result<PrtFile, PrtFileError> {
        let file = path.display().to_string();
        let b = std::fs::read(path).map_err(|source| PrtFileError::Io {
            file: file.clone(),
            source,
        })?;
        PrtFile::from_bytes(&b, &file)
    }
}
