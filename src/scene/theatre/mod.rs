//! The parametric Roman theatre (Aspendos and its restoration hypotheses): a preset of sourced
//! dimensions ([`params`]), the present-state parts ([`parts`]), the parts each hypothesis adds
//! ([`hypotheses`]), turned to the theatre's axis azimuth. Produces a [`Mesh`] with a role and
//! albedo per part; knows nothing of rays or lightmaps.

pub mod cavea;
pub mod frons;
pub mod gallery;
pub mod hypotheses;
pub mod lod;
pub mod materials;
pub mod params;
pub mod parts;
pub mod rigging;
pub mod rings;
pub mod roof;
pub mod shapes;
pub mod stage_building;
pub mod stairs;
pub mod uv;
pub mod vomitoria;

use glam::{Quat, Vec3};

pub use lod::Lod;
pub use params::{ASPENDOS_TOML, Hypothesis, TheatreParams, TheatrePreset};

use crate::scene::{Mesh, SceneError};

/// The rotation from the theatre's local frame (axis along +X) to the world frame, for an axis
/// azimuth clockwise from north: local +X goes to (sin A, 0, −cos A).
pub fn axis_rotation(axis_azimuth_deg: f32) -> Quat {
    Quat::from_rotation_y((90.0 - axis_azimuth_deg).to_radians())
}

/// Builds the theatre of `preset` under hypothesis `hypothesis` (None: present state), at the
/// preset's level of detail.
pub fn build(preset: &TheatrePreset, hypothesis: Option<&str>) -> Result<Mesh, SceneError> {
    let file = format!("scene preset '{}'", preset.name);
    preset.theatre.check().map_err(|what| SceneError::Invalid {
        file: file.clone(),
        what,
    })?;
    let t = &preset.theatre.at_lod();
    let mut m = Mesh::default();
    parts::present_state(&mut m, t);
    if let Some(name) = hypothesis {
        let h = preset
            .hypothesis(name)
            .map_err(|what| SceneError::Invalid {
                file: file.clone(),
                what,
            })?;
        hypotheses::add_parts(&mut m, t, h);
    }
    // Texture coordinates in the local frame (the cavea's curves about its origin), then the
    // stone of each named part.
    uv::assign(&mut m);
    t.stone.apply(&mut m).map_err(|what| SceneError::Invalid {
        file: file.clone(),
        what,
    })?;
    let q = axis_rotation(t.axis_azimuth_deg);
    for p in &mut m.positions {
        *p = q * *p;
    }
    for n in &mut m.normals {
        *n = (q * *n).normalize_or(Vec3::Y);
    }
    m.finish(&file)?;
    Ok(m)
}

/// The bundled `aspendos` preset.
pub fn aspendos() -> TheatrePreset {
    TheatrePreset::parse(ASPENDOS_TOML).expect("the bundled aspendos preset parses")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn part_vertices<'a>(m: &'a Mesh, name: &str) -> impl Iterator<Item = Vec3> + 'a {
        let k = m
            .parts
            .iter()
            .position(|p| p.name == name)
            .unwrap_or_else(|| panic!("no part {name}")) as u32;
        m.positions
            .iter()
            .zip(&m.vertex_part)
            .filter(move |(_, p)| **p == k)
            .map(|(v, _)| *v)
    }

    #[test]
    fn dimensions_as_built_match_the_preset() {
        let preset = aspendos();
        let t = &preset.theatre;
        let m = build(&preset, None).unwrap();
        let r = part_vertices(&m, "cavea_outer_wall")
            .map(|p| Vec3::new(p.x, 0.0, p.z).length())
            .fold(0.0f32, f32::max);
        assert!((2.0 * r - 95.5).abs() < 0.01, "cavea diameter {}", 2.0 * r);
        // Rows: distinct heights of the up-facing seat faces.
        let k = m.parts.iter().position(|p| p.name == "seats").unwrap() as u32;
        let mut heights: Vec<i32> = (0..m.positions.len())
            .filter(|&v| m.vertex_part[v] == k && m.normals[v].y > 0.99)
            .map(|v| (m.positions[v].y * 1000.0).round() as i32)
            .collect();
        heights.sort();
        heights.dedup();
        assert_eq!(heights.len(), t.rows_lower + t.rows_upper);
        assert_eq!(heights.len(), 41);
        // Stage building: 100 m along the scene, 23 m high, depth as preset (axis 90°: along z).
        let (lo, hi) = part_vertices(&m, "stage_building").fold(
            (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
            |(a, b), p| (a.min(p), b.max(p)),
        );
        assert!(
            ((hi.z - lo.z) - 100.0).abs() < 0.01
                && (hi.y - 23.0).abs() < 0.01
                && ((hi.x - lo.x) - 10.0).abs() < 0.01,
            "{lo} {hi}"
        );
        let (plo, phi) = part_vertices(&m, "pulpitum").fold(
            (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
            |(a, b), p| (a.min(p), b.max(p)),
        );
        assert!(
            ((phi.z - plo.z) - 62.4).abs() < 0.01
                && ((phi.x - plo.x) - 4.1).abs() < 0.01
                && (phi.y - 1.6).abs() < 0.01
        );
        let orchestra = part_vertices(&m, "orchestra")
            .filter(|p| p.x <= 0.0)
            .map(|p| p.length())
            .fold(0.0f32, f32::max);
        assert!((orchestra - 12.5).abs() < 0.01);
    }

    #[test]
    fn hypotheses_add_only_their_parts() {
        let preset = aspendos();
        let base = build(&preset, None).unwrap();
        let names = |m: &Mesh| m.parts.iter().map(|p| p.name.clone()).collect::<Vec<_>>();
        let present = build(&preset, Some("present-state")).unwrap();
        assert_eq!(names(&present), names(&base));
        assert_eq!(present.triangles.len(), base.triangles.len());
        for (h, added) in [
            ("velum-izenour", vec!["masts", "velum_cavea", "velum_ropes"]),
            (
                "velum-debernardi",
                vec![
                    "masts",
                    "stage_masts",
                    "velum_cavea",
                    "velum_ropes",
                    "velum_stage",
                ],
            ),
            (
                "roof-lanckoronski",
                vec![
                    "stage_roof",
                    "arcade_connection",
                    "paraskenia_roofs",
                    "paraskenia_gables",
                ],
            ),
        ] {
            let m = build(&preset, Some(h)).unwrap();
            let n = names(&m);
            assert_eq!(&n[..base.parts.len()], &names(&base)[..], "{h}");
            assert_eq!(&n[base.parts.len()..], &added[..], "{h}");
            // The present-state geometry is untouched.
            assert_eq!(&m.positions[..base.positions.len()], &base.positions[..]);
            assert!(!preset.hypothesis[h].description.is_empty());
        }
        assert!(
            build(&preset, Some("no-such"))
                .unwrap_err()
                .to_string()
                .contains("velum-izenour")
        );
    }

    #[test]
    fn every_hypothesis_at_every_level_stays_within_the_triangle_budget() {
        // The full theatre within about 300,000 triangles (issue 22's level of detail), and a
        // preview within it too. Counts printed for BENCHMARKS.md (`-- --nocapture`).
        // Every hypothesis the preset names (the present state among them: `None` builds it).
        let names: Vec<Option<String>> = aspendos().hypothesis.keys().cloned().map(Some).collect();
        assert!(names.len() >= 4 && names.contains(&Some("present-state".into())));
        for lod in [Lod::Full, Lod::Preview] {
            let mut preset = aspendos();
            preset.theatre.lod = lod;
            for h in &names {
                let m = build(&preset, h.as_deref()).unwrap();
                let cavea = m
                    .triangles
                    .iter()
                    .filter(|tri| {
                        let p = m.vertex_part[tri[0] as usize] as usize;
                        cavea::PART_NAMES.contains(&m.parts[p].name.as_str())
                    })
                    .count();
                eprintln!(
                    "{} {}: {} triangles ({cavea} of the cavea), {} vertices",
                    lod.name(),
                    h.as_deref().unwrap_or("present-state"),
                    m.triangles.len(),
                    m.positions.len()
                );
                assert!(
                    m.triangles.len() <= 300_000,
                    "{lod:?} {h:?}: {}",
                    m.triangles.len()
                );
            }
        }
    }

    #[test]
    fn axis_rotation_moves_the_stage_to_the_right_side() {
        let mut preset = aspendos();
        for (az, expect) in [
            (90.0f32, Vec3::X),
            (180.0, Vec3::Z),
            (0.0, -Vec3::Z),
            (270.0, -Vec3::X),
        ] {
            preset.theatre.axis_azimuth_deg = az;
            let m = build(&preset, None).unwrap();
            let (sum, n) = part_vertices(&m, "stage_building")
                .fold((Vec3::ZERO, 0), |(s, n), p| (s + p, n + 1));
            let c = Vec3::new(sum.x, 0.0, sum.z) / n as f32;
            assert!(
                c.normalize().dot(expect) > 0.999,
                "azimuth {az}: stage centre {c}"
            );
            // The cavea lies on the opposite side.
            let (cs, cn) =
                part_vertices(&m, "seats").fold((Vec3::ZERO, 0), |(s, n), p| (s + p, n + 1));
            assert!((cs / cn as f32).dot(expect) < -5.0);
        }
    }

    #[test]
    fn no_hypothesis_has_coplanar_overlapping_faces() {
        // Two faces in one plane sharing area z-fight when drawn two-sided and tie when traced
        // (a pier's foot on the gallery floor, the pulpitum's back against the scaenae frons).
        let mut names: Vec<(Lod, Option<String>)> = Vec::new();
        for lod in [Lod::Full, Lod::Preview] {
            names.push((lod, None));
            names.extend(aspendos().hypothesis.keys().map(|k| (lod, Some(k.clone()))));
        }
        for (lod, h) in names {
            let mut preset = aspendos();
            preset.theatre.lod = lod;
            let m = build(&preset, h.as_deref()).unwrap();
            let found = crate::scene::coplanar::coplanar_overlaps(&m, 1e-4);
            let part = |t: u32| {
                let v = m.triangles[t as usize][0] as usize;
                m.parts[m.vertex_part[v] as usize].name.clone()
            };
            let report: Vec<String> = found
                .iter()
                .take(8)
                .map(|o| {
                    format!(
                        "{} / {} at {:.2} ({:.3} m²)",
                        part(o.a),
                        part(o.b),
                        crate::scene::coplanar::centroid(&m, o.a),
                        o.area_m2
                    )
                })
                .collect();
            assert!(
                found.is_empty(),
                "{lod:?} {h:?}: {} coplanar overlapping pairs, e.g. {report:#?}",
                found.len()
            );
        }
    }

    #[test]
    fn preview_has_markedly_fewer_triangles_and_every_part() {
        let full = aspendos();
        let mut preview = aspendos();
        preview.theatre.lod = Lod::Preview;
        let names = |m: &Mesh| m.parts.iter().map(|p| p.name.clone()).collect::<Vec<_>>();
        let count_of = |m: &Mesh| {
            let mut count = vec![0usize; m.parts.len()];
            for t in &m.triangles {
                count[m.vertex_part[t[0] as usize] as usize] += 1;
            }
            count
        };
        for h in [None, Some("velum-debernardi"), Some("roof-lanckoronski")] {
            let (f, p) = (build(&full, h).unwrap(), build(&preview, h).unwrap());
            assert_eq!(names(&f), names(&p), "{h:?}");
            // Every part has triangles at both levels.
            for m in [&f, &p] {
                let mut count = vec![0usize; m.parts.len()];
                for t in &m.triangles {
                    count[m.vertex_part[t[0] as usize] as usize] += 1;
                }
                assert!(count.iter().all(|&c| c > 0), "{h:?}: {count:?}");
            }
            let ratio = p.triangles.len() as f64 / f.triangles.len() as f64;
            eprintln!(
                "{h:?}: full {} triangles, preview {} ({ratio:.2})",
                f.triangles.len(),
                p.triangles.len()
            );
            // Counts the preset fixes (the façade's openings, the 76 consoles, the stairways'
            // channels in every ring) do not scale: a preview is about 0.6 of the full theatre.
            assert!(
                ratio < 0.65,
                "{h:?}: preview / full = {ratio:.2}: {:?} {:?}",
                names(&f).iter().zip(count_of(&f)).collect::<Vec<_>>(),
                count_of(&p)
            );
        }
        // The preset's `lod` key and `--lod` both reach the build.
        let text = ASPENDOS_TOML.replace("lod = \"full\"", "lod = \"preview\"");
        let from_key = TheatrePreset::parse(&text).unwrap();
        assert_eq!(from_key.theatre.lod, Lod::Preview);
        let m = crate::scene::preset::load_scene_at("aspendos", None, Some(Lod::Preview)).unwrap();
        assert_eq!(
            m.triangles.len(),
            build(&preview, None).unwrap().triangles.len()
        );
        let e = crate::scene::preset::load_scene_at("no-such.glb", None, Some(Lod::Preview));
        assert!(e.is_err());
    }

    #[test]
    fn stone_goes_to_the_named_parts_and_its_coordinates_do_not_tear() {
        let preset = aspendos();
        let stone = &preset.theatre.stone;
        // Every part the preset names exists in some hypothesis (no typo leaves one plain).
        let mut built = std::collections::BTreeSet::new();
        for h in preset.hypothesis.keys() {
            let m = build(&preset, Some(h)).unwrap();
            built.extend(m.parts.iter().map(|p| p.name.clone()));
        }
        for name in stone.parts.keys() {
            assert!(
                built.contains(name),
                "[theatre.stone] parts.{name}: no such part"
            );
        }
        let m = build(&preset, None).unwrap();
        let kind_of = |name: &str| {
            let k = m.parts.iter().position(|p| p.name == name).unwrap() as u32;
            m.stone.get(&k).map(|s| s.kind)
        };
        use crate::scene::stone::StoneKind;
        assert_eq!(kind_of("cavea_outer_wall"), Some(StoneKind::Conglomerate));
        assert_eq!(kind_of("seats"), Some(StoneKind::MarbleGrey));
        assert_eq!(kind_of("orchestra"), Some(StoneKind::Paving));
        assert_eq!(kind_of("pulpitum"), Some(StoneKind::MarbleWhite));
        assert_eq!(kind_of("ground"), None);
        // Texture coordinates: a vertex of a textured part at the same position as another
        // of the same part and facing the same way (two facets of a curved wall, two cells of
        // a floor) has the same UV, so the stone continues across the edge between them.
        let uvs = m.uvs.as_ref().expect("the theatre has texture coordinates");
        let mut seen: std::collections::HashMap<(u32, [i32; 3], [i32; 3]), [f32; 2]> =
            Default::default();
        let (mut shared, mut torn) = (0, Vec::new());
        for v in 0..m.positions.len() {
            let part = m.vertex_part[v];
            if !m.stone.contains_key(&part) {
                continue;
            }
            let q = |x: Vec3, s: f32| (x * s).round().as_ivec3().to_array();
            // Facets of the 144-gon differ by 1.25°: a normal rounded to 0.1 rad joins them.
            let key = (part, q(m.positions[v], 1e3), q(m.normals[v], 10.0));
            if let Some(uv) = seen.insert(key, uvs[v]) {
                shared += 1;
                if (uv[0] - uvs[v][0]).abs() > 2e-3 || (uv[1] - uvs[v][1]).abs() > 2e-3 {
                    torn.push((
                        m.parts[part as usize].name.clone(),
                        m.positions[v],
                        uv,
                        uvs[v],
                    ));
                }
            }
        }
        assert!(shared > 10_000, "{shared}");
        assert!(
            torn.len() * 200 < shared,
            "{} of {shared} torn: {:?}",
            torn.len(),
            &torn[..torn.len().min(6)]
        );
        // A bad range for a part's albedo is refused with the part named.
        let mut bad = aspendos();
        bad.theatre
            .stone
            .ranges
            .insert(StoneKind::Paving, [0.5, 0.6]);
        let e = build(&bad, None).unwrap_err().to_string();
        assert!(e.contains("parts.orchestra") && e.contains("range"), "{e}");
    }

    #[test]
    fn impossible_dimensions_are_refused() {
        let mut preset = aspendos();
        preset.theatre.rows_upper = 40;
        assert!(
            build(&preset, None)
                .unwrap_err()
                .to_string()
                .contains("gallery")
        );
        assert!(TheatrePreset::parse("name = 1").is_err());
    }
}

/// Test support: the first triangle a ray meets (brute force, Möller–Trumbore), independent of
/// the crate's accelerators.
#[cfg(test)]
pub(crate) mod probe {
    use glam::Vec3;

    use crate::scene::Mesh;

    /// Every hit of the ray `o + t d` (t > 0) with the mesh: (t, part name), nearest first.
    pub fn hits(m: &Mesh, o: Vec3, d: Vec3) -> Vec<(f32, String)> {
        let mut out = Vec::new();
        for tri in &m.triangles {
            let [a, b, c] = tri.map(|v| m.positions[v as usize]);
            let (e1, e2) = (b - a, c - a);
            let p = d.cross(e2);
            let det = e1.dot(p);
            if det.abs() < 1e-12 {
                continue;
            }
            let s = o - a;
            let u = s.dot(p) / det;
            let q = s.cross(e1);
            let v = d.dot(q) / det;
            let t = e2.dot(q) / det;
            if (0.0..=1.0).contains(&u) && v >= 0.0 && u + v <= 1.0 && t > 1e-5 {
                let part = m.vertex_part[tri[0] as usize] as usize;
                out.push((t, m.parts[part].name.clone()));
            }
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        out
    }

    /// The nearest hit.
    pub fn first(m: &Mesh, o: Vec3, d: Vec3) -> Option<(f32, String)> {
        hits(m, o, d).into_iter().next()
    }
}
