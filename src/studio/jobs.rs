//! Background work of the studio, off the UI thread, with progress and cancellation: the
//! shadowed transfer (DSR) of a scene's receivers over the unshadowed (DUO) start, and the
//! lightmap bake (atlas, sun, sky, bounce), re-baking only the sun layer when only the sun
//! moved. Both are the library's (`prt::compute_with`, `bake::bake_with`), followed through the
//! one `control::Control`. A cancelled job stops at its next vertex or texel and its result is
//! dropped; a finished job's result is taken once.

use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Instant;

use crate::bake::{AtlasOptions, BakeError, BakeOptions, BakeScene, Lightmaps, SkyLight};
use crate::control::Control;
use crate::prt::{PrtError, PrtOptions, Transfer};
use crate::scene::{Mesh, Role};

/// Handed to a job's body: report progress, ask whether to stop.
#[derive(Clone)]
pub struct Progress {
    cancel: Arc<AtomicBool>,
    permille: Arc<AtomicU32>,
    phase: Arc<Mutex<String>>,
}

impl Progress {
    /// Sets the fraction done, 0–1, and what is being done.
    pub fn set(&self, fraction: f32, phase: &str) {
        self.permille.store(
            (fraction.clamp(0.0, 1.0) * 1000.0) as u32,
            Ordering::Relaxed,
        );
        if let Ok(mut p) = self.phase.lock() {
            phase.clone_into(&mut p);
        }
    }

    /// Whether the job was cancelled.
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// The cancel flag itself, for library code that checks it as it goes ([`Control`]).
    pub fn cancel_flag(&self) -> &AtomicBool {
        &self.cancel
    }
}

/// A running or finished background job producing `T`.
pub struct Job<T> {
    /// What it does, for the UI.
    pub label: String,
    progress: Progress,
    result: Arc<Mutex<Option<Result<T, String>>>>,
    handle: Option<JoinHandle<()>>,
    started: Instant,
}

impl<T: Send + 'static> Job<T> {
    /// Starts `body` on its own thread.
    pub fn spawn(
        label: impl Into<String>,
        body: impl FnOnce(&Progress) -> Result<T, String> + Send + 'static,
    ) -> Job<T> {
        let progress = Progress {
            cancel: Arc::new(AtomicBool::new(false)),
            permille: Arc::new(AtomicU32::new(0)),
            phase: Arc::new(Mutex::new(String::from("starting"))),
        };
        let result = Arc::new(Mutex::new(None));
        let (p, r) = (progress.clone(), result.clone());
        let handle = std::thread::Builder::new()
            .name("velum-studio-job".into())
            .spawn(move || {
                let out = body(&p);
                if let Ok(mut slot) = r.lock() {
                    *slot = Some(out);
                }
            })
            .ok();
        Job {
            label: label.into(),
            progress,
            result,
            handle,
            started: Instant::now(),
        }
    }

    /// Fraction done, 0–1.
    pub fn fraction(&self) -> f32 {
        self.progress.permille.load(Ordering::Relaxed) as f32 / 1000.0
    }

    /// What it is doing now.
    pub fn phase(&self) -> String {
        self.progress
            .phase
            .lock()
            .map(|p| p.clone())
            .unwrap_or_default()
    }

    /// Seconds since it started.
    pub fn elapsed_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Asks the job to stop at its next boundary.
    pub fn cancel(&self) {
        self.progress.cancel.store(true, Ordering::Relaxed);
    }

    /// The result once finished (taken once), `None` while running.
    pub fn take(&mut self) -> Option<Result<T, String>> {
        let out = self.result.lock().ok()?.take()?;
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
        Some(out)
    }

    /// Blocks until the job ends and returns its result.
    pub fn wait(mut self) -> Result<T, String> {
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
        self.result
            .lock()
            .ok()
            .and_then(|mut r| r.take())
            .unwrap_or_else(|| Err("the job ended without a result".into()))
    }
}

/// The studio's transfer, the library's own (`prt::compute_with`, the same as `velum prt`'s for
/// the same options): DUO for occluders and for the vertices nothing can shadow, DSR for the
/// other receivers (docs/ARCHITECTURE.md, "Lighting terms"). The window shows DUO while this
/// runs and the result once it ends. Returns `Err("cancelled")` when cancelled.
pub fn progressive_dsr(
    mesh: &Mesh,
    options: &PrtOptions,
    progress: &Progress,
) -> Result<Transfer, String> {
    let receivers = (0..mesh.positions.len())
        .filter(|&v| mesh.role(v) == Role::Receiver)
        .count();
    let phase = format!("DSR over {receivers} receiver vertices");
    progress.set(0.0, &phase);
    let report = |f: f32| progress.set(f, &phase);
    let control = Control {
        cancel: Some(progress.cancel_flag()),
        progress: Some(&report),
    };
    match crate::prt::compute_with(mesh, options, &control) {
        Ok((transfer, _)) => Ok(transfer),
        Err(PrtError::Cancelled) => Err("cancelled".into()),
        Err(e) => Err(e.to_string()),
    }
}

/// A finished bake with the scene it was made on (kept for sun-only re-bakes).
#[derive(Clone)]
pub struct Baked {
    /// The atlas, texels and caster.
    pub scene: Arc<BakeScene>,
    /// The layers.
    pub maps: Lightmaps,
    /// Sun direction the sun layer is valid for.
    pub sun_direction: glam::Vec3,
    /// Per mesh vertex of a thin part, `E / π` of sky and bounce on the face its normal points
    /// out of and on the other ([`thin_light`]); `None` elsewhere.
    pub thin_light: Vec<Option<[[f32; 3]; 2]>>,
    /// Radiance SH (RGB cd/m², [`SKY_LAYER_BANDS`] bands) of the sky the sky layer was baked
    /// under (a sun-only re-bake keeps the old sky layer, and its SH); `None` when the bake
    /// traced no sky. The renderer takes the receivers' sky term from that layer, relit by the
    /// transfer as the sky changes (docs/ARCHITECTURE.md, "Lighting terms").
    pub sky_sh: Option<Vec<[f32; 3]>>,
}

/// SH bands of [`Baked::sky_sh`]: the studio's and `velum render`'s (the same projection of the
/// same panorama gives the frame's coefficients bit for bit, so the relighting ratio is 1).
pub const SKY_LAYER_BANDS: usize = 3;

/// The SH of `light`'s sky (disc-free panorama) as [`Baked::sky_sh`] holds it; `None` when the
/// bake traces no sky (`options.sky_samples` 0) or the panorama does not project.
pub fn sky_layer_sh(light: &SkyLight, options: &BakeOptions) -> Option<Vec<[f32; 3]>> {
    if options.sky_samples == 0 {
        return None;
    }
    let sh = crate::sh::project::project_panorama(&light.panorama, SKY_LAYER_BANDS).ok()?;
    Some(sh.rgb.iter().map(|c| c.map(|v| v as f32)).collect())
}

/// Coarsest lightmap whose sun layer replaces the shadow map, texels per metre: below it the
/// shadow map's texels (≈ 6 cm over the theatre) are the sharper sun, and the bake serves
/// the bounce layer only.
pub const SUN_LAYER_MIN_TEXELS_PER_M: f32 = 10.0;

impl Baked {
    /// Whether the sun layer should give the sun for a sun at `direction`: baked for it, at a
    /// density no coarser than [`SUN_LAYER_MIN_TEXELS_PER_M`].
    pub fn sun_layer_for(&self, direction: Option<glam::Vec3>) -> bool {
        direction == Some(self.sun_direction)
            && self.scene.atlas.options.texels_per_m >= SUN_LAYER_MIN_TEXELS_PER_M
    }
}

/// Bakes every layer of `mesh` under `light`, or — given the `previous` bake of the same
/// scene — only the sun layer (the bounce layer keeps the old sun's indirect light, the sky
/// layer the old sky, relit by the transfer in the renderer).
pub fn bake_layers(
    mesh: &Mesh,
    light: &SkyLight,
    texels_per_m: f32,
    options: &BakeOptions,
    previous: Option<Baked>,
    progress: &Progress,
) -> Result<Baked, String> {
    let sun_direction = light.sun.direction;
    let cancelled = |e: BakeError| match e {
        BakeError::Cancelled => "cancelled".to_string(),
        e => e.to_string(),
    };
    if let Some(Baked {
        scene,
        mut maps,
        sky_sh,
        ..
    }) = previous
    {
        let report = |f: f32| progress.set(0.1 + 0.9 * f, "re-baking the sun layer");
        let control = Control {
            cancel: Some(progress.cancel_flag()),
            progress: Some(&report),
        };
        crate::bake::rebake_sun_with(&scene, light, options, &mut maps, control)
            .map_err(cancelled)?;
        let thin_light = thin_light(mesh, &scene, light, options, &maps);
        progress.set(1.0, "sun layer baked");
        return Ok(Baked {
            scene,
            maps,
            sun_direction,
            thin_light,
            sky_sh,
        });
    }
    progress.set(0.02, "atlas and texels");
    let scene = BakeScene::new(
        mesh,
        AtlasOptions {
            texels_per_m,
            ..AtlasOptions::default()
        },
    )
    .map_err(|e| e.to_string())?;
    if progress.cancelled() {
        return Err("cancelled".into());
    }
    let phase = format!(
        "sun, sky and {} bounce(s) over {} texels",
        options.bounces,
        scene.texels.texels.len()
    );
    progress.set(0.2, &phase);
    let report = |f: f32| progress.set(0.2 + 0.8 * f, &phase);
    let control = Control {
        cancel: Some(progress.cancel_flag()),
        progress: Some(&report),
    };
    let maps = crate::bake::bake_with(&scene, light, options, control).map_err(cancelled)?;
    let thin_light = thin_light(mesh, &scene, light, options, &maps);
    progress.set(1.0, "baked");
    Ok(Baked {
        scene: Arc::new(scene),
        maps,
        sun_direction,
        thin_light,
        sky_sh: sky_layer_sh(light, options),
    })
}

/// Bakes the hypothesis `mesh` from `base`, a full bake of its present state under the same
/// light and options: only the texels its added parts can change are traced again
/// (`bake::incremental`); a full bake when it cannot be derived (not the base plus parts, or
/// the light or density changed since).
pub fn derive_layers(
    mesh: &Mesh,
    light: &SkyLight,
    texels_per_m: f32,
    options: &BakeOptions,
    base: (Arc<BakeScene>, Lightmaps),
    progress: &Progress,
) -> Result<Baked, String> {
    let (base, base_maps) = base;
    let fits = base.atlas.options.texels_per_m == texels_per_m
        && base_maps.direct_key == crate::bake::direct_key(light, options);
    progress.set(
        0.02,
        "the present state's scene, plus the hypothesis's parts",
    );
    let addition = match crate::bake::Addition::new(&base, mesh) {
        Ok(a) if fits => a,
        _ => return bake_layers(mesh, light, texels_per_m, options, None, progress),
    };
    let cancelled = |e: BakeError| match e {
        BakeError::Cancelled => "cancelled".to_string(),
        e => e.to_string(),
    };
    let phase = "sun, sky and bounces where the added parts reach";
    let report = |f: f32| progress.set(0.2 + 0.8 * f, phase);
    let control = Control {
        cancel: Some(progress.cancel_flag()),
        progress: Some(&report),
    };
    let maps = addition
        .derive(&base_maps, light, options, control)
        .map_err(cancelled)?;
    let thin_light = thin_light(mesh, &addition.scene, light, options, &maps);
    progress.set(1.0, "baked (derived from the present state)");
    Ok(Baked {
        scene: Arc::new(addition.scene),
        maps,
        sun_direction: light.sun.direction,
        thin_light,
        sky_sh: sky_layer_sh(light, options),
    })
}

/// The light on thin parts' two faces, per mesh vertex (`None` off thin parts): `E / π` of the
/// sky and the bounce at the vertex facing along its normal, then against it, by
/// `velum illuminance`'s own function (`bake::irradiance_at_points`, gathering from `maps`).
/// Thin parts carry no lightmap texels and their transfer is the unshadowed DUO, whose face
/// looking down sees the probe's lower half, the open ground as if sunlit: under a canvas lies
/// the shaded cavea, about half as bright. The sun is left out (the renderer's shadow map gives
/// it, live).
pub fn thin_light(
    mesh: &Mesh,
    scene: &BakeScene,
    light: &SkyLight,
    options: &BakeOptions,
    maps: &Lightmaps,
) -> Vec<Option<[[f32; 3]; 2]>> {
    let thin: Vec<usize> = (0..mesh.positions.len())
        .filter(|&v| mesh.thin(v).is_some())
        .collect();
    let points: Vec<crate::bake::Point> = thin
        .iter()
        .flat_map(|&v| {
            [1.0, -1.0].map(|side| crate::bake::Point {
                position: mesh.positions[v],
                normal: mesh.normals[v] * side,
            })
        })
        .collect();
    // The sun is the renderer's: none traced here.
    let options = BakeOptions {
        sun_samples: 0,
        ..*options
    };
    let e = crate::bake::irradiance_at_points(scene, light, &options, &points, Some(maps));
    let over_pi = |[_, sky, bounce]: [[f32; 3]; 3]| {
        [0, 1, 2].map(|c| (sky[c] + bounce[c]) / std::f32::consts::PI)
    };
    let mut out = vec![None; mesh.positions.len()];
    for (&v, faces) in thin.iter().zip(e.chunks_exact(2)) {
        out[v] = Some([over_pi(faces[0]), over_pi(faces[1])]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::generate::{TierOptions, stepped_tiers};

    #[test]
    fn the_studios_transfer_is_velum_prts() {
        let mesh = Arc::new(
            stepped_tiers(&TierOptions {
                tiers: 3,
                segments: 12,
                ..Default::default()
            })
            .unwrap(),
        );
        let options = crate::studio::session::dsr_options(32, 3);
        let job = Job::spawn("DSR", {
            let mesh = mesh.clone();
            move |p| progressive_dsr(&mesh, &options, p)
        });
        let studio = job.wait().unwrap();
        let (cli, _) = crate::prt::compute(&mesh, &options).unwrap();
        assert_eq!(studio.coefficients, cli.coefficients);
        assert_eq!(studio.kind_per_vertex, cli.kind_per_vertex);
    }

    #[test]
    fn a_cancelled_transfer_job_ends_cancelled() {
        let mesh = stepped_tiers(&TierOptions::default()).unwrap();
        let options = crate::studio::session::dsr_options(64, 3);
        let job = Job::spawn("DSR", move |p| progressive_dsr(&mesh, &options, p));
        job.cancel();
        assert_eq!(job.wait().unwrap_err(), "cancelled");
    }
}
