//! Ray casting over a triangle soup: one trait ([`RayCaster`]), two structures — a wide BVH
//! (binned SAH, 4-wide nodes with slab tests over the 4 children at once, occlusion with early
//! exit, 8-ray packets for the rays of one vertex; the default) and the paper's uniform grid
//! (Amanatides–Woo traversal; kept for comparison). Both run the same Möller–Trumbore test
//! ([`triangle`]) on the same precomputed triangles, so they agree on visibility ray for ray.
//! Knows triangles and rays only: no meshes' roles, no SH, no sampling.

pub mod bvh;
pub mod grid;
pub mod triangle;

pub use bvh::Bvh;
pub use grid::Grid;
pub use triangle::Triangle;

use glam::Vec3;

/// A closest hit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Distance along the (unit or not) direction: point = origin + t · direction.
    pub t: f32,
    /// Index of the triangle in the input order.
    pub triangle: u32,
    /// Barycentric coordinates of the hit (weights of vertices 1 and 2).
    pub u: f32,
    /// See `u`.
    pub v: f32,
}

/// Occlusion and closest-hit queries over a fixed set of triangles. Hits count for
/// `0 < t < t_max`, both faces.
pub trait RayCaster: Send + Sync {
    /// Whether anything lies on the ray before `t_max`.
    fn occluded(&self, origin: Vec3, direction: Vec3, t_max: f32) -> bool;
    /// The nearest hit before `t_max`.
    fn closest_hit(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<Hit>;
    /// Occlusion of many rays sharing one origin (a vertex's samples); `out[k]` for `directions[k]`.
    fn occluded_from(&self, origin: Vec3, directions: &[Vec3], t_max: f32, out: &mut [bool]) {
        for (o, d) in out.iter_mut().zip(directions) {
            *o = self.occluded(origin, *d, t_max);
        }
    }
    /// Name for reports.
    fn name(&self) -> &'static str;
}

/// Which structure to build.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum AccelKind {
    /// Wide BVH, a vertex's rays as 8-ray packets (default).
    #[default]
    Bvh,
    /// The same BVH, one ray at a time (for comparison).
    BvhSingle,
    /// Uniform grid (the paper's).
    Grid,
}

/// Why a structure could not be built.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum AccelError {
    /// No triangles.
    #[error("no triangles to build a ray-casting structure over")]
    Empty,
    /// A vertex is not finite.
    #[error("triangle {triangle} has a non-finite vertex: expected finite coordinates")]
    NonFinite { triangle: usize },
}

/// Precomputes the triangles of an indexed mesh.
pub fn triangles_of(positions: &[Vec3], indices: &[[u32; 3]]) -> Result<Vec<Triangle>, AccelError> {
    if indices.is_empty() {
        return Err(AccelError::Empty);
    }
    indices
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            if !(a.is_finite() && b.is_finite() && c.is_finite()) {
                return Err(AccelError::NonFinite { triangle: k });
            }
            Ok(Triangle::new(a, b, c))
        })
        .collect()
}

/// Builds the structure named by `kind`.
pub fn build(kind: AccelKind, triangles: Vec<Triangle>) -> Result<Box<dyn RayCaster>, AccelError> {
    Ok(match kind {
        AccelKind::Bvh => Box::new(Bvh::build(triangles)?),
        AccelKind::BvhSingle => Box::new(Bvh::build(triangles)?.with_packets(false)),
        AccelKind::Grid => Box::new(Grid::build(triangles, 4.0)?),
    })
}
