//! Wavefront OBJ through `tobj` (triangulated, one index per vertex): each object/group is a
//! part named as in the file, its role from the load options or its name
//! ([`super::role_from_name`]); the MTL diffuse colour (Kd) is the albedo when present.

use std::path::Path;

use glam::Vec3;

use super::gltf::LoadOptions;
use super::{Mesh, Part, SceneError};

/// Loads an OBJ file.
pub fn load(path: &Path, options: &LoadOptions) -> Result<Mesh, SceneError> {
    let file = path.display().to_string();
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let (models, materials) = tobj::load_obj(path, &opts).map_err(|e| SceneError::Read {
        file: file.clone(),
        message: e.to_string(),
    })?;
    let materials = materials.unwrap_or_default();
    let transform = options.transform.unwrap_or(glam::Mat4::IDENTITY);
    let normal_matrix = glam::Mat3::from_mat4(transform).inverse().transpose();
    let mut mesh = Mesh::default();
    for model in models {
        let m = &model.mesh;
        let positions: Vec<Vec3> = m
            .positions
            .chunks_exact(3)
            .map(|p| transform.transform_point3(Vec3::new(p[0], p[1], p[2])))
            .collect();
        let normals = (m.normals.len() == m.positions.len() && !m.normals.is_empty()).then(|| {
            m.normals
                .chunks_exact(3)
                .map(|n| (normal_matrix * Vec3::new(n[0], n[1], n[2])).normalize_or_zero())
                .collect()
        });
        let uvs = (m.texcoords.len() / 2 == positions.len() && !m.texcoords.is_empty())
            .then(|| m.texcoords.chunks_exact(2).map(|t| [t[0], t[1]]).collect());
        let triangles = m
            .indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        let albedo = m
            .material_id
            .and_then(|i| materials.get(i))
            .and_then(|mat| mat.diffuse)
            .or(options.default_albedo)
            .unwrap_or([0.5; 3]);
        let role = options.role_for(&[&model.name], None);
        mesh.push_part(
            &file,
            Part {
                name: model.name.clone(),
                role,
                albedo,
            },
            positions,
            normals,
            uvs,
            triangles,
        )?;
    }
    mesh.finish(&file)?;
    Ok(mesh)
}
