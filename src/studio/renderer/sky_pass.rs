//! The viewport's background: `shaders/sky.wgsl` draws one screen-covering triangle that looks
//! the view direction up in the equirectangular sky texture (Rgba16Float, value ×
//! [`TEXTURE_SCALE`]) and draws the sun disc analytically. It is drawn first in the scene's render
//! pass, neither testing nor writing depth.

use eframe::wgpu;

use super::resources::{
    fullscreen_pipeline, half_texture, pipeline_layout, sampler_entry, texture_entry, uniform_entry,
};
use super::{HDR_FORMAT, TEXTURE_SCALE};

/// The sky pipeline and texture.
pub(super) struct SkyPass {
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::RenderPipeline,
    bind_group: wgpu::BindGroup,
    /// Size of the sky texture, texels.
    pub(super) size: (u32, u32),
    view: wgpu::TextureView,
}

impl SkyPass {
    /// Builds the pipeline with `initial` as the sky until [`SkyPass::set`].
    pub(super) fn new(
        device: &wgpu::Device,
        frame_buffer: &wgpu::Buffer,
        initial: wgpu::TextureView,
        sampler: &wgpu::Sampler,
    ) -> SkyPass {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("velum::studio::sky.wgsl"),
            source: wgpu::ShaderSource::Wgsl(
                concat!(
                    include_str!("../../../shaders/frame.wgsl"),
                    include_str!("../../../shaders/sky.wgsl")
                )
                .into(),
            ),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("Renderer::sky_layout"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT),
                texture_entry(1, true),
                sampler_entry(2, wgpu::SamplerBindingType::Filtering),
            ],
        });
        let pipeline_layout = pipeline_layout(device, "Renderer::sky_pipeline_layout", &[&layout]);
        let pipeline = fullscreen_pipeline(
            device,
            "Renderer::sky_pipeline",
            &module,
            "fs_sky",
            &pipeline_layout,
            HDR_FORMAT,
            true,
        );
        let bind_group = bind(device, &layout, frame_buffer, &initial, sampler);
        SkyPass {
            layout,
            pipeline,
            bind_group,
            size: (1, 1),
            view: initial,
        }
    }

    /// Uploads the background panorama (sky without its disc, ground below), RGB cd/m², row
    /// major, `width` × `pixels.len() / width`.
    pub(super) fn set(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        width: usize,
        pixels: &[[f32; 3]],
        frame_buffer: &wgpu::Buffer,
        sampler: &wgpu::Sampler,
    ) {
        let height = pixels.len() / width.max(1);
        let texture = half_texture(
            device,
            queue,
            "Renderer::sky_texture",
            width as u32,
            height as u32,
            pixels,
            TEXTURE_SCALE,
        );
        self.view = texture.create_view(&Default::default());
        self.size = (width as u32, height as u32);
        self.bind_group = bind(device, &self.layout, frame_buffer, &self.view, sampler);
    }

    /// Draws the background into `pass` (the scene's render pass, before the scene).
    pub(super) fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}

fn bind(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    frame: &wgpu::Buffer,
    view: &wgpu::TextureView,
    sampler: &wgpu::Sampler,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("Renderer::sky_bind_group"),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: frame.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(view),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: wgpu::BindingResource::Sampler(sampler),
            },
        ],
    })
}
