//! The studio's background work, driven from its state: loading the scenes (and starting their
//! DSR), recomputing the live sky, starting lightmap bakes (a sun-only re-bake when the sun
//! moves, a derived bake for a hypothesis of a baked present state), collecting finished jobs
//! into the scenes, and the lighting buttons. The jobs themselves are [`super::jobs`]'s.

use super::jobs::{Job, bake_layers, derive_layers, progressive_dsr};
use super::session::{SceneVariant, camera_presets, dsr_options};
use super::settings::REFINED_TEXELS_PER_M;
use super::sky_light::{LiveSky, PREVIEW_WIDTH};
use super::state::{STUDIO_BANDS, StudioState, ViewScene};
use crate::bake::SkyLight;
use crate::panorama::Panorama;
use crate::prt::Transfer;

/// Whether a variant is the present state (what hypotheses are derived from).
fn is_present_state(hypothesis: &Option<String>) -> bool {
    hypothesis.as_deref().is_none_or(|h| h == "present-state")
}

impl StudioState {
    /// (Re)loads the main scene and, in split view, the second hypothesis.
    pub fn load_scenes(&mut self) {
        for s in &self.scenes {
            if let Some(j) = &s.dsr {
                j.cancel();
            }
            if let Some(j) = &s.bake {
                j.cancel();
            }
        }
        self.scenes.clear();
        self.refined = false;
        let mut wanted = vec![self.settings.hypothesis.clone()];
        if let Some(h) = &self.settings.split_hypothesis {
            wanted.push(Some(h.clone()));
        }
        for h in wanted {
            match SceneVariant::load_at(
                &self.settings.scene,
                h.as_deref(),
                self.settings.lod,
                STUDIO_BANDS,
            ) {
                Ok(variant) => {
                    let mut scene = ViewScene {
                        variant,
                        gpu: None,
                        dsr: None,
                        bake: None,
                        upload: true,
                    };
                    if self.settings.prt_rays > 0 {
                        scene.dsr = Some(start_dsr(&scene.variant, self.settings.prt_rays));
                    }
                    self.scenes.push(scene);
                }
                Err(e) => self.status = format!("scene: {e:#}"),
            }
        }
        if let Some(first) = self.scenes.first() {
            self.cameras = camera_presets(&self.settings.scene, &first.variant.render);
            if self.settings.camera.is_none()
                && let Some(p) = self.cameras.first()
            {
                self.camera = p.camera;
            }
        }
        if self.settings.texels_per_m > 0.0 {
            self.start_bakes(false);
        }
        self.frame_dirty = true;
    }

    /// Recomputes the live sky for the current settings (the time slider's path: ≤ 100 ms at
    /// the preview width is the goal).
    pub fn recompute_sky(&mut self) {
        self.sky_dirty = false;
        let sky = self
            .settings
            .resolve_sky()
            .and_then(|r| LiveSky::compute(&r, PREVIEW_WIDTH, STUDIO_BANDS));
        match sky {
            Ok(sky) => {
                let moved = self
                    .sky
                    .as_ref()
                    .is_none_or(|old| old.sun.direction != sky.sun.direction);
                self.sky = Some(sky);
                self.sky_error = None;
                self.sky_version += 1;
                self.sky_upload = true;
                self.frame_dirty = true;
                if moved {
                    self.sun_moved();
                }
            }
            Err(e) => self.sky_error = Some(format!("{e:#}")),
        }
    }

    /// Drops the sun layer of every upload baked for another sun (the shadow map takes over)
    /// and starts their sun re-bakes.
    fn sun_moved(&mut self) {
        let mut rebake = false;
        for s in &mut self.scenes {
            if let (Some(gpu), Some(b)) = (&mut s.gpu, &s.variant.baked) {
                let now = self.sky.as_ref().map(|k| k.sun.direction);
                if !b.sun_layer_for(now) {
                    gpu.invalidate_sun_lightmap();
                }
                if now != Some(b.sun_direction) {
                    rebake = true;
                }
            }
        }
        if rebake && self.settings.texels_per_m > 0.0 {
            self.start_bakes(true);
        }
    }

    /// Starts the background bakes of every scene (`sun_only`: re-bake the sun layer only).
    pub(super) fn start_bakes(&mut self, sun_only: bool) {
        let Some(sky) = &self.sky else {
            return;
        };
        let Ok(panorama) = Panorama::from_pixels(sky.width, sky.width / 2, sky.pixels.clone())
        else {
            return;
        };
        for s in &mut self.scenes {
            if s.bake.is_some() {
                // One at a time; a finished one re-checks the sun.
                continue;
            }
            let light = SkyLight {
                panorama: panorama.clone(),
                sun: sky.sun,
            };
            let previous = if sun_only {
                s.variant.baked.clone()
            } else {
                None
            };
            let mesh = s.variant.mesh.clone();
            let texels = self.settings.texels_per_m;
            let options = self.settings.bake_options();
            let base = match &self.base_bake {
                Some((scene, t, base, maps))
                    if previous.is_none()
                        && !is_present_state(&s.variant.hypothesis)
                        && *scene == self.settings.scene
                        && *t == texels =>
                {
                    Some((base.clone(), maps.clone()))
                }
                _ => None,
            };
            let label = if previous.is_some() {
                "sun re-bake"
            } else if base.is_some() {
                "lightmap bake (from the present state)"
            } else {
                "lightmap bake"
            };
            s.bake = Some(Job::spawn(label, move |p| match base {
                Some(base) => derive_layers(&mesh, &light, texels, &options, base, p),
                None => bake_layers(&mesh, &light, texels, &options, previous, p),
            }));
        }
    }

    /// Collects finished jobs: transfers and bakes into their scenes, the export's message
    /// into the status line.
    pub fn poll_jobs(&mut self) {
        let mut sun_check = false;
        for s in &mut self.scenes {
            if let Some(job) = &mut s.dsr
                && let Some(result) = job.take()
            {
                match result {
                    Ok(t) => {
                        let label = format!(
                            "DSR {} rays (receivers), DUO (occluders)",
                            self.settings.prt_rays
                        );
                        s.variant.set_transfer(t, label);
                        s.upload = true;
                    }
                    Err(e) => self.status = format!("PRT: {e}"),
                }
                s.dsr = None;
            }
            if let Some(job) = &mut s.bake
                && let Some(result) = job.take()
            {
                match result {
                    Ok(b) => {
                        if is_present_state(&s.variant.hypothesis) && b.maps.direct_key != 0 {
                            self.base_bake = Some((
                                self.settings.scene.clone(),
                                self.settings.texels_per_m,
                                b.scene.clone(),
                                b.maps.clone(),
                            ));
                        }
                        s.variant.set_baked(b);
                        s.upload = true;
                        sun_check = true;
                    }
                    Err(e) => self.status = format!("bake: {e}"),
                }
                s.bake = None;
            }
        }
        if let Some(job) = &mut self.export
            && let Some(result) = job.take()
        {
            self.status = match result {
                Ok(m) => m,
                Err(e) => format!("export failed: {e}"),
            };
            self.export = None;
        }
        if sun_check {
            self.frame_dirty = true;
            self.sun_moved();
            self.refine_bakes();
        }
    }

    /// Progressive lighting: once every scene holds a bake at the default coarse density (the
    /// bounce within seconds of loading), bakes them again at [`REFINED_TEXELS_PER_M`] in the
    /// background; the coarse layers stay on screen until the finer ones arrive.
    fn refine_bakes(&mut self) {
        let coarse = self.settings.texels_per_m > 0.0
            && self.settings.texels_per_m < REFINED_TEXELS_PER_M
            && self.texels_choice <= self.settings.texels_per_m;
        let all_baked = self
            .scenes
            .iter()
            .all(|s| s.bake.is_none() && s.variant.baked.is_some());
        if coarse && all_baked && !self.refined {
            self.refined = true;
            self.settings.texels_per_m = REFINED_TEXELS_PER_M;
            self.texels_choice = REFINED_TEXELS_PER_M;
            self.start_bakes(false);
        }
    }

    /// Whether anything runs (a job or the day-lapse): the window keeps repainting.
    pub fn busy(&self) -> bool {
        self.export.is_some()
            || self.daylapse.speed.is_some()
            || self
                .scenes
                .iter()
                .any(|s| s.dsr.is_some() || s.bake.is_some())
    }

    /// Whether no scene has a DSR or bake running.
    pub fn jobs_done(&self) -> bool {
        self.scenes
            .iter()
            .all(|s| s.dsr.is_none() && s.bake.is_none())
    }

    /// "bake lightmaps": bakes every scene at the chosen texel density.
    pub fn bake_lightmaps(&mut self) {
        self.settings.texels_per_m = self.texels_choice;
        for s in &mut self.scenes {
            s.variant.baked = None;
        }
        self.start_bakes(false);
    }

    /// "shadow map only": cancels the bakes and drops the lightmaps (the sun from the shadow
    /// map, the sky from PRT).
    pub fn shadow_map_only(&mut self) {
        self.settings.texels_per_m = 0.0;
        for s in &mut self.scenes {
            if let Some(j) = &s.bake {
                j.cancel();
            }
            s.variant.baked = None;
            s.variant
                .set_transfer(s.variant.transfer.clone(), s.variant.transfer_label.clone());
            s.upload = true;
        }
    }
}

/// Starts the DSR of `variant`'s receivers with `rays` rays.
fn start_dsr(variant: &SceneVariant, rays: usize) -> Job<Transfer> {
    let mesh = variant.mesh.clone();
    let options = dsr_options(rays, STUDIO_BANDS);
    Job::spawn("DSR", move |p| progressive_dsr(&mesh, &options, p))
}
