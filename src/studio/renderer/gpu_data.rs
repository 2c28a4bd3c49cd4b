//! The uniform blocks the renderer writes and the shaders read, field by field as declared in
//! `shaders/frame.wgsl` (`FrameUniform`, prepended to scene.wgsl and sky.wgsl),
//! `shaders/scene.wgsl` (`MeshUniform`) and `shaders/post.wgsl` (`PostUniform`): the same names in the same order, each field's unit
//! and meaning said here, padding spelled out (`_pad*`) where WGSL's alignment leaves a gap, and
//! each size checked at compile time, so a field added on one side only fails the build instead
//! of shifting every later field on the GPU.

use bytemuck::{Pod, Zeroable};

use super::MAX_SH_COEFFICIENTS;
use super::shadow_pass::SHADOW_CASCADES;

/// Per frame (`@group(0) @binding(0)` of the scene, sky and shadow pipelines).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct FrameUniform {
    /// World (metres) → clip of the camera, column major.
    pub view_proj: [[f32; 4]; 4],
    /// Clip → world of the camera (the sky pass turns a pixel into a view direction).
    pub inv_view_proj: [[f32; 4]; 4],
    /// Camera position, metres, homogeneous (w = 1).
    pub eye: [f32; 4],
    /// Unit direction to the sun (world, y up).
    pub sun_direction: [f32; 3],
    /// Cosine of the disc's angular radius: a view direction `d` is in the disc when
    /// `d · sun_direction ≥` this.
    pub sun_cos_angular_radius: f32,
    /// Normal irradiance of the sun, RGB (Y in lux).
    pub sun_irradiance: [f32; 3],
    /// 1 when the sun is above the horizon (some irradiance), else 0: multiplies the live sun
    /// term and gates the disc.
    pub sun_above_horizon: f32,
    /// Mean radiance of the disc, RGB cd/m², drawn in the background.
    pub sun_radiance: [f32; 3],
    /// Padding (WGSL aligns the next block to 16 bytes).
    pub _pad0: f32,
    /// Exposure scale, 1 / saturation luminance of EV100 (cd/m² → exposed units; 1 = sensor
    /// saturation).
    pub exposure_scale: f32,
    /// Scale of the sky texture: texel × this = cd/m² (`1 / TEXTURE_SCALE`).
    pub sky_texture_scale: f32,
    /// log10 lux at the cold end of the false-colour layer.
    pub false_colour_log10_lux_min: f32,
    /// log10 lux at the hot end of the false-colour layer.
    pub false_colour_log10_lux_max: f32,
    /// What each pixel shows: [`super::Layer::index`].
    pub layer: u32,
    /// SH coefficients of the sky in `sh` (bands²), at most [`MAX_SH_COEFFICIENTS`].
    pub sh_coefficients: u32,
    /// Padding (WGSL aligns `sh` to 16 bytes).
    pub _pad2: [u32; 2],
    /// Radiance SH of the sky without the sun disc, RGB cd/m² in xyz (w unused), Velum's order
    /// i = l(l+1)+m.
    pub sh: [[f32; 4]; MAX_SH_COEFFICIENTS],
    /// World → clip of each shadow cascade's orthographic sun camera, finest first
    /// (`super::shadow_pass::shadow_cascades`; layer k of the shadow map).
    pub shadow_view_proj: [[[f32; 4]; 4]; SHADOW_CASCADES],
    /// Each cascade's texel size, world metres (the normal offset against acne is 1.5 of these).
    pub shadow_texel_m: [f32; SHADOW_CASCADES],
    /// Each cascade's depth bias of the shadow test, its NDC depth units (one texel's worth).
    pub shadow_depth_bias: [f32; SHADOW_CASCADES],
}

/// Per scene (`@group(1) @binding(0)` of the scene pipeline).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct MeshUniform {
    /// Floats per vertex in the transfer buffer.
    pub transfer_stride: u32,
    /// Transfer channels: 1 (grey) or 3 (RGB, one vector per channel).
    pub transfer_channels: u32,
    /// SH coefficients per channel of the transfer.
    pub transfer_coefficients: u32,
    /// Lightmap layers bound: bit 0 ([`LIGHTMAP_SUN`]) the sun layer, valid for the current sun;
    /// bit 1 ([`LIGHTMAP_BOUNCE`]) the bounce layer; bit 2 ([`LIGHTMAP_SKY`]) the sky layer,
    /// baked under the sky of `sky_layer_sh`.
    pub lightmap_layers: u32,
    /// Scale of the lightmap textures: texel × this = lux (`1 / TEXTURE_SCALE`).
    pub lightmap_scale: f32,
    /// SH coefficients in `sky_layer_sh` (bands²), at most [`MAX_SH_COEFFICIENTS`].
    pub sky_layer_coefficients: u32,
    /// Padding.
    pub _pad1: f32,
    /// Padding.
    pub _pad2: f32,
    /// Radiance SH (RGB cd/m² in xyz, w unused) of the sky the sky layer was baked under: the
    /// shader relights that layer by the transfer's ratio `Σ T_i L_i(now) / Σ T_i L_i(baked)`
    /// (exactly 1 while the sky is the baked one).
    pub sky_layer_sh: [[f32; 4]; MAX_SH_COEFFICIENTS],
}

/// `MeshUniform::lightmap_layers` bit: the sun layer is bound and valid for the current sun.
pub const LIGHTMAP_SUN: u32 = 1;
/// `MeshUniform::lightmap_layers` bit: the bounce layer is bound.
pub const LIGHTMAP_BOUNCE: u32 = 2;
/// `MeshUniform::lightmap_layers` bit: the sky layer is bound (the receivers' sky term, relit
/// by the transfer when the sky changes).
pub const LIGHTMAP_SKY: u32 = 4;

/// Per frame (`@group(0) @binding(0)` of the tone-mapping pipeline).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct PostUniform {
    /// Tone-mapping operator: 0 linear (also for display layers), 1 Reinhard, 2 Reinhard
    /// extended, 3 ACES, 4 AgX.
    pub tone_operator: u32,
    /// White point of Reinhard extended, exposed units (0 for the others).
    pub reinhard_white: f32,
    /// Padding (to a 16-byte block).
    pub _pad0: [u32; 2],
}

const _: () = assert!(
    std::mem::size_of::<FrameUniform>()
        == 224 + 16 * MAX_SH_COEFFICIENTS + 64 * SHADOW_CASCADES + 2 * 4 * SHADOW_CASCADES
);
const _: () = assert!(std::mem::size_of::<MeshUniform>() == 32 + 16 * MAX_SH_COEFFICIENTS);
const _: () = assert!(std::mem::offset_of!(MeshUniform, sky_layer_sh) == 32);
const _: () = assert!(std::mem::size_of::<PostUniform>() == 16);
const _: () = assert!(std::mem::offset_of!(FrameUniform, eye) == 128);
const _: () = assert!(std::mem::offset_of!(FrameUniform, exposure_scale) == 192);
const _: () = assert!(std::mem::offset_of!(FrameUniform, layer) == 208);
const _: () = assert!(std::mem::offset_of!(FrameUniform, sh) == 224);
const _: () =
    assert!(std::mem::offset_of!(FrameUniform, shadow_view_proj) == 224 + 16 * MAX_SH_COEFFICIENTS);
const _: () = assert!(std::mem::offset_of!(MeshUniform, lightmap_scale) == 16);
