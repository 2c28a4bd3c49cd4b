//! The viewport camera: a pinhole with eye, target and vertical field of view, moved by orbiting
//! (around the target), panning, zooming or flying (eye and target together), and named presets
//! per scene ("from the cavea's top row", "from the orchestra"), which users can add to and save.

use glam::{Mat4, Vec3};
use serde::{Deserialize, Serialize};

use super::render_mesh::RenderMesh;
use crate::scene::theatre::{TheatrePreset, axis_rotation, parts::frons_x_m};

/// A pinhole camera, world frame (+Y up), metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Camera {
    /// Eye position.
    pub eye: [f32; 3],
    /// Point looked at.
    pub target: [f32; 3],
    /// Vertical field of view, degrees.
    pub fov_deg: f32,
}

/// A named camera.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CameraPreset {
    /// Name in the menu.
    pub name: String,
    /// The camera.
    #[serde(flatten)]
    pub camera: Camera,
}

impl Camera {
    /// A camera at `eye` looking at `target`, 50° vertical field of view.
    pub fn looking(eye: Vec3, target: Vec3) -> Camera {
        Camera {
            eye: eye.to_array(),
            target: target.to_array(),
            fov_deg: 50.0,
        }
    }

    /// Eye as a vector.
    pub fn eye(&self) -> Vec3 {
        Vec3::from_array(self.eye)
    }

    /// Target as a vector.
    pub fn target(&self) -> Vec3 {
        Vec3::from_array(self.target)
    }

    /// World → clip for an `aspect` (width / height) viewport; near and far from the distance
    /// to the target so depth precision follows the scene's scale.
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let eye = self.eye();
        let mut target = self.target();
        if (target - eye).length_squared() < 1e-12 {
            target = eye + Vec3::NEG_Z;
        }
        let forward = (target - eye).normalize();
        let up = if forward.y.abs() > 0.999 {
            Vec3::NEG_Z
        } else {
            Vec3::Y
        };
        let view = Mat4::look_at_rh(eye, target, up);
        let distance = (target - eye).length().max(0.1);
        let near = (distance * 0.002).clamp(0.05, 5.0);
        let far = (distance * 50.0).max(2000.0);
        let proj = Mat4::perspective_rh(self.fov_deg.to_radians(), aspect.max(1e-3), near, far);
        proj * view
    }

    /// Turns the eye around the target: `yaw_deg` about +Y, `pitch_deg` up/down (kept off the
    /// poles).
    pub fn orbit(&mut self, yaw_deg: f32, pitch_deg: f32) {
        let target = self.target();
        let offset = self.eye() - target;
        let distance = offset.length().max(1e-3);
        let mut yaw = offset.x.atan2(offset.z);
        let mut pitch = (offset.y / distance).clamp(-1.0, 1.0).asin();
        yaw -= yaw_deg.to_radians();
        pitch = (pitch + pitch_deg.to_radians()).clamp(-1.45, 1.45);
        let eye = target
            + distance
                * Vec3::new(
                    pitch.cos() * yaw.sin(),
                    pitch.sin(),
                    pitch.cos() * yaw.cos(),
                );
        self.eye = eye.to_array();
    }

    /// Moves eye and target together across the view plane, in fractions of the distance.
    pub fn pan(&mut self, right: f32, up: f32) {
        let (eye, target) = (self.eye(), self.target());
        let forward = (target - eye).normalize_or(Vec3::NEG_Z);
        let r = forward.cross(Vec3::Y).normalize_or(Vec3::X);
        let u = r.cross(forward);
        let d = (target - eye).length();
        let shift = (r * right + u * up) * d;
        self.eye = (eye + shift).to_array();
        self.target = (target + shift).to_array();
    }

    /// Moves the eye towards the target by `factor` of the distance (negative: away).
    pub fn zoom(&mut self, factor: f32) {
        let (eye, target) = (self.eye(), self.target());
        let d = (target - eye).length();
        let new_d = (d * (1.0 - factor)).clamp(0.5, 5000.0);
        self.eye = (target + (eye - target).normalize_or(Vec3::Z) * new_d).to_array();
    }

    /// Flies eye and target by `forward`, `right` and `up` metres (view-relative, level).
    pub fn fly(&mut self, forward: f32, right: f32, up: f32) {
        let (eye, target) = (self.eye(), self.target());
        let f = (target - eye) * Vec3::new(1.0, 0.0, 1.0);
        let f = f.normalize_or(Vec3::NEG_Z);
        let r = f.cross(Vec3::Y);
        let shift = f * forward + r * right + Vec3::Y * up;
        self.eye = (eye + shift).to_array();
        self.target = (target + shift).to_array();
    }
}

/// Presets of the theatre: positions from its dimensions, turned to its axis azimuth.
pub fn theatre_cameras(preset: &TheatrePreset) -> Vec<CameraPreset> {
    let t = &preset.theatre;
    let q = axis_rotation(t.axis_azimuth_deg);
    let at = |x: f32, y: f32, z: f32| q * Vec3::new(x, y, z);
    let top_r = t.rows_end_radius_m();
    let top_y = t.rows_top_m();
    let frons = frons_x_m(t);
    let diazoma_r =
        t.orchestra_radius_m + t.rows_lower as f32 * t.seat_tread_m + 0.5 * t.diazoma_width_m;
    let diazoma_y = t.rows_lower as f32 * t.seat_rise_m;
    vec![
        CameraPreset {
            name: "from the cavea's top row".into(),
            camera: Camera::looking(at(-top_r + 2.0, top_y + 1.6, 0.0), at(frons, 10.0, 0.0)),
        },
        CameraPreset {
            name: "from the orchestra".into(),
            camera: Camera::looking(at(2.0, 1.6, 0.0), at(-top_r, top_y * 0.6, 0.0)),
        },
        CameraPreset {
            name: "aerial, over the stage".into(),
            camera: Camera::looking(at(frons + 60.0, 70.0, 45.0), at(-top_r * 0.4, 5.0, 0.0)),
        },
        CameraPreset {
            // Above and behind the cavea's top, looking down over the seats at the scaenae
            // frons (the stage view from the air; "over the stage" sees the outer façade).
            name: "aerial, over the cavea".into(),
            camera: Camera::looking(at(-top_r - 25.0, top_y + 45.0, -30.0), at(frons, 8.0, 0.0)),
        },
        CameraPreset {
            name: "from the diazoma, side".into(),
            // Standing on the diazoma's walkway, 50° round from the axis (the old eye, at
            // 0.81 of the top row's radius and half its height, was inside the cavea).
            camera: Camera::looking(
                at(
                    -diazoma_r * 50f32.to_radians().cos(),
                    diazoma_y + 1.6,
                    diazoma_r * 50f32.to_radians().sin(),
                ),
                at(frons, 8.0, -10.0),
            ),
        },
    ]
}

/// Presets of any mesh: a three-quarter view and a top view around its bounds.
pub fn generic_cameras(mesh: &RenderMesh) -> Vec<CameraPreset> {
    let (centre, radius) = mesh.bounding_sphere();
    vec![
        CameraPreset {
            name: "three-quarter".into(),
            camera: Camera::looking(
                centre + Vec3::new(1.2, 0.9, 1.6).normalize() * radius * 2.2,
                centre,
            ),
        },
        CameraPreset {
            name: "top".into(),
            camera: Camera::looking(centre + Vec3::new(0.0, radius * 2.5, 0.01), centre),
        },
    ]
}

/// Where a scene's saved cameras live: `$XDG_CONFIG_HOME/velum/cameras/<scene>.toml`
/// (else `~/.config/...`).
pub fn saved_cameras_path(scene: &str) -> Option<std::path::PathBuf> {
    let base = std::env::var_os("XDG_CONFIG_HOME")
        .map(std::path::PathBuf::from)
        .or_else(|| {
            std::env::var_os("HOME").map(|h| std::path::PathBuf::from(h).join(".config"))
        })?;
    let stem: String = std::path::Path::new(scene)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| scene.to_string())
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    Some(
        base.join("velum")
            .join("cameras")
            .join(format!("{stem}.toml")),
    )
}

#[derive(Serialize, Deserialize, Default)]
struct SavedCameras {
    #[serde(default)]
    camera: Vec<CameraPreset>,
}

/// Reads saved cameras (none when the file is absent); a bad file is an error naming it.
pub fn load_saved(path: &std::path::Path) -> Result<Vec<CameraPreset>, String> {
    match std::fs::read_to_string(path) {
        Ok(text) => toml::from_str::<SavedCameras>(&text)
            .map(|s| s.camera)
            .map_err(|e| format!("{}: {e}", path.display())),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Vec::new()),
        Err(e) => Err(format!("{}: {e}", path.display())),
    }
}

/// Writes cameras atomically.
pub fn save(path: &std::path::Path, cameras: &[CameraPreset]) -> Result<(), String> {
    let text = toml::to_string_pretty(&SavedCameras {
        camera: cameras.to_vec(),
    })
    .map_err(|e| e.to_string())?;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    crate::io::atomic::write_atomically(path, |w| {
        use std::io::Write;
        w.write_all(text.as_bytes())
    })
    .map_err(|e| format!("{}: {e}", path.display()))
}
