//! Spherical harmonics: the sky's light as a few numbers.
//!
//! Owns the real orthonormal SH basis (docs/ARCHITECTURE.md, "SH basis": index `i = l(l+1)+m`, no Condon–Shortley
//! phase, world `z` as the polar axis), its stable evaluation at any band count ([`basis`]),
//! projection of panoramas and cube faces ([`project`]), rotation ([`rotation`]), windowing
//! ([`window`]), the Ramamoorthi–Hanrahan irradiance convolution ([`irradiance`]), removal of the
//! solar disc before projection ([`sun`]) and adapters to other libraries' layouts ([`export`]).
//! Knows nothing of meshes, rays or transfer: `prt/` builds on it.

pub mod basis;
pub mod coefficients;
pub mod export;
pub mod irradiance;
pub mod project;
pub mod rotation;
pub mod sun;
pub mod window;

pub use basis::{ShBasis, eval_basis};
pub use coefficients::ShCoefficients;
pub use irradiance::{cosine_lobe_a, irradiance_at};
pub use project::{CubeFace, project_cube, project_panorama};
pub use rotation::ShRotation;
pub use window::Window;

/// Text naming Velum's SH basis, written into every export.
pub const CONVENTION: &str = "real orthonormal SH, i = l(l+1)+m, no Condon-Shortley phase, \
z polar axis on world (x, y, z) with +Y up, +X east, -Z north (right-handed), radiance coefficients";

/// Index of `(l, m)` in Velum's order.
pub const fn index(l: usize, m: i64) -> usize {
    ((l * (l + 1)) as i64 + m) as usize
}

/// Number of coefficients of `bands` bands (l = 0 … bands−1).
pub const fn coefficient_count(bands: usize) -> usize {
    bands * bands
}

/// Band `l` of coefficient index `i`.
pub fn band_of(i: usize) -> usize {
    (i as f64).sqrt().floor() as usize
}

/// Why an SH operation was refused.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ShError {
    /// Bands must be at least 1.
    #[error("SH band count {0} is invalid: expected 1 or more (3 = 9 coefficients)")]
    BadBands(usize),
    /// A coefficient vector has the wrong length.
    #[error("SH coefficient vector has {got} entries: expected {expected} ({bands} bands)")]
    Length {
        got: usize,
        expected: usize,
        bands: usize,
    },
    /// A cube face is not square or faces differ in size.
    #[error("cube face {face} is {width}×{height}: expected square faces of one size ({expected})")]
    CubeFace {
        face: usize,
        width: usize,
        height: usize,
        expected: usize,
    },
    /// The export needs exactly 3 bands.
    #[error("{target} layout needs 3 bands (9 coefficients): got {bands}")]
    ExportBands { target: &'static str, bands: usize },
    /// A value is not finite.
    #[error("{what} is {value}: expected a finite number")]
    NonFinite { what: &'static str, value: f64 },
    /// A pixel of a radiance map is negative or not finite ([`project::check_radiance`]).
    #[error("pixel ({x}, {y}) is {value:?}: expected finite non-negative radiance")]
    BadRadiance { x: usize, y: usize, value: [f32; 3] },
}
