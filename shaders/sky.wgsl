// The probe as the viewport's background: the sky panorama (without its disc, ground below the
// horizon) sampled from an equirectangular Rgba16Float texture (docs/ARCHITECTURE.md, "Panorama mapping"), with the
// sun disc drawn analytically at its mean radiance (a 0.53° disc would be a few texels of a
// preview panorama, and 1.6·10⁹ cd/m² overflows half floats). Exposed like the scene.

// `FrameUniform` is defined once in frame.wgsl, which the renderer puts before this file.

@group(0) @binding(0) var<uniform> frame: FrameUniform;
@group(0) @binding(1) var sky_texture: texture_2d<f32>;
@group(0) @binding(2) var sky_sampler: sampler;

const PI: f32 = 3.14159265358979;
const HALF_MAX: f32 = 65000.0;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) ndc: vec2<f32>,
}

// One triangle that covers the screen.
@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> VertexOut {
    let xy = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u)) * 2.0 - 1.0;
    var out: VertexOut;
    out.clip = vec4<f32>(xy, 0.0, 1.0);
    out.ndc = xy;
    return out;
}

// Equirectangular texture coordinates of a world direction: azimuth A = atan2(x, −z) clockwise
// from north (u = A / 2π), elevation h = asin(y) (v = ½ − h/π).
fn equirect_uv(d: vec3<f32>) -> vec2<f32> {
    let azimuth = atan2(d.x, -d.z);
    let u = fract(azimuth / (2.0 * PI) + 1.0);
    let v = 0.5 - asin(clamp(d.y, -1.0, 1.0)) / PI;
    return vec2<f32>(u, v);
}

@fragment
fn fs_sky(in: VertexOut) -> @location(0) vec4<f32> {
    let far = frame.inv_view_proj * vec4<f32>(in.ndc, 1.0, 1.0);
    let d = normalize(far.xyz / far.w - frame.eye.xyz);
    let sky = textureSampleLevel(sky_texture, sky_sampler, equirect_uv(d), 0.0).rgb * frame.sky_texture_scale;
    let in_disc = dot(d, frame.sun_direction) >= frame.sun_cos_angular_radius;
    let radiance = select(sky, frame.sun_radiance, in_disc && frame.sun_above_horizon > 0.0);
    return vec4<f32>(min(radiance * frame.exposure_scale, vec3<f32>(HALF_MAX)), 1.0);
}
