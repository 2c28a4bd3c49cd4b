// The studio's scene shader: docs/ARCHITECTURE.md, "Lighting terms", multitextured as in the paper.
//
//   exit radiance = albedo · ( sky + (E_sun + E_bounce) / π )
//   albedo        = the part's stone texture at TEXCOORD_0 (layer in flag bits 16–23, sampled
//                   trilinearly from its CPU-built mip chain), else the vertex's albedo
//   sky           = receivers with a baked sky layer: E_sky / π of that layer (TEXCOORD_1),
//                   relit by the transfer as the sky changes, × Σ T_i L_i(now) / Σ T_i L_i(baked)
//                   per vertex (exactly 1 under the baked sky); else Σ_i T_i L_i per vertex
//                   (transfer vector · the sky's radiance SH, RGB). Three SH bands cannot hold a
//                   slot's visibility against the sky: in the stage hall the 3-band DSR at the
//                   point itself reads ≈ 1.5× the traced sky (examples/sky_term_vs_illuminance.rs)
//   E_sun         = sun lightmap layer (TEXCOORD_1) when a bake for this sun is in,
//                   else E_n · max(0, n·s) · shadow-map visibility (real-time fallback;
//                   cascades fitted to the view, src/studio/renderer/shadow_pass.rs)
//   E_bounce      = bounce lightmap layer (TEXCOORD_1), 0 without one
//
// Thin parts (flag bit 2: a canvas standing for both its faces) are shaded on the face the
// viewer sees (the normal flipped towards the eye; the other face's unshadowed sky is the
// transfer with its odd bands negated, Y_lm(−s) = (−1)^l Y_lm(s)) and add what they transmit
// from the far face, diffusely: + τ · E_far / π, τ in flag bits 8–15.
//
// The result is exposed (× exposure scale of EV100, 1 = sensor saturation) into an Rgba16Float
// target; `post.wgsl` tone-maps it. Units: radiance cd/m², irradiance lux (Y of linear Rec.709).
// The fragment stage is loop-free: lavapipe runs loops as written (~10× the unrolled cost).

// `FrameUniform` is defined once in frame.wgsl, which the renderer puts before this file.

// Per scene: `MeshUniform` of src/studio/renderer/gpu_data.rs.
struct MeshUniform {
    transfer_stride: u32,
    transfer_channels: u32,
    transfer_coefficients: u32,
    // Bit 0: sun layer valid for this sun; bit 1: bounce layer present.
    // Bit 2: sky layer present, baked under the sky `sky_layer_sh`.
    lightmap_layers: u32,
    lightmap_scale: f32,
    sky_layer_coefficients: u32,
    _pad1: f32,
    _pad2: f32,
    sky_layer_sh: array<vec4<f32>, 64>,
}

@group(0) @binding(0) var<uniform> frame: FrameUniform;
@group(0) @binding(1) var shadow_map: texture_depth_2d_array;
@group(0) @binding(2) var shadow_sampler: sampler_comparison;

@group(1) @binding(0) var<uniform> mesh: MeshUniform;
@group(1) @binding(1) var<storage, read> transfer: array<f32>;
@group(1) @binding(2) var lightmap_sun: texture_2d<f32>;
@group(1) @binding(3) var lightmap_bounce: texture_2d<f32>;
@group(1) @binding(4) var lightmap_sampler: sampler;
@group(1) @binding(5) var albedo_textures: texture_2d_array<f32>;
@group(1) @binding(6) var albedo_sampler: sampler;
@group(1) @binding(7) var lightmap_sky: texture_2d<f32>;

const PI: f32 = 3.14159265358979;
const LAYER_COMBINED: u32 = 0u;
const LAYER_ALBEDO: u32 = 1u;
const LAYER_PRT: u32 = 2u;
const LAYER_SUN: u32 = 3u;
const LAYER_BOUNCE: u32 = 4u;
const LAYER_FALSE_COLOUR: u32 = 5u;
const LAYER_ROLES: u32 = 6u;
const HALF_MAX: f32 = 65000.0;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) albedo: vec3<f32>,
    @location(3) uv1: vec2<f32>,
    // bit 0: receiver; bit 1: has lightmap UVs; bit 2: thin (τ · 255 in bits 8–15); bit 3: the
    // thin part's faces have their own light (front_light, back_light); albedo texture layer + 1
    // in bits 16–23 (0: none).
    @location(4) flags: u32,
    // TEXCOORD_0 in tiles of the albedo texture.
    @location(5) uv0: vec2<f32>,
    // Bit 3: E / π of sky and bounce on the face the normal points out of and on the other
    // (baked, shadowed: under a canvas lies the shaded cavea).
    @location(6) front_light: vec3<f32>,
    @location(7) back_light: vec3<f32>,
}

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) albedo: vec3<f32>,
    @location(3) uv1: vec2<f32>,
    @location(4) sky: vec3<f32>,
    @location(5) @interpolate(flat) flags: u32,
    // The sky term of the opposite face (thin parts: the unshadowed transfer mirrored, or the
    // baked light where flag bit 3 says so).
    @location(6) sky_back: vec3<f32>,
    @location(7) uv0: vec2<f32>,
    // Receivers with the sky layer: Σ T_i L_i(now) / Σ T_i L_i(baked), per channel.
    @location(8) sky_relight: vec3<f32>,
}

// Σ_i (−1)^l T_i L_i: the transfer of the opposite normal for an unshadowed (DUO) vector.
fn transfer_dot_mirrored(base: u32, count: u32) -> vec3<f32> {
    var s = vec3<f32>(0.0);
    for (var i = 0u; i < count; i++) {
        let l = u32(floor(sqrt(f32(i) + 0.5)));
        let sign = select(1.0, -1.0, (l & 1u) == 1u);
        s += sign * transfer[base + i] * frame.sh[i].xyz;
    }
    return s;
}

// Σ_i T_i L_i(baked) for one channel's transfer: the sky the sky layer was baked under.
fn transfer_dot_baked(base: u32, count: u32) -> vec3<f32> {
    var s = vec3<f32>(0.0);
    for (var i = 0u; i < count; i++) {
        s += transfer[base + i] * mesh.sky_layer_sh[i].xyz;
    }
    return s;
}

// Σ_i T_i L_i(now) over the first `count` terms (the relighting ratio's numerator).
fn transfer_dot_now(base: u32, count: u32) -> vec3<f32> {
    var s = vec3<f32>(0.0);
    for (var i = 0u; i < count; i++) {
        s += transfer[base + i] * frame.sh[i].xyz;
    }
    return s;
}

// Σ_i T_i L_i for one channel's transfer starting at `base`; the first 9 terms written out.
fn transfer_dot(base: u32, count: u32) -> vec3<f32> {
    var s = transfer[base] * frame.sh[0].xyz
        + transfer[base + 1u] * frame.sh[1].xyz
        + transfer[base + 2u] * frame.sh[2].xyz
        + transfer[base + 3u] * frame.sh[3].xyz;
    if (count >= 9u) {
        s += transfer[base + 4u] * frame.sh[4].xyz
            + transfer[base + 5u] * frame.sh[5].xyz
            + transfer[base + 6u] * frame.sh[6].xyz
            + transfer[base + 7u] * frame.sh[7].xyz
            + transfer[base + 8u] * frame.sh[8].xyz;
    }
    for (var i = 9u; i < count; i++) {
        s += transfer[base + i] * frame.sh[i].xyz;
    }
    return s;
}

@vertex
fn vs_main(v: VertexIn, @builtin(vertex_index) index: u32) -> VertexOut {
    var out: VertexOut;
    out.clip = frame.view_proj * vec4<f32>(v.position, 1.0);
    out.world = v.position;
    out.normal = v.normal;
    out.albedo = v.albedo;
    out.uv1 = v.uv1;
    out.uv0 = v.uv0;
    out.flags = v.flags;
    let stride = mesh.transfer_stride;
    let channels = mesh.transfer_channels;
    let count = min(min(mesh.transfer_coefficients, frame.sh_coefficients), 64u);
    let base = index * stride;
    if (count < 4u) {
        out.sky = vec3<f32>(transfer[base] * frame.sh[0].xyz);
    } else if (channels == 1u) {
        out.sky = transfer_dot(base, count);
    } else {
        let n = mesh.transfer_coefficients;
        out.sky = vec3<f32>(
            transfer_dot(base, count).x,
            transfer_dot(base + n, count).y,
            transfer_dot(base + 2u * n, count).z,
        );
    }
    out.sky = max(out.sky, vec3<f32>(0.0));
    out.sky_back = out.sky;
    // The sky layer's relighting ratio (receivers with lightmap UVs, solid parts). Where the
    // baked sky reaches a vertex hardly at all, the sky's own change (its mean radiance).
    out.sky_relight = vec3<f32>(1.0);
    if ((mesh.lightmap_layers & 4u) != 0u && (v.flags & 6u) == 2u) {
        let c = min(count, mesh.sky_layer_coefficients);
        var now: vec3<f32>;
        var baked: vec3<f32>;
        if (channels == 1u) {
            now = transfer_dot_now(base, c);
            baked = transfer_dot_baked(base, c);
        } else {
            let n = mesh.transfer_coefficients;
            now = vec3<f32>(
                transfer_dot_now(base, c).x,
                transfer_dot_now(base + n, c).y,
                transfer_dot_now(base + 2u * n, c).z,
            );
            baked = vec3<f32>(
                transfer_dot_baked(base, c).x,
                transfer_dot_baked(base + n, c).y,
                transfer_dot_baked(base + 2u * n, c).z,
            );
        }
        let mean_baked = max(mesh.sky_layer_sh[0].xyz, vec3<f32>(1e-30));
        let global = max(frame.sh[0].xyz, vec3<f32>(0.0)) / mean_baked;
        let open = baked > 1e-4 * mean_baked;
        out.sky_relight = select(global, max(now, vec3<f32>(0.0)) / max(baked, vec3<f32>(1e-30)), open);
    }
    if ((v.flags & 4u) != 0u) {
        if (channels == 1u) {
            out.sky_back = transfer_dot_mirrored(base, count);
        } else {
            let n = mesh.transfer_coefficients;
            out.sky_back = vec3<f32>(
                transfer_dot_mirrored(base, count).x,
                transfer_dot_mirrored(base + n, count).y,
                transfer_dot_mirrored(base + 2u * n, count).z,
            );
        }
        out.sky_back = max(out.sky_back, vec3<f32>(0.0));
        // The unshadowed transfer of a face looking down sees the probe's lower half (the open
        // ground, sunlit); under a canvas lies the shaded cavea, whose light the bake gathered
        // (src/studio/jobs.rs, thin_light).
        if ((v.flags & 8u) != 0u) {
            out.sky = v.front_light;
            out.sky_back = v.back_light;
        }
    }
    return out;
}

// Cascade k of the shadow map is drawn as instance k (src/studio/renderer/shadow_pass.rs).
@vertex
fn vs_shadow(v: VertexIn, @builtin(instance_index) cascade: u32) -> @builtin(position) vec4<f32> {
    return frame.shadow_view_proj[min(cascade, 3u)] * vec4<f32>(v.position, 1.0);
}

// The point `world` offset along the normal by 1.5 texels of cascade `k` (against acne), in
// that cascade's map: (u, v, depth); u, v outside [m, 1 − m] when the map does not hold it.
fn cascade_point(k: u32, world: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let p = frame.shadow_view_proj[k] * vec4<f32>(world + n * (1.5 * frame.shadow_texel_m[k]), 1.0);
    let ndc = p.xyz / p.w;
    return vec3<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5, ndc.z);
}

// Whether cascade k's map holds its point q: 3 texels inside its edges (CASCADE_MARGIN_TEXELS).
fn cascade_holds(q: vec3<f32>) -> bool {
    let m = 3.0 / 2048.0;
    return all(q.xy >= vec2<f32>(m)) && all(q.xy <= vec2<f32>(1.0 - m)) && q.z >= 0.0 && q.z <= 1.0;
}

fn cascade_lit(k: u32, q: vec3<f32>) -> f32 {
    return textureSampleCompareLevel(shadow_map, shadow_sampler, q.xy, i32(k), q.z - frame.shadow_depth_bias[k]);
}

// Fraction of the sun seen at `world` by the shadow map (hardware 2×2 PCF) of the finest
// cascade that holds it; 1 outside every cascade. Written out (no loop: see the top).
fn sun_visibility(world: vec3<f32>, n: vec3<f32>) -> f32 {
    let q0 = cascade_point(0u, world, n);
    if (cascade_holds(q0)) {
        return cascade_lit(0u, q0);
    }
    let q1 = cascade_point(1u, world, n);
    if (cascade_holds(q1)) {
        return cascade_lit(1u, q1);
    }
    let q2 = cascade_point(2u, world, n);
    if (cascade_holds(q2)) {
        return cascade_lit(2u, q2);
    }
    let q3 = cascade_point(3u, world, n);
    if (cascade_holds(q3)) {
        return cascade_lit(3u, q3);
    }
    return 1.0;
}

// A perceptual rainbow (Mikhailov's "Turbo", polynomial fit) for the false-colour layer
// (`turbo` of src/hdr/false_colour.rs).
fn turbo(t_in: f32) -> vec3<f32> {
    let t = clamp(t_in, 0.0, 1.0);
    let r = vec4<f32>(0.13572138, 4.61539260, -42.66032258, 132.13108234);
    let g = vec4<f32>(0.09140261, 2.19418839, 4.84296658, -14.18503333);
    let b = vec4<f32>(0.10667330, 12.64194608, -60.58204836, 110.36276771);
    let r2 = vec2<f32>(-152.94239396, 59.28637943);
    let g2 = vec2<f32>(4.27729857, 2.82956604);
    let b2 = vec2<f32>(-89.90310912, 27.34824973);
    let v4 = vec4<f32>(1.0, t, t * t, t * t * t);
    let v2 = v4.zw * v4.z;
    return clamp(vec3<f32>(
        dot(v4, r) + dot(v2, r2),
        dot(v4, g) + dot(v2, g2),
        dot(v4, b) + dot(v2, b2),
    ), vec3<f32>(0.0), vec3<f32>(1.0));
}

// The false-colour key of src/hdr/false_colour.rs: Turbo at 0.92 t², t the position of log10 lux
// on the key. Turbo's values are sRGB-encoded; the post pass encodes what it is given, so the
// colour is decoded here (IEC 61966-2-1) and the output bytes are the key's.
fn false_colour(lux: f32) -> vec3<f32> {
    let l = log2(max(lux, 1e-30)) * 0.30103;
    let t = clamp((l - frame.false_colour_log10_lux_min) / (frame.false_colour_log10_lux_max - frame.false_colour_log10_lux_min), 0.0, 1.0);
    let c = turbo(0.92 * t * t);
    let low = c / 12.92;
    let high = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(high, low, c <= vec3<f32>(0.04045));
}

fn luminance(c: vec3<f32>) -> f32 {
    return dot(c, vec3<f32>(0.2126, 0.7152, 0.0722));
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    // The albedo texture first, in uniform control flow (implicit derivatives pick the mip).
    let texture_layer = (in.flags >> 16u) & 255u;
    let texel = textureSample(albedo_textures, albedo_sampler, in.uv0, i32(max(texture_layer, 1u) - 1u)).rgb;
    let albedo = select(in.albedo, texel, texture_layer != 0u);
    let n_surface = normalize(in.normal);
    let s = frame.sun_direction;
    let thin = (in.flags & 4u) != 0u;
    // A solid surface seen from behind is the inside of a solid, never visible: where it abuts a
    // visible face (a tread behind the riser below it, seen from under the tread's level) the
    // two depths are equal to within depth precision, and the hidden face won single pixels of
    // the edge (sunlit dots along the seat rows). Both the winding and the normal must say so.
    if (!thin && !front_facing && dot(n_surface, frame.eye.xyz - in.world) < 0.0) {
        discard;
    }
    // A thin part seen from behind is shaded as its back face.
    let back = thin && dot(n_surface, frame.eye.xyz - in.world) < 0.0;
    let n = select(n_surface, -n_surface, back);
    let sky_transfer = select(in.sky, in.sky_back, back);
    let has_uv1 = (in.flags & 2u) != 0u && !thin;
    let sun_layer = (mesh.lightmap_layers & 1u) != 0u && has_uv1;
    let bounce_layer = (mesh.lightmap_layers & 2u) != 0u && has_uv1;
    let sky_layer = (mesh.lightmap_layers & 4u) != 0u && has_uv1;
    let lm_sun = textureSampleLevel(lightmap_sun, lightmap_sampler, in.uv1, 0.0).rgb * mesh.lightmap_scale;
    let lm_bounce = textureSampleLevel(lightmap_bounce, lightmap_sampler, in.uv1, 0.0).rgb * mesh.lightmap_scale;
    let lm_sky = textureSampleLevel(lightmap_sky, lightmap_sampler, in.uv1, 0.0).rgb * mesh.lightmap_scale;
    let sky_near = select(sky_transfer, lm_sky / PI * in.sky_relight, sky_layer);
    let visibility = sun_visibility(in.world, n);
    let e_sun_live = frame.sun_irradiance * (max(dot(n, s), 0.0) * visibility * frame.sun_above_horizon);
    let e_sun = select(e_sun_live, lm_sun, sun_layer);
    let e_bounce = select(vec3<f32>(0.0), lm_bounce, bounce_layer);
    // What a thin part passes from its far face: τ · E_far / π (sky and sun).
    var transmitted = vec3<f32>(0.0);
    if (thin) {
        let tau = f32((in.flags >> 8u) & 255u) / 255.0;
        let sky_far = select(in.sky_back, in.sky, back);
        let far_visibility = sun_visibility(in.world, -n);
        let e_sun_far = frame.sun_irradiance * (max(dot(-n, s), 0.0) * far_visibility * frame.sun_above_horizon);
        transmitted = tau * (sky_far + e_sun_far / PI);
    }
    let layer = frame.layer;
    let exposure = frame.exposure_scale;
    var radiance: vec3<f32>;
    switch layer {
        case LAYER_ALBEDO: {
            return vec4<f32>(albedo, 1.0);
        }
        case LAYER_PRT: {
            radiance = albedo * sky_near;
        }
        case LAYER_SUN: {
            radiance = albedo * e_sun / PI;
        }
        case LAYER_BOUNCE: {
            radiance = albedo * e_bounce / PI;
        }
        case LAYER_FALSE_COLOUR: {
            // Illuminance on the surface, lux: E_sky = π Σ T_i L_i (T carries the 1/π).
            let lux = luminance(PI * sky_near + e_sun + e_bounce);
            return vec4<f32>(false_colour(lux), 1.0);
        }
        case LAYER_ROLES: {
            let shade = 0.35 + 0.65 * max(dot(n, normalize(vec3<f32>(0.3, 1.0, 0.5))), 0.0);
            let receiver = (in.flags & 1u) != 0u;
            let colour = select(vec3<f32>(0.15, 0.3, 0.9), vec3<f32>(0.9, 0.6, 0.3), receiver);
            return vec4<f32>(colour * shade, 1.0);
        }
        default: {
            radiance = albedo * (sky_near + (e_sun + e_bounce) / PI) + transmitted;
        }
    }
    return vec4<f32>(min(radiance * exposure, vec3<f32>(HALF_MAX)), 1.0);
}

// Wireframe overlay (drawn with PolygonMode::Line where the adapter has it).
@fragment
fn fs_wire() -> @location(0) vec4<f32> {
    return vec4<f32>(0.02, 0.02, 0.02, 1.0);
}
