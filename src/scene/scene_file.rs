//! A scene TOML: which files (or procedural meshes) make the scene, where, with which role and
//! albedo. Paths are relative to the TOML.
//!
//! ```toml
//! [[part]]
//! file = "theatre.glb"        # or generate = "tiers" (see scene::generate), or "plane"
//! role = "receiver"           # default for this file's parts; names in the file may override
//! albedo = [0.6, 0.55, 0.5]   # default albedo for parts without a material
//! translate = [0.0, 0.0, 0.0]
//! scale = 1.0
//! [roles]                     # by node / object name, over every file
//! "velum_awning" = "occluder"
//! ```

use std::collections::HashMap;
use std::path::Path;

use glam::{Mat4, Vec3};
use serde::Deserialize;

use super::generate::{TierOptions, stepped_tiers};
use super::gltf::LoadOptions;
use super::{Mesh, Role, SceneError};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneToml {
    #[serde(default)]
    part: Vec<PartToml>,
    #[serde(default)]
    roles: HashMap<String, Role>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PartToml {
    file: Option<String>,
    generate: Option<String>,
    role: Option<Role>,
    albedo: Option<[f32; 3]>,
    #[serde(default)]
    translate: [f32; 3],
    scale: Option<f32>,
    /// Generator size: segments around the tiers.
    segments: Option<usize>,
    /// Generator size: number of tiers.
    tiers: Option<usize>,
}

/// Loads a scene TOML.
pub fn load(path: &Path) -> Result<Mesh, SceneError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| SceneError::Read {
        file: file.clone(),
        message: e.to_string(),
    })?;
    let scene: SceneToml = toml::from_str(&text).map_err(|e| SceneError::Read {
        file: file.clone(),
        message: e.to_string(),
    })?;
    if scene.part.is_empty() {
        return Err(SceneError::Invalid { file, what: "no [[part]] entries: expected at least one".into() });
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut out = Mesh::default();
    for (k, p) in scene.part.iter().enumerate() {
        let scale = p.scale.unwrap_or(1.0);
        if !(scale.is_finite() && scale > 0.0 && p.translate.iter().all(|v| v.is_finite())) {
            return Err(SceneError::Invalid { file, what: format!("part {k}: scale {scale} / translate {:?}: expected a positive scale and finite offsets", p.translate) });
        }
        let transform = Mat4::from_translation(Vec3::from(p.translate)) * Mat4::from_scale(Vec3::splat(scale));
        let options = LoadOptions {
            roles: scene.roles.clone(),
            default_role: p.role,
            default_albedo: p.albedo,
            transform: Some(transform),
        };
        let mesh = match (&p.file, &p.generate) {
            (Some(f), None) => {
                let sub = dir.join(f);
                super::load_with(&sub, &options)?
            }
            (None, Some(g)) if g == "tiers" => {
                let mut o = TierOptions::default();
                if let Some(s) = p.segments { o.segments = s; }
                if let Some(t) = p.tiers { o.tiers = t; }
                let mut m = stepped_tiers(&o).map_err(|what| SceneError::Invalid { file: file.clone(), what })?;
                for part in &mut m.parts {
                    part.role = options.role_for(&[&part.name], None);
                    if let Some(a) = p.albedo { part.albedo = a; }
                }
                for q in &mut m.positions { *q = transform.transform_point3(*q); }
                m
            }
            _ => {
                return Err(SceneError::Invalid { file, what: format!("part {k}: expected exactly one of file = \"…\" or generate = \"tiers\"") });
            }
        };
        append(&mut out, mesh);
    }
    out.finish(&file)?;
    Ok(out)
}

/// Appends `m` to `out` (parts renumbered).
pub fn append(out: &mut Mesh, m: Mesh) {
    let base = out.positions.len() as u32;
    let part_base = out.parts.len() as u32;
    let uv_ok = (out.positions.is_empty() || out.uvs.is_some()) && m.uvs.is_some();
    if uv_ok {
        out.uvs.get_or_insert_with(Vec::new).extend(m.uvs.unwrap());
    } else {
        out.uvs = None;
    }
    out.positions.extend(m.positions);
    out.normals.extend(m.normals);
    out.vertex_part.extend(m.vertex_part.into_iter().map(|p| p + part_base));
    out.parts.extend(m.parts);
    out.triangles.extend(m.triangles.into_iter().map(|t| t.map(|i| i + base)));
}
