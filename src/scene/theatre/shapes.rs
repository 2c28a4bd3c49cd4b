//! Building blocks of the parametric theatre: quads, boxes and swept strips, appended to a
//! [`Mesh`] with split vertices per quad (flat normals, as architectural exports have).
//! Knows nothing of theatres: only geometry.

use glam::Vec3;

use crate::scene::{Mesh, Part, Role};

/// Adds a part and returns its index.
pub fn part(mesh: &mut Mesh, name: &str, role: Role, albedo: [f32; 3]) -> u32 {
    mesh.parts.push(Part {
        name: name.into(),
        role,
        albedo,
    });
    (mesh.parts.len() - 1) as u32
}

/// Longest edge of a receiver's quad, metres: larger ones are cut into a grid of cells, so the
/// per-vertex transfer (PRT) resolves the sky's shadows across a wall or a floor.
pub const MAX_RECEIVER_CELL_M: f32 = 2.0;

/// A planar quad `a b c d` (in order around it), facing `facing` (flipped to agree with it);
/// a receiver's is cut into cells of at most [`MAX_RECEIVER_CELL_M`].
pub fn quad(mesh: &mut Mesh, part: u32, q: [Vec3; 4], facing: Vec3) {
    let receiver = mesh.parts[part as usize].role == Role::Receiver;
    let (nu, nv) = if receiver {
        let along = |a: Vec3, b: Vec3, c: Vec3, d: Vec3| {
            (((b - a).length().max((c - d).length())) / MAX_RECEIVER_CELL_M)
                .ceil()
                .max(1.0) as usize
        };
        (along(q[0], q[1], q[2], q[3]), along(q[0], q[3], q[2], q[1]))
    } else {
        (1, 1)
    };
    if nu * nv == 1 {
        return cell(mesh, part, q, facing);
    }
    let at = |i: usize, j: usize| {
        let (s, t) = (i as f32 / nu as f32, j as f32 / nv as f32);
        let bottom = q[0].lerp(q[1], s);
        let top = q[3].lerp(q[2], s);
        bottom.lerp(top, t)
    };
    for j in 0..nv {
        for i in 0..nu {
            cell(
                mesh,
                part,
                [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)],
                facing,
            );
        }
    }
}

/// One planar quad as two triangles with its own four vertices.
fn cell(mesh: &mut Mesh, part: u32, q: [Vec3; 4], facing: Vec3) {
    let n = (q[1] - q[0]).cross(q[2] - q[0]) + (q[2] - q[0]).cross(q[3] - q[0]);
    if n.length_squared() < 1e-12 {
        return;
    }
    let flip = n.dot(facing) < 0.0;
    let n = if flip { -n.normalize() } else { n.normalize() };
    let base = mesh.positions.len() as u32;
    for p in q {
        mesh.positions.push(p);
        mesh.normals.push(n);
        mesh.vertex_part.push(part);
    }
    let (t0, t1) = if flip {
        ([0, 2, 1], [0, 3, 2])
    } else {
        ([0, 1, 2], [0, 2, 3])
    };
    mesh.triangles.push(t0.map(|i| base + i));
    mesh.triangles.push(t1.map(|i| base + i));
}

/// Faces of an axis-aligned box, for [`cuboid_faces`]: bits in the order +X, −X, +Y, −Y, +Z, −Z.
pub mod face {
    /// The face at `max.x`.
    pub const POS_X: u8 = 1;
    /// The face at `min.x`.
    pub const NEG_X: u8 = 2;
    /// The face at `max.y` (top).
    pub const POS_Y: u8 = 4;
    /// The face at `min.y` (bottom).
    pub const NEG_Y: u8 = 8;
    /// The face at `max.z`.
    pub const POS_Z: u8 = 16;
    /// The face at `min.z`.
    pub const NEG_Z: u8 = 32;
    /// All six.
    pub const ALL: u8 = 63;
}

/// An axis-aligned box, faces outward (`skip_bottom` leaves the face at `min.y` out).
pub fn cuboid(mesh: &mut Mesh, part: u32, min: Vec3, max: Vec3, skip_bottom: bool) {
    let faces = if skip_bottom {
        face::ALL & !face::NEG_Y
    } else {
        face::ALL
    };
    cuboid_faces(mesh, part, min, max, faces);
}

/// The faces of an axis-aligned box named by the bits of `faces` ([`face`]), outward: a box
/// that stands against another leaves out the face the other covers (two faces in one plane
/// z-fight and tie under a ray).
pub fn cuboid_faces(mesh: &mut Mesh, part: u32, min: Vec3, max: Vec3, faces: u8) {
    box_faces(mesh, part, min, max, faces, 1.0);
}

/// The faces of the axis-aligned box `min`–`max` named by the bits of `faces` ([`face`]),
/// facing into it: the jambs, soffit, sill and back of an opening cut into a wall (the bits
/// leave out the open side, or both sides of a hole through the wall).
pub fn box_inside(mesh: &mut Mesh, part: u32, min: Vec3, max: Vec3, faces: u8) {
    box_faces(mesh, part, min, max, faces, -1.0);
}

/// [`cuboid_faces`] (`sign` 1, outward) and [`box_inside`] (`sign` −1).
fn box_faces(mesh: &mut Mesh, part: u32, min: Vec3, max: Vec3, faces: u8, sign: f32) {
    let v = |x: bool, y: bool, z: bool| {
        Vec3::new(
            if x { max.x } else { min.x },
            if y { max.y } else { min.y },
            if z { max.z } else { min.z },
        )
    };
    let all = [
        (
            [
                v(true, false, false),
                v(true, true, false),
                v(true, true, true),
                v(true, false, true),
            ],
            Vec3::X,
        ),
        (
            [
                v(false, false, false),
                v(false, false, true),
                v(false, true, true),
                v(false, true, false),
            ],
            -Vec3::X,
        ),
        (
            [
                v(false, true, false),
                v(false, true, true),
                v(true, true, true),
                v(true, true, false),
            ],
            Vec3::Y,
        ),
        (
            [
                v(false, false, false),
                v(true, false, false),
                v(true, false, true),
                v(false, false, true),
            ],
            -Vec3::Y,
        ),
        (
            [
                v(false, false, true),
                v(true, false, true),
                v(true, true, true),
                v(false, true, true),
            ],
            Vec3::Z,
        ),
        (
            [
                v(false, false, false),
                v(false, true, false),
                v(true, true, false),
                v(true, false, false),
            ],
            -Vec3::Z,
        ),
    ];
    for (k, (q, n)) in all.into_iter().enumerate() {
        if faces & (1 << k) != 0 {
            quad(mesh, part, q, sign * n);
        }
    }
}

/// An interval `[lo, hi]`, metres.
pub type Span = (f32, f32);

/// A rectangle in the plane `x = x` (spans in z and y), minus the rectangles `holes` (what
/// another face in that plane covers), as quads facing `facing`: the plane is cut at every
/// hole's edges and each cell outside all holes is kept.
pub fn x_rect_minus(
    mesh: &mut Mesh,
    part: u32,
    x: f32,
    z: Span,
    y: Span,
    holes: &[(Span, Span)],
    facing: Vec3,
) {
    let cuts = |span: Span, pick: fn(&(Span, Span)) -> Span| {
        let mut c = vec![span.0, span.1];
        for h in holes {
            let s = pick(h);
            for e in [s.0, s.1] {
                if e > span.0 && e < span.1 {
                    c.push(e);
                }
            }
        }
        c.sort_by(f32::total_cmp);
        c.dedup();
        c
    };
    let (zs, ys) = (cuts(z, |h| h.0), cuts(y, |h| h.1));
    for zw in zs.windows(2) {
        for yw in ys.windows(2) {
            let (zc, yc) = (0.5 * (zw[0] + zw[1]), 0.5 * (yw[0] + yw[1]));
            let covered = holes
                .iter()
                .any(|(hz, hy)| zc > hz.0 && zc < hz.1 && yc > hy.0 && yc < hy.1);
            if !covered {
                quad(
                    mesh,
                    part,
                    [
                        Vec3::new(x, yw[0], zw[0]),
                        Vec3::new(x, yw[0], zw[1]),
                        Vec3::new(x, yw[1], zw[1]),
                        Vec3::new(x, yw[1], zw[0]),
                    ],
                    facing,
                );
            }
        }
    }
}

/// A box between two points in plan (x, z) of given width, from `y0` to `y1`, faces outward.
pub fn beam_box(mesh: &mut Mesh, part: u32, a: Vec3, b: Vec3, width: f32, y0: f32, y1: f32) {
    beam_box_caps(mesh, part, a, b, width, (y0, y1), (true, true));
}

/// [`beam_box`] with its (bottom, top) caps each left out where `caps` says `false` (a pier
/// standing on a floor under a vault has neither).
pub fn beam_box_caps(
    mesh: &mut Mesh,
    part: u32,
    a: Vec3,
    b: Vec3,
    width: f32,
    (y0, y1): Span,
    caps: (bool, bool),
) {
    let along = Vec3::new(b.x - a.x, 0.0, b.z - a.z).normalize_or(Vec3::X);
    let side = Vec3::new(-along.z, 0.0, along.x) * (width * 0.5);
    let at = |p: Vec3, s: f32, y: f32| Vec3::new(p.x + side.x * s, y, p.z + side.z * s);
    let bottom = [
        at(a, -1.0, y0),
        at(b, -1.0, y0),
        at(b, 1.0, y0),
        at(a, 1.0, y0),
    ];
    let top = bottom.map(|p| Vec3::new(p.x, y1, p.z));
    let centre = (a + b) * 0.5 + Vec3::Y * (0.5 * (y0 + y1) - 0.5 * (a.y + b.y));
    if caps.1 {
        quad(mesh, part, top, Vec3::Y);
    }
    if caps.0 {
        quad(mesh, part, bottom, -Vec3::Y);
    }
    for k in 0..4 {
        let (p, q) = (bottom[k], bottom[(k + 1) % 4]);
        let out = (p + q) * 0.5 - centre;
        quad(
            mesh,
            part,
            [p, q, top[(k + 1) % 4], top[k]],
            Vec3::new(out.x, 0.0, out.z),
        );
    }
}

/// A strip between two polylines of equal length, one quad per segment, facing `facing(point)`.
pub fn strip(mesh: &mut Mesh, part: u32, a: &[Vec3], b: &[Vec3], facing: impl Fn(Vec3) -> Vec3) {
    for k in 0..a.len().min(b.len()).saturating_sub(1) {
        let q = [a[k], a[k + 1], b[k + 1], b[k]];
        let c = (q[0] + q[1] + q[2] + q[3]) * 0.25;
        quad(mesh, part, q, facing(c));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_inside_faces_its_centre_and_a_cuboid_faces_away() {
        // A 3 × 2 × 5 m receiver box (its faces cut into 2 m cells), the −X side left open.
        let (min, max) = (Vec3::new(1.0, 0.0, -2.0), Vec3::new(4.0, 2.0, 3.0));
        let centre = 0.5 * (min + max);
        for (inward, sign) in [(true, -1.0f32), (false, 1.0)] {
            let mut m = Mesh::default();
            let k = part(&mut m, "box", Role::Receiver, [0.5; 3]);
            let faces = face::ALL & !face::NEG_X;
            if inward {
                box_inside(&mut m, k, min, max, faces);
            } else {
                cuboid_faces(&mut m, k, min, max, faces);
            }
            let mut area = 0.0;
            for t in &m.triangles {
                let [a, b, c] = t.map(|v| m.positions[v as usize]);
                let n = (b - a).cross(c - a);
                area += 0.5 * n.length();
                // The winding's normal and the vertex normals agree, pointing away from the
                // centre for a cuboid and towards it for a box seen from inside.
                let away = ((a + b + c) / 3.0 - centre).dot(n.normalize());
                assert!(sign * away > 0.4, "{inward}: {a} {b} {c}");
                assert!(m.normals[t[0] as usize].dot(n.normalize()) > 0.999);
                // No face at min.x.
                assert!(!(a.x == min.x && b.x == min.x && c.x == min.x));
            }
            // Five faces: 2·(3·5) + 2·(3·2) + 2·5.
            assert!((area - 52.0).abs() < 1e-3, "{area}");
        }
    }
}
