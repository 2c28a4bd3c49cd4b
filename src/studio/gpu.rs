//! The GPU context for headless rendering (`velum render`, tests): an adapter, a device and a
//! queue, and a plain-words description of the adapter (which `velum render` prints). The window
//! gets its device from eframe instead; both feed the same [`super::renderer::Renderer`].
//!
//! There is no GPU on the development and CI machines: Mesa's lavapipe (Vulkan, `llvmpipe`) or
//! llvmpipe GL serve. `WGPU_BACKEND=vulkan|gl` pins the backend. With `CI=true` a missing adapter
//! is an error the tests report, not a reason to skip them, so a lost install line shows.

use eframe::wgpu;

/// A device and queue with what they run on.
pub struct Gpu {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter.
    pub adapter_info: wgpu::AdapterInfo,
    /// Whether wireframe (PolygonMode::Line) is available.
    pub wireframe: bool,
}

/// Why no GPU context could be made.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter at all.
    #[error(
        "no GPU adapter found ({0}); on Debian install Mesa's software rasteriser: apt-get install libvulkan1 mesa-vulkan-drivers"
    )]
    NoAdapter(String),
    /// The adapter refused a device.
    #[error("the GPU adapter refused a device: {0}")]
    Device(String),
}

/// Describes an adapter in one line: name, backend, device type, driver.
pub fn describe(info: &wgpu::AdapterInfo) -> String {
    format!(
        "{} ({:?}, {:?}, driver {} {})",
        info.name, info.backend, info.device_type, info.driver, info.driver_info
    )
}

/// The features the renderer uses when the adapter has them.
pub fn optional_features(adapter_features: wgpu::Features) -> wgpu::Features {
    adapter_features & wgpu::Features::POLYGON_MODE_LINE
}

/// Opens the default adapter (backends from `WGPU_BACKEND`, else all) without a window.
pub fn headless() -> Result<Gpu, GpuError> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        force_fallback_adapter: false,
        compatible_surface: None,
        apply_limit_buckets: false,
    }))
    .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
    let features = optional_features(adapter.features());
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("velum::studio::device"),
        required_features: features,
        required_limits: adapter.limits(),
        ..Default::default()
    }))
    .map_err(|e| GpuError::Device(e.to_string()))?;
    Ok(Gpu {
        device,
        queue,
        adapter_info: adapter.get_info(),
        wireframe: features.contains(wgpu::Features::POLYGON_MODE_LINE),
    })
}

/// True when running under CI (`CI=true`): GPU tests must then find an adapter.
pub fn required_by_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true" || v == "1")
}
