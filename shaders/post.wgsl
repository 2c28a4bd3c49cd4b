// Tone mapping of the exposed HDR target to the 8-bit sRGB output: the operators of
// `src/hdr/tonemap.rs` (`velum tonemap`), written out identically, so a studio frame and a PNG
// preview of the same exposed values agree. The output target is Rgba8Unorm holding
// sRGB-encoded values (the piecewise IEC 61966-2-1 curve, as `tonemap_to_srgb8` on the CPU):
// egui samples user textures as gamma-encoded, and a PNG wants the same bytes.

// `PostUniform` of src/studio/renderer/gpu_data.rs, field by field.
struct PostUniform {
    // 0 linear, 1 Reinhard, 2 Reinhard extended, 3 ACES, 4 AgX.
    tone_operator: u32,
    // White point of Reinhard extended (exposed units).
    reinhard_white: f32,
    _pad0: vec2<u32>,
}

@group(0) @binding(0) var<uniform> post: PostUniform;
@group(0) @binding(1) var hdr: texture_2d<f32>;

@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let xy = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u)) * 2.0 - 1.0;
    return vec4<f32>(xy, 0.0, 1.0);
}

fn aces(x_in: vec3<f32>) -> vec3<f32> {
    let x = 0.6 * x_in;
    return (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14);
}

// AgX, Benjamin Wrensch's polynomial fit (as in tonemap.rs).
fn agx(rgb: vec3<f32>) -> vec3<f32> {
    let inset = mat3x3<f32>(
        vec3<f32>(0.84247906, 0.042328242, 0.042375655),
        vec3<f32>(0.0784336, 0.8784686, 0.0784336),
        vec3<f32>(0.079223745, 0.07916613, 0.879143),
    );
    let outset = mat3x3<f32>(
        vec3<f32>(1.196879, -0.05289685, -0.052971635),
        vec3<f32>(-0.09802088, 1.1519031, -0.09804345),
        vec3<f32>(-0.09902974, -0.09896118, 1.1510737),
    );
    let min_ev = -12.47393;
    let max_ev = 4.026069;
    let v = inset * max(rgb, vec3<f32>(0.0));
    let e = clamp(log2(max(v, vec3<f32>(1e-30))), vec3<f32>(min_ev), vec3<f32>(max_ev));
    let t = (e - min_ev) / (max_ev - min_ev);
    let t2 = t * t;
    let t4 = t2 * t2;
    let p = 15.5 * t4 * t2 - 40.14 * t4 * t + 31.96 * t4 - 6.868 * t2 * t + 0.4298 * t2 + 0.1191 * t - 0.00232;
    let encoded = clamp(outset * p, vec3<f32>(0.0), vec3<f32>(1.0));
    return pow(encoded, vec3<f32>(2.2));
}

fn srgb_encode(linear: vec3<f32>) -> vec3<f32> {
    let low = linear * 12.92;
    let high = 1.055 * pow(linear, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(high, low, linear <= vec3<f32>(0.0031308));
}

@fragment
fn fs_post(@builtin(position) pixel: vec4<f32>) -> @location(0) vec4<f32> {
    let x = max(textureLoad(hdr, vec2<i32>(pixel.xy), 0).rgb, vec3<f32>(0.0));
    var y: vec3<f32>;
    switch post.tone_operator {
        case 1u: {
            y = x / (1.0 + x);
        }
        case 2u: {
            let w2 = max(post.reinhard_white * post.reinhard_white, 1e-12);
            y = x * (1.0 + x / w2) / (1.0 + x);
        }
        case 3u: {
            y = aces(x);
        }
        case 4u: {
            y = agx(x);
        }
        default: {
            y = x;
        }
    }
    return vec4<f32>(srgb_encode(clamp(y, vec3<f32>(0.0), vec3<f32>(1.0))), 1.0);
}
