//! The stage building behind the scaenae frons and the structures at its ends (local frame of
//! `parts`): the building as a shell — the frons wall (built by `frons`), the plain outer
//! façade with its three rows of windows, its doors and its high openings cut through the wall's
//! thickness, the end walls — round a hall open to the sky (its timber floors and roof are lost);
//! the paraskenia (side wings) flanking the pulpitum with their eaves cornice; the vaulted
//! parodoi between the cavea's ends and the stage; the tribunalia boxes over the parodoi.
//! Sizes in the preset's `[theatre.stage]`.

use glam::Vec3;
use serde::Deserialize;

use super::frons::Layout;
use super::params::TheatreParams;
use super::parts::{frons_x_m, ordered, parodoi_meet_pulpitum, parodos_rect};
use super::shapes::{Span, box_inside, cuboid_faces, face, part, quad};
use crate::scene::{Mesh, Role};

/// Sizes of the stage building's shell and openings, the paraskenia, the tribunalia and the
/// parodoi's vaults (metres, degrees). Sources and estimates beside them in the preset.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct StageParams {
    /// Thickness of the outer façade (the wall facing away from the cavea).
    pub outer_wall_m: f32,
    /// Thickness of the building's end walls.
    pub end_wall_m: f32,
    /// Sill height of each row of windows in the outer façade, bottom to top.
    pub window_sills_m: Vec<f32>,
    /// Windows in each row, evenly along the hall.
    pub windows_per_row: usize,
    pub window_width_m: f32,
    pub window_height_m: f32,
    /// Doors of the outer façade on the ground, on axes `door_spacing_m` apart about the axis.
    pub doors: usize,
    pub door_spacing_m: f32,
    pub door_width_m: f32,
    pub door_height_m: f32,
    pub central_door_width_m: f32,
    pub central_door_height_m: f32,
    /// Small openings high in the outer wall, evenly along it.
    pub high_openings: usize,
    pub high_opening_sill_m: f32,
    pub high_opening_width_m: f32,
    pub high_opening_height_m: f32,
    /// Height of the paraskenia's eaves (the top of their walls).
    pub paraskenion_height_m: f32,
    /// Projection of the paraskenia's eaves cornice from their front.
    pub cornice_projection_m: f32,
    /// Slope of the paraskenia's lean-to roofs (added by a hypothesis).
    pub paraskenion_roof_slope_deg: f32,
    /// Tribunalia: length along the parodos, height over the parodos, wall and parapet.
    pub tribunal_length_m: f32,
    pub tribunal_height_m: f32,
    pub tribunal_wall_m: f32,
    pub tribunal_parapet_m: f32,
    /// Parodoi: side walls' thickness, the covering over the vault's apex, the vault's pieces.
    pub parodos_wall_m: f32,
    pub parodos_covering_m: f32,
    pub vault_pieces: usize,
}

impl Default for StageParams {
    fn default() -> Self {
        StageParams {
            outer_wall_m: 1.6,
            end_wall_m: 1.6,
            window_sills_m: vec![4.8, 10.8, 16.4],
            windows_per_row: 25,
            window_width_m: 1.2,
            window_height_m: 1.8,
            doors: 5,
            door_spacing_m: 11.0,
            door_width_m: 2.2,
            door_height_m: 3.4,
            central_door_width_m: 3.0,
            central_door_height_m: 4.2,
            high_openings: 11,
            high_opening_sill_m: 19.6,
            high_opening_width_m: 0.9,
            high_opening_height_m: 1.2,
            paraskenion_height_m: 9.0,
            cornice_projection_m: 0.5,
            paraskenion_roof_slope_deg: 20.0,
            tribunal_length_m: 6.0,
            tribunal_height_m: 3.0,
            tribunal_wall_m: 0.4,
            tribunal_parapet_m: 1.0,
            parodos_wall_m: 0.8,
            parodos_covering_m: 0.5,
            vault_pieces: 8,
        }
    }
}

/// What an opening of the outer façade is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OpeningKind {
    /// A window of row `0..` (bottom first).
    Window(usize),
    /// A door on the ground.
    Door,
    /// A small opening high in the wall.
    High,
}

/// An opening through the outer façade: its z and y spans and kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Opening {
    /// Span along the façade, m.
    pub z: Span,
    /// Sill to lintel, m.
    pub y: Span,
    /// What it is.
    pub kind: OpeningKind,
}

/// The hall inside the shell: its x span (frons wall's back to the outer wall's inner face)
/// and half-length in z.
pub fn hall(t: &TheatreParams) -> (Span, f32) {
    let xs = frons_x_m(t);
    let s = &t.stage;
    (
        (
            xs + t.frons.door_depth_m,
            xs + t.stage_depth_m - s.outer_wall_m,
        ),
        0.5 * t.stage_length_m - s.end_wall_m,
    )
}

/// The openings of the outer façade: the window rows over the hall's length, the doors about
/// the axis, the high openings over the hall's length.
pub fn openings(t: &TheatreParams) -> Vec<Opening> {
    let s = &t.stage;
    let (_, zi) = hall(t);
    let mut out = Vec::new();
    let even = |n: usize, k: usize| -zi + (k as f32 + 0.5) * 2.0 * zi / n as f32;
    for (row, &sill) in s.window_sills_m.iter().enumerate() {
        for k in 0..s.windows_per_row {
            let z = even(s.windows_per_row, k);
            out.push(Opening {
                z: (z - 0.5 * s.window_width_m, z + 0.5 * s.window_width_m),
                y: (sill, sill + s.window_height_m),
                kind: OpeningKind::Window(row),
            });
        }
    }
    let mid = (s.doors as f32 - 1.0) * 0.5;
    for k in 0..s.doors {
        let z = (k as f32 - mid) * s.door_spacing_m;
        let central = s.doors % 2 == 1 && k == s.doors / 2;
        let (w, h) = if central {
            (s.central_door_width_m, s.central_door_height_m)
        } else {
            (s.door_width_m, s.door_height_m)
        };
        out.push(Opening {
            z: (z - 0.5 * w, z + 0.5 * w),
            y: (0.0, h),
            kind: OpeningKind::Door,
        });
    }
    for k in 0..s.high_openings {
        let z = even(s.high_openings, k);
        out.push(Opening {
            z: (
                z - 0.5 * s.high_opening_width_m,
                z + 0.5 * s.high_opening_width_m,
            ),
            y: (
                s.high_opening_sill_m,
                s.high_opening_sill_m + s.high_opening_height_m,
            ),
            kind: OpeningKind::High,
        });
    }
    out
}

/// The paraskenion on `side` (±1): its x span (pulpitum front to the frons), z span (pulpitum
/// end to the building's end) and eaves height.
pub fn paraskenion(t: &TheatreParams, side: f32) -> (Span, Span, f32) {
    (
        (t.pulpitum_front_m, frons_x_m(t)),
        ordered(
            side * 0.5 * t.pulpitum_length_m,
            side * 0.5 * t.stage_length_m,
        ),
        t.stage.paraskenion_height_m,
    )
}

/// The paraskenion's front in the plane x = `pulpitum_front_m`, as (z span, y span): what a
/// face of the parodos or of the raised connection in that plane must leave out.
pub fn paraskenion_front(t: &TheatreParams, side: f32) -> (Span, Span) {
    let (_, z, h) = paraskenion(t, side);
    (z, (-0.05, h))
}

/// The parodos vault's section: (centre x, radius, spring height).
pub fn parodos_vault(t: &TheatreParams) -> (f32, f32, f32) {
    let s = &t.stage;
    let rho = 0.5 * t.parodos_width_m - s.parodos_wall_m;
    (
        0.5 * t.parodos_width_m,
        rho,
        t.parodos_height_m - s.parodos_covering_m - rho,
    )
}

/// The tribunal over the parodos on `side`: (x span, z span, y span) of its box.
pub fn tribunal(t: &TheatreParams, side: f32) -> (Span, Span, Span) {
    let s = &t.stage;
    let inner = t.cavea_outer_radius_m - t.parodos_length_m + 0.3;
    (
        (0.3, t.parodos_width_m - 0.3),
        ordered(side * inner, side * (inner + s.tribunal_length_m)),
        (t.parodos_height_m, t.parodos_height_m + s.tribunal_height_m),
    )
}

impl StageParams {
    /// Refuses sizes the shell, wings and passages cannot be built from.
    pub fn check(&self, t: &TheatreParams) -> Result<(), String> {
        let s = self;
        for (name, v) in [
            ("outer_wall_m", s.outer_wall_m),
            ("end_wall_m", s.end_wall_m),
            ("window_width_m", s.window_width_m),
            ("window_height_m", s.window_height_m),
            ("door_spacing_m", s.door_spacing_m),
            ("door_width_m", s.door_width_m),
            ("door_height_m", s.door_height_m),
            ("central_door_width_m", s.central_door_width_m),
            ("central_door_height_m", s.central_door_height_m),
            ("high_opening_sill_m", s.high_opening_sill_m),
            ("high_opening_width_m", s.high_opening_width_m),
            ("high_opening_height_m", s.high_opening_height_m),
            ("paraskenion_height_m", s.paraskenion_height_m),
            ("cornice_projection_m", s.cornice_projection_m),
            ("tribunal_length_m", s.tribunal_length_m),
            ("tribunal_height_m", s.tribunal_height_m),
            ("tribunal_wall_m", s.tribunal_wall_m),
            ("tribunal_parapet_m", s.tribunal_parapet_m),
            ("parodos_wall_m", s.parodos_wall_m),
            ("parodos_covering_m", s.parodos_covering_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!(
                    "[theatre.stage] {name} = {v}: expected a positive number of metres"
                ));
            }
        }
        if s.window_sills_m.len() > 16
            || s.windows_per_row > 200
            || s.doors > 31
            || s.high_openings > 200
            || !(2..=64).contains(&s.vault_pieces)
        {
            return Err(format!(
                "[theatre.stage] {} window rows, windows_per_row = {}, doors = {}, high_openings = {}, vault_pieces = {}: expected ≤ 16 rows, ≤ 200 a row, ≤ 31 doors, ≤ 200 high openings, 2–64 vault pieces",
                s.window_sills_m.len(),
                s.windows_per_row,
                s.doors,
                s.high_openings,
                s.vault_pieces
            ));
        }
        if !(s.paraskenion_roof_slope_deg.is_finite()
            && (1.0..=60.0).contains(&s.paraskenion_roof_slope_deg))
        {
            return Err(format!(
                "[theatre.stage] paraskenion_roof_slope_deg = {}: expected 1–60°",
                s.paraskenion_roof_slope_deg
            ));
        }
        let ((x0, x1), zi) = hall(t);
        if x1 - x0 < 1.0 || zi < 1.0 {
            return Err(format!(
                "[theatre.stage] outer_wall_m = {}, end_wall_m = {} with the frons's door_depth_m = {} leave a hall of {:.2} × {:.2} m inside the {} × {} m building: expected ≥ 1 m each way",
                s.outer_wall_m,
                s.end_wall_m,
                t.frons.door_depth_m,
                x1 - x0,
                2.0 * zi,
                t.stage_depth_m,
                t.stage_length_m
            ));
        }
        let h = t.stage_height_m;
        let mut all = openings(t);
        all.sort_by(|a, b| a.z.0.total_cmp(&b.z.0));
        for o in &all {
            if o.z.0 < -zi || o.z.1 > zi || o.y.1 > h - 0.3 {
                return Err(format!(
                    "[theatre.stage] an opening ({:?}) over z {:.2}–{:.2} m, y {:.2}–{:.2} m: expected it within the hall's ±{zi:.2} m and ≥ 0.3 m under the {h} m crown",
                    o.kind, o.z.0, o.z.1, o.y.0, o.y.1
                ));
            }
        }
        for (i, a) in all.iter().enumerate() {
            for b in &all[i + 1..] {
                if b.z.0 > a.z.1 + 0.2 {
                    break;
                }
                if a.y.0 < b.y.1 + 0.2 && b.y.0 < a.y.1 + 0.2 {
                    return Err(format!(
                        "[theatre.stage] the openings {:?} at z {:.2}–{:.2} m and {:?} at z {:.2}–{:.2} m (y {:.2}–{:.2} and {:.2}–{:.2} m) overlap or stand closer than 0.2 m: expected fewer or smaller openings, or other sills",
                        a.kind, a.z.0, a.z.1, b.kind, b.z.0, b.z.1, a.y.0, a.y.1, b.y.0, b.y.1
                    ));
                }
            }
        }
        if s.paraskenion_height_m <= t.parodos_height_m + 0.5
            || s.paraskenion_height_m > h - 1.0
            || t.pulpitum_length_m >= t.stage_length_m - 1.0
        {
            return Err(format!(
                "[theatre.stage] paraskenion_height_m = {}: expected between the parodoi's {} m + 0.5 and the stage building's {h} m − 1, and a pulpitum shorter than the building",
                s.paraskenion_height_m, t.parodos_height_m
            ));
        }
        let (_, rho, spring) = parodos_vault(t);
        if rho < 0.5 || spring < 1.5 {
            return Err(format!(
                "[theatre.stage] parodos_wall_m = {}, parodos_covering_m = {}: the parodoi's vault of radius {rho:.2} m springs at {spring:.2} m: expected a radius ≥ 0.5 m springing ≥ 1.5 m (a wider or higher parodos, thinner walls)",
                s.parodos_wall_m, s.parodos_covering_m
            ));
        }
        if 2.0 * s.tribunal_wall_m + 0.5 > t.parodos_width_m - 0.6
            || s.tribunal_parapet_m >= s.tribunal_height_m
            || s.tribunal_length_m + 0.3 > t.parodos_length_m
        {
            return Err(format!(
                "[theatre.stage] tribunal_wall_m = {}, tribunal_parapet_m = {}, tribunal_length_m = {}: expected the box within the parodos ({} × {} m) and its parapet lower than its {} m walls",
                s.tribunal_wall_m,
                s.tribunal_parapet_m,
                s.tribunal_length_m,
                t.parodos_width_m,
                t.parodos_length_m,
                s.tribunal_height_m
            ));
        }
        Ok(())
    }

    /// An upper bound of the quads the shell, wings and parodoi need (receiver faces cut into
    /// cells of ≤ 2 m).
    pub fn quad_bound(&self, t: &TheatreParams) -> usize {
        let n = self
            .window_sills_m
            .len()
            .min(16)
            .saturating_mul(self.windows_per_row.min(200))
            + self.doors.min(31)
            + self.high_openings.min(200);
        let cells = |a: f32, b: f32| {
            let c = |v: f32| ((v.abs() / 2.0).ceil() as usize).min(1 << 20) + 1;
            c(a).saturating_mul(c(b))
        };
        let (l, h, d) = (t.stage_length_m, t.stage_height_m, t.stage_depth_m);
        n.saturating_mul(40)
            .saturating_add(cells(l, h).saturating_mul(4))
            .saturating_add(cells(l, d).saturating_mul(2))
            .saturating_add(cells(d, h).saturating_mul(4))
            .saturating_add(self.vault_pieces.min(64) * 8 + 256)
    }
}

/// A rectangle in the plane x = `x` (spans in z and y) minus the rectangles `holes`, cut in
/// horizontal bands at the holes' sills and lintels and, within a band, only at the edges of
/// the holes it crosses (a wall with rows of windows needs a band per row, not a full grid).
pub fn x_wall_minus(
    m: &mut Mesh,
    part_k: u32,
    x: f32,
    z: Span,
    y: Span,
    holes: &[(Span, Span)],
    facing: Vec3,
) {
    let mut ys = vec![y.0, y.1];
    for h in holes {
        for e in [h.1.0, h.1.1] {
            if e > y.0 && e < y.1 {
                ys.push(e);
            }
        }
    }
    ys.sort_by(f32::total_cmp);
    ys.dedup();
    for band in ys.windows(2) {
        let yc = 0.5 * (band[0] + band[1]);
        let active: Vec<Span> = holes
            .iter()
            .filter(|h| yc > h.1.0 && yc < h.1.1)
            .map(|h| h.0)
            .collect();
        let mut zs = vec![z.0, z.1];
        for h in &active {
            for e in [h.0, h.1] {
                if e > z.0 && e < z.1 {
                    zs.push(e);
                }
            }
        }
        zs.sort_by(f32::total_cmp);
        zs.dedup();
        for w in zs.windows(2) {
            let zc = 0.5 * (w[0] + w[1]);
            if active.iter().any(|h| zc > h.0 && zc < h.1) {
                continue;
            }
            quad(
                m,
                part_k,
                [
                    Vec3::new(x, band[0], w[0]),
                    Vec3::new(x, band[0], w[1]),
                    Vec3::new(x, band[1], w[1]),
                    Vec3::new(x, band[1], w[0]),
                ],
                facing,
            );
        }
    }
}

/// The reveals of an opening through a wall from x = `x.0` to `x.1`: jambs, soffit and sill,
/// facing into the opening.
pub fn reveal(m: &mut Mesh, part_k: u32, x: Span, z: Span, y: Span) {
    box_inside(
        m,
        part_k,
        Vec3::new(x.0, y.0, z.0),
        Vec3::new(x.1, y.1, z.1),
        face::ALL & !(face::POS_X | face::NEG_X),
    );
}

/// Appends the stage building's shell (part `stage_building`, the frons itself excepted), its
/// hall floor (`stage_hall`), the paraskenia (`paraskenia`) and the tribunalia (`tribunalia`).
pub fn build(m: &mut Mesh, t: &TheatreParams) {
    let s = &t.stage;
    let xs = frons_x_m(t);
    let xb = xs + t.stage_depth_m;
    let hs = 0.5 * t.stage_length_m;
    let h = t.stage_height_m;
    let ((xi0, xi1), zi) = hall(t);
    let shell = part(m, "stage_building", Role::Receiver, t.stone_albedo);
    let p = Vec3::new;

    // Tops of the walls round the open hall: the frons's, the outer wall's, the end walls'.
    let top = |m: &mut Mesh, x: Span, z: Span| {
        quad(
            m,
            shell,
            [
                p(x.0, h, z.0),
                p(x.0, h, z.1),
                p(x.1, h, z.1),
                p(x.1, h, z.0),
            ],
            Vec3::Y,
        );
    };
    top(m, (xs, xi0), (-hs, hs));
    top(m, (xi1, xb), (-hs, hs));
    top(m, (xi0, xi1), (zi, hs));
    top(m, (xi0, xi1), (-hs, -zi));

    // The outer façade, both faces less the openings, and the openings' reveals.
    let holes: Vec<(Span, Span)> = openings(t).iter().map(|o| (o.z, o.y)).collect();
    x_wall_minus(m, shell, xb, (-hs, hs), (-0.05, h), &holes, Vec3::X);
    x_wall_minus(m, shell, xi1, (-zi, zi), (0.0, h), &holes, -Vec3::X);
    for &(z, y) in &holes {
        reveal(m, shell, (xi1, xb), z, y);
    }
    // The frons wall's back, less its doors (whose leaves close them in that plane).
    let lay = Layout::new(t, &t.frons);
    let doors: Vec<(Span, Span)> = lay
        .doors
        .iter()
        .map(|&(z, w, dh)| {
            (
                (z - 0.5 * w, z + 0.5 * w),
                (t.pulpitum_height_m, t.pulpitum_height_m + dh),
            )
        })
        .collect();
    x_wall_minus(m, shell, xi0, (-zi, zi), (0.0, h), &doors, Vec3::X);
    // The end walls: outer faces over the whole depth, inner faces on the hall.
    for side in [-1.0f32, 1.0] {
        quad(
            m,
            shell,
            [
                p(xs, -0.05, side * hs),
                p(xb, -0.05, side * hs),
                p(xb, h, side * hs),
                p(xs, h, side * hs),
            ],
            Vec3::Z * side,
        );
        quad(
            m,
            shell,
            [
                p(xi0, 0.0, side * zi),
                p(xi1, 0.0, side * zi),
                p(xi1, h, side * zi),
                p(xi0, h, side * zi),
            ],
            -Vec3::Z * side,
        );
    }
    let floor = part(m, "stage_hall", Role::Receiver, t.stone_albedo);
    quad(
        m,
        floor,
        [
            p(xi0, 0.0, -zi),
            p(xi1, 0.0, -zi),
            p(xi1, 0.0, zi),
            p(xi0, 0.0, zi),
        ],
        Vec3::Y,
    );

    // The paraskenia: solid wings from the pulpitum's front to the frons, beside the pulpitum,
    // their flat tops at the eaves (the lean-to roofs are lost), the eaves cornice in front.
    let wings = part(m, "paraskenia", Role::Occluder, t.stone_albedo);
    let meet = parodoi_meet_pulpitum(t);
    for side in [-1.0f32, 1.0] {
        let ((x0, x1), (z0, z1), ye) = paraskenion(t, side);
        let (zin, zout) = if side > 0.0 { (z0, z1) } else { (z1, z0) };
        let parodos: Vec<(Span, Span)> = if meet {
            vec![parodos_rect(t, side)]
        } else {
            Vec::new()
        };
        super::shapes::x_rect_minus(m, wings, x0, (z0, z1), (-0.05, ye), &parodos, -Vec3::X);
        quad(
            m,
            wings,
            [p(x0, ye, z0), p(x0, ye, z1), p(x1, ye, z1), p(x1, ye, z0)],
            Vec3::Y,
        );
        // Its outer end; its inner end over the pulpitum (whose end face is the rest).
        quad(
            m,
            wings,
            [
                p(x0, -0.05, zout),
                p(x1, -0.05, zout),
                p(x1, ye, zout),
                p(x0, ye, zout),
            ],
            Vec3::Z * side,
        );
        quad(
            m,
            wings,
            [
                p(x0, t.pulpitum_height_m, zin),
                p(x1, t.pulpitum_height_m, zin),
                p(x1, ye, zin),
                p(x0, ye, zin),
            ],
            -Vec3::Z * side,
        );
        // The eaves cornice, set into the wing's front under its top, short of its ends.
        let c = s.cornice_projection_m;
        cuboid_faces(
            m,
            wings,
            p(x0 - c, ye - 0.45, z0 + 0.1),
            p(x0 + 0.3, ye - 0.05, z1 - 0.1),
            face::ALL & !face::POS_X,
        );
    }

    // The tribunalia over the parodoi's inner ends: side walls, back wall, parapet towards the
    // orchestra and a roof slab, standing in the parodos's covering.
    let boxes = part(m, "tribunalia", Role::Occluder, t.stone_albedo);
    let w = s.tribunal_wall_m;
    for side in [-1.0f32, 1.0] {
        let ((x0, x1), (z0, z1), (y0, y1)) = tribunal(t, side);
        let (near, far) = if side > 0.0 { (z0, z1) } else { (z1, z0) };
        let zspan = |a: f32, b: f32| ordered(a, b);
        let (nz, fz) = (side, side);
        let walls_top = y1 + 0.15;
        for (xa, xb2) in [(x0, x0 + w), (x1 - w, x1)] {
            cuboid_faces(
                m,
                boxes,
                p(xa, y0 - 0.1, z0),
                p(xb2, walls_top, z1),
                face::ALL & !face::NEG_Y,
            );
        }
        let (bz0, bz1) = zspan(far - fz * (w + 0.05), far - fz * 0.05);
        cuboid_faces(
            m,
            boxes,
            p(x0 + 0.5 * w, y0 - 0.1, bz0),
            p(x1 - 0.5 * w, y1 + 0.1, bz1),
            face::ALL & !face::NEG_Y,
        );
        let (pz0, pz1) = zspan(near + nz * 0.05, near + nz * (0.05 + w));
        cuboid_faces(
            m,
            boxes,
            p(x0 + 0.5 * w, y0 - 0.1, pz0),
            p(x1 - 0.5 * w, y0 + s.tribunal_parapet_m, pz1),
            face::ALL & !face::NEG_Y,
        );
        let (rz0, rz1) = zspan(near - nz * 0.1, far + fz * 0.1);
        cuboid_faces(
            m,
            boxes,
            p(x0 - 0.1, y1, rz0),
            p(x1 + 0.1, y1 + 0.3, rz1),
            face::ALL,
        );
    }
}

/// Appends the vaulted parodoi (part `parodoi`): each a passage between two side walls under a
/// barrel vault, its floor, the arched portals at both ends, the covering on top; its face
/// towards the stage leaves out what the pulpitum's front and the paraskenion cover.
pub fn parodoi(m: &mut Mesh, t: &TheatreParams) {
    let s = &t.stage;
    let k = part(m, "parodoi", Role::Occluder, t.stone_albedo);
    let (wd, hh) = (t.parodos_width_m, t.parodos_height_m);
    let (xc, rho, ys) = parodos_vault(t);
    let (a0, a1) = (xc - rho, xc + rho);
    let hp = 0.5 * t.pulpitum_length_m;
    let p = Vec3::new;
    let arch: Vec<(f32, f32)> = (0..=s.vault_pieces)
        .map(|j| {
            let a = std::f32::consts::PI * (1.0 - j as f32 / s.vault_pieces as f32);
            (xc + rho * a.cos(), ys + rho * a.sin())
        })
        .collect();
    for side in [-1.0f32, 1.0] {
        let (z, _) = parodos_rect(t, side);
        // Covering and the back against the cavea's end.
        quad(
            m,
            k,
            [
                p(0.0, hh, z.0),
                p(0.0, hh, z.1),
                p(wd, hh, z.1),
                p(wd, hh, z.0),
            ],
            Vec3::Y,
        );
        quad(
            m,
            k,
            [
                p(0.0, 0.0, z.0),
                p(0.0, 0.0, z.1),
                p(0.0, hh, z.1),
                p(0.0, hh, z.0),
            ],
            -Vec3::X,
        );
        // The face towards the stage.
        let mut covered: Vec<(Span, Span)> = Vec::new();
        if parodoi_meet_pulpitum(t) {
            covered.push(((-hp, hp), (0.0, t.pulpitum_height_m)));
            covered.push(paraskenion_front(t, side));
        }
        super::shapes::x_rect_minus(m, k, wd, z, (0.0, hh), &covered, Vec3::X);
        // Inside: the side walls up to the spring, the vault, the floor.
        for (x, n) in [(a0, Vec3::X), (a1, -Vec3::X)] {
            quad(
                m,
                k,
                [p(x, 0.0, z.0), p(x, 0.0, z.1), p(x, ys, z.1), p(x, ys, z.0)],
                n,
            );
        }
        for w in arch.windows(2) {
            let ((xa, ya), (xb, yb)) = (w[0], w[1]);
            let mid = p(0.5 * (xa + xb), 0.5 * (ya + yb), 0.0);
            quad(
                m,
                k,
                [
                    p(xa, ya, z.0),
                    p(xa, ya, z.1),
                    p(xb, yb, z.1),
                    p(xb, yb, z.0),
                ],
                p(xc, ys, 0.0) - mid,
            );
        }
        quad(
            m,
            k,
            [
                p(a0, 0.0, z.0),
                p(a0, 0.0, z.1),
                p(a1, 0.0, z.1),
                p(a1, 0.0, z.0),
            ],
            Vec3::Y,
        );
        // The portals: the walls' ends and the spandrels over the arch.
        for (zz, n) in [(z.0, -Vec3::Z), (z.1, Vec3::Z)] {
            for (xa, xb) in [(0.0, a0), (a1, wd)] {
                quad(
                    m,
                    k,
                    [p(xa, 0.0, zz), p(xb, 0.0, zz), p(xb, hh, zz), p(xa, hh, zz)],
                    n,
                );
            }
            for w in arch.windows(2) {
                let ((xa, ya), (xb, yb)) = (w[0], w[1]);
                quad(
                    m,
                    k,
                    [p(xa, ya, zz), p(xb, yb, zz), p(xb, hh, zz), p(xa, hh, zz)],
                    n,
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;
    use crate::scene::theatre::{aspendos, build as build_theatre, probe};

    /// The open intervals (no hit within `reach` m) met by rays `ray(s)` for s sampled over
    /// `span` every `step`: each interval's (first, last) s.
    fn open_runs(
        m: &Mesh,
        span: Span,
        step: f32,
        reach: f32,
        ray: impl Fn(f32) -> (Vec3, Vec3),
    ) -> Vec<Span> {
        let mut runs: Vec<Span> = Vec::new();
        let mut open_before = false;
        let mut s = span.0;
        while s <= span.1 {
            let (o, d) = ray(s);
            let open = probe::first(m, o, d).is_none_or(|(t, _)| t > reach);
            if open && !open_before {
                runs.push((s, s));
            }
            if open {
                runs.last_mut().unwrap().1 = s;
            }
            open_before = open;
            s += step;
        }
        runs
    }

    #[test]
    fn the_outer_facade_has_three_rows_of_windows_cut_through_its_thickness() {
        let preset = aspendos();
        let t = &preset.theatre;
        assert_eq!(t.axis_azimuth_deg, 90.0, "the local frame is the world's");
        let m = build_theatre(&preset, None).unwrap();
        let s = &t.stage;
        let xb = frons_x_m(t) + t.stage_depth_m;
        let ((xi0, xi1), zi) = hall(t);
        // A ray from outside meets the façade at xb; through an opening it crosses the wall
        // and the hall (the frons's back at xi0): "open" = nothing within the wall's thickness.
        let reach = 1.0 + s.outer_wall_m + 0.05;
        let from_outside = |z: f32, y: f32| (Vec3::new(xb + 1.0, y, z), -Vec3::X);
        // Up a column of windows: three openings, at the rows' sills and lintels.
        let z0 = -zi + zi / s.windows_per_row as f32;
        let rows = open_runs(&m, (0.1, t.stage_height_m - 0.1), 0.05, reach, |y| {
            from_outside(z0, y)
        });
        assert_eq!(rows.len(), 3, "{rows:?}");
        assert_eq!(rows.len(), s.window_sills_m.len());
        for (run, &sill) in rows.iter().zip(&s.window_sills_m) {
            assert!(
                (run.0 - sill).abs() < 0.06 && (run.1 - sill - s.window_height_m).abs() < 0.06,
                "{run:?} for a sill at {sill}"
            );
        }
        // Along each row: windows_per_row openings; along the ground, the doors; high up, the
        // high openings: 16 other openings [DON].
        for &sill in &s.window_sills_m {
            let y = sill + 0.5 * s.window_height_m;
            let runs = open_runs(&m, (-zi, zi), 0.1, reach, |z| from_outside(z, y));
            assert_eq!(runs.len(), s.windows_per_row, "row at {sill} m");
            assert_eq!(runs.len(), 25);
        }
        let doors = open_runs(&m, (-zi, zi), 0.1, reach, |z| from_outside(z, 1.0));
        let high = open_runs(&m, (-zi, zi), 0.1, reach, |z| {
            from_outside(z, s.high_opening_sill_m + 0.5 * s.high_opening_height_m)
        });
        assert_eq!((doors.len(), high.len()), (s.doors, s.high_openings));
        assert_eq!(doors.len() + high.len(), 16);
        // Through a window the ray crosses the hall to the frons's back.
        let y = s.window_sills_m[1] + 0.5 * s.window_height_m;
        let (d, part) = probe::first(&m, Vec3::new(xb + 1.0, y, z0), -Vec3::X).unwrap();
        assert_eq!(part, "stage_building");
        assert!((d - (1.0 + xb - xi0)).abs() < 1e-3, "{d}");
        // Between windows it stops at the façade.
        let zmid = z0 + zi / s.windows_per_row as f32;
        let (d, _) = probe::first(&m, Vec3::new(xb + 1.0, y, zmid), -Vec3::X).unwrap();
        assert!((d - 1.0).abs() < 1e-3, "{d}");
        // Inside the wall's thickness, a ray along the opening meets its jamb: the reveal.
        let (d, part) = probe::first(&m, Vec3::new(0.5 * (xi1 + xb), y, z0), Vec3::Z).unwrap();
        assert_eq!(part, "stage_building");
        assert!((d - 0.5 * s.window_width_m).abs() < 1e-3, "{d}");
        // Sunlight passes: a ray down through a window's opening at 30° lands on the hall floor.
        let dir = Vec3::new(-40f32.to_radians().cos(), -40f32.to_radians().sin(), 0.0);
        let o = Vec3::new(xb, s.window_sills_m[0] + 1.7, z0) - dir * 1.0;
        let (_, part) = probe::first(&m, o, dir).unwrap();
        assert_eq!(part, "stage_hall");
    }

    #[test]
    fn parodoi_are_vaulted_passages_with_tribunalia_over_them() {
        let preset = aspendos();
        let t = &preset.theatre;
        let m = build_theatre(&preset, None).unwrap();
        let (xc, rho, ys) = parodos_vault(t);
        let rr = t.cavea_outer_radius_m;
        let z_in = rr - t.parodos_length_m;
        for side in [-1.0f32, 1.0] {
            // Along the passage from the orchestra side: through both portals, out beyond.
            let o = Vec3::new(xc, 1.0, side * (z_in - 2.0));
            assert!(
                probe::first(&m, o, Vec3::Z * side).is_none_or(|(d, _)| d > 2.0 + 29.0),
                "{side}"
            );
            // Looking up from the passage's floor: the vault's apex; off the axis, the vault
            // where the circle is (within the polygon's chord).
            let zc = side * (z_in + 0.5 * t.parodos_length_m);
            let (d, part) = probe::first(&m, Vec3::new(xc, 0.1, zc), Vec3::Y).unwrap();
            assert_eq!(part, "parodoi");
            assert!((0.1 + d - (ys + rho)).abs() < 1e-3, "{}", 0.1 + d);
            let dx = 0.8 * rho;
            let (d, _) = probe::first(&m, Vec3::new(xc + dx, 0.1, zc), Vec3::Y).unwrap();
            let circle = ys + (rho * rho - dx * dx).sqrt();
            let chord = rho * (1.0 - (std::f32::consts::PI / 16.0).cos());
            assert!(
                0.1 + d <= circle + 1e-3 && 0.1 + d >= circle - chord - 0.05,
                "{} vs {circle}",
                0.1 + d
            );
            // Across: the side walls at the vault's span.
            let (d, _) = probe::first(&m, Vec3::new(xc, 1.0, zc), Vec3::X).unwrap();
            assert!((d - rho).abs() < 1e-3);
            // The tribunal over the inner end: its roof slab from above; over its parapet, the
            // back wall; at the parapet's height, the parapet.
            let ((x0, x1), tz, (y0, y1)) = tribunal(t, side);
            let c = 0.5 * (tz.0 + tz.1);
            let (d, part) =
                probe::first(&m, Vec3::new(0.5 * (x0 + x1), 40.0, c), -Vec3::Y).unwrap();
            assert_eq!(part, "tribunalia");
            assert!((40.0 - d - (y1 + 0.3)).abs() < 1e-3);
            let near = side * (z_in + 0.3);
            let w = t.stage.tribunal_wall_m;
            let o = Vec3::new(
                0.5 * (x0 + x1),
                y0 + t.stage.tribunal_parapet_m + 0.5,
                side * 15.0,
            );
            let (d, part) = probe::first(&m, o, Vec3::Z * side).unwrap();
            assert_eq!(part, "tribunalia");
            assert!((d - (t.stage.tribunal_length_m + 0.3 + z_in - 15.0 - w - 0.05)).abs() < 1e-3);
            let o = Vec3::new(0.5 * (x0 + x1), y0 + 0.5, side * 15.0);
            let (d, _) = probe::first(&m, o, Vec3::Z * side).unwrap();
            assert!((15.0 + d - (near.abs() + 0.05)).abs() < 1e-3, "{d}");
        }
    }

    #[test]
    fn paraskenia_flank_the_pulpitum_up_to_their_eaves() {
        let preset = aspendos();
        let t = &preset.theatre;
        let m = build_theatre(&preset, None).unwrap();
        let hp = 0.5 * t.pulpitum_length_m;
        let hs = 0.5 * t.stage_length_m;
        let xs = frons_x_m(t);
        let x = 0.5 * (t.pulpitum_front_m + xs);
        for side in [-1.0f32, 1.0] {
            // From above: the wing's top at the eaves beside the pulpitum, the pulpitum inside.
            let z = side * 0.5 * (hp + hs);
            let (d, part) = probe::first(&m, Vec3::new(x, 40.0, z), -Vec3::Y).unwrap();
            assert_eq!(part, "paraskenia");
            assert!((40.0 - d - t.stage.paraskenion_height_m).abs() < 1e-3);
            let (d, part) =
                probe::first(&m, Vec3::new(x, 40.0, side * (hp - 1.0)), -Vec3::Y).unwrap();
            assert!(part == "pulpitum" && (40.0 - d - t.pulpitum_height_m).abs() < 1e-3);
            // From the orchestra side over the parodos: the wing's front in the pulpitum's
            // front plane; under the eaves the cornice projects.
            let o = Vec3::new(1.0, t.parodos_height_m + 1.0, side * 40.0);
            let (d, part) = probe::first(&m, o, Vec3::X).unwrap();
            assert!(part == "paraskenia" && (1.0 + d - t.pulpitum_front_m).abs() < 1e-3);
            let o = Vec3::new(1.0, t.stage.paraskenion_height_m - 0.2, side * 40.0);
            let (d, _) = probe::first(&m, o, Vec3::X).unwrap();
            assert!((1.0 + d - (t.pulpitum_front_m - t.stage.cornice_projection_m)).abs() < 1e-3);
        }
    }

    #[test]
    fn impossible_openings_are_refused() {
        let mut preset = aspendos();
        preset.theatre.stage.window_sills_m = vec![4.8, 5.5];
        let e = preset.theatre.check().unwrap_err();
        assert!(
            e.contains("[theatre.stage]") && e.contains("overlap"),
            "{e}"
        );
        let mut preset = aspendos();
        preset.theatre.stage.windows_per_row = 70;
        let e = preset.theatre.check().unwrap_err();
        assert!(e.contains("overlap"), "{e}");
        let mut preset = aspendos();
        preset.theatre.stage.outer_wall_m = 9.0;
        assert!(preset.theatre.check().unwrap_err().contains("hall"));
    }
}
