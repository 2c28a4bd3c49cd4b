//! The sun's shadow map: depth from an orthographic camera along the sun around the scenes'
//! bounds ([`sun_view_proj`]), `vs_shadow` of `shaders/scene.wgsl` with a slope-scaled bias,
//! into a [`SHADOW_MAP_SIZE`]² Depth32Float map that the scene pass samples with hardware PCF.
//! The pass is skipped while scene, sun and bounds stay the same (a camera move alone: 4096²
//! depth on lavapipe is most of a frame).

use std::cell::Cell;

use eframe::wgpu;
use glam::{Mat4, Vec3};

use super::resources::{pipeline_layout, uniform_entry, vertex_layout};
use super::{DEPTH_FORMAT, FrameInputs, GpuScene, SHADOW_MAP_SIZE};

/// The sun's orthographic shadow camera around `bounds`, and its texel size in metres.
pub fn sun_view_proj(sun_direction: Vec3, bounds: (Vec3, Vec3)) -> (Mat4, f32) {
    let centre = (bounds.0 + bounds.1) * 0.5;
    let radius = ((bounds.1 - bounds.0) * 0.5).length().max(1e-3);
    let s = sun_direction.normalize_or(Vec3::Y);
    let up = if s.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
    let view = Mat4::look_at_rh(centre + s * (2.0 * radius), centre, up);
    let proj = Mat4::orthographic_rh(-radius, radius, -radius, radius, 0.0, 4.0 * radius);
    (proj * view, 2.0 * radius / SHADOW_MAP_SIZE as f32)
}

/// The shadow pipeline and map.
pub(super) struct ShadowPass {
    pipeline: wgpu::RenderPipeline,
    bind_group: wgpu::BindGroup,
    /// The shadow map (the scene pass samples it).
    pub(super) view: wgpu::TextureView,
    /// The comparison sampler the scene pass reads the map with (2×2 PCF).
    pub(super) sampler: wgpu::Sampler,
    /// What the map holds now: scene id, sun direction and bounds bits.
    key: Cell<Option<(u64, [u32; 9])>>,
}

impl ShadowPass {
    /// Builds the pipeline (`vs_shadow` of `scene_module`, frame uniforms in `frame_buffer`)
    /// and the map.
    pub(super) fn new(
        device: &wgpu::Device,
        scene_module: &wgpu::ShaderModule,
        frame_buffer: &wgpu::Buffer,
    ) -> ShadowPass {
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("Renderer::shadow_frame_layout"),
            entries: &[uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT)],
        });
        let layout = pipeline_layout(device, "Renderer::shadow_pipeline_layout", &[&frame_layout]);
        let vertex_buffers = [Some(vertex_layout())];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("Renderer::shadow_pipeline"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: scene_module,
                entry_point: Some("vs_shadow"),
                compilation_options: Default::default(),
                buffers: &vertex_buffers,
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::LessEqual),
                stencil: Default::default(),
                bias: wgpu::DepthBiasState {
                    constant: 2,
                    slope_scale: 2.0,
                    clamp: 0.0,
                },
            }),
            multisample: Default::default(),
            fragment: None,
            multiview_mask: None,
            cache: None,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("Renderer::shadow_sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let map = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("Renderer::shadow_map"),
            size: wgpu::Extent3d {
                width: SHADOW_MAP_SIZE,
                height: SHADOW_MAP_SIZE,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let view = map.create_view(&Default::default());
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("Renderer::shadow_frame_bind_group"),
            layout: &frame_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: frame_buffer.as_entire_binding(),
            }],
        });
        ShadowPass {
            pipeline,
            bind_group,
            view,
            sampler,
            key: Cell::new(None),
        }
    }

    /// Encodes the shadow map of `scene` for the sun and bounds of `inputs`, unless the map
    /// already holds it.
    pub(super) fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        inputs: &FrameInputs,
    ) {
        let d = inputs.sun_direction;
        let (lo, hi) = inputs.shadow_bounds;
        let key = (
            scene.id,
            [d.x, d.y, d.z, lo.x, lo.y, lo.z, hi.x, hi.y, hi.z].map(f32::to_bits),
        );
        if self.key.get() == Some(key) {
            return;
        }
        self.key.set(Some(key));
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("Renderer::shadow_pass"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_vertex_buffer(0, scene.vertex_buffer.slice(..));
        pass.set_index_buffer(scene.index_buffer.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..scene.index_count, 0, 0..1);
    }
}
