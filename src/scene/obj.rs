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
        message: explain(path, &e),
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

/// tobj's errors name neither the line nor the cause: the OS error for a file that cannot be
/// read, else the first malformed statement found by a scan of the text (`line N: …`), else
/// tobj's own words.
fn explain(path: &Path, error: &tobj::LoadError) -> String {
    let text = match std::fs::read(path) {
        Ok(bytes) => String::from_utf8_lossy(&bytes).into_owned(),
        Err(e) => return format!("cannot read: {e}"),
    };
    match first_malformed_line(&text) {
        Some((line, statement, what)) => format!("line {line}: `{statement}`: {what}"),
        None => format!("{error} (tobj)"),
    }
}

/// The first statement tobj refuses, as (1-based line, the statement, what is wrong): a
/// `v`/`vn`/`vt` without its numbers, a face index that does not parse, is 0 or points past
/// the vertices (texture coordinates, normals) the file has.
fn first_malformed_line(text: &str) -> Option<(usize, String, String)> {
    let count = |tag: &str| {
        text.lines()
            .filter(|l| l.split_whitespace().next() == Some(tag))
            .count()
    };
    let totals = [count("v"), count("vt"), count("vn")];
    let mut seen = [0usize; 3];
    let names = ["vertex", "texture coordinate", "normal"];
    let plurals = ["vertices", "texture coordinates", "normals"];
    for (k, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let tag = words.next();
        let numbers = |words: std::str::SplitWhitespace, n: usize| {
            let got: Vec<&str> = words.take(n).collect();
            got.len() == n && got.iter().all(|w| w.parse::<f32>().is_ok())
        };
        let bad = |what: String| Some((k + 1, line.trim().to_string(), what));
        match tag {
            Some("v") => {
                if !numbers(words, 3) {
                    return bad("a vertex needs three numbers: v x y z".into());
                }
                seen[0] += 1;
            }
            Some("vt") => {
                if !numbers(words, 2) {
                    return bad("a texture coordinate needs two numbers: vt u v".into());
                }
                seen[1] += 1;
            }
            Some("vn") => {
                if !numbers(words, 3) {
                    return bad("a normal needs three numbers: vn x y z".into());
                }
                seen[2] += 1;
            }
            Some("f") => {
                for corner in words {
                    for (slot, index) in corner.split('/').enumerate() {
                        if index.is_empty() {
                            continue;
                        }
                        if slot > 2 {
                            return bad(format!(
                                "`{corner}` has more than three indices (v/vt/vn)"
                            ));
                        }
                        let Ok(i) = index.parse::<i64>() else {
                            return bad(format!(
                                "`{index}` in `{corner}` is not a {} index",
                                names[slot]
                            ));
                        };
                        let ok = if i > 0 {
                            i as usize <= totals[slot]
                        } else {
                            i < 0 && i.unsigned_abs() as usize <= seen[slot]
                        };
                        if !ok {
                            return bad(format!(
                                "{} index {i} is out of range (the file has {} {}; indices count from 1, negative ones back from the last)",
                                names[slot],
                                totals[slot],
                                if totals[slot] == 1 {
                                    names[slot]
                                } else {
                                    plurals[slot]
                                }
                            ));
                        }
                    }
                }
            }
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::first_malformed_line;

    #[test]
    fn the_scan_finds_the_malformed_line() {
        let ok = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf -1 -2 -3\n";
        assert_eq!(first_malformed_line(ok), None);
        let (line, _, what) = first_malformed_line("v 0 0 0\nv 1 x 0\n").unwrap();
        assert_eq!(line, 2, "{what}");
        let (line, statement, what) =
            first_malformed_line("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n").unwrap();
        assert_eq!((line, statement.as_str()), (4, "f 1 2 9"));
        assert!(
            what.contains("index 9") && what.contains("3 vertices"),
            "{what}"
        );
        let (line, _, _) = first_malformed_line("v 0 0 0\nf 0 1 1\n").unwrap();
        assert_eq!(line, 2);
        let (line, _, _) = first_malformed_line("v 0 0 0\nf 1/a 1 1\n").unwrap();
        assert_eq!(line, 2);
    }
}
