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
use std::path::{Path, PathBuf};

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

/// Deepest nesting of scene TOMLs naming scene TOMLs (a.toml → b.toml → …).
pub const MAX_INCLUDE_DEPTH: usize = 16;

/// Loads a scene TOML.
pub fn load(path: &Path) -> Result<Mesh, SceneError> {
    load_nested(path, &mut Vec::new())
}

/// The chain of TOMLs being loaded, as `a.toml → b.toml → …`.
fn chain_text(chain: &[PathBuf], last: &Path) -> String {
    chain
        .iter()
        .map(|p| p.display().to_string())
        .chain([last.display().to_string()])
        .collect::<Vec<_>>()
        .join(" → ")
}

/// Loads a scene TOML that `chain` (the canonical paths of the TOMLs including it, outermost
/// first) is loading: an include cycle or nesting deeper than [`MAX_INCLUDE_DEPTH`] is an
/// error naming the chain, not a stack overflow.
fn load_nested(path: &Path, chain: &mut Vec<PathBuf>) -> Result<Mesh, SceneError> {
    let file = path.display().to_string();
    let canonical = std::fs::canonicalize(path).map_err(|e| SceneError::Read {
        file: file.clone(),
        message: e.to_string(),
    })?;
    if chain.contains(&canonical) {
        return Err(SceneError::Invalid {
            file: file.clone(),
            what: format!(
                "scene files include each other in a cycle ({}): expected each TOML to be loaded once per chain",
                chain_text(chain, &canonical)
            ),
        });
    }
    if chain.len() >= MAX_INCLUDE_DEPTH {
        return Err(SceneError::Invalid {
            file: file.clone(),
            what: format!(
                "scene files nested {} deep ({}): expected at most {MAX_INCLUDE_DEPTH}",
                chain.len() + 1,
                chain_text(chain, &canonical)
            ),
        });
    }
    chain.push(canonical);
    let result = load_one(path, chain);
    chain.pop();
    result
}

fn load_one(path: &Path, chain: &mut Vec<PathBuf>) -> Result<Mesh, SceneError> {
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
        return Err(SceneError::Invalid {
            file,
            what: "no [[part]] entries: expected at least one".into(),
        });
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut out = Mesh::default();
    for (k, p) in scene.part.iter().enumerate() {
        let scale = p.scale.unwrap_or(1.0);
        if !(scale.is_finite() && scale > 0.0 && p.translate.iter().all(|v| v.is_finite())) {
            return Err(SceneError::Invalid {
                file,
                what: format!(
                    "part {k}: scale {scale} / translate {:?}: expected a positive scale and finite offsets",
                    p.translate
                ),
            });
        }
        if let Some(a) = p.albedo
            && !a.iter().all(|c| (0.0..=1.0).contains(c))
        {
            return Err(SceneError::Invalid {
                file,
                what: format!("part {k}: albedo {a:?}: expected [0, 1] per channel"),
            });
        }
        let transform =
            Mat4::from_translation(Vec3::from(p.translate)) * Mat4::from_scale(Vec3::splat(scale));
        let options = LoadOptions {
            roles: scene.roles.clone(),
            default_role: p.role,
            default_albedo: p.albedo,
            transform: Some(transform),
        };
        let mesh = match (&p.file, &p.generate) {
            (Some(f), None) => {
                let sub = dir.join(f);
                let is_toml = sub
                    .extension()
                    .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
                if is_toml {
                    load_nested(&sub, chain)?
                } else {
                    super::load_with(&sub, &options)?
                }
            }
            (None, Some(g)) if g == "tiers" => {
                let mut o = TierOptions::default();
                if let Some(s) = p.segments {
                    o.segments = s;
                }
                if let Some(t) = p.tiers {
                    o.tiers = t;
                }
                o.check_size().map_err(|what| SceneError::Invalid {
                    file: file.clone(),
                    what: format!("part {k}: {what}"),
                })?;
                let mut m = stepped_tiers(&o).map_err(|what| SceneError::Invalid {
                    file: file.clone(),
                    what,
                })?;
                for part in &mut m.parts {
                    part.role = options.role_for(&[&part.name], None);
                    if let Some(a) = p.albedo {
                        part.albedo = a;
                    }
                }
                for q in &mut m.positions {
                    *q = transform.transform_point3(*q);
                }
                m
            }
            _ => {
                return Err(SceneError::Invalid {
                    file,
                    what: format!(
                        "part {k}: expected exactly one of file = \"…\" or generate = \"tiers\""
                    ),
                });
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
    out.vertex_part
        .extend(m.vertex_part.into_iter().map(|p| p + part_base));
    out.parts.extend(m.parts);
    out.triangles
        .extend(m.triangles.into_iter().map(|t| t.map(|i| i + base)));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn include_cycles_and_deep_nesting_are_errors_naming_the_chain() {
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str, file: &str| {
            std::fs::write(
                dir.path().join(name),
                format!("[[part]]\nfile = \"{file}\"\n"),
            )
            .unwrap();
        };
        write("a.toml", "b.toml");
        write("b.toml", "a.toml");
        let e = load(&dir.path().join("a.toml")).unwrap_err().to_string();
        assert!(
            e.contains("cycle") && e.contains("a.toml → ") && e.contains("b.toml"),
            "{e}"
        );
        for k in 0..=MAX_INCLUDE_DEPTH {
            write(&format!("d{k}.toml"), &format!("d{}.toml", k + 1));
        }
        let e = load(&dir.path().join("d0.toml")).unwrap_err().to_string();
        assert!(e.contains("nested") && e.contains("at most 16"), "{e}");
    }
}
