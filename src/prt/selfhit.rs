//! The paper's two self-intersection heuristics, as options next to the crease-safe offset of
//! [`super::offset`]: a minimum hit distance scaled to the scene's size (hits closer than
//! `t_min` are ignored) and ignoring the faces that share the ray's vertex — its welded
//! one-ring, i.e. every triangle touching the vertex's position, whichever split copy of the
//! vertex it uses. Both cure rounding self-hits on smooth surfaces; at a concave crease
//! ignoring the one-ring also ignores the neighbouring face that really blocks half the
//! hemisphere: it leaks (notes/raycast.md §4), which the tests measure.

use crate::scene::Mesh;
use crate::scene::weld::weld;

use crate::offset::epsilon_m;

/// Which self-intersection heuristics DSR applies (both off by default).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SelfHit {
    /// Minimum hit distance as a fraction of the scene's size ([`scene_size_m`]); 0 = off.
    pub min_hit_rel: f32,
    /// Ignore the triangles touching the ray's vertex (its welded one-ring).
    pub ignore_one_ring: bool,
}

/// The scene's size for scaling `t_min`: the larger of its bounding-box diagonal and its
/// largest absolute coordinate (float error grows with the coordinates, not only the extent).
pub fn scene_size_m(mesh: &Mesh) -> f32 {
    let (mut lo, mut hi) = (
        glam::Vec3::splat(f32::INFINITY),
        glam::Vec3::splat(f32::NEG_INFINITY),
    );
    for p in &mesh.positions {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let diagonal = if mesh.positions.is_empty() {
        0.0
    } else {
        (hi - lo).length()
    };
    diagonal.max(mesh.max_abs_coordinate())
}

/// The minimum hit distance in metres for `rel` (0 when `rel` is 0).
pub fn min_hit_distance_m(mesh: &Mesh, rel: f32) -> f32 {
    rel.max(0.0) * scene_size_m(mesh)
}

/// Triangles around each welded vertex position (compressed rows).
#[derive(Debug, Clone)]
pub struct OneRing {
    welded: Vec<u32>,
    start: Vec<u32>,
    triangles: Vec<u32>,
}

impl OneRing {
    /// Builds the welded one-rings of `mesh` (welding at the offset tolerance of
    /// [`super::offset`]).
    pub fn new(mesh: &Mesh) -> OneRing {
        let (welded, count) = weld(&mesh.positions, epsilon_m(mesh) * 0.25);
        let mut counts = vec![0u32; count + 1];
        let corners = |t: &[u32; 3]| {
            let w = t.map(|i| welded[i as usize]);
            // A triangle touching one position with two corners (degenerate) counts once.
            (0..3)
                .filter(move |&k| (0..k).all(|j| w[j] != w[k]))
                .map(move |k| w[k])
        };
        for t in &mesh.triangles {
            for w in corners(t) {
                counts[w as usize + 1] += 1;
            }
        }
        for k in 0..count {
            counts[k + 1] += counts[k];
        }
        let start = counts.clone();
        let mut fill = counts;
        let mut triangles = vec![0u32; start[count] as usize];
        for (k, t) in mesh.triangles.iter().enumerate() {
            for w in corners(t) {
                triangles[fill[w as usize] as usize] = k as u32;
                fill[w as usize] += 1;
            }
        }
        OneRing {
            welded,
            start,
            triangles,
        }
    }

    /// The triangles touching vertex `v`'s position.
    pub fn of(&self, v: usize) -> &[u32] {
        let w = self.welded[v] as usize;
        &self.triangles[self.start[w] as usize..self.start[w + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::generate::{corner, plane};

    #[test]
    fn one_ring_of_a_grid_vertex_and_a_crease_vertex() {
        // An interior vertex of a regular quad grid split into 2 triangles per quad touches 6
        // triangles; a crease vertex of the 90° corner touches those of both faces.
        let m = plane(2.0, 4);
        let ring = OneRing::new(&m);
        let centre = (0..m.positions.len())
            .find(|&v| m.positions[v].length() < 1e-6)
            .unwrap();
        assert_eq!(ring.of(centre).len(), 6);
        for &t in ring.of(centre) {
            assert!(m.triangles[t as usize].contains(&(centre as u32)));
        }
        let c = corner(2.0, 4);
        let ring = OneRing::new(&c);
        let on_crease = (0..c.positions.len())
            .find(|&v| c.positions[v].length() < 1e-6)
            .unwrap();
        let faces = ring.of(on_crease);
        let normals: Vec<bool> = faces
            .iter()
            .map(|&t| c.normals[c.triangles[t as usize][0] as usize].y > 0.5)
            .collect();
        assert!(
            normals.contains(&true) && normals.contains(&false),
            "{faces:?}"
        );
        assert!((min_hit_distance_m(&m, 1e-3) - 1e-3 * 8f32.sqrt()).abs() < 1e-6);
    }
}
