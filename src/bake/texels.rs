//! Texel setup: every atlas chart rasterised conservatively in UV space (a texel belongs to the
//! nearest triangle of its chart within 0.75 texel of its centre, so edge texels are covered),
//! with a world position, the face normal and a ray origin per texel. The origin is pulled a
//! little into the triangle (so a texel on a crease does not sit on the neighbour's plane) and
//! pushed off the surface by the scene's float-aware epsilon (notes/raycast.md §4).

use glam::{Vec2, Vec3};

use super::atlas::{Atlas, face_normal};

/// One covered texel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Texel {
    /// Pixel index in the atlas (y · width + x).
    pub pixel: u32,
    /// Triangle it lies on.
    pub triangle: u32,
    /// World position on the surface, metres.
    pub position: Vec3,
    /// Unit face normal.
    pub normal: Vec3,
    /// Ray origin (offset from the surface).
    pub origin: Vec3,
}

/// All covered texels and the pixel → texel map.
#[derive(Debug, Clone)]
pub struct TexelSetup {
    /// The texels, in pixel order.
    pub texels: Vec<Texel>,
    /// Texel index of each atlas pixel, `u32::MAX` where none (gutter).
    pub texel_of_pixel: Vec<u32>,
    /// Offset distance used, metres.
    pub epsilon_m: f32,
}

/// Closest point of triangle `t` to `p` in 2D, as barycentric weights (w0, w1, w2), and distance.
pub fn closest_barycentric(p: Vec2, t: [Vec2; 3]) -> ([f32; 3], f32) {
    let [a, b, c] = t;
    let (v0, v1, v2) = (b - a, c - a, p - a);
    let d = v0.perp_dot(v1);
    if d.abs() > 1e-12 {
        let w1 = v2.perp_dot(v1) / d;
        let w2 = v0.perp_dot(v2) / d;
        if w1 >= 0.0 && w2 >= 0.0 && w1 + w2 <= 1.0 {
            return ([1.0 - w1 - w2, w1, w2], 0.0);
        }
    }
    let mut best = ([1.0, 0.0, 0.0], (p - a).length());
    for (i, j) in [(0usize, 1usize), (1, 2), (2, 0)] {
        let (e0, e1) = (t[i], t[j]);
        let e = e1 - e0;
        let s = if e.length_squared() > 0.0 {
            ((p - e0).dot(e) / e.length_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let q = e0 + e * s;
        let dist = (p - q).length();
        if dist < best.1 {
            let mut w = [0.0; 3];
            w[i] = 1.0 - s;
            w[j] = s;
            best = (w, dist);
        }
    }
    best
}

/// Rasterises the atlas's charts. `epsilon_m` is the ray-origin offset.
pub fn rasterise(
    atlas: &Atlas,
    positions: &[Vec3],
    normals: &[Vec3],
    triangles: &[[u32; 3]],
    epsilon_m: f32,
) -> TexelSetup {
    let (w, h) = (atlas.width, atlas.height);
    let mut best = vec![f32::MAX; w * h];
    let mut owner = vec![(u32::MAX, [0.0f32; 3]); w * h];
    for chart in &atlas.charts {
        let [rx, ry, rw, rh] = chart.rect;
        for &t in &chart.triangles {
            let Some(uv) = atlas.triangle_uv[t as usize] else {
                continue;
            };
            let lo = uv[0].min(uv[1]).min(uv[2]) - Vec2::ONE;
            let hi = uv[0].max(uv[1]).max(uv[2]) + Vec2::ONE;
            let (x0, y0) = (
                (lo.x.floor().max(rx as f32)) as usize,
                (lo.y.floor().max(ry as f32)) as usize,
            );
            let (x1, y1) = (
                (hi.x.ceil() as usize).min(rx + rw),
                (hi.y.ceil() as usize).min(ry + rh),
            );
            for y in y0..y1.min(h) {
                for x in x0..x1.min(w) {
                    let (bary, d) =
                        closest_barycentric(Vec2::new(x as f32 + 0.5, y as f32 + 0.5), uv);
                    let i = y * w + x;
                    if d <= 0.75 && d < best[i] {
                        best[i] = d;
                        owner[i] = (t, bary);
                    }
                }
            }
        }
    }
    let inset = 2.0 * epsilon_m;
    let mut texels = Vec::new();
    let mut texel_of_pixel = vec![u32::MAX; w * h];
    for (i, &(t, bary)) in owner.iter().enumerate() {
        if t == u32::MAX {
            continue;
        }
        let tri = triangles[t as usize];
        let [a, b, c] = tri.map(|v| positions[v as usize]);
        let p = a * bary[0] + b * bary[1] + c * bary[2];
        let centre = (a + b + c) / 3.0;
        let to_centre = centre - p;
        let d = to_centre.length();
        let p_in = if d > 0.0 {
            p + to_centre * (inset.min(0.5 * d) / d)
        } else {
            p
        };
        let n = face_normal(positions, normals, tri);
        texel_of_pixel[i] = texels.len() as u32;
        texels.push(Texel {
            pixel: i as u32,
            triangle: t,
            position: p,
            normal: n,
            origin: p_in + n * epsilon_m,
        });
    }
    TexelSetup {
        texels,
        texel_of_pixel,
        epsilon_m,
    }
}

/// `base`'s texels (laid out on an atlas `base_width` wide) followed by `added`'s, the texels of
/// charts packed below the base's rows on the extended atlas `width` wide ([`super::atlas::extend_atlas`],
/// rasterised alone): the texel list a full rasterisation of the extended atlas gives, since
/// charts are rasterised independently and the new ones lie after every base pixel.
pub fn append(base: &TexelSetup, base_width: usize, added: TexelSetup, width: usize) -> TexelSetup {
    let nb = base.texels.len() as u32;
    let mut texel_of_pixel = added.texel_of_pixel;
    for v in texel_of_pixel.iter_mut().filter(|v| **v != u32::MAX) {
        *v += nb;
    }
    let mut texels = Vec::with_capacity(base.texels.len() + added.texels.len());
    for (k, t) in base.texels.iter().enumerate() {
        let (x, y) = (t.pixel as usize % base_width, t.pixel as usize / base_width);
        let pixel = y * width + x;
        texel_of_pixel[pixel] = k as u32;
        texels.push(Texel {
            pixel: pixel as u32,
            ..*t
        });
    }
    texels.extend(added.texels);
    TexelSetup {
        texels,
        texel_of_pixel,
        epsilon_m: base.epsilon_m,
    }
}

/// Ray origins spread over texel `t`'s footprint, `n × n` of them: the centres of an `n × n`
/// grid over its atlas pixel, each mapped onto its triangle (a sub-point off the triangle takes
/// the triangle's nearest point), pulled into the triangle and pushed off it as the texel's own
/// origin is. A texel's light is then the mean over the surface it stands for, not the value at
/// one point: at 1 texel/m a seat's tread is two texels deep and the sunlit strip along its
/// front edge, 0.2 m, is either missed or taken whole by a point sample.
pub fn footprint_origins(
    t: &Texel,
    atlas: &Atlas,
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    epsilon_m: f32,
    n: usize,
) -> Vec<Vec3> {
    let Some(uv) = atlas
        .triangle_uv
        .get(t.triangle as usize)
        .copied()
        .flatten()
    else {
        return vec![t.origin];
    };
    let (x, y) = (
        (t.pixel as usize % atlas.width) as f32,
        (t.pixel as usize / atlas.width) as f32,
    );
    let [a, b, c] = triangles[t.triangle as usize].map(|v| positions[v as usize]);
    let centre = (a + b + c) / 3.0;
    let inset = 2.0 * epsilon_m;
    let mut out = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            let q = Vec2::new(
                x + (i as f32 + 0.5) / n as f32,
                y + (j as f32 + 0.5) / n as f32,
            );
            let (w, _) = closest_barycentric(q, uv);
            let p = a * w[0] + b * w[1] + c * w[2];
            let to_centre = centre - p;
            let d = to_centre.length();
            let p_in = if d > 0.0 {
                p + to_centre * (inset.min(0.5 * d) / d)
            } else {
                p
            };
            out.push(p_in + t.normal * epsilon_m);
        }
    }
    out
}
