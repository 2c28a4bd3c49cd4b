//! The wgpu renderer shared by the studio window and headless `velum render`: persistent
//! pipelines and samplers ([`Renderer`]), per-scene GPU data ([`GpuScene`]: vertices, indices,
//! transfer vectors, lightmap layers), per-view targets ([`Targets`]) and the per-frame inputs
//! ([`FrameInputs`]). A frame is four passes: the sun's shadow map (depth from the sun), the sky
//! background, the scene (`shaders/scene.wgsl`: PRT × lightmap multitexturing, exposed into
//! Rgba16Float) and tone mapping into sRGB-encoded Rgba8Unorm (`shaders/post.wgsl`).

use bytemuck::{Pod, Zeroable};
use eframe::wgpu;
use glam::{Mat4, Vec3};
use half::f16;

use super::render_mesh::{GpuVertex, RenderMesh};
use crate::hdr::tonemap::Operator;

/// Shadow map side, texels.
pub const SHADOW_MAP_SIZE: u32 = 4096;
/// Format of the exposed HDR target.
pub const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// Format of the tone-mapped output: sRGB-encoded bytes in a plain Rgba8Unorm texture (what
/// egui samples user textures as, and what a PNG stores).
pub const OUTPUT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Most SH coefficients the frame uniform carries (8 bands).
pub const MAX_SH_COEFFICIENTS: usize = 64;
/// Lightmap and sky textures store value × this scale (half floats stop at 65504; noon sun
/// irradiance is ~10⁵ lux, circumsolar sky ~10⁵–10⁶ cd/m²).
pub const TEXTURE_SCALE: f32 = 1.0 / 64.0;

/// What each pixel shows.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Default,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum Layer {
    /// albedo · (sky + (E_sun + E_bounce)/π).
    #[default]
    Combined,
    /// The albedo alone (display values).
    Albedo,
    /// albedo · Σ T_i L_i: PRT sky light only.
    Prt,
    /// albedo · E_sun/π: the sun alone.
    Sun,
    /// albedo · E_bounce/π: the bounce lightmap alone.
    Bounce,
    /// Illuminance on the surface, lux, false colour on a log scale.
    FalseColour,
    /// Occluders (blue) and receivers (orange).
    Roles,
}

impl Layer {
    /// All layers, in menu order.
    pub const ALL: [Layer; 7] = [
        Layer::Combined,
        Layer::Albedo,
        Layer::Prt,
        Layer::Sun,
        Layer::Bounce,
        Layer::FalseColour,
        Layer::Roles,
    ];

    /// Index the shader switches on.
    pub fn index(self) -> u32 {
        Layer::ALL.iter().position(|l| *l == self).unwrap_or(0) as u32
    }

    /// Whether the layer writes display values (not exposed radiance): tone mapping is skipped.
    pub fn is_display(self) -> bool {
        matches!(self, Layer::Albedo | Layer::FalseColour | Layer::Roles)
    }

    /// Name in menus.
    pub fn label(self) -> &'static str {
        match self {
            Layer::Combined => "combined",
            Layer::Albedo => "albedo",
            Layer::Prt => "PRT sky only",
            Layer::Sun => "sun only",
            Layer::Bounce => "bounce only",
            Layer::FalseColour => "illuminance (lux)",
            Layer::Roles => "roles",
        }
    }
}

/// Everything a frame needs besides the scene.
#[derive(Debug, Clone)]
pub struct FrameInputs {
    /// Camera position, metres.
    pub eye: Vec3,
    /// World → clip.
    pub view_proj: Mat4,
    /// Unit direction to the sun.
    pub sun_direction: Vec3,
    /// Angular radius of the disc, radians.
    pub sun_angular_radius_rad: f32,
    /// Normal irradiance of the sun, RGB (Y lux); zero below the horizon.
    pub sun_irradiance: [f32; 3],
    /// Mean disc radiance, RGB cd/m².
    pub sun_radiance: [f32; 3],
    /// The sky's radiance SH (no disc), RGB.
    pub sky_sh: Vec<[f32; 3]>,
    /// Exposure scale (1 / saturation luminance of EV100).
    pub exposure_scale: f32,
    /// Tone-mapping operator.
    pub operator: Operator,
    /// What to show.
    pub layer: Layer,
    /// log10 lux range of the false-colour layer.
    pub false_colour_log10_lux: (f32, f32),
    /// Draw the wireframe over the scene (where the adapter can).
    pub wireframe: bool,
    /// Bounds that the sun's shadow map must cover (all scenes drawn with these inputs).
    pub shadow_bounds: (Vec3, Vec3),
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct FrameUniform {
    view_proj: [[f32; 4]; 4],
    inv_view_proj: [[f32; 4]; 4],
    sun_view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    sun_direction: [f32; 4],
    sun_irradiance: [f32; 4],
    sun_radiance: [f32; 4],
    params: [f32; 4],
    shadow: [f32; 4],
    modes: [u32; 4],
    sh: [[f32; 4]; MAX_SH_COEFFICIENTS],
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct MeshUniform {
    layout: [u32; 4],
    scale: [f32; 4],
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct PostUniform {
    mode: [u32; 4],
    values: [f32; 4],
}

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

fn operator_mode(op: Operator) -> (u32, f32) {
    match op {
        Operator::Linear => (0, 0.0),
        Operator::Reinhard => (1, 0.0),
        Operator::ReinhardExtended { white } => (2, white),
        Operator::Aces => (3, 0.0),
        Operator::Agx => (4, 0.0),
    }
}

/// Persistent GPU objects: pipelines, layouts, samplers, the shadow map and the sky texture.
pub struct Renderer {
    sky_layout: wgpu::BindGroupLayout,
    mesh_layout: wgpu::BindGroupLayout,
    post_layout: wgpu::BindGroupLayout,
    shadow_pipeline: wgpu::RenderPipeline,
    scene_pipeline: wgpu::RenderPipeline,
    wire_pipeline: Option<wgpu::RenderPipeline>,
    sky_pipeline: wgpu::RenderPipeline,
    post_pipeline: wgpu::RenderPipeline,
    frame_buffer: wgpu::Buffer,
    post_buffer: wgpu::Buffer,
    linear_sampler: wgpu::Sampler,
    shadow_view: wgpu::TextureView,
    frame_bind_group: wgpu::BindGroup,
    shadow_frame_bind_group: wgpu::BindGroup,
    sky_bind_group: wgpu::BindGroup,
    sky_size: (u32, u32),
    sky_view: wgpu::TextureView,
    black_view: wgpu::TextureView,
    /// What the shadow map holds now (scene id, sun direction and bounds bits): a frame whose
    /// camera alone moved skips the shadow pass (4096² depth on lavapipe is most of a frame).
    shadow_key: std::cell::Cell<Option<(u64, [u32; 9])>>,
}

static NEXT_SCENE_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

fn uniform_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn texture_entry(binding: u32, filterable: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

fn sampler_entry(binding: u32, ty: wgpu::SamplerBindingType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Sampler(ty),
        count: None,
    }
}

fn half_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    width: u32,
    height: u32,
    rgb: &[[f32; 3]],
    scale: f32,
) -> wgpu::Texture {
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba16Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let mut texels: Vec<u16> = Vec::with_capacity(rgb.len() * 4);
    for c in rgb {
        for v in c {
            let x = if v.is_finite() {
                (v * scale).clamp(0.0, 65000.0)
            } else {
                0.0
            };
            texels.push(f16::from_f32(x).to_bits());
        }
        texels.push(f16::ONE.to_bits());
    }
    queue.write_texture(
        wgpu::TexelCopyTextureInfo {
            texture: &texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        bytemuck::cast_slice(&texels),
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(width * 8),
            rows_per_image: Some(height),
        },
        wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
    );
    texture
}

fn vertex_layout() -> wgpu::VertexBufferLayout<'static> {
    const ATTRIBUTES: [wgpu::VertexAttribute; 5] = wgpu::vertex_attr_array![
        0 => Float32x3, 1 => Float32x3, 2 => Float32x3, 3 => Float32x2, 4 => Uint32
    ];
    wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<GpuVertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &ATTRIBUTES,
    }
}

impl Renderer {
    /// Builds the pipelines on `device`; `wireframe` where the device has PolygonMode::Line.
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, wireframe: bool) -> Renderer {
        let scene_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("velum::studio::scene.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/scene.wgsl").into()),
        });
        let sky_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("velum::studio::sky.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/sky.wgsl").into()),
        });
        let post_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("velum::studio::post.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/post.wgsl").into()),
        });
        let all = wgpu::ShaderStages::VERTEX_FRAGMENT;
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("Renderer::frame_layout"),
            entries: &[
                uniform_entry(0, all),
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                sampler_entry(2, wgpu::SamplerBindingType::Comparison),
            ],
        });
        let shadow_frame_layout =
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("Renderer::shadow_frame_layout"),
                entries: &[uniform_entry(0, all)],
            });
        let sky_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("Renderer::sky_layout"),
            entries: &[
                uniform_entry(0, all),
                texture_entry(1, true),
                sampler_entry(2, wgpu::SamplerBindingType::Filtering),
            ],
        });
        let mesh_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("Renderer::mesh_layout"),
            entries: &[
                uniform_entry(0, all),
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
            ],
        });
        let post_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("Renderer::post_layout"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::FRAGMENT),
                texture_entry(1, false),
            ],
        });
        let layout = |label: &str, groups: &[&wgpu::BindGroupLayout]| {
            let groups: Vec<Option<&wgpu::BindGroupLayout>> =
                groups.iter().map(|g| Some(*g)).collect();
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: &groups,
                immediate_size: 0,
            })
        };
        let scene_layout = layout(
            "Renderer::scene_pipeline_layout",
            &[&frame_layout, &mesh_layout],
        );
        let shadow_layout = layout("Renderer::shadow_pipeline_layout", &[&shadow_frame_layout]);
        let sky_pipeline_layout = layout("Renderer::sky_pipeline_layout", &[&sky_layout]);
        let post_pipeline_layout = layout("Renderer::post_pipeline_layout", &[&post_layout]);
        let vertex_buffers = [Some(vertex_layout())];
        let shadow_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("Renderer::shadow_pipeline"),
            layout: Some(&shadow_layout),
            vertex: wgpu::VertexState {
                module: &scene_module,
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
        let scene_pipeline_with = |mode: wgpu::PolygonMode, entry: &str, label: &str| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&scene_layout),
                vertex: wgpu::VertexState {
                    module: &scene_module,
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
                    module: &scene_module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    targets: &[Some(HDR_FORMAT.into())],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let scene_pipeline = scene_pipeline_with(
            wgpu::PolygonMode::Fill,
            "fs_main",
            "Renderer::scene_pipeline",
        );
        let wire_pipeline = wireframe.then(|| {
            scene_pipeline_with(
                wgpu::PolygonMode::Line,
                "fs_wire",
                "Renderer::wire_pipeline",
            )
        });
        let fullscreen = |label: &str,
                          module: &wgpu::ShaderModule,
                          fs: &str,
                          layout: &wgpu::PipelineLayout,
                          format: wgpu::TextureFormat,
                          depth: bool| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module,
                    entry_point: Some("vs_fullscreen"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: depth.then(|| wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(false),
                    depth_compare: Some(wgpu::CompareFunction::Always),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &[Some(format.into())],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let sky_pipeline = fullscreen(
            "Renderer::sky_pipeline",
            &sky_module,
            "fs_sky",
            &sky_pipeline_layout,
            HDR_FORMAT,
            true,
        );
        let post_pipeline = fullscreen(
            "Renderer::post_pipeline",
            &post_module,
            "fs_post",
            &post_pipeline_layout,
            OUTPUT_FORMAT,
            false,
        );
        let frame_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("Renderer::frame_buffer"),
            size: std::mem::size_of::<FrameUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let post_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("Renderer::post_buffer"),
            size: std::mem::size_of::<PostUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let linear_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("Renderer::linear_sampler"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let shadow_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("Renderer::shadow_sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let shadow_map = device.create_texture(&wgpu::TextureDescriptor {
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
        let shadow_view = shadow_map.create_view(&Default::default());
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
                    resource: wgpu::BindingResource::TextureView(&shadow_view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&shadow_sampler),
                },
            ],
        });
        let shadow_frame_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("Renderer::shadow_frame_bind_group"),
            layout: &shadow_frame_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: frame_buffer.as_entire_binding(),
            }],
        });
        let black = half_texture(device, queue, "Renderer::black", 1, 1, &[[0.0; 3]], 1.0);
        let black_view = black.create_view(&Default::default());
        let sky_view = black.create_view(&Default::default());
        let sky_bind_group = Self::sky_group(
            device,
            &sky_layout,
            &frame_buffer,
            &sky_view,
            &linear_sampler,
        );
        Renderer {
            sky_layout,
            mesh_layout,
            post_layout,
            shadow_pipeline,
            scene_pipeline,
            wire_pipeline,
            sky_pipeline,
            post_pipeline,
            frame_buffer,
            post_buffer,
            linear_sampler,
            shadow_view,
            frame_bind_group,
            shadow_frame_bind_group,
            sky_bind_group,
            sky_size: (1, 1),
            sky_view,
            black_view,
            shadow_key: std::cell::Cell::new(None),
        }
    }

    fn sky_group(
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

    /// Whether the wireframe overlay is available.
    pub fn has_wireframe(&self) -> bool {
        self.wire_pipeline.is_some()
    }

    /// Uploads the background panorama (sky without its disc, ground below), RGB cd/m², row
    /// major, `width` × `width/2`.
    pub fn set_sky(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        width: usize,
        pixels: &[[f32; 3]],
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
        self.sky_view = texture.create_view(&Default::default());
        self.sky_size = (width as u32, height as u32);
        self.sky_bind_group = Self::sky_group(
            device,
            &self.sky_layout,
            &self.frame_buffer,
            &self.sky_view,
            &self.linear_sampler,
        );
    }

    /// Size of the current sky texture.
    pub fn sky_size(&self) -> (u32, u32) {
        self.sky_size
    }

    /// Uploads a scene.
    pub fn upload(&self, device: &wgpu::Device, mesh: &RenderMesh) -> GpuScene {
        use wgpu::util::DeviceExt;
        let vertex_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("GpuScene::vertex_buffer"),
            contents: bytemuck::cast_slice(&mesh.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let index_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("GpuScene::index_buffer"),
            contents: bytemuck::cast_slice(&mesh.indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        let transfer: &[f32] = if mesh.transfer.is_empty() {
            &[0.0]
        } else {
            &mesh.transfer
        };
        let transfer_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("GpuScene::transfer_buffer"),
            contents: bytemuck::cast_slice(transfer),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let mesh_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("GpuScene::mesh_buffer"),
            size: std::mem::size_of::<MeshUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut scene = GpuScene {
            vertex_buffer,
            index_buffer,
            index_count: mesh.indices.len() as u32,
            transfer_buffer,
            mesh_buffer,
            bind_group: None,
            uniform: MeshUniform {
                layout: [
                    mesh.transfer_stride as u32,
                    mesh.channels as u32,
                    mesh.coefficients as u32,
                    0,
                ],
                scale: [1.0 / TEXTURE_SCALE, 0.0, 0.0, 0.0],
            },
            lightmap_views: None,
            bounds: mesh.bounds,
            id: NEXT_SCENE_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        };
        self.bind_scene(device, &mut scene);
        scene
    }

    /// Sets (or clears) a scene's lightmap layers: sun (valid for the current sun only) and
    /// bounce, RGB irradiance in lux, `width` × `height` texels each.
    pub fn set_lightmaps(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &mut GpuScene,
        layers: Option<LightmapLayers<'_>>,
    ) {
        scene.lightmap_views = layers.map(|l| {
            let make = |label: &str, rgb: &[[f32; 3]]| {
                half_texture(device, queue, label, l.width, l.height, rgb, TEXTURE_SCALE)
                    .create_view(&Default::default())
            };
            let sun = l.sun.map(|s| make("GpuScene::lightmap_sun", s));
            let bounce = l.bounce.map(|b| make("GpuScene::lightmap_bounce", b));
            (sun, bounce)
        });
        let (has_sun, has_bounce) = match &scene.lightmap_views {
            Some((s, b)) => (s.is_some(), b.is_some()),
            None => (false, false),
        };
        scene.uniform.layout[3] = u32::from(has_sun) | (u32::from(has_bounce) << 1);
        self.bind_scene(device, scene);
    }

    /// Marks a scene's sun lightmap as stale (the sun moved): the shadow map takes over.
    pub fn invalidate_sun_lightmap(&self, scene: &mut GpuScene) {
        scene.uniform.layout[3] &= !1;
    }

    fn bind_scene(&self, device: &wgpu::Device, scene: &mut GpuScene) {
        let (sun, bounce) = match &scene.lightmap_views {
            Some((s, b)) => (
                s.as_ref().unwrap_or(&self.black_view),
                b.as_ref().unwrap_or(&self.black_view),
            ),
            None => (&self.black_view, &self.black_view),
        };
        scene.bind_group = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("GpuScene::bind_group"),
            layout: &self.mesh_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: scene.mesh_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: scene.transfer_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(sun),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(bounce),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::Sampler(&self.linear_sampler),
                },
            ],
        }));
    }

    /// Makes the targets of one view.
    pub fn targets(&self, device: &wgpu::Device, width: u32, height: u32) -> Targets {
        let make = |label: &str, format: wgpu::TextureFormat, usage: wgpu::TextureUsages| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: width.max(1),
                    height: height.max(1),
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let attach = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let hdr = make(
            "Targets::hdr",
            HDR_FORMAT,
            attach | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC,
        );
        let depth = make("Targets::depth", DEPTH_FORMAT, attach);
        let output = make(
            "Targets::output",
            OUTPUT_FORMAT,
            attach | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC,
        );
        let hdr_view = hdr.create_view(&Default::default());
        let post_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("Targets::post_bind_group"),
            layout: &self.post_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.post_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&hdr_view),
                },
            ],
        });
        Targets {
            width: width.max(1),
            height: height.max(1),
            depth_view: depth.create_view(&Default::default()),
            output_view: output.create_view(&Default::default()),
            hdr_view,
            hdr,
            output,
            post_bind_group,
        }
    }

    /// Writes the frame uniforms. Call once per frame before [`Renderer::encode`].
    pub fn prepare(&self, queue: &wgpu::Queue, scenes: &[&GpuScene], inputs: &FrameInputs) {
        let (sun_vp, texel_m) = sun_view_proj(inputs.sun_direction, inputs.shadow_bounds);
        let mut sh = [[0.0f32; 4]; MAX_SH_COEFFICIENTS];
        for (slot, c) in sh.iter_mut().zip(&inputs.sky_sh) {
            *slot = [c[0], c[1], c[2], 0.0];
        }
        let up = inputs.sun_irradiance.iter().any(|c| *c > 0.0);
        let frame = FrameUniform {
            view_proj: inputs.view_proj.to_cols_array_2d(),
            inv_view_proj: inputs.view_proj.inverse().to_cols_array_2d(),
            sun_view_proj: sun_vp.to_cols_array_2d(),
            eye: inputs.eye.extend(1.0).to_array(),
            sun_direction: inputs
                .sun_direction
                .normalize_or(Vec3::Y)
                .extend(inputs.sun_angular_radius_rad.cos())
                .to_array(),
            sun_irradiance: [
                inputs.sun_irradiance[0],
                inputs.sun_irradiance[1],
                inputs.sun_irradiance[2],
                if up { 1.0 } else { 0.0 },
            ],
            sun_radiance: [
                inputs.sun_radiance[0],
                inputs.sun_radiance[1],
                inputs.sun_radiance[2],
                0.0,
            ],
            params: [
                inputs.exposure_scale,
                1.0 / TEXTURE_SCALE,
                inputs.false_colour_log10_lux.0,
                inputs.false_colour_log10_lux.1,
            ],
            shadow: [texel_m, 2.0 / (4.0 * SHADOW_MAP_SIZE as f32), 0.0, 0.0],
            modes: [
                inputs.layer.index(),
                inputs.sky_sh.len().min(MAX_SH_COEFFICIENTS) as u32,
                0,
                0,
            ],
            sh,
        };
        queue.write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(&frame));
        let (mode, white) = if inputs.layer.is_display() {
            (0, 0.0)
        } else {
            operator_mode(inputs.operator)
        };
        let post = PostUniform {
            mode: [mode, 0, 0, 0],
            values: [white, 0.0, 0.0, 0.0],
        };
        queue.write_buffer(&self.post_buffer, 0, bytemuck::bytes_of(&post));
        for scene in scenes {
            queue.write_buffer(&scene.mesh_buffer, 0, bytemuck::bytes_of(&scene.uniform));
        }
    }

    /// Encodes one view of `scene` into `targets`: shadow map, sky, scene, tone mapping.
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        targets: &Targets,
        inputs: &FrameInputs,
    ) {
        let d = inputs.sun_direction;
        let (lo, hi) = inputs.shadow_bounds;
        let key = (
            scene.id,
            [d.x, d.y, d.z, lo.x, lo.y, lo.z, hi.x, hi.y, hi.z].map(f32::to_bits),
        );
        if self.shadow_key.get() != Some(key) {
            self.shadow_key.set(Some(key));
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("Renderer::shadow_pass"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.shadow_view,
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
            pass.set_pipeline(&self.shadow_pipeline);
            pass.set_bind_group(0, &self.shadow_frame_bind_group, &[]);
            pass.set_vertex_buffer(0, scene.vertex_buffer.slice(..));
            pass.set_index_buffer(scene.index_buffer.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..scene.index_count, 0, 0..1);
        }
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("Renderer::scene_pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &targets.hdr_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &targets.depth_view,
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
            if !inputs.layer.is_display() || inputs.layer == Layer::Albedo {
                pass.set_pipeline(&self.sky_pipeline);
                pass.set_bind_group(0, &self.sky_bind_group, &[]);
                pass.draw(0..3, 0..1);
            }
            pass.set_pipeline(&self.scene_pipeline);
            pass.set_bind_group(0, &self.frame_bind_group, &[]);
            pass.set_bind_group(1, scene.bind_group.as_ref().expect("bound at upload"), &[]);
            pass.set_vertex_buffer(0, scene.vertex_buffer.slice(..));
            pass.set_index_buffer(scene.index_buffer.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..scene.index_count, 0, 0..1);
            if let (true, Some(wire)) = (inputs.wireframe, &self.wire_pipeline) {
                pass.set_pipeline(wire);
                pass.draw_indexed(0..scene.index_count, 0, 0..1);
            }
        }
        {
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
            pass.set_pipeline(&self.post_pipeline);
            pass.set_bind_group(0, &targets.post_bind_group, &[]);
            pass.draw(0..3, 0..1);
        }
    }
}

/// Lightmap layers to upload (irradiance RGB, lux).
#[derive(Debug, Clone, Copy)]
pub struct LightmapLayers<'a> {
    /// Width, texels.
    pub width: u32,
    /// Height, texels.
    pub height: u32,
    /// Direct sun (for the current sun), if baked.
    pub sun: Option<&'a [[f32; 3]]>,
    /// Bounced light, if baked.
    pub bounce: Option<&'a [[f32; 3]]>,
}

/// A scene on the GPU.
pub struct GpuScene {
    vertex_buffer: wgpu::Buffer,
    index_buffer: wgpu::Buffer,
    index_count: u32,
    transfer_buffer: wgpu::Buffer,
    mesh_buffer: wgpu::Buffer,
    bind_group: Option<wgpu::BindGroup>,
    uniform: MeshUniform,
    lightmap_views: Option<(Option<wgpu::TextureView>, Option<wgpu::TextureView>)>,
    /// Bounds, metres.
    pub bounds: (Vec3, Vec3),
    id: u64,
}

impl GpuScene {
    /// Triangles drawn.
    pub fn triangle_count(&self) -> u32 {
        self.index_count / 3
    }

    /// Whether the sun layer is valid (else the shadow map gives the sun).
    pub fn sun_from_lightmap(&self) -> bool {
        self.uniform.layout[3] & 1 != 0
    }
}

/// The render targets of one view.
pub struct Targets {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Exposed HDR colour (Rgba16Float).
    pub hdr: wgpu::Texture,
    hdr_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    /// Tone-mapped output (sRGB-encoded Rgba8Unorm).
    pub output: wgpu::Texture,
    /// View of the output (the window shows it as an egui image).
    pub output_view: wgpu::TextureView,
    post_bind_group: wgpu::BindGroup,
}
