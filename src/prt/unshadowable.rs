//! Which vertices nothing can shadow: those whose tangent plane has the whole scene's bounding
//! box on or below it. Every ray of such a vertex leaves into the open half-space above the
//! plane, where no triangle lies, so its shadowed transfer equals the unshadowed one exactly —
//! `TransferKind::Auto` gives them DUO and casts no rays (the roof of a building, the top of a
//! wall; "model only what the scene requires", measured in `velum tradeoff --stage prt`).

use glam::Vec3;

use crate::scene::Mesh;

/// Per vertex: true when no part of the scene rises above its tangent plane (by more than a
/// quarter of the ray-offset epsilon, which is below where any ray starts).
pub fn unshadowable_vertices(mesh: &Mesh) -> Vec<bool> {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for t in &mesh.triangles {
        for &i in t {
            let p = mesh.positions[i as usize];
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    let corners: Vec<Vec3> = (0..8)
        .map(|k| {
            Vec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            )
        })
        .collect();
    let tolerance = 0.25 * f64::from(crate::offset::epsilon_m(mesh));
    mesh.positions
        .iter()
        .zip(&mesh.normals)
        .map(|(x, n)| {
            !lo.x.is_infinite()
                && corners
                    .iter()
                    .all(|c| n.as_dvec3().dot(c.as_dvec3() - x.as_dvec3()) <= tolerance)
        })
        .collect()
}
