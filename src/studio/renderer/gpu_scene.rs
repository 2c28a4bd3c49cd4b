//! A scene on the GPU ([`GpuScene`]): vertex and index buffers, the transfer vectors (a storage
//! buffer the vertex stage reads), its `MeshUniform` and its lightmap layers, bound as group 1 of
//! the scene pass, with its stone textures; uploaded by [`Renderer::upload`], with a bake's layers by
//! [`Renderer::upload_with_lightmaps`] (the one upload of the window and `velum render`).

use std::sync::atomic::{AtomicU64, Ordering};

use eframe::wgpu;
use glam::Vec3;

use super::gpu_data::{LIGHTMAP_BOUNCE, LIGHTMAP_SKY, LIGHTMAP_SUN, MeshUniform};
use super::resources::{albedo_array, half_texture};
use super::{MAX_SH_COEFFICIENTS, Renderer, TEXTURE_SCALE};
use crate::studio::jobs::Baked;
use crate::studio::render_mesh::RenderMesh;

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
    /// Direct sky, if baked, with the radiance SH of the sky it was baked under.
    pub sky: Option<SkyLayer<'a>>,
}

/// A sky layer (irradiance RGB, lux, per texel) and the radiance SH of the sky it was baked
/// under (RGB cd/m², Velum's order).
pub type SkyLayer<'a> = (&'a [[f32; 3]], &'a [[f32; 3]]);

impl<'a> LightmapLayers<'a> {
    /// The sun, sky and bounce layers of a bake (the sky layer where it traced the sky).
    pub fn of(baked: &'a Baked) -> LightmapLayers<'a> {
        let maps = &baked.maps;
        LightmapLayers {
            width: maps.width as u32,
            height: maps.height as u32,
            sun: Some(&maps.sun),
            bounce: Some(&maps.bounce),
            sky: baked
                .sky_sh
                .as_deref()
                .filter(|_| maps.sky.len() == maps.sun.len())
                .map(|sh| (maps.sky.as_slice(), sh)),
        }
    }
}

/// A scene's lightmap textures: sun, bounce, sky.
type LightmapViews = [Option<wgpu::TextureView>; 3];

/// A scene on the GPU.
pub struct GpuScene {
    pub(super) vertex_buffer: wgpu::Buffer,
    pub(super) index_buffer: wgpu::Buffer,
    pub(super) index_count: u32,
    transfer_buffer: wgpu::Buffer,
    pub(super) mesh_buffer: wgpu::Buffer,
    pub(super) bind_group: Option<wgpu::BindGroup>,
    pub(super) uniform: MeshUniform,
    lightmap_views: Option<LightmapViews>,
    /// The stone textures (a layer each), if the scene has any.
    albedo_view: Option<wgpu::TextureView>,
    /// Bounds, metres.
    pub bounds: (Vec3, Vec3),
    /// Identifies the scene to the shadow pass (which scene its map holds).
    pub(super) id: u64,
}

static NEXT_SCENE_ID: AtomicU64 = AtomicU64::new(1);

impl GpuScene {
    /// Triangles drawn.
    pub fn triangle_count(&self) -> u32 {
        self.index_count / 3
    }

    /// Whether the sun layer is valid (else the shadow map gives the sun).
    pub fn sun_from_lightmap(&self) -> bool {
        self.uniform.lightmap_layers & LIGHTMAP_SUN != 0
    }

    /// Marks the sun lightmap as stale (the sun moved): the shadow map takes over.
    pub fn invalidate_sun_lightmap(&mut self) {
        self.uniform.lightmap_layers &= !LIGHTMAP_SUN;
    }

    /// Whether the receivers' sky term is the sky layer's (relit by the transfer).
    pub fn sky_from_lightmap(&self) -> bool {
        self.uniform.lightmap_layers & LIGHTMAP_SKY != 0
    }

    /// Leaves the sky layer out: the receivers' sky term is the per-vertex transfer alone
    /// (`SkyTerm::Transfer`).
    pub fn drop_sky_lightmap(&mut self) {
        self.uniform.lightmap_layers &= !LIGHTMAP_SKY;
    }
}

impl Renderer {
    /// Uploads a scene (and its albedo textures, through `queue`).
    pub fn upload(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        mesh: &RenderMesh,
    ) -> GpuScene {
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
                transfer_stride: mesh.transfer_stride as u32,
                transfer_channels: mesh.channels as u32,
                transfer_coefficients: mesh.coefficients as u32,
                lightmap_layers: 0,
                lightmap_scale: 1.0 / TEXTURE_SCALE,
                sky_layer_coefficients: 0,
                _pad1: 0.0,
                _pad2: 0.0,
                sky_layer_sh: [[0.0; 4]; MAX_SH_COEFFICIENTS],
            },
            lightmap_views: None,
            albedo_view: (!mesh.textures.is_empty()).then(|| {
                albedo_array(device, queue, "GpuScene::albedo", &mesh.textures).create_view(
                    &wgpu::TextureViewDescriptor {
                        dimension: Some(wgpu::TextureViewDimension::D2Array),
                        ..Default::default()
                    },
                )
            }),
            bounds: mesh.bounds,
            id: NEXT_SCENE_ID.fetch_add(1, Ordering::Relaxed),
        };
        self.bind_scene(device, &mut scene);
        scene
    }

    /// Uploads a scene with the sun, sky and bounce layers of `baked`, if baked.
    pub fn upload_with_lightmaps(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        mesh: &RenderMesh,
        baked: Option<&Baked>,
    ) -> GpuScene {
        let mut scene = self.upload(device, queue, mesh);
        if let Some(b) = baked {
            self.set_lightmaps(device, queue, &mut scene, Some(LightmapLayers::of(b)));
        }
        scene
    }

    /// Sets (or clears) a scene's lightmap layers: sun (valid for the current sun only),
    /// bounce and sky (with the SH of the sky it was baked under), RGB irradiance in lux,
    /// `width` × `height` texels each.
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
            let sky = l.sky.map(|(k, _)| make("GpuScene::lightmap_sky", k));
            [sun, bounce, sky]
        });
        let sky_sh = layers.and_then(|l| l.sky).map(|(_, sh)| sh).unwrap_or(&[]);
        let n = sky_sh.len().min(MAX_SH_COEFFICIENTS);
        scene.uniform.sky_layer_coefficients = n as u32;
        scene.uniform.sky_layer_sh = [[0.0; 4]; MAX_SH_COEFFICIENTS];
        for (slot, c) in scene.uniform.sky_layer_sh.iter_mut().zip(&sky_sh[..n]) {
            *slot = [c[0], c[1], c[2], 0.0];
        }
        let has = |k: usize| {
            scene
                .lightmap_views
                .as_ref()
                .is_some_and(|v| v[k].is_some())
        };
        scene.uniform.lightmap_layers = [LIGHTMAP_SUN, LIGHTMAP_BOUNCE, LIGHTMAP_SKY]
            .iter()
            .enumerate()
            .filter(|&(k, _)| has(k) && (k != 2 || n > 0))
            .fold(0, |bits, (_, b)| bits | b);
        self.bind_scene(device, scene);
    }

    fn bind_scene(&self, device: &wgpu::Device, scene: &mut GpuScene) {
        let view = |k: usize| {
            scene
                .lightmap_views
                .as_ref()
                .and_then(|v| v[k].as_ref())
                .unwrap_or(&self.black_view)
        };
        let (sun, bounce, sky) = (view(0), view(1), view(2));
        scene.bind_group = Some(
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("GpuScene::bind_group"),
                layout: &self.scene.mesh_layout,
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
                    wgpu::BindGroupEntry {
                        binding: 5,
                        resource: wgpu::BindingResource::TextureView(
                            scene
                                .albedo_view
                                .as_ref()
                                .unwrap_or(&self.white_albedo_view),
                        ),
                    },
                    wgpu::BindGroupEntry {
                        binding: 6,
                        resource: wgpu::BindingResource::Sampler(&self.albedo_sampler),
                    },
                    wgpu::BindGroupEntry {
                        binding: 7,
                        resource: wgpu::BindingResource::TextureView(sky),
                    },
                ],
            }),
        );
    }
}
