//! The cloud layer's ray march: radiance (linear Rec.709, Y in cd/m²) scattered towards the
//! observer along one view ray through a [`CloudField`], and the ray's transmittance.
//!
//! Per view ray: samples at a per-ray jittered offset (so that coarse steps give noise, never
//! terraced bands), the energy-conserving step integral `T·S·(1 − e^{−σΔt})`, and an early exit
//! once the ray is opaque. The source `S` at a sample (albedo 1: cloud droplets absorb almost
//! nothing in the visible) is
//! - the sun: a light march of [`LIGHT_STEPS`] nodes towards it gives the optical depth τ☉
//!   (the field's continuous density level linear between nodes, its clamp integrated exactly:
//!   τ☉ moves smoothly over a cloud, where a midpoint rule over sharp-edged clouds takes a few
//!   whole-sample values and shades the cloud in flat terraces);
//!   single scattering `E☉·p(θ)·e^{−τ☉}` with the two-lobe droplet phase function and the
//!   forward-peaked low orders as Wrenninge's octaves (Wrenninge, Kulla & Lundqvist 2013, "Oz:
//!   the great and volumetric"): octave `i` adds `bⁱ·p(θ; cⁱg)·e^{−aⁱτ☉}` — light scattered a
//!   few times through small angles is less attenuated and still forward-peaked (the bright
//!   rim of a thin cloud next to the sun); and the diffuse high orders with the two-stream
//!   diffusion shape `1/(1 + ¾(1 − g)τ☉)` (thick clouds: a bright sunlit side, a dark base),
//!   built up with the cloud's vertical optical thickness (a thin wisp scatters once);
//! - the sky: the clear sky's mean radiance over the upper hemisphere, scattered isotropically
//!   (½ of it: one hemisphere) and attenuated by the two-stream diffuse transmission
//!   `1/(1 + ¾(1 − g)τ)` of the optical depth τ↑ to the layer's top (three nodes, the level
//!   interpolated as for the sun);
//! - the ground: its radiance from below, likewise through the optical depth to the base.
//!
//! The octave constants were fitted against the reference path tracer (tests/support/
//! cloud_path_tracer.rs, BENCHMARKS.md "Clouds against the path tracer").

use glam::Vec3;

use super::field::{CloudField, altitude_m, sphere_crossings};
use super::phase::{MEAN_COSINE, cloud_phase_scaled};

/// Samples of the light march towards the sun.
pub const LIGHT_STEPS: usize = 6;
/// How far the light march looks towards the sun, m.
const LIGHT_REACH_M: f32 = 4000.0;
/// Octaves of the forward-peaked low orders (the first is single scattering).
pub const MS_OCTAVES: usize = 3;
/// Octave attenuation factor `a` (optical depth × aⁱ).
pub const MS_A: f32 = 0.25;
/// Octave contribution factor `b` (bⁱ).
pub const MS_B: f32 = 0.5;
/// Octave phase factor `c` (asymmetry × cⁱ).
pub const MS_C: f32 = 0.8;
/// Diffuse high orders: strength of the source, × E☉·(base + slope·sin h☉)/(4π) (the sun's
/// elevation h☉ sets how much flux the deck intercepts). 2.8 as first fitted; 2.55 since the
/// light march interpolates the density level (its optical depths came out lower on cloud
/// edges, the 35° probe 7 % too bright; BENCHMARKS.md).
pub const MS_STRENGTH: f32 = 2.55;
/// Diffuse high orders: see [`MS_STRENGTH`].
pub const MS_STRENGTH_BASE: f32 = 0.7;
/// Diffuse high orders: see [`MS_STRENGTH`].
pub const MS_STRENGTH_SLOPE: f32 = 0.55;
/// Diffuse high orders: optical depth towards the sun over which the source falls to half, the
/// two-stream diffusion length `1/(¾(1 − g))` = 8.8 for the droplets' g.
pub const MS_DEPTH: f32 = 1.0 / (0.75 * (1.0 - MEAN_COSINE as f32));
/// Diffuse high orders: vertical optical thickness of the cloud at which the source reaches
/// 1 − 1/e of its thick-cloud value (thin wisps scatter only once).
pub const MS_BUILD_UP: f32 = 6.0;
/// Diffuse high orders: their phase, the droplets' with its asymmetry × this.
pub const MS_G_SCALE: f32 = 0.1;
/// The march stops once the view transmittance is below this.
const OPAQUE: f32 = 0.003;

/// The light a cloud is lit by.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CloudLight {
    /// Unit direction to the sun.
    pub sun_direction: Vec3,
    /// The sun's normal irradiance above the clouds, linear Rec.709 (Y in lux).
    pub sun_rgb: [f32; 3],
    /// The clear sky's mean radiance over the upper hemisphere, cd/m².
    pub sky_rgb: [f32; 3],
    /// The ground's (Lambertian) radiance, cd/m².
    pub ground_rgb: [f32; 3],
}

/// What one view ray collected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarchResult {
    /// Radiance scattered towards the observer by the cloud, cd/m².
    pub radiance_rgb: [f32; 3],
    /// Transmittance of the layer along the ray.
    pub transmittance: f32,
    /// Distance to the first cloud sample, m (∞ when the ray met none).
    pub first_hit_m: f32,
}

/// The view ray's span through the layer from the observer: distances to the base and top
/// spheres, the far end no further than `max_m` beyond the near one.
pub fn layer_span(field: &CloudField, direction: Vec3, max_m: f32) -> Option<(f32, f32)> {
    let d = direction.as_dvec3();
    let (_, t0) = sphere_crossings(glam::DVec3::ZERO, d, f64::from(field.base_m))?;
    let (_, t1) = sphere_crossings(glam::DVec3::ZERO, d, f64::from(field.top_m))?;
    if t1 <= t0 {
        return None;
    }
    Some((t0 as f32, (t1 as f32).min(t0 as f32 + max_m)))
}

/// Diffuse transmission of optical depth `tau` in the two-stream limit (conservative scattering,
/// the droplets' asymmetry).
#[inline]
fn diffuse_transmission(tau: f32) -> f32 {
    1.0 / (1.0 + 0.75 * (1.0 - MEAN_COSINE as f32) * tau)
}

/// How far outside [0, 1] a node's density level counts when it is interpolated: deep inside a
/// cloud or far outside one the level is tens of units and far from linear (domes of √coverage,
/// eroded), and a long light-march segment from such a node would put the cloud's edge where
/// the far node's magnitude says rather than about where it is. Bounded, a segment between a
/// node well inside and one well outside counts about half of it in cloud, as the midpoint
/// rule would, while the optical depth still moves continuously with the nodes.
const LEVEL_SPAN: f32 = 1.0;

/// The mean of `clamp(x, 0, 1)` over the straight line from `a` to `b` (each first bounded to
/// [−LEVEL_SPAN, 1 + LEVEL_SPAN]): exact for a density level that is linear between two nodes.
#[inline]
fn mean_clamped(a: f32, b: f32) -> f32 {
    let a = a.clamp(-LEVEL_SPAN, 1.0 + LEVEL_SPAN);
    let b = b.clamp(-LEVEL_SPAN, 1.0 + LEVEL_SPAN);
    // An antiderivative of clamp(x, 0, 1).
    let antiderivative = |x: f32| {
        if x <= 0.0 {
            0.0
        } else if x <= 1.0 {
            0.5 * x * x
        } else {
            x - 0.5
        }
    };
    if (b - a).abs() < 1e-3 {
        (0.5 * (a + b)).clamp(0.0, 1.0)
    } else {
        (antiderivative(b) - antiderivative(a)) / (b - a)
    }
}

/// Optical depth from `p` (whose density level is `level_p`) towards the sun (unit `sun`), by
/// a light march whose nodes crowd quadratically towards the sample (fine near it, where the
/// density matters most). The density level ([`CloudField::level`]) is interpolated linearly
/// between nodes and its clamp integrated exactly, so the optical depth is a continuous
/// function of `p`: a midpoint rule over a cloud with sharp edges gives a few whole-sample
/// values instead, which show as flat, sharply outlined terraces in the cloud's shading.
fn optical_depth_to_sun(field: &CloudField, p: Vec3, level_p: f32, sun: Vec3) -> f32 {
    let reach = sphere_crossings(p.as_dvec3(), sun.as_dvec3(), f64::from(field.top_m))
        .map_or(0.0, |(_, t)| t.max(0.0) as f32)
        .min(LIGHT_REACH_M);
    let mut depth_m = 0.0;
    let (mut previous, mut level) = (0.0, level_p);
    for k in 1..=LIGHT_STEPS {
        let f = k as f32 / LIGHT_STEPS as f32;
        let edge = reach * f * f;
        let next = field.level(p + sun * edge);
        depth_m += mean_clamped(level, next) * (edge - previous);
        previous = edge;
        level = next;
    }
    field.max_extinction_per_m * depth_m
}

/// In-scattered radiance per unit scattering coefficient at `p` (density level `level_p`)
/// towards `-view` (cos θ the cosine between the view ray and the sun), cd/m².
fn source(
    field: &CloudField,
    light: &CloudLight,
    p: Vec3,
    level_p: f32,
    cos_theta: f32,
) -> [f32; 3] {
    let alt = altitude_m(p);
    let sigma = field.max_extinction_per_m;
    // Optical depths to the layer's top and base, the level linear between the nodes (the
    // base node's level is ≤ 0: taken as 0).
    let up = (field.top_m - alt).max(0.0);
    let mid_up = field.level(p + Vec3::Y * (0.5 * up));
    let top_level = field.level(p + Vec3::Y * up);
    let tau_up =
        sigma * 0.5 * up * (mean_clamped(level_p, mid_up) + mean_clamped(mid_up, top_level));
    let down = (alt - field.base_m).max(0.0);
    let mid_down = field.level(p - Vec3::Y * (0.5 * down));
    let tau_down =
        sigma * 0.5 * down * (mean_clamped(level_p, mid_down) + mean_clamped(mid_down, 0.0));
    let mut sun_weight = 0.0;
    if light.sun_rgb.iter().any(|c| *c > 0.0) {
        let tau_sun = optical_depth_to_sun(field, p, level_p, light.sun_direction);
        // Single scattering and the forward-peaked low orders (octaves).
        let mut forward = 0.0;
        let (mut a, mut b, mut c) = (1.0f32, 1.0f32, 1.0f32);
        for _ in 0..MS_OCTAVES {
            forward += b * cloud_phase_scaled(cos_theta, c) * (-a * tau_sun).exp();
            a *= MS_A;
            b *= MS_B;
            c *= MS_C;
        }
        // The diffuse high orders.
        let diffuse = MS_STRENGTH
            * (MS_STRENGTH_BASE + MS_STRENGTH_SLOPE * light.sun_direction.y.max(0.0))
            * cloud_phase_scaled(cos_theta, MS_G_SCALE)
            * (1.0 - (-(tau_up + tau_down) / MS_BUILD_UP).exp())
            / (1.0 + tau_sun / MS_DEPTH);
        sun_weight = forward + diffuse;
    }
    let sky = 0.5 * diffuse_transmission(tau_up);
    let ground = 0.5 * diffuse_transmission(tau_down);
    std::array::from_fn(|k| {
        light.sun_rgb[k] * sun_weight + light.sky_rgb[k] * sky + light.ground_rgb[k] * ground
    })
}

/// Marches the view ray `direction` (unit, from the observer) over `span` in `steps` samples
/// offset by `jitter` ∈ [0, 1) of a step.
pub fn march(
    field: &CloudField,
    light: &CloudLight,
    direction: Vec3,
    span: (f32, f32),
    steps: usize,
    jitter: f32,
) -> MarchResult {
    let (t0, t1) = span;
    let dt = (t1 - t0) / steps.max(1) as f32;
    let cos_theta = direction.dot(light.sun_direction);
    let mut transmittance = 1.0f32;
    let mut radiance = [0.0f32; 3];
    let mut first_hit = f32::INFINITY;
    for i in 0..steps {
        let t = t0 + (i as f32 + jitter) * dt;
        let p = direction * t;
        let level = field.level(p);
        let sigma = field.max_extinction_per_m * level.clamp(0.0, 1.0);
        if sigma <= 0.0 {
            continue;
        }
        if first_hit.is_infinite() {
            first_hit = t;
        }
        let s = source(field, light, p, level, cos_theta);
        let step_t = (-sigma * dt).exp();
        let w = transmittance * (1.0 - step_t);
        for k in 0..3 {
            radiance[k] += w * s[k];
        }
        transmittance *= step_t;
        if transmittance < OPAQUE {
            transmittance = 0.0;
            break;
        }
    }
    MarchResult {
        radiance_rgb: radiance,
        transmittance,
        first_hit_m: first_hit,
    }
}

/// Transmittance of the layer along `direction` from the observer (no scattering), by a fine
/// unjittered march of `steps` samples.
pub fn transmittance(field: &CloudField, direction: Vec3, max_m: f32, steps: usize) -> f32 {
    let Some((t0, t1)) = layer_span(field, direction, max_m) else {
        return 1.0;
    };
    let dt = (t1 - t0) / steps.max(1) as f32;
    let depth: f32 = (0..steps)
        .map(|i| field.extinction(direction * (t0 + (i as f32 + 0.5) * dt)) * dt)
        .sum();
    (-depth).exp()
}

/// A per-direction offset in [0, 1): a hash of the direction's bits (neighbouring pixels get
/// unrelated offsets, the same direction always the same one).
#[inline]
pub fn jitter_of(direction: Vec3) -> f32 {
    let mut h = direction.x.to_bits().wrapping_mul(0x9e37_79b1)
        ^ direction.y.to_bits().wrapping_mul(0x85eb_ca77)
        ^ direction.z.to_bits().wrapping_mul(0xc2b2_ae3d);
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb_352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846c_a68b);
    h ^= h >> 16;
    (h >> 8) as f32 / (1u32 << 24) as f32
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sky::clouds::field::CloudShape;

    /// Optical depth to the sun by brute force: a fine midpoint rule on the extinction.
    fn fine_depth(field: &CloudField, p: Vec3, sun: Vec3) -> f32 {
        let reach = sphere_crossings(p.as_dvec3(), sun.as_dvec3(), f64::from(field.top_m))
            .map_or(0.0, |(_, t)| t.max(0.0) as f32)
            .min(LIGHT_REACH_M);
        let n = 4000;
        let dt = reach / n as f32;
        (0..n)
            .map(|k| field.extinction(p + sun * ((k as f32 + 0.5) * dt)) * dt)
            .sum()
    }

    /// The same light march's nodes with the midpoint rule on the extinction (what the march
    /// did before it interpolated the level): the comparison the measure must tell apart.
    fn midpoint_depth(field: &CloudField, p: Vec3, sun: Vec3) -> f32 {
        let reach = sphere_crossings(p.as_dvec3(), sun.as_dvec3(), f64::from(field.top_m))
            .map_or(0.0, |(_, t)| t.max(0.0) as f32)
            .min(LIGHT_REACH_M);
        let (mut tau, mut previous) = (0.0, 0.0);
        for k in 1..=LIGHT_STEPS {
            let f = k as f32 / LIGHT_STEPS as f32;
            let edge = reach * f * f;
            tau += field.extinction(p + sun * (0.5 * (previous + edge))) * (edge - previous);
            previous = edge;
        }
        tau
    }

    /// Where the eye sees a cloud (the first sample of view rays that meet one), the light
    /// march's optical depth to the sun, put through the diffuse orders' shape 1/(1 + τ/8.8)
    /// and the second octave's attenuation e^{−τ/4}, against a fine quadrature. The midpoint
    /// rule on the same nodes takes a handful of whole-sample values over a cloud with sharp
    /// edges — the flat, sharply outlined terraces the probe showed — and is far off; the
    /// interpolated level is close and continuous.
    #[test]
    fn the_light_march_follows_a_fine_quadrature_without_terraces() {
        let field = CloudField::new(CloudShape::Cumulus, 1500.0, 1000.0, 0.5, 0.05, 7);
        let sun = Vec3::new(-0.6, 0.75, 0.28).normalize();
        let shape = |tau: f32| 1.0 / (1.0 + tau / MS_DEPTH);
        let octave = |tau: f32| (-MS_A * tau).exp();
        let (mut err_new, mut err_old, mut n) = ([0.0f64; 2], [0.0f64; 2], 0);
        // Histograms of τ in bins of 0.1 (fine, interpolated, midpoint).
        let mut bins: [std::collections::HashMap<i64, usize>; 3] = Default::default();
        for k in 0..4000 {
            let az = k as f32 * 2.399_963;
            let el = (15.0 + 45.0 * ((k as f32 * 0.618_034).fract())).to_radians();
            let d = Vec3::new(el.cos() * az.cos(), el.sin(), el.cos() * az.sin());
            let Some((t0, t1)) = layer_span(&field, d, 30_000.0) else {
                continue;
            };
            let mut t = t0;
            while t < t1 && field.level(d * t) <= 0.0 {
                t += 4.0;
            }
            if t >= t1 {
                continue;
            }
            // Just inside the surface (0–30 m, as a view sample lands).
            let p = d * (t + 30.0 * ((k as f32 * 0.754_877).fract()));
            let level = field.level(p);
            let truth = fine_depth(&field, p, sun);
            let new = optical_depth_to_sun(&field, p, level, sun);
            let old = midpoint_depth(&field, p, sun);
            for (h, tau) in bins.iter_mut().zip([truth, new, old]) {
                *h.entry((tau * 10.0).round() as i64).or_insert(0) += 1;
            }
            for (e, f) in [(0, &shape as &dyn Fn(f32) -> f32), (1, &octave)] {
                err_new[e] += f64::from(f(new) - f(truth)).powi(2);
                err_old[e] += f64::from(f(old) - f(truth)).powi(2);
            }
            n += 1;
        }
        let rms = |e: f64| (e / n as f64).sqrt();
        // Posterised shading: a few values of τ hold most of the points. The share of the
        // points in the 8 commonest bins.
        let share: Vec<f64> = bins
            .iter()
            .map(|h| {
                let mut counts: Vec<usize> = h.values().copied().collect();
                counts.sort_unstable_by(|a, b| b.cmp(a));
                counts.iter().take(8).sum::<usize>() as f64 / n as f64
            })
            .collect();
        let what = format!(
            "{n} points: RMS error of 1/(1+τ/8.8) interpolated {:.4}, midpoint {:.4}; of e^(−τ/4) {:.4}, {:.4}; share of the 8 commonest τ (bins of 0.1): fine {:.3}, interpolated {:.3}, midpoint {:.3}",
            rms(err_new[0]),
            rms(err_old[0]),
            rms(err_new[1]),
            rms(err_old[1]),
            share[0],
            share[1],
            share[2]
        );
        eprintln!("{what}");
        assert!(n > 500, "{what}");
        // Measured: 0.0137 and 0.0206 interpolated, 0.0332 and 0.0360 midpoint.
        assert!(rms(err_new[0]) < 0.02 && rms(err_new[1]) < 0.03, "{what}");
        assert!(
            rms(err_old[0]) > 1.4 * rms(err_new[0]) && rms(err_old[1]) > 1.4 * rms(err_new[1]),
            "{what}"
        );
        // No terraces: about as many distinct values as the fine quadrature; the midpoint
        // rule's few values, which the measure sees (measured: 0.282, 0.274, 0.421).
        assert!(share[1] < 1.2 * share[0] + 0.03, "{what}");
        assert!(share[2] > 1.4 * share[1], "{what}");
    }
}
