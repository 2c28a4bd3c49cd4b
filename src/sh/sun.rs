//! Removing the solar disc from a panorama before projection (docs/ARCHITECTURE.md, "Lighting terms": the sky's SH exclude
//! the sun, which is its own term). Pixels whose centres lie within the disc's angular radius
//! plus one pixel diagonal (so every pixel a burnt-in disc touched) are replaced by the mean of
//! the surrounding ring of sky, two pixel sizes wide.

use glam::Vec3;

use crate::panorama::Panorama;

/// What [`exclude_disc`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscExclusion {
    /// Pixels replaced.
    pub pixels_replaced: usize,
    /// Pixels in the ring that gave the replacement value.
    pub ring_pixels: usize,
    /// Radius of the replaced cap, degrees (disc + one pixel diagonal).
    pub cap_radius_deg: f64,
    /// The replacement radiance (mean of the ring).
    pub fill_rgb: [f32; 3],
}

/// Replaces the disc of angular radius `radius_deg` around `sun` (any length) by the
/// surrounding sky. Works at any place (poles, azimuth wrap) by testing every pixel's angle.
pub fn exclude_disc(p: &mut Panorama, sun: Vec3, radius_deg: f64) -> DiscExclusion {
    let (w, h) = (p.width(), p.height());
    let d = sun.normalize_or(Vec3::Y).as_dvec3();
    let pixel_rad = std::f64::consts::PI / h as f64;
    let cap = radius_deg.max(0.0).to_radians() + pixel_rad * 2f64.sqrt();
    let ring = cap + 2.0 * pixel_rad * 2f64.sqrt();
    let (cos_cap, cos_ring) = (
        cap.min(std::f64::consts::PI).cos(),
        ring.min(std::f64::consts::PI).cos(),
    );
    let mut inside = Vec::new();
    let mut sum = [0.0f64; 3];
    let mut weight = 0.0f64;
    let mut ring_pixels = 0;
    for j in 0..h {
        let omega = p.pixel_solid_angle(j);
        for i in 0..w {
            let c = p.direction(i, j).as_dvec3().dot(d);
            if c >= cos_cap {
                inside.push(j * w + i);
            } else if c >= cos_ring {
                let px = p.get(i, j);
                for k in 0..3 {
                    sum[k] += f64::from(px[k]) * omega;
                }
                weight += omega;
                ring_pixels += 1;
            }
        }
    }
    let fill = if weight > 0.0 {
        [
            (sum[0] / weight) as f32,
            (sum[1] / weight) as f32,
            (sum[2] / weight) as f32,
        ]
    } else {
        [0.0; 3]
    };
    for &k in &inside {
        p.pixels_mut()[k] = fill;
    }
    DiscExclusion {
        pixels_replaced: inside.len(),
        ring_pixels,
        cap_radius_deg: cap.to_degrees(),
        fill_rgb: fill,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disc_pixels_are_replaced_by_the_sky_around_them() {
        let sun = Vec3::new(0.3, 0.6, -0.74).normalize();
        let mut p = Panorama::from_fn(512, |d| {
            if d.dot(sun) > 0.2666f32.to_radians().cos() - 1e-4 {
                [1e6; 3]
            } else {
                [2.0, 3.0, 4.0]
            }
        })
        .unwrap();
        let r = exclude_disc(&mut p, sun, 0.2666);
        assert!(r.pixels_replaced > 0 && r.ring_pixels > 0);
        let (max, ok) = p.max_and_validity();
        assert!(ok && max <= 4.0 + 1e-5, "{max}");
        assert!((r.fill_rgb[0] - 2.0).abs() < 1e-5);
    }
}
