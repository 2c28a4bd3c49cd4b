//! The cavea in the theatre's local frame (`parts`): the rows of seats in two tiers, each seat a
//! tread, its front lip and the undercut riser below the lip; the stairways cut into the rows
//! ([`super::stairs`]); the diazoma's walkway and its podium wall; the vomitoria from the
//! mid-height corridor ([`super::vomitoria`]); the row ends at the horns. Where the stairways
//! and vomitoria stand ([`Layout`]) and the sizes the preset does not give are its
//! `[theatre.cavea]` ([`CaveaParams`]); the faces follow [`super::rings`], so they meet
//! without cracks. Fine detail is counted (`steps_per_row`, `profile_faces`,
//! `corridor_vault_pieces`, with the theatre's `segments`), so a level of detail can scale it.

use glam::Vec3;
use serde::Deserialize;

use super::params::TheatreParams;
use super::parts::{ordered, parodos_rect};
use super::rings::{self, Channel, band, inward, ring, wall};
use super::shapes::{part, quad, x_rect_minus};
use crate::scene::{Mesh, Role};

/// Sizes and counts of the cavea's detail (metres). Sources and estimates beside them in the
/// preset's `[theatre.cavea]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct CaveaParams {
    pub stair_width_lower_m: f32,
    pub stair_width_upper_m: f32,
    /// Steps a stairway takes per row of seats (2: each half the row's rise and tread).
    pub steps_per_row: usize,
    /// Faces of a seat's profile: 3 (lip front, undercut riser, tread) or 2 (riser, tread).
    pub profile_faces: usize,
    /// How far a seat's front lip overhangs the riser's foot.
    pub seat_lip_m: f32,
    /// Height of the lip's front face.
    pub seat_lip_height_m: f32,
    /// Run of the steps that climb the podium wall from the walkway (they stand on it).
    pub diazoma_step_run_m: f32,
    /// Vomitoria from the corridor onto the diazoma, in the middles of upper cunei.
    pub vomitoria: usize,
    pub vomitorium_width_m: f32,
    /// Rows of the upper tier a vomitorium cuts through (the next row is its lintel).
    pub vomitorium_rows: usize,
    /// The corridor's inner wall behind the podium wall's face.
    pub corridor_offset_m: f32,
    pub corridor_width_m: f32,
    /// Height of its vault's spring over the walkway.
    pub corridor_spring_m: f32,
    /// Pieces of the vault's half circle.
    pub corridor_vault_pieces: usize,
    /// Thickness of the corridor's end walls at the horns.
    pub corridor_end_m: f32,
}

impl Default for CaveaParams {
    fn default() -> Self {
        CaveaParams {
            stair_width_lower_m: 0.9,
            stair_width_upper_m: 0.7,
            steps_per_row: 2,
            profile_faces: 3,
            seat_lip_m: 0.06,
            seat_lip_height_m: 0.1,
            diazoma_step_run_m: 0.25,
            vomitoria: 10,
            vomitorium_width_m: 1.5,
            vomitorium_rows: 3,
            corridor_offset_m: 7.0,
            corridor_width_m: 3.0,
            corridor_spring_m: 2.4,
            corridor_vault_pieces: 6,
            corridor_end_m: 0.5,
        }
    }
}

/// One row of seats: its front (the lip's face) radius, base and top heights.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// Radius of the front face.
    pub r: f32,
    /// Height of its foot (the tread below, the orchestra, the podium wall's top).
    pub y0: f32,
    /// Height of its tread.
    pub y1: f32,
    /// Radius where its tread ends (under the next row's lip, or the walkway's or gallery's edge).
    pub r_out: f32,
    /// In the upper tier.
    pub upper: bool,
    /// First of its tier.
    pub first: bool,
    /// Last of its tier.
    pub last: bool,
}

/// Where everything of the cavea stands.
#[derive(Debug, Clone)]
pub struct Layout {
    /// The rows, bottom to top.
    pub rows: Vec<Row>,
    /// The lower tier's stairways.
    pub lower: Vec<Channel>,
    /// The upper tier's channels in `phi` order: its stairways and the vomitoria.
    pub upper: Vec<Channel>,
    /// Which of `upper` are vomitoria.
    pub is_vomitorium: Vec<bool>,
    /// The lip's overhang (0 for a two-face profile) and the lip face's height.
    pub lip_m: f32,
    /// See `lip_m`.
    pub lip_height_m: f32,
    /// Inner and outer radius of the walkway (its outer edge is the podium wall's face).
    pub walk_r: (f32, f32),
    /// Height of the walkway.
    pub walk_y: f32,
    /// Radius of the corridor's inner and outer walls.
    pub corridor_r: (f32, f32),
}

/// Azimuths (radians, as `parts::arc`) of `n` stairways dividing a tier into `n + 1` equal
/// cunei, none at the horns.
pub fn stair_azimuths(n: usize) -> Vec<f32> {
    (0..n)
        .map(|i| std::f32::consts::PI * ((i + 1) as f32 / (n + 1) as f32 - 0.5))
        .collect()
}

/// Azimuths of `n` vomitoria in the middles of the upper tier's `cunei` cunei, spread as evenly
/// as whole cunei allow and symmetric about the axis.
pub fn vomitorium_azimuths(n: usize, cunei: usize) -> Vec<f32> {
    (0..n)
        .map(|i| {
            let x = (i as f32 + 0.5) * cunei as f32 / n as f32 - 0.5;
            // Round halves away from the axis's middle, so the layout mirrors.
            let mid = 0.5 * (cunei as f32 - 1.0);
            let j = if x < mid {
                (x - 1e-4).round()
            } else {
                (x + 1e-4).round()
            };
            std::f32::consts::PI * ((j + 0.5) / cunei as f32 - 0.5)
        })
        .collect()
}

impl Layout {
    /// The layout of `t`.
    pub fn new(t: &TheatreParams) -> Layout {
        let c = &t.cavea;
        let (lip_m, lip_height_m) = if c.profile_faces >= 3 {
            (c.seat_lip_m, c.seat_lip_height_m)
        } else {
            (0.0, 0.0)
        };
        let mut rows = Vec::with_capacity(t.rows_lower + t.rows_upper);
        let (mut r, mut y) = (t.orchestra_radius_m, 0.0f32);
        let mut walk_r = (0.0, 0.0);
        let mut walk_y = 0.0;
        for k in 0..t.rows_lower + t.rows_upper {
            if k == t.rows_lower {
                walk_r = (r, r + t.diazoma_width_m);
                walk_y = y;
                r += t.diazoma_width_m;
                y += t.diazoma_wall_m;
            }
            let upper = k >= t.rows_lower;
            let last = k + 1 == t.rows_lower || k + 1 == t.rows_lower + t.rows_upper;
            rows.push(Row {
                r,
                y0: y,
                y1: y + t.seat_rise_m,
                r_out: r + t.seat_tread_m + if last { 0.0 } else { lip_m },
                upper,
                first: k == 0 || k == t.rows_lower,
                last,
            });
            r += t.seat_tread_m;
            y += t.seat_rise_m;
        }
        let channel = |w: f32| {
            move |phi: f32| Channel {
                phi,
                half_width_m: 0.5 * w,
            }
        };
        let lower: Vec<Channel> = stair_azimuths(t.stairs_lower)
            .into_iter()
            .map(channel(c.stair_width_lower_m))
            .collect();
        let mut upper: Vec<(Channel, bool)> = stair_azimuths(t.stairs_upper)
            .into_iter()
            .map(|p| (channel(c.stair_width_upper_m)(p), false))
            .chain(
                vomitorium_azimuths(c.vomitoria, t.stairs_upper + 1)
                    .into_iter()
                    .map(|p| (channel(c.vomitorium_width_m)(p), true)),
            )
            .collect();
        upper.sort_by(|a, b| a.0.phi.total_cmp(&b.0.phi));
        let wall_r = walk_r.1;
        Layout {
            rows,
            lower,
            is_vomitorium: upper.iter().map(|u| u.1).collect(),
            upper: upper.into_iter().map(|u| u.0).collect(),
            lip_m,
            lip_height_m,
            walk_r,
            walk_y,
            corridor_r: (
                wall_r + c.corridor_offset_m,
                wall_r + c.corridor_offset_m + c.corridor_width_m,
            ),
        }
    }

    /// The channels of a row's tier.
    pub fn channels(&self, row: &Row) -> &[Channel] {
        if row.upper { &self.upper } else { &self.lower }
    }

    /// Index of the first upper row.
    pub fn first_upper(&self) -> usize {
        self.rows
            .iter()
            .position(|r| r.upper)
            .unwrap_or(self.rows.len())
    }

    /// Whether channel `c` of row `k`'s tier removes that row's seat (a stairway always, a
    /// vomitorium in the rows it cuts through).
    pub fn cuts(&self, t: &TheatreParams, k: usize, c: usize) -> bool {
        let row = &self.rows[k];
        if !row.upper {
            return true;
        }
        !self.is_vomitorium[c] || k < self.first_upper() + t.cavea.vomitorium_rows
    }

    /// Radius of the first run of stair steps in a row (the riser's foot behind the lip), and
    /// the run of one step.
    pub fn steps(&self, t: &TheatreParams, row: &Row) -> (f32, f32) {
        let n = t.cavea.steps_per_row.max(1);
        (row.r + self.lip_m, t.seat_tread_m / n as f32)
    }
}

impl CaveaParams {
    /// Refuses sizes the cavea cannot be built from (`t`: the theatre around it).
    pub fn check(&self, t: &TheatreParams) -> Result<(), String> {
        let c = self;
        for (name, v) in [
            ("stair_width_lower_m", c.stair_width_lower_m),
            ("stair_width_upper_m", c.stair_width_upper_m),
            ("seat_lip_height_m", c.seat_lip_height_m),
            ("diazoma_step_run_m", c.diazoma_step_run_m),
            ("vomitorium_width_m", c.vomitorium_width_m),
            ("corridor_offset_m", c.corridor_offset_m),
            ("corridor_width_m", c.corridor_width_m),
            ("corridor_spring_m", c.corridor_spring_m),
            ("corridor_end_m", c.corridor_end_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!(
                    "[theatre.cavea] {name} = {v}: expected a positive number of metres"
                ));
            }
        }
        if !(1..=8).contains(&c.steps_per_row)
            || !(2..=3).contains(&c.profile_faces)
            || !(2..=32).contains(&c.corridor_vault_pieces)
        {
            return Err(format!(
                "[theatre.cavea] steps_per_row = {}, profile_faces = {}, corridor_vault_pieces = {}: expected 1–8, 2 or 3, 2–32",
                c.steps_per_row, c.profile_faces, c.corridor_vault_pieces
            ));
        }
        if !(c.seat_lip_m.is_finite()
            && c.seat_lip_m >= 0.0
            && c.seat_lip_m < 0.25 * t.seat_tread_m / c.steps_per_row as f32
            && c.seat_lip_height_m < 0.5 * t.seat_rise_m)
        {
            return Err(format!(
                "[theatre.cavea] seat_lip_m = {}, seat_lip_height_m = {}: expected an overhang under a quarter of a step's run ({:.3} m) and a lip under half the rise ({:.3} m)",
                c.seat_lip_m,
                c.seat_lip_height_m,
                0.25 * t.seat_tread_m / c.steps_per_row as f32,
                0.5 * t.seat_rise_m
            ));
        }
        if t.stairs_lower > 64 || t.stairs_upper > 128 || c.vomitoria > t.stairs_upper + 1 {
            return Err(format!(
                "stairs_lower = {}, stairs_upper = {}, [theatre.cavea] vomitoria = {}: expected at most 64 and 128 stairways and a vomitorium at most in each upper cuneus ({})",
                t.stairs_lower,
                t.stairs_upper,
                c.vomitoria,
                t.stairs_upper + 1
            ));
        }
        let lay = Layout::new(t);
        // Channels apart from each other and from the horns, at their tier's smallest radius.
        for (tier, chans, r) in [
            ("lower", &lay.lower, t.orchestra_radius_m),
            ("upper", &lay.upper, lay.walk_r.1),
        ] {
            let mut prev = -std::f32::consts::FRAC_PI_2;
            let mut prev_w = 0.0;
            for ch in chans.iter() {
                let gap = (ch.phi - prev) * r - prev_w - ch.half_width_m;
                if ch.half_width_m >= 0.45 * r || gap < 0.3 {
                    return Err(format!(
                        "the {tier} cavea's stairways and vomitoria leave {gap:.2} m between neighbours (or the horn) at r = {r:.2} m: expected ≥ 0.3 m (fewer or narrower stairways)"
                    ));
                }
                prev = ch.phi;
                prev_w = ch.half_width_m;
            }
            if (std::f32::consts::FRAC_PI_2 - prev) * r - prev_w < 0.3 {
                return Err(format!(
                    "the {tier} cavea's last stairway stands within 0.3 m of the horn: expected fewer or narrower stairways"
                ));
            }
        }
        let q = t.seat_rise_m / c.steps_per_row as f32;
        let wall_steps = wall_steps(t);
        if (wall_steps - 1) as f32 * c.diazoma_step_run_m > t.diazoma_width_m - 0.5
            || wall_steps > 64
        {
            return Err(format!(
                "[theatre.cavea] diazoma_step_run_m = {}: the {wall_steps} steps of {q:.2} m up the {} m podium wall would leave under 0.5 m of the {} m walkway",
                c.diazoma_step_run_m, t.diazoma_wall_m, t.diazoma_width_m
            ));
        }
        let k0 = lay.first_upper();
        if c.vomitoria > 0 {
            let v = c.vomitorium_rows;
            if v == 0 || k0 + v + 1 >= lay.rows.len() {
                return Err(format!(
                    "[theatre.cavea] vomitorium_rows = {v}: expected 1 to {} (rows_upper − 2)",
                    t.rows_upper.saturating_sub(2)
                ));
            }
            let (ri, ro) = lay.corridor_r;
            let lintel = lay.rows[k0 + v].y0 - lay.walk_y;
            let spring = c.corridor_spring_m;
            let apex = spring + 0.5 * c.corridor_width_m;
            let over = lay
                .rows
                .iter()
                .filter(|r| r.r <= ri)
                .map(|r| r.y0)
                .fold(f32::MIN, f32::max)
                - lay.walk_y;
            if lay.rows[k0 + v].r + lay.lip_m >= ri
                || lintel > spring
                || apex + 0.3 > over
                || ro > t.rows_end_radius_m() - 1.0
            {
                return Err(format!(
                    "[theatre.cavea] corridor_offset_m = {}, corridor_width_m = {}, corridor_spring_m = {spring}, vomitorium_rows = {v}: expected the corridor (r {ri:.2}–{ro:.2} m) behind the vomitoria's lintel, within the rows (to {:.2} m), its spring over the {lintel:.2} m vomitoria and its vault's apex ({apex:.2} m) ≥ 0.3 m under the seats over it ({over:.2} m)",
                    c.corridor_offset_m,
                    c.corridor_width_m,
                    t.rows_end_radius_m() - 1.0
                ));
            }
            if c.corridor_end_m >= 0.5 * ri {
                return Err(format!(
                    "[theatre.cavea] corridor_end_m = {}: expected under half the corridor's radius",
                    c.corridor_end_m
                ));
            }
        }
        Ok(())
    }

    /// An upper bound of the quads the cavea needs (a triangle counted as a quad).
    pub fn quad_bound(&self, t: &TheatreParams) -> usize {
        let rows = t.rows_lower.saturating_add(t.rows_upper);
        let channels = t
            .stairs_lower
            .min(64)
            .saturating_add(t.stairs_upper.min(128))
            .saturating_add(self.vomitoria.min(129));
        let pieces = t
            .segments
            .saturating_add(4)
            .saturating_add(channels.saturating_mul(2));
        let n = self.steps_per_row.min(8);
        let per_row = pieces.saturating_mul(6).saturating_add(64);
        let stairs = channels.saturating_mul(4 * n + 12);
        let corridor = pieces
            .saturating_mul(self.corridor_vault_pieces.min(32) + 8)
            .saturating_add(256);
        rows.saturating_mul(per_row.saturating_add(stairs))
            .saturating_add(corridor)
            .saturating_add(channels.saturating_mul(64))
    }
}

/// Steps up the podium wall from the walkway, each about a stair step's rise.
pub fn wall_steps(t: &TheatreParams) -> usize {
    let q = t.seat_rise_m / t.cavea.steps_per_row.max(1) as f32;
    ((t.diazoma_wall_m / q) - 1e-3).ceil().clamp(1.0, 1e4) as usize
}

/// The parts the cavea builds (`cavea_landings` only for seats with a lip).
pub const PART_NAMES: [&str; 7] = [
    "seats",
    "stairs",
    "diazoma",
    "cavea_landings",
    "cavea_ends",
    "vomitoria",
    "corridor",
];

/// Thickness of the end wall where it closes a seat's groove at the horns, metres (the row
/// ends are faces in the plane x = 0, the groove's end a face this far inside it).
const END_WALL_M: f32 = 0.005;

fn up(_: Vec3) -> Vec3 {
    Vec3::Y
}

/// Appends the cavea.
pub fn build(m: &mut Mesh, t: &TheatreParams) {
    let lay = Layout::new(t);
    let s = t.segments;
    let seats = part(m, "seats", Role::Receiver, t.seat_albedo);
    let diazoma = part(m, "diazoma", Role::Receiver, t.stone_albedo);
    let ends = part(m, "cavea_ends", Role::Occluder, t.stone_albedo);
    let rr = t.cavea_outer_radius_m;
    let (u, lh) = (lay.lip_m, lay.lip_height_m);
    // The floor strips under the first rows' lips: only a seat with a lip has them (a
    // two-face profile's riser stands on the row's foot), so without one there is no part.
    let landings = (u > 0.0).then(|| part(m, "cavea_landings", Role::Receiver, t.seat_albedo));
    let n = t.cavea.steps_per_row.max(1);
    // The row ends in the plane x = 0, less what the parodos box standing against them covers;
    // with a lip, the groove under it closed just inside by the end wall's inner face.
    let end_wall = |m: &mut Mesh, r0: f32, y0: f32, y1: f32| {
        for side in [-1.0f32, 1.0] {
            x_rect_minus(
                m,
                ends,
                0.0,
                ordered(side * r0, side * rr),
                (y0, y1),
                &[parodos_rect(t, side)],
                Vec3::X,
            );
        }
    };
    for (k, row) in lay.rows.iter().enumerate() {
        let chans = lay.channels(row);
        let cut = |c: usize| lay.cuts(t, k, c);
        let lip_foot = row.y1 - lh;
        let front = ring(row.r, lip_foot, s, chans, 0.0);
        // The lip's face (with no lip, the whole riser).
        let face_from = if u > 0.0 { lip_foot } else { row.y0 };
        wall(m, seats, &front.at(face_from), row.y1, &cut, &inward);
        let foot = ring(row.r + u, row.y0, s, chans, 0.0);
        if u > 0.0 {
            // The undercut riser from the lip's foot back to the riser's foot.
            let rise = lip_foot - row.y0;
            let len = (rise * rise + u * u).sqrt();
            let (nr, ny) = (-rise / len, -u / len);
            band(m, seats, &front, &foot, &cut, &|p| {
                (rings::outward(p) * nr + Vec3::Y * ny).normalize()
            });
            // At the horns the end wall closes the groove: its inner face just inside the
            // plane of the row ends, and the strip of its thickness under the lip.
            for side in [-1.0f32, 1.0] {
                let x = -END_WALL_M;
                let z = |r: f32, x: f32| side * (r * r - x * x).sqrt();
                rings::fan(
                    m,
                    ends,
                    &[
                        Vec3::new(x, lip_foot, z(row.r, x)),
                        Vec3::new(x, row.y0, z(row.r + u, x)),
                        Vec3::new(x, row.y0, z(row.r, x)),
                    ],
                    -Vec3::X,
                );
                quad(
                    m,
                    ends,
                    [
                        Vec3::new(x, row.y0, z(row.r, x)),
                        Vec3::new(0.0, row.y0, z(row.r, 0.0)),
                        Vec3::new(0.0, lip_foot, z(row.r, 0.0)),
                        Vec3::new(x, lip_foot, z(row.r, x)),
                    ],
                    Vec3::new(0.0, 0.0, -side),
                );
            }
        }
        // The tread (the top row's last step's width joined to the gallery floor's edge).
        let tread_in = front.at(row.y1);
        if row.last && row.upper {
            let split = lay.steps(t, row).0 + (n - 1) as f32 * lay.steps(t, row).1;
            let mid = ring(split, row.y1, s, chans, 0.0);
            band(m, seats, &tread_in, &mid, &cut, &up);
            band(
                m,
                seats,
                &mid,
                &ring(row.r_out, row.y1, s, &[], 0.0),
                &rings::none,
                &up,
            );
        } else {
            band(
                m,
                seats,
                &tread_in,
                &ring(row.r_out, row.y1, s, chans, 0.0),
                &cut,
                &up,
            );
        }
        // Under the first row's lip, the floor it stands on: the orchestra's edge (the
        // orchestra's own polygon) or the podium wall's top.
        if let (true, Some(landings)) = (row.first, landings) {
            let inner = if row.upper {
                ring(row.r, row.y0, s, chans, 0.0)
            } else {
                ring(row.r, row.y0, s, &[], 0.0)
            };
            let vom = |c: usize| row.upper && lay.is_vomitorium[c];
            band(m, landings, &inner, &foot, &vom, &up);
        }
        if row.first && row.upper {
            // The walkway from the lower tier's last tread to the podium wall, and the wall.
            let (r0, r1) = lay.walk_r;
            let y = lay.walk_y;
            band(
                m,
                diazoma,
                &ring(r0, y, s, &lay.lower, 0.0),
                &ring(r1, y, s, &lay.upper, 0.0),
                &rings::none,
                &up,
            );
            wall(
                m,
                diazoma,
                &ring(r1, y, s, &lay.upper, 0.0),
                row.y0,
                &rings::all,
                &inward,
            );
            end_wall(m, r1, y, row.y0);
        }
        end_wall(m, row.r, row.y0, row.y1);
    }
    super::stairs::build(m, t, &lay);
    super::vomitoria::build(m, t, &lay);
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;
    use crate::accel::{AccelKind, RayCaster, build as build_accel, triangles_of};
    use crate::scene::theatre::{aspendos, build as build_theatre};

    struct Scene {
        m: Mesh,
        caster: Box<dyn RayCaster>,
    }

    impl Scene {
        fn new(hypothesis: Option<&str>) -> Scene {
            let m = build_theatre(&aspendos(), hypothesis).unwrap();
            let caster = build_accel(
                AccelKind::Bvh,
                triangles_of(&m.positions, &m.triangles).unwrap(),
            )
            .unwrap();
            Scene { m, caster }
        }

        /// First hit: (distance, part name, face normal).
        fn hit(&self, o: Vec3, d: Vec3) -> Option<(f32, &str, Vec3)> {
            let h = self.caster.closest_hit(o, d, 1e4)?;
            let tri = self.m.triangles[h.triangle as usize];
            let [a, b, c] = tri.map(|v| self.m.positions[v as usize]);
            let part = &self.m.parts[self.m.vertex_part[tri[0] as usize] as usize].name;
            Some((h.t, part.as_str(), (b - a).cross(c - a).normalize()))
        }

        /// Height of the first surface under (x, z), and its part.
        fn height(&self, x: f32, z: f32) -> (f32, String) {
            let (d, p, _) = self.hit(Vec3::new(x, 60.0, z), -Vec3::Y).unwrap();
            (60.0 - d, p.to_string())
        }
    }

    fn at(r: f32, phi: f32) -> (f32, f32) {
        (-r * phi.cos(), r * phi.sin())
    }

    #[test]
    fn stairways_stand_where_the_preset_says_with_half_row_steps() {
        let preset = aspendos();
        let t = &preset.theatre;
        let sc = Scene::new(None);
        let lay = Layout::new(t);
        let (rise, tread) = (t.seat_rise_m, t.seat_tread_m);
        // Sweep round a row of each tier just behind its lip, where a seat's tread is at the
        // row's top and a stair's first step half a rise lower: count the stairways and find
        // their middles and widths.
        for (tier, k, count, width) in [("lower", 6usize, 10usize, 0.9f32), ("upper", 30, 21, 0.7)]
        {
            let row = lay.rows[k];
            let r = row.r + lay.lip_m + 0.25 * tread / 2.0;
            let n = 20000;
            let mut runs: Vec<(f32, f32)> = Vec::new();
            let mut inside = false;
            for i in 0..n {
                let phi = std::f32::consts::PI * ((i as f32 + 0.5) / n as f32 - 0.5);
                let (x, z) = at(r, phi);
                let (y, part) = sc.height(x, z);
                let step = part == "stairs";
                if step {
                    assert!((y - (row.y0 + 0.5 * rise)).abs() < 1e-3, "{tier} {y}");
                } else {
                    assert_eq!(part, "seats", "{tier} at {phi}");
                    assert!((y - row.y1).abs() < 1e-3, "{tier} seat at {y}");
                }
                if step && !inside {
                    runs.push((phi, phi));
                }
                if step {
                    runs.last_mut().unwrap().1 = phi;
                }
                inside = step;
            }
            assert_eq!(runs.len(), count, "{tier}");
            for (i, (a, b)) in runs.iter().enumerate() {
                // Equal cunei, none at the horns: the (i+1)-th of count+1 divisions.
                let expect = 180.0 * (i as f32 + 1.0) / (count as f32 + 1.0) - 90.0;
                let mid = (0.5 * (a + b)).to_degrees();
                assert!((mid - expect).abs() < 0.02, "{tier} stair {i} at {mid}°");
                let w = (b - a) * r;
                assert!(
                    (w - width).abs() < 2.0 * std::f32::consts::PI * r / n as f32 + 1e-3,
                    "{w}"
                );
            }
        }
        // Up one stairway's axis: the steps rise half a row each half tread, from the
        // orchestra to the walkway (lower) and from the podium wall's top to the gallery.
        let upper_stair = lay.upper[lay.is_vomitorium.iter().position(|v| !v).unwrap()];
        for (chan, upper) in [(lay.lower[3], false), (upper_stair, true)] {
            for row in lay.rows.iter().filter(|r| r.upper == upper) {
                for (f, want) in [(0.25, row.y0 + 0.5 * rise), (0.75, row.y1)] {
                    let rr = row.r + lay.lip_m + f * tread;
                    if rr >= row.r_out {
                        continue;
                    }
                    let (x, z) = at(rr, chan.phi);
                    let (y, part) = sc.height(x, z);
                    // The top row's last step is one face with its seats' tread.
                    let joined = row.last && row.upper && f > 0.5;
                    assert_eq!(part, if joined { "seats" } else { "stairs" });
                    assert!((y - want).abs() < 1e-3, "at r {rr}: {y} for {want}");
                }
            }
        }
    }

    #[test]
    fn a_seat_is_a_tread_over_a_lip_that_overhangs_its_riser() {
        let preset = aspendos();
        let t = &preset.theatre;
        let sc = Scene::new(None);
        let lay = Layout::new(t);
        let (u, lh) = (lay.lip_m, lay.lip_height_m);
        assert!(u > 0.0 && lh > 0.0);
        // In the middle of a cuneus of each tier (away from stairways and vomitoria).
        let upper_mid = {
            let (a, b) = (lay.upper[0].phi, lay.upper[1].phi);
            0.5 * (a + b)
        };
        for (k, phi) in [
            (5usize, 0.5 * (lay.lower[0].phi + lay.lower[1].phi)),
            (33, upper_mid),
        ] {
            let row = lay.rows[k];
            let d = Vec3::new(-phi.cos(), 0.0, phi.sin());
            // The lip's face, at the row's front radius, facing the orchestra.
            let (dist, part, n) = sc.hit(Vec3::Y * (row.y1 - 0.5 * lh), d).unwrap();
            assert_eq!(part, "seats");
            assert!(
                (dist - row.r).abs() < 2e-3 && n.dot(d) < -0.99,
                "{dist} {n}"
            );
            // Below the lip, the riser stands back: at 2 cm over the tread below, within
            // 10 % of the overhang of its foot, and it faces down as well as out.
            let y = row.y0 + 0.02;
            let (dist, part, n) = sc.hit(Vec3::Y * y, d).unwrap();
            let expect = row.r + u * (row.y1 - lh - y) / (row.y1 - lh - row.y0);
            assert_eq!(part, "seats");
            assert!((dist - expect).abs() < 0.1 * u, "{dist} vs {expect}");
            assert!(n.dot(d) < 0.0 && n.y < -0.05, "{n}");
            // The tread at the row's top, from the lip back to the next row's riser.
            for f in [0.05f32, 0.5, 0.9] {
                let (x, z) = at(row.r + f * (row.r_out - row.r), phi);
                let (h, part) = sc.height(x, z);
                assert_eq!(part, "seats");
                assert!((h - row.y1).abs() < 1e-3, "{h}");
            }
        }
    }

    #[test]
    fn the_diazoma_is_a_walkway_before_its_podium_wall_with_steps_up_it() {
        let preset = aspendos();
        let t = &preset.theatre;
        let sc = Scene::new(None);
        let lay = Layout::new(t);
        let (r0, r1) = lay.walk_r;
        let y = lay.walk_y;
        assert!((r1 - r0 - 1.80).abs() < 1e-4 && (y - 20.0 * 0.40).abs() < 1e-4);
        // Between an upper stairway and the next channel.
        let phi = 0.5 * (lay.upper[0].phi + lay.upper[1].phi);
        let (x, z) = at(0.5 * (r0 + r1), phi);
        let (h, part) = sc.height(x, z);
        assert_eq!(part, "diazoma");
        assert!((h - y).abs() < 1e-3);
        let d = Vec3::new(-phi.cos(), 0.0, phi.sin());
        let (dist, part, n) = sc.hit(Vec3::Y * (y + 0.5 * t.diazoma_wall_m), d).unwrap();
        assert_eq!(part, "diazoma");
        assert!((dist - r1).abs() < 2e-3 && n.dot(d) < -0.99, "{dist}");
        // At each upper stairway's foot, steps of a stair step's rise up the 0.90 m wall.
        let nw = wall_steps(t);
        assert_eq!(nw, 5);
        let qw = t.diazoma_wall_m / nw as f32;
        let run = t.cavea.diazoma_step_run_m;
        let mut stairs = 0;
        for (c, v) in lay.upper.iter().zip(&lay.is_vomitorium) {
            if *v {
                continue;
            }
            stairs += 1;
            for k in 0..nw - 1 {
                let rr = r1 - (nw - 1 - k) as f32 * run + 0.5 * run;
                let (x, z) = at(rr, c.phi);
                let (h, part) = sc.height(x, z);
                assert_eq!(part, "stairs");
                assert!((h - (y + (k + 1) as f32 * qw)).abs() < 1e-3, "{h}");
            }
            // In front of the steps, the walkway.
            let (x, z) = at(r1 - (nw - 1) as f32 * run - 0.1, c.phi);
            assert_eq!(sc.height(x, z).1, "diazoma");
        }
        assert_eq!(stairs, t.stairs_upper);
    }

    #[test]
    fn vomitoria_open_from_the_corridor_onto_the_walkway() {
        let preset = aspendos();
        let t = &preset.theatre;
        let sc = Scene::new(None);
        let lay = Layout::new(t);
        let (yw, rw) = (lay.walk_y, lay.walk_r.1);
        let (ri, ro) = lay.corridor_r;
        // A level ray from the axis 1 m over the walkway: through a vomitorium it crosses the
        // corridor to its outer wall; elsewhere it meets the podium wall or a stairway's steps.
        let n = 6000;
        let mut runs: Vec<(f32, f32)> = Vec::new();
        let mut open_before = false;
        for i in 0..n {
            let phi = std::f32::consts::PI * ((i as f32 + 0.5) / n as f32 - 0.5);
            let d = Vec3::new(-phi.cos(), 0.0, phi.sin());
            let (dist, part, nrm) = sc.hit(Vec3::Y * (yw + 1.0), d).unwrap();
            assert!(nrm.dot(d) < 0.0, "a back face at {phi}: {part}");
            // Through an opening (a radial ray leaves the straight passage by its sides).
            let open = dist > rw + 0.5;
            if open {
                assert!(
                    ["corridor", "seats", "vomitoria"].contains(&part) && dist < ro + 0.01,
                    "{part} at {dist}"
                );
            }
            if open && !open_before {
                runs.push((phi, phi));
            }
            if open {
                runs.last_mut().unwrap().1 = phi;
            }
            open_before = open;
        }
        for (a, b) in &runs {
            let phi = 0.5 * (a + b);
            let d = Vec3::new(-phi.cos(), 0.0, phi.sin());
            let (dist, part, _) = sc.hit(Vec3::Y * (yw + 1.0), d).unwrap();
            assert_eq!(part, "corridor");
            assert!((dist - ro).abs() < 0.01, "{dist}");
        }
        assert_eq!(runs.len(), t.cavea.vomitoria);
        assert_eq!(runs.len(), 10);
        // In the middles of upper cunei, mirrored about the axis.
        let cuneus = std::f32::consts::PI / (t.stairs_upper + 1) as f32;
        for (i, (a, b)) in runs.iter().enumerate() {
            let mid = 0.5 * (a + b);
            let j = (mid + std::f32::consts::FRAC_PI_2) / cuneus - 0.5;
            assert!((j - j.round()).abs() < 0.02, "vomitorium {i} at cuneus {j}");
            let (ma, mb) = runs[runs.len() - 1 - i];
            assert!((mid + 0.5 * (ma + mb)).abs() < 1e-3);
        }
        // Its passage is roofed by the row over it, level with that row's foot.
        let c = lay.upper[lay.is_vomitorium.iter().position(|v| *v).unwrap()];
        let lintel = lay.rows[lay.first_upper() + t.cavea.vomitorium_rows];
        let (x, z) = at(0.5 * (lintel.r + ri), c.phi);
        let (dist, part, _) = sc.hit(Vec3::new(x, yw + 0.5, z), Vec3::Y).unwrap();
        assert_eq!(part, "vomitoria");
        assert!((yw + 0.5 + dist - lintel.y0).abs() < 1e-3);
        assert!((lintel.y0 - yw - (0.9 + 3.0 * 0.4)).abs() < 1e-3);
    }

    #[test]
    fn every_cavea_face_seen_from_the_air_is_a_front_face() {
        // From points in the open air (the orchestra, over the cavea, on the walkway, in the
        // vomitoria and the corridor), the first face a ray meets faces it: the faces are
        // wound outward and no crack shows the inside of the seats.
        let preset = aspendos();
        let t = &preset.theatre;
        let sc = Scene::new(None);
        let lay = Layout::new(t);
        let (yw, (r0, r1)) = (lay.walk_y, lay.walk_r);
        let (ri, ro) = lay.corridor_r;
        let vom = lay.upper[lay.is_vomitorium.iter().position(|v| *v).unwrap()];
        let lintel = lay.rows[lay.first_upper() + t.cavea.vomitorium_rows];
        let mut rng = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 40) as f32 / (1u64 << 24) as f32
        };
        let mine = PART_NAMES;
        let mut checked = 0;
        for k in 0..6000 {
            let phi = std::f32::consts::PI * (next() - 0.5) * 0.96;
            let o = match k % 5 {
                0 => Vec3::new(-8.0 * next(), 1.0 + 2.0 * next(), 16.0 * (next() - 0.5)),
                1 => {
                    let (x, z) = at(13.0 + 30.0 * next(), phi);
                    Vec3::new(x, 25.0, z)
                }
                2 => {
                    let (x, z) = at(r0 + (r1 - r0) * (0.1 + 0.3 * next()), phi);
                    Vec3::new(x, yw + 1.2, z)
                }
                3 => {
                    let (x, z) = at(ri + (ro - ri) * (0.2 + 0.6 * next()), phi);
                    Vec3::new(x, yw + 0.3 + 2.0 * next(), z)
                }
                _ => {
                    let r = lintel.r + 0.1 + (ri - lintel.r - 0.2) * next();
                    vom.edge(0.8 * (2.0 * next() - 1.0), r, yw + 0.2 + 1.5 * next())
                }
            };
            let (a, b) = (2.0 * std::f32::consts::PI * next(), 2.0 * next() - 1.0);
            let s = (1.0 - b * b).sqrt();
            let d = Vec3::new(s * a.cos(), b, s * a.sin());
            if let Some((_, part, n)) = sc.hit(o, d)
                && mine.contains(&part)
            {
                checked += 1;
                assert!(n.dot(d) < 0.0, "from {o} along {d}: the back of {part}");
            }
        }
        assert!(checked > 3000, "{checked}");
    }

    #[test]
    fn a_two_face_profile_has_plain_risers_and_no_empty_part() {
        // profile_faces = 2: no lip, so no floor strips under the first rows' lips; every part
        // the theatre declares has triangles, and a riser is vertical from its foot to the tread.
        let mut preset = aspendos();
        preset.theatre.cavea.profile_faces = 2;
        for lod in [
            crate::scene::theatre::Lod::Full,
            crate::scene::theatre::Lod::Preview,
        ] {
            preset.theatre.lod = lod;
            for h in [None, Some("velum-debernardi"), Some("roof-lanckoronski")] {
                let m = build_theatre(&preset, h).unwrap();
                let mut count = vec![0usize; m.parts.len()];
                for tri in &m.triangles {
                    count[m.vertex_part[tri[0] as usize] as usize] += 1;
                }
                let empty: Vec<&str> = m
                    .parts
                    .iter()
                    .zip(&count)
                    .filter(|(_, c)| **c == 0)
                    .map(|(p, _)| p.name.as_str())
                    .collect();
                assert!(empty.is_empty(), "{lod:?} {h:?}: empty parts {empty:?}");
                assert!(!m.parts.iter().any(|p| p.name == "cavea_landings"));
            }
        }
        preset.theatre.lod = crate::scene::theatre::Lod::Full;
        let m = build_theatre(&preset, None).unwrap();
        let lay = Layout::new(&preset.theatre);
        assert_eq!(lay.lip_m, 0.0);
        let phi = 0.5 * (lay.lower[0].phi + lay.lower[1].phi);
        let d = Vec3::new(-phi.cos(), 0.0, phi.sin());
        let row = lay.rows[5];
        for f in [0.05f32, 0.5, 0.95] {
            let y = row.y0 + f * (row.y1 - row.y0);
            let (dist, part) = crate::scene::theatre::probe::first(&m, Vec3::Y * y, d).unwrap();
            assert_eq!(part, "seats");
            assert!((dist - row.r).abs() < 2e-3, "at {y}: {dist} for {}", row.r);
        }
    }

    #[test]
    fn cavea_sizes_that_cannot_be_built_are_refused() {
        let mut t = aspendos().theatre;
        t.cavea.vomitorium_width_m = 4.0;
        let e = t.check().unwrap_err();
        assert!(e.contains("upper cavea's stairways and vomitoria"), "{e}");
        let mut t = aspendos().theatre;
        t.stairs_lower = 40;
        assert!(t.check().unwrap_err().contains("lower cavea"));
        let mut t = aspendos().theatre;
        t.cavea.corridor_offset_m = 2.0;
        assert!(t.check().unwrap_err().contains("corridor_offset_m = 2"));
        let mut t = aspendos().theatre;
        t.cavea.steps_per_row = 0;
        assert!(t.check().unwrap_err().contains("steps_per_row = 0"));
        let mut t = aspendos().theatre;
        t.cavea.diazoma_step_run_m = 0.5;
        assert!(t.check().unwrap_err().contains("diazoma_step_run_m"));
    }
}
