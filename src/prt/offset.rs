//! Ray origins that do not fall on a neighbouring face (notes/raycast.md §4). At a concave
//! crease with split normals, the vertex moved along its own normal lands on the adjacent
//! face's plane, and the answer becomes rounding noise (−31 % to +46 %). The corner-aware rule:
//! weld by position, take `m` = the normalised sum of the unit face normals around the welded
//! position, and move by `ε m / (m·n)`, with `ε` float-error aware (256 ulps of the largest
//! coordinate, Wächter & Binder 2019; ≈ 1.2 mm at 40 m). The naive rule (along `n`) is kept for
//! measurement.

use glam::Vec3;
use rayon::prelude::*;

use crate::scene::Mesh;
use crate::scene::weld::{weld, welded_face_normals};

/// How ray origins are offset from their vertex.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum OffsetMode {
    /// Along the welded face-normal sum (default; crease-safe).
    #[default]
    CornerAware,
    /// Along the vertex's own normal (the usual "bias"; leaks or self-shadows at creases).
    Normal,
    /// At the vertex itself, no offset: the paper's setting, where only the self-hit
    /// heuristics of [`super::selfhit`] (minimum hit distance, ignored one-ring) keep a vertex
    /// from shadowing itself.
    Vertex,
}

/// The offset distance for a mesh: 256 ulps of its largest coordinate, at least 1e-5 m.
pub fn epsilon_m(mesh: &Mesh) -> f32 {
    (256.0 * f32::EPSILON * mesh.max_abs_coordinate()).max(1e-5)
}

/// One ray origin per vertex.
pub fn ray_origins(mesh: &Mesh, mode: OffsetMode) -> Vec<Vec3> {
    let eps = epsilon_m(mesh);
    match mode {
        OffsetMode::Vertex => mesh.positions.clone(),
        OffsetMode::Normal => mesh
            .positions
            .iter()
            .zip(&mesh.normals)
            .map(|(p, n)| *p + *n * eps)
            .collect(),
        OffsetMode::CornerAware => {
            let (ids, count) = weld(&mesh.positions, eps * 0.25);
            let m = welded_face_normals(&mesh.positions, &mesh.triangles, &ids, count);
            (0..mesh.positions.len())
                .into_par_iter()
                .map(|v| {
                    let n = mesh.normals[v];
                    let mv = m[v];
                    let c = mv.dot(n);
                    let dir = if c > 0.2 { mv / c } else { n };
                    mesh.positions[v] + dir * eps
                })
                .collect()
        }
    }
}
