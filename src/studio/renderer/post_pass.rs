//! Tone mapping: `shaders/post.wgsl` reads each pixel of the exposed HDR target and writes the
//! operator's sRGB-encoded bytes into the Rgba8Unorm output (the CPU's `tonemap_to_srgb8`,
//! written out identically). Display layers (albedo, false colour, roles) pass through.

use eframe::wgpu;

use super::gpu_data::PostUniform;
use super::resources::{fullscreen_pipeline, pipeline_layout, texture_entry, uniform_entry};
use super::{OUTPUT_FORMAT, Targets};

/// The tone-mapping pipeline and its uniforms.
pub(super) struct PostPass {
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::RenderPipeline,
    /// The [`PostUniform`] block.
    pub(super) buffer: wgpu::Buffer,
}

impl PostPass {
    /// Builds the pipeline.
    pub(super) fn new(device: &wgpu::Device) -> PostPass {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("velum::studio::post.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../../shaders/post.wgsl").into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("Renderer::post_layout"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::FRAGMENT),
                texture_entry(1, false),
            ],
        });
        let pipeline_layout = pipeline_layout(device, "Renderer::post_pipeline_layout", &[&layout]);
        let pipeline = fullscreen_pipeline(
            device,
            "Renderer::post_pipeline",
            &module,
            "fs_post",
            &pipeline_layout,
            OUTPUT_FORMAT,
            false,
        );
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("Renderer::post_buffer"),
            size: std::mem::size_of::<PostUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        PostPass {
            layout,
            pipeline,
            buffer,
        }
    }

    /// The bind group that tone-maps `hdr` (one per view's targets).
    pub(super) fn bind(&self, device: &wgpu::Device, hdr: &wgpu::TextureView) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("Targets::post_bind_group"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(hdr),
                },
            ],
        })
    }

    /// Encodes the tone mapping of `targets`' HDR colour into its output.
    pub(super) fn encode(&self, encoder: &mut wgpu::CommandEncoder, targets: &Targets) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("Renderer::post_pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &targets.output_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &targets.post_bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
