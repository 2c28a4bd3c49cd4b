//! Procedural meshes: the stepped-tier benchmark mesh (a semicircular theatre-like bowl of
//! 38 tiers, 76,800 triangles at the default size) and the small analytic shapes the tests
//! need (plane, sphere, hemispherical bowl, 90° corner). Every surface has its own vertices
//! with its own normal (split normals at creases), as exported meshes usually do.

use glam::Vec3;

use super::{Mesh, Part, Role};

/// Size of the stepped-tier mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TierOptions {
    /// Tiers (each a riser and a tread).
    pub tiers: usize,
    /// Segments around the half circle.
    pub segments: usize,
    /// Radius of the first riser, metres.
    pub inner_radius_m: f32,
    /// Tread depth, metres.
    pub tread_m: f32,
    /// Riser height, metres.
    pub riser_m: f32,
}

impl Default for TierOptions {
    /// 38 tiers × 480 segments: 4·480·(38 + 2) = 76,800 triangles (tiers, floor, back wall).
    fn default() -> Self {
        TierOptions {
            tiers: 38,
            segments: 480,
            inner_radius_m: 10.0,
            tread_m: 0.8,
            riser_m: 0.4,
        }
    }
}

impl TierOptions {
    /// Triangles the mesh will have: 4 per segment per tier, floor (2 rings) and wall (2 rows).
    pub fn triangle_count(&self) -> usize {
        self.segments
            .saturating_mul(self.tiers.saturating_add(2))
            .saturating_mul(4)
    }

    /// Vertices the mesh will have: 2 rows of `segments + 1` per riser and per tread, 3 for
    /// the floor and 3 for the wall.
    pub fn vertex_count(&self) -> usize {
        self.segments
            .saturating_add(1)
            .saturating_mul(self.tiers.saturating_mul(4).saturating_add(6))
    }

    /// Refuses a size whose mesh would need more than [`super::mesh::MAX_MESH_BYTES`], naming
    /// `segments` and `tiers` and the bytes.
    pub fn check_size(&self) -> Result<(), String> {
        let bytes = Mesh::bytes_for(self.vertex_count(), self.triangle_count());
        if bytes > super::mesh::MAX_MESH_BYTES {
            return Err(format!(
                "tier mesh of segments = {} and tiers = {} would need {bytes} bytes: expected at most {} bytes (4 GiB)",
                self.segments,
                self.tiers,
                super::mesh::MAX_MESH_BYTES
            ));
        }
        Ok(())
    }
}

/// A grid of `(rows + 1) × (segments + 1)` vertices from `point(row_t, angle_t)`, all with the
/// normal `normal(point)`, triangles wound to face that normal.
fn strip(
    mesh: &mut Mesh,
    part: u32,
    rows: usize,
    segments: usize,
    point: impl Fn(f32, f32) -> Vec3,
    normal: impl Fn(Vec3) -> Vec3,
) {
    let base = mesh.positions.len() as u32;
    for r in 0..=rows {
        for s in 0..=segments {
            let p = point(r as f32 / rows as f32, s as f32 / segments as f32);
            mesh.positions.push(p);
            mesh.normals.push(normal(p));
            mesh.vertex_part.push(part);
        }
    }
    let w = segments as u32 + 1;
    for r in 0..rows as u32 {
        for s in 0..segments as u32 {
            let (a, b, c, d) = (
                base + r * w + s,
                base + r * w + s + 1,
                base + (r + 1) * w + s,
                base + (r + 1) * w + s + 1,
            );
            for t in [[a, b, d], [a, d, c]] {
                push_facing(mesh, t);
            }
        }
    }
}

/// Pushes a triangle wound so its face normal agrees with its first vertex's normal.
fn push_facing(mesh: &mut Mesh, t: [u32; 3]) {
    let [p0, p1, p2] = t.map(|i| mesh.positions[i as usize]);
    let f = (p1 - p0).cross(p2 - p0);
    let n = mesh.normals[t[0] as usize];
    mesh.triangles.push(if f.dot(n) >= 0.0 {
        t
    } else {
        [t[0], t[2], t[1]]
    });
}

fn part(mesh: &mut Mesh, name: &str, role: Role) -> u32 {
    mesh.parts.push(Part {
        name: name.into(),
        role,
        albedo: [0.6, 0.55, 0.5],
    });
    (mesh.parts.len() - 1) as u32
}

/// The stepped-tier mesh: risers face the centre, treads face up, a floor under everything
/// out to the back wall, the wall facing the centre. Every crease has split vertices.
pub fn stepped_tiers(o: &TierOptions) -> Result<Mesh, String> {
    if o.tiers == 0
        || o.segments < 2
        || !(o.inner_radius_m > 0.0 && o.tread_m > 0.0 && o.riser_m > 0.0)
    {
        return Err(format!(
            "tier mesh {o:?}: expected ≥ 1 tier, ≥ 2 segments and positive sizes"
        ));
    }
    o.check_size()?;
    let mut m = Mesh::with_room(o.vertex_count(), o.triangle_count(), "tier mesh")?;
    let pi = std::f32::consts::PI;
    let at = |r: f32, y: f32, a: f32| Vec3::new(r * (pi * a).cos(), y, r * (pi * a).sin());
    let inward = |p: Vec3| -Vec3::new(p.x, 0.0, p.z).normalize_or_zero();
    let tiers = part(&mut m, "tiers", Role::Receiver);
    for k in 0..o.tiers {
        let r = o.inner_radius_m + k as f32 * o.tread_m;
        let (y0, y1) = (k as f32 * o.riser_m, (k + 1) as f32 * o.riser_m);
        strip(
            &mut m,
            tiers,
            1,
            o.segments,
            |t, a| at(r, y0 + t * (y1 - y0), a),
            inward,
        );
        strip(
            &mut m,
            tiers,
            1,
            o.segments,
            |t, a| at(r + t * o.tread_m, y1, a),
            |_| Vec3::Y,
        );
    }
    let back = o.inner_radius_m + o.tiers as f32 * o.tread_m;
    let top = (o.tiers + 2) as f32 * o.riser_m;
    let floor = part(&mut m, "floor", Role::Receiver);
    strip(
        &mut m,
        floor,
        2,
        o.segments,
        |t, a| at(0.02 * back + t * 0.98 * back, 0.0, a),
        |_| Vec3::Y,
    );
    let wall = part(&mut m, "wall", Role::Receiver);
    strip(
        &mut m,
        wall,
        2,
        o.segments,
        |t, a| at(back, t * top, a),
        inward,
    );
    m.finish("stepped tiers").map_err(|e| e.to_string())?;
    Ok(m)
}

/// A square plane of side `size_m` at y = 0 facing +Y, `n × n` quads.
pub fn plane(size_m: f32, n: usize) -> Mesh {
    let mut m = Mesh::default();
    let p = part(&mut m, "plane", Role::Receiver);
    let h = size_m / 2.0;
    strip(
        &mut m,
        p,
        n.max(1),
        n.max(1),
        |t, a| Vec3::new(-h + a * size_m, 0.0, -h + t * size_m),
        |_| Vec3::Y,
    );
    let _ = m.finish("plane");
    m
}

/// A UV sphere of radius `r` (outward normals), `rings × segments` quads, poles welded.
pub fn sphere(r: f32, rings: usize, segments: usize) -> Mesh {
    let mut m = Mesh::default();
    let p = part(&mut m, "sphere", Role::Receiver);
    let pi = std::f32::consts::PI;
    strip(
        &mut m,
        p,
        rings.max(2),
        segments.max(3),
        |t, a| {
            let th = pi * t;
            let ph = 2.0 * pi * a;
            r * Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin())
        },
        |q| q.normalize_or(Vec3::Y),
    );
    let _ = m.finish("sphere");
    m
}

/// The inside of a hemispherical bowl of radius `r`, rim at y = 0, bottom at (0, −r, 0),
/// normals towards the centre. Vertex 0 is the bottom.
pub fn bowl(r: f32, rings: usize, segments: usize) -> Mesh {
    let mut m = Mesh::default();
    let p = part(&mut m, "bowl", Role::Receiver);
    let pi = std::f32::consts::PI;
    strip(
        &mut m,
        p,
        rings.max(2),
        segments.max(3),
        |t, a| {
            let th = 0.5 * pi * t; // 0 at the bottom, π/2 at the rim
            let ph = 2.0 * pi * a;
            r * Vec3::new(th.sin() * ph.cos(), -th.cos(), th.sin() * ph.sin())
        },
        |q| (-q).normalize_or(Vec3::Y),
    );
    let _ = m.finish("bowl");
    m
}

/// A concave 90° corner: a floor (y = 0, facing +Y) and a wall (z = 0, facing +Z) meeting
/// along the x axis, each `size_m` deep with its own vertices on the crease (split normals),
/// `n × n` quads each.
pub fn corner(size_m: f32, n: usize) -> Mesh {
    let mut m = Mesh::default();
    let f = part(&mut m, "floor", Role::Receiver);
    let h = size_m / 2.0;
    strip(
        &mut m,
        f,
        n,
        n,
        |t, a| Vec3::new(-h + a * size_m, 0.0, t * size_m),
        |_| Vec3::Y,
    );
    let w = part(&mut m, "wall", Role::Receiver);
    strip(
        &mut m,
        w,
        n,
        n,
        |t, a| Vec3::new(-h + a * size_m, t * size_m, 0.0),
        |_| Vec3::Z,
    );
    let _ = m.finish("corner");
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huge_tier_meshes_are_refused_before_allocating() {
        for (tiers, segments) in [(3, 100_000_000), (100_000_000, 8), (3, usize::MAX)] {
            let o = TierOptions {
                tiers,
                segments,
                ..TierOptions::default()
            };
            let e = stepped_tiers(&o).unwrap_err();
            assert!(
                e.contains("bytes") && e.contains(&segments.to_string()),
                "{e}"
            );
        }
        assert!(TierOptions::default().check_size().is_ok());
    }

    #[test]
    fn default_tier_mesh_has_76800_triangles() {
        let o = TierOptions::default();
        assert_eq!(o.triangle_count(), 76_800);
        let small = TierOptions {
            tiers: 3,
            segments: 8,
            ..o
        };
        let m = stepped_tiers(&small).unwrap();
        assert_eq!(m.triangles.len(), small.triangle_count());
        // Every face agrees with its vertex normals.
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            let f = (b - a).cross(c - a).normalize();
            // Facets of 22.5° around the half circle: within half a facet of the vertex normal.
            assert!(f.dot(m.normals[t[0] as usize]) > 0.97);
        }
    }
}
