//! The scene: `shaders/scene.wgsl` (`vs_main`, `fs_main`) lights each vertex with its transfer
//! vector · the sky's SH and each fragment with the lightmap layers or the shadow-mapped sun,
//! exposed into the Rgba16Float target with depth; `fs_wire` draws the optional wireframe over
//! it (PolygonMode::Line, where the adapter has it). Group 0 is the frame (uniforms, shadow map
//! and its comparison sampler), group 1 the scene ([`GpuScene`]: `MeshUniform`, transfer,
//! lightmaps, the albedo texture array and its sampler).

use eframe::wgpu;

use super::resources::{
    pipeline_layout, sampler_entry, texture_array_entry, texture_entry, uniform_entry,
    vertex_layout,
};
use super::shadow_pass::ShadowPass;
use super::{DEPTH_FORMAT, GpuScene, HDR_FORMAT};

/// The scene and wireframe pipelines.
pub(super) struct ScenePass {
    /// Layout of a scene's group 1 (see `GpuScene`'s binding).
    pub(super) mesh_layout: wgpu::BindGroupLayout,
    pipeline: wgpu::RenderPipeline,
    wire_pipeline: Option<wgpu::RenderPipeline>,
    frame_bind_group: wgpu::BindGroup,
}

impl ScenePass {
    /// Builds the pipelines from `module` (`shaders/scene.wgsl`), the wireframe one if
    /// `wireframe`; the frame group binds `frame_buffer` and the shadow map of `shadow`.
    pub(super) fn new(
        device: &wgpu::Device,
        module: &wgpu::ShaderModule,
        frame_buffer: &wgpu::Buffer,
        shadow: &ShadowPass,
        wireframe: bool,
    ) -> ScenePass {
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("Renderer::frame_layout"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT),
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2Array,
                        multisampled: false,
                    },
                    count: None,
                },
                sampler_entry(2, wgpu::SamplerBindingType::Comparison),
            ],
        });
        let mesh_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("Renderer::mesh_layout"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT),
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::VERTEX,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Storage { read_only: true },
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                texture_entry(2, true),
                texture_entry(3, true),
                sampler_entry(4, wgpu::SamplerBindingType::Filtering),
                texture_array_entry(5),
                sampler_entry(6, wgpu::SamplerBindingType::Filtering),
                texture_entry(7, true),
            ],
        });
        let layout = pipeline_layout(
            device,
            "Renderer::scene_pipeline_layout",
            &[&frame_layout, &mesh_layout],
        );
        let vertex_buffers = [Some(vertex_layout())];
        let pipeline_with = |mode: wgpu::PolygonMode, entry: &str, label: &str| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &vertex_buffers,
                },
                primitive: wgpu::PrimitiveState {
                    polygon_mode: mode,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(mode == wgpu::PolygonMode::Fill),
                    depth_compare: Some(wgpu::CompareFunction::LessEqual),
                    stencil: Default::default(),
                    bias: if mode == wgpu::PolygonMode::Fill {
                        Default::default()
                    } else {
                        wgpu::DepthBiasState {
                            constant: -4,
                            slope_scale: -1.0,
                            clamp: 0.0,
                        }
                    },
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    targets: &[Some(HDR_FORMAT.into())],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let pipeline = pipeline_with(
            wgpu::PolygonMode::Fill,
            "fs_main",
            "Renderer::scene_pipeline",
        );
        let wire_pipeline = wireframe.then(|| {
            pipeline_with(
                wgpu::PolygonMode::Line,
                "fs_wire",
                "Renderer::wire_pipeline",
            )
        });
        let frame_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("Renderer::frame_bind_group"),
            layout: &frame_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: frame_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&shadow.view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&shadow.sampler),
                },
            ],
        });
        ScenePass {
            mesh_layout,
            pipeline,
            wire_pipeline,
            frame_bind_group,
        }
    }

    /// Whether the wireframe pipeline was built.
    pub(super) fn has_wireframe(&self) -> bool {
        self.wire_pipeline.is_some()
    }

    /// Draws `scene` into `pass`, then its wireframe if `wireframe` and available.
    pub(super) fn draw(&self, pass: &mut wgpu::RenderPass<'_>, scene: &GpuScene, wireframe: bool) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.frame_bind_group, &[]);
        pass.set_bind_group(1, scene.bind_group.as_ref().expect("bound at upload"), &[]);
        pass.set_vertex_buffer(0, scene.vertex_buffer.slice(..));
        pass.set_index_buffer(scene.index_buffer.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..scene.index_count, 0, 0..1);
        if let (true, Some(wire)) = (wireframe, &self.wire_pipeline) {
            pass.set_pipeline(wire);
            pass.draw_indexed(0..scene.index_count, 0, 0..1);
        }
    }
}
