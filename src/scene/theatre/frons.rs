//! The scaenae frons in the theatre's local frame (its wall in the plane x = `frons_x_m`,
//! facing −X, the orchestra): the wall in three storeys with the five doors cut through it,
//! two superposed orders of aediculae (paired columns on a pedestal, an entablature projecting
//! over each pair), pediments over the second storey (triangular and segmental alternating, the
//! central one largest), the blind windows of the upper storeys and the top storey's piers.
//! Only what casts a shadow is modelled: depths and projections, no moulding profiles.

use glam::Vec3;
use serde::Deserialize;

use super::params::TheatreParams;
use super::shapes::{Span, box_inside, cuboid_faces, face, part, quad, x_rect_minus};
use crate::scene::{Mesh, Role};

/// Sizes of the scaenae frons's openings and orders (metres). Sources and estimates beside
/// them in the preset's `[theatre.frons]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct FronsParams {
    /// Door axes apart, along the frons.
    pub door_spacing_m: f32,
    pub door_width_m: f32,
    pub door_height_m: f32,
    pub central_door_width_m: f32,
    pub central_door_height_m: f32,
    /// Depth of the door reveals (the wall's thickness at the doors).
    pub door_depth_m: f32,
    pub column_diameter_m: f32,
    /// Axis-to-axis distance of the two columns of a pair.
    pub column_pair_m: f32,
    pub pedestal_height_m: f32,
    pub entablature_height_m: f32,
    /// Projection of the continuous entablature from the wall.
    pub entablature_depth_m: f32,
    /// Projection of the aediculae (pedestal, ressaut) from the wall.
    pub aedicula_depth_m: f32,
    pub pediment_height_m: f32,
    pub central_pediment_height_m: f32,
    pub window_width_m: f32,
    pub window_height_m: f32,
    pub window_depth_m: f32,
    /// Piers of the top storey (widths along the frons, projection).
    pub top_pier_width_m: f32,
    pub top_pier_depth_m: f32,
    /// Sides of each column's polygon (4: square piers).
    pub column_sides: usize,
    /// Pieces of a segmental pediment's arc.
    pub arc_pieces: usize,
}

impl Default for FronsParams {
    fn default() -> Self {
        FronsParams {
            door_spacing_m: 11.0,
            door_width_m: 2.2,
            door_height_m: 3.6,
            central_door_width_m: 3.4,
            central_door_height_m: 4.6,
            door_depth_m: 1.5,
            column_diameter_m: 0.75,
            column_pair_m: 1.5,
            pedestal_height_m: 1.3,
            entablature_height_m: 1.0,
            entablature_depth_m: 1.0,
            aedicula_depth_m: 2.0,
            pediment_height_m: 1.4,
            central_pediment_height_m: 2.4,
            window_width_m: 1.3,
            window_height_m: 2.4,
            window_depth_m: 0.35,
            top_pier_width_m: 1.2,
            top_pier_depth_m: 0.6,
            column_sides: 8,
            arc_pieces: 8,
        }
    }
}

impl FronsParams {
    /// Refuses sizes the frons cannot be built from (`t`: the theatre around it).
    pub fn check(&self, t: &TheatreParams) -> Result<(), String> {
        let f = self;
        for (name, v) in [
            ("door_spacing_m", f.door_spacing_m),
            ("door_width_m", f.door_width_m),
            ("door_height_m", f.door_height_m),
            ("central_door_width_m", f.central_door_width_m),
            ("central_door_height_m", f.central_door_height_m),
            ("door_depth_m", f.door_depth_m),
            ("column_diameter_m", f.column_diameter_m),
            ("column_pair_m", f.column_pair_m),
            ("pedestal_height_m", f.pedestal_height_m),
            ("entablature_height_m", f.entablature_height_m),
            ("entablature_depth_m", f.entablature_depth_m),
            ("aedicula_depth_m", f.aedicula_depth_m),
            ("pediment_height_m", f.pediment_height_m),
            ("central_pediment_height_m", f.central_pediment_height_m),
            ("window_width_m", f.window_width_m),
            ("window_height_m", f.window_height_m),
            ("window_depth_m", f.window_depth_m),
            ("top_pier_width_m", f.top_pier_width_m),
            ("top_pier_depth_m", f.top_pier_depth_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!(
                    "[theatre.frons] {name} = {v}: expected a positive number of metres"
                ));
            }
        }
        if !(3..=64).contains(&f.column_sides) || !(2..=64).contains(&f.arc_pieces) {
            return Err(format!(
                "[theatre.frons] column_sides = {}, arc_pieces = {}: expected 3–64 and 2–64",
                f.column_sides, f.arc_pieces
            ));
        }
        if t.scaenae_doors == 0 || t.scaenae_doors > 15 {
            return Err(format!(
                "scaenae_doors = {}: expected 1–15",
                t.scaenae_doors
            ));
        }
        let orders = t.scaenae_column_orders;
        if orders == 0 || orders > 2 || t.scaenae_storeys != orders + 1 {
            return Err(format!(
                "scaenae_column_orders = {orders}, scaenae_storeys = {}: expected 1 or 2 orders and one storey more than orders (the top storey of piers)",
                t.scaenae_storeys
            ));
        }
        if t.scaenae_columns != 4 * t.scaenae_doors * orders {
            return Err(format!(
                "scaenae_columns = {}: expected 4 × scaenae_doors × scaenae_column_orders = {} (a pair of columns each side of each door, in each order)",
                t.scaenae_columns,
                4 * t.scaenae_doors * orders
            ));
        }
        if f.entablature_depth_m >= f.aedicula_depth_m
            || f.aedicula_depth_m >= t.pulpitum_depth_m
            || f.column_diameter_m >= f.column_pair_m
        {
            return Err(format!(
                "[theatre.frons] entablature_depth_m {} < aedicula_depth_m {} < pulpitum_depth_m {} and column_diameter_m {} < column_pair_m {} expected",
                f.entablature_depth_m,
                f.aedicula_depth_m,
                t.pulpitum_depth_m,
                f.column_diameter_m,
                f.column_pair_m
            ));
        }
        let storey = t.stage_height_m / t.scaenae_storeys as f32;
        let order_room = storey - t.pulpitum_height_m;
        let needed = f.pedestal_height_m + f.entablature_height_m + 1.0;
        if order_room < needed
            || f.central_door_height_m.max(f.door_height_m)
                > storey - f.entablature_height_m - t.pulpitum_height_m - 0.3
            || f.central_pediment_height_m.max(f.pediment_height_m) > 0.8 * storey
        {
            return Err(format!(
                "stage_height_m {} in {} storeys leaves {storey:.2} m a storey: expected room for a pedestal, a column ≥ 1 m and an entablature ({needed:.2} m over the pulpitum), the doors under the first entablature and the pediments within the top storey",
                t.stage_height_m, t.scaenae_storeys
            ));
        }
        let layout = Layout::new(t, f);
        let (lo, hi) = layout.extent_z();
        if lo < -0.5 * t.pulpitum_length_m || hi > 0.5 * t.pulpitum_length_m {
            return Err(format!(
                "[theatre.frons] door_spacing_m {} with {} doors puts the aediculae over z {lo:.2}–{hi:.2} m: expected them within the pulpitum's ±{:.2} m",
                f.door_spacing_m,
                t.scaenae_doors,
                0.5 * t.pulpitum_length_m
            ));
        }
        if layout.pairs.windows(2).any(|w| w[0].1 >= w[1].0) {
            return Err(format!(
                "[theatre.frons] door_spacing_m {}: the aediculae of neighbouring doors overlap: expected a wider spacing or narrower doors",
                f.door_spacing_m
            ));
        }
        Ok(())
    }

    /// An upper bound of the quads the frons needs.
    pub fn quad_bound(&self, t: &TheatreParams) -> usize {
        let doors = t.scaenae_doors.min(64);
        let holes = doors * 3 + 64;
        // The wall cut at every hole's edges, the orders, pediments and piers.
        (2 * holes + 2) * (2 * holes + 2)
            + t.scaenae_columns.min(1024) * (self.column_sides.min(64) + 2)
            + doors * 4 * (12 + 2 * self.arc_pieces.min(64))
            + 256 * 6
    }
}

/// Where the frons's elements stand along it (z, metres): doors, aediculae.
pub struct Layout {
    /// Each door: centre z, width, height.
    pub doors: Vec<(f32, f32, f32)>,
    /// Each aedicula (a pair of columns): its z span (the ressaut's), in order along z.
    pub pairs: Vec<Span>,
}

impl Layout {
    /// The layout of `t`'s frons: doors on axes `door_spacing_m` apart, the central one in the
    /// theatre's axis; a pair of columns each side of each door.
    pub fn new(t: &TheatreParams, f: &FronsParams) -> Layout {
        let n = t.scaenae_doors;
        let mid = (n as f32 - 1.0) * 0.5;
        let central = |k: usize| n % 2 == 1 && k == n / 2;
        let doors: Vec<(f32, f32, f32)> = (0..n)
            .map(|k| {
                let z = (k as f32 - mid) * f.door_spacing_m;
                if central(k) {
                    (z, f.central_door_width_m, f.central_door_height_m)
                } else {
                    (z, f.door_width_m, f.door_height_m)
                }
            })
            .collect();
        let half_pair = 0.5 * f.column_pair_m + 0.5 * f.column_diameter_m + 0.15;
        let mut pairs = Vec::new();
        for &(z, w, _) in &doors {
            let c = 0.5 * w + 0.5 + half_pair;
            pairs.push((z - c - half_pair, z - c + half_pair));
            pairs.push((z + c - half_pair, z + c + half_pair));
        }
        Layout { doors, pairs }
    }

    /// The z span the aediculae cover.
    pub fn extent_z(&self) -> Span {
        (
            self.pairs.first().map_or(0.0, |p| p.0),
            self.pairs.last().map_or(0.0, |p| p.1),
        )
    }

    /// The index of the central door, if the count is odd.
    pub fn central(&self) -> Option<usize> {
        (self.doors.len() % 2 == 1).then_some(self.doors.len() / 2)
    }
}

/// What the frons's builder reports for tests and neighbours: door openings as (z span, y
/// span), the pediments as (z span, apex y, segmental).
pub struct Built {
    /// Door openings in the wall plane.
    pub doors: Vec<(Span, Span)>,
    /// Pediments: z span, apex height, whether segmental.
    pub pediments: Vec<(Span, f32, bool)>,
    /// Blind windows in the wall plane.
    pub windows: Vec<(Span, Span)>,
    /// Top-storey piers' z spans.
    pub piers: Vec<Span>,
}

/// Appends the scaenae frons: the wall (part `scaenae_frons`), the doors' reveals
/// (`scaenae_doors`), the orders (`scaenae_columns`), pediments (`scaenae_pediments`).
pub fn build(m: &mut Mesh, t: &TheatreParams, x_wall: f32, wall_z: Span) -> Built {
    let f = &t.frons;
    let lay = Layout::new(t, f);
    let h = t.stage_height_m;
    let storey = h / t.scaenae_storeys as f32;
    let ph = t.pulpitum_height_m;
    let orders = t.scaenae_column_orders;
    let centre = lay.central();

    // Openings: doors on the stage floor; a blind window over each door in the upper order's
    // storey and between the top storey's piers.
    let doors: Vec<(Span, Span)> = lay
        .doors
        .iter()
        .map(|&(z, w, dh)| ((z - 0.5 * w, z + 0.5 * w), (ph, ph + dh)))
        .collect();
    let mut windows: Vec<(Span, Span)> = Vec::new();
    if orders == 2 {
        let y0 = storey + f.pedestal_height_m + 0.4;
        for (k, &(z, _, _)) in lay.doors.iter().enumerate() {
            let grow = if Some(k) == centre { 1.3 } else { 1.0 };
            let (w, wh) = (f.window_width_m * grow, f.window_height_m * grow);
            windows.push(((z - 0.5 * w, z + 0.5 * w), (y0, y0 + wh)));
        }
    }
    // Pediments over the top order: one per aedicula, the two beside the central door joined
    // under the largest; triangular and segmental alternating outwards from the centre.
    let top_order_y = orders as f32 * storey;
    let mut pediments: Vec<(Span, f32, bool)> = Vec::new();
    let np = lay.pairs.len();
    let mut k = 0;
    while k < np {
        let door = k / 2;
        if Some(door) == centre && k % 2 == 0 {
            let span = (lay.pairs[k].0, lay.pairs[k + 1].1);
            pediments.push((span, top_order_y + f.central_pediment_height_m, false));
            k += 2;
            continue;
        }
        // Distance from the centre, in aediculae: 1 next to the central pair.
        let from_centre = if k < np / 2 {
            np / 2 - 1 - k
        } else {
            k - np / 2
        };
        let segmental = from_centre % 2 == 1;
        pediments.push((lay.pairs[k], top_order_y + f.pediment_height_m, segmental));
        k += 1;
    }
    // Top storey: piers over the gaps between pediments (and beyond the outer ones), blind
    // windows between neighbouring piers over the pediments' gaps.
    let mut piers: Vec<Span> = Vec::new();
    let (ext_lo, ext_hi) = lay.extent_z();
    let pw = f.top_pier_width_m;
    let mut gaps: Vec<Span> = vec![(ext_lo - 2.0 * pw, ext_lo - 0.3)];
    for w in pediments.windows(2) {
        gaps.push((w[0].0.1 + 0.3, w[1].0.0 - 0.3));
    }
    gaps.push((ext_hi + 0.3, ext_hi + 2.0 * pw));
    for g in &gaps {
        if g.1 - g.0 >= pw {
            let c = 0.5 * (g.0 + g.1);
            piers.push((c - 0.5 * pw, c + 0.5 * pw));
        }
    }
    let top_y0 = top_order_y + f.entablature_height_m.min(0.6 * storey);
    if orders == 2 {
        let y0 = top_y0 + f.central_pediment_height_m.max(f.pediment_height_m) + 0.5;
        let wh = f.window_height_m.min(h - y0 - 0.6);
        for p in &pediments {
            let c = 0.5 * (p.0.0 + p.0.1);
            let w = f.window_width_m;
            if wh > 0.5 {
                windows.push(((c - 0.5 * w, c + 0.5 * w), (y0, y0 + wh)));
            }
        }
    }

    // The wall, less the openings; the doors' reveals and the windows' recesses.
    let wall = part(m, "scaenae_frons", Role::Receiver, t.stone_albedo);
    let holes: Vec<(Span, Span)> = doors.iter().chain(&windows).copied().collect();
    x_rect_minus(m, wall, x_wall, wall_z, (0.0, h), &holes, -Vec3::X);
    let reveals = part(m, "scaenae_doors", Role::Receiver, t.stone_albedo);
    for &(z, y) in &doors {
        recess(m, reveals, x_wall, z, y, f.door_depth_m);
    }
    for &(z, y) in &windows {
        recess(m, wall, x_wall, z, y, f.window_depth_m);
    }

    // The orders: pedestal, paired columns, the ressaut over them; the continuous entablature
    // between; on the top order the pediments stand on the ressauts.
    let columns = part(m, "scaenae_columns", Role::Occluder, t.marble_albedo);
    let xa = x_wall - f.aedicula_depth_m;
    let xe = x_wall - f.entablature_depth_m;
    let col_x = xa + 0.2 + 0.5 * f.column_diameter_m;
    let (zl, zh) = (
        wall_z.0.max(ext_lo - 3.0 * pw),
        wall_z.1.min(ext_hi + 3.0 * pw),
    );
    for o in 0..orders {
        let y0 = if o == 0 { ph } else { o as f32 * storey };
        let y1 = (o + 1) as f32 * storey;
        let ye = y1 - f.entablature_height_m;
        let yp = y0 + f.pedestal_height_m;
        let top = o + 1 == orders;
        // Continuous entablature: its back against the wall.
        cuboid_faces(
            m,
            columns,
            Vec3::new(xe, ye, zl),
            Vec3::new(x_wall, y1, zh),
            face::ALL & !face::POS_X,
        );
        for (k, &(z0, z1)) in lay.pairs.iter().enumerate() {
            // Pedestal: on the stage floor or the order below; back against the wall.
            cuboid_faces(
                m,
                columns,
                Vec3::new(xa + 0.1, y0, z0 + 0.1),
                Vec3::new(x_wall, yp, z1 - 0.1),
                face::ALL & !(face::POS_X | face::NEG_Y),
            );
            // The ressaut in front of the continuous entablature; on the top order its top is
            // the pediment's floor (neither drawn). The central pediment spans two
            // ressauts and the entablature between: that stretch gets a ressaut of its own.
            let joined = top && centre.is_some_and(|c| k / 2 == c);
            if !(joined && k % 2 == 1) {
                let z_end = if joined { lay.pairs[k + 1].1 } else { z1 };
                let faces = face::ALL & !face::POS_X & if top { !face::POS_Y } else { face::ALL };
                cuboid_faces(
                    m,
                    columns,
                    Vec3::new(xa, ye, z0),
                    Vec3::new(xe, y1, z_end),
                    faces,
                );
            }
            let zc = 0.5 * (z0 + z1);
            for s in [-0.5f32, 0.5] {
                column(
                    m,
                    columns,
                    Vec3::new(col_x, 0.0, zc + s * f.column_pair_m),
                    0.5 * f.column_diameter_m,
                    (yp, ye),
                    f.column_sides,
                );
            }
        }
    }
    let peds = part(m, "scaenae_pediments", Role::Occluder, t.marble_albedo);
    for &((z0, z1), apex, segmental) in &pediments {
        pediment(
            m,
            peds,
            (xa, x_wall),
            (z0, z1),
            (top_order_y, apex),
            segmental,
            f.arc_pieces,
        );
    }
    // Top-storey piers: on the top entablature, up to the crown (the stage building's roof
    // quad stops at the wall, so their tops share only an edge with it).
    for &(z0, z1) in &piers {
        cuboid_faces(
            m,
            columns,
            Vec3::new(x_wall - f.top_pier_depth_m, top_order_y, z0),
            Vec3::new(x_wall, h, z1),
            face::ALL & !(face::POS_X | face::NEG_Y),
        );
    }
    Built {
        doors,
        pediments,
        windows,
        piers,
    }
}

/// An opening's reveal behind the wall plane x = `x`: jambs, lintel soffit, sill and the back
/// at `depth` (a closed door leaf, a blind window's back), all facing into the opening.
pub fn recess(m: &mut Mesh, part_k: u32, x: f32, z: Span, y: Span, depth: f32) {
    box_inside(
        m,
        part_k,
        Vec3::new(x, y.0, z.0),
        Vec3::new(x + depth, y.1, z.1),
        face::ALL & !face::NEG_X,
    );
}

/// A column: the sides of a regular `sides`-gon prism of radius `r` about the vertical through
/// `axis` (x, z), from `y.0` to `y.1`; no caps (it stands on a pedestal and carries a ressaut).
pub fn column(m: &mut Mesh, part_k: u32, axis: Vec3, r: f32, y: Span, sides: usize) {
    let at = |k: usize, yy: f32| {
        let a = std::f32::consts::TAU * (k as f32 + 0.5) / sides as f32;
        Vec3::new(axis.x + r * a.cos(), yy, axis.z + r * a.sin())
    };
    for k in 0..sides {
        let (a, b) = (at(k, y.0), at(k + 1, y.0));
        let out = 0.5 * (a + b) - Vec3::new(axis.x, a.y, axis.z);
        quad(m, part_k, [a, b, at(k + 1, y.1), at(k, y.1)], out);
    }
}

/// A pediment over `z` on the floor `y.0`, apex `y.1`, from its front `x.0` back to the wall
/// `x.1` (no back, no floor: both stand against other faces): the tympanum's front and the
/// raking (or curved) roof.
pub fn pediment(
    m: &mut Mesh,
    part_k: u32,
    x: Span,
    z: Span,
    y: Span,
    segmental: bool,
    pieces: usize,
) {
    let (zc, hw, rise) = (0.5 * (z.0 + z.1), 0.5 * (z.1 - z.0), y.1 - y.0);
    // Profile points along z from z.0 to z.1 (the top line of the tympanum).
    let profile: Vec<(f32, f32)> = if segmental {
        // A circular segment through (±hw, 0) and (0, rise).
        let rad = (hw * hw + rise * rise) / (2.0 * rise);
        let half = (hw / rad).asin();
        (0..=pieces)
            .map(|k| {
                let a = -half + 2.0 * half * k as f32 / pieces as f32;
                (zc + rad * a.sin(), y.0 + rad * a.cos() - (rad - rise))
            })
            .collect()
    } else {
        vec![(z.0, y.0), (zc, y.1), (z.1, y.0)]
    };
    for w in profile.windows(2) {
        let ((za, ya), (zb, yb)) = (w[0], w[1]);
        // Front: a fan from the floor's midpoint.
        let base = Vec3::new(x.0, y.0, zc);
        let tri = [base, Vec3::new(x.0, ya, za), Vec3::new(x.0, yb, zb), base];
        quad(m, part_k, tri, -Vec3::X);
        // Roof piece.
        let out = Vec3::new(0.0, zb - za, -(yb - ya));
        let out = if out.y < 0.0 { -out } else { out };
        quad(
            m,
            part_k,
            [
                Vec3::new(x.0, ya, za),
                Vec3::new(x.0, yb, zb),
                Vec3::new(x.1, yb, zb),
                Vec3::new(x.1, ya, za),
            ],
            out,
        );
    }
    // The ends' bottom strips are the floor: left out.
    let _ = rise;
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;
    use crate::scene::theatre::{aspendos, build as build_theatre, parts::frons_x_m, probe};

    #[test]
    fn doors_are_openings_with_depth_and_the_wall_stands_between() {
        let preset = aspendos();
        let t = &preset.theatre;
        // Axis 90°: the local frame is the world frame.
        assert_eq!(t.axis_azimuth_deg, 90.0);
        let m = build_theatre(&preset, None).unwrap();
        let xs = frons_x_m(t);
        let lay = Layout::new(t, &t.frons);
        assert_eq!(lay.doors.len(), 5);
        let widest = lay.doors.iter().map(|d| d.1).fold(0.0, f32::max);
        assert_eq!(lay.doors[2].1, widest);
        assert!(lay.doors[2].2 > lay.doors[0].2 && lay.doors[2].1 > lay.doors[1].1);
        for &(z, w, h) in &lay.doors {
            // Through the middle of the door and near its jamb: past the wall plane to the
            // door's back, `door_depth_m` behind it.
            for (dz, dy) in [(0.0, 0.5 * h), (0.45 * w, 0.1 * h), (-0.45 * w, 0.9 * h)] {
                let o = Vec3::new(xs - 3.0, t.pulpitum_height_m + dy, z + dz);
                let (d, part) = probe::first(&m, o, Vec3::X).unwrap();
                assert_eq!(part, "scaenae_doors", "door at z {z}");
                assert!((d - 3.0 - t.frons.door_depth_m).abs() < 1e-3, "{d}");
            }
            // Just beside the door (inside the aedicula, between the pedestal and the
            // ressaut): the wall, in its plane.
            let o = Vec3::new(xs - 3.0, t.pulpitum_height_m + 0.5 * h, z + 0.5 * w + 0.3);
            let (d, part) = probe::first(&m, o, Vec3::X).unwrap();
            assert_eq!(part, "scaenae_frons");
            assert!((d - 3.0).abs() < 1e-3);
        }
    }

    #[test]
    fn two_orders_of_paired_columns_stand_on_pedestals() {
        let preset = aspendos();
        let t = &preset.theatre;
        let f = &t.frons;
        let m = build_theatre(&preset, None).unwrap();
        let xs = frons_x_m(t);
        let storey = t.stage_height_m / 3.0;
        let col_x = xs - f.aedicula_depth_m + 0.2 + 0.5 * f.column_diameter_m;
        let mut total = 0;
        for (o, y0) in [(0, t.pulpitum_height_m), (1, storey)] {
            // Mid-shaft, a ray along the frons: in and out of every column of the order.
            let y =
                0.5 * (y0 + f.pedestal_height_m + (o + 1) as f32 * storey - f.entablature_height_m);
            let hits = probe::hits(&m, Vec3::new(col_x, y, -60.0), Vec3::Z);
            let n = hits.iter().filter(|h| h.1 == "scaenae_columns").count();
            assert_eq!(n % 2, 0);
            total += n / 2;
            // The pedestal under each pair: a ray from the orchestra at pedestal height
            // meets it, aedicula_depth_m - 0.1 in front of the wall.
            let lay = Layout::new(t, f);
            for &(z0, z1) in &lay.pairs {
                let o3 = Vec3::new(xs - 3.0, y0 + 0.5 * f.pedestal_height_m, 0.5 * (z0 + z1));
                let (d, part) = probe::first(&m, o3, Vec3::X).unwrap();
                assert_eq!(part, "scaenae_columns");
                assert!((d - (3.0 - f.aedicula_depth_m + 0.1)).abs() < 1e-3, "{d}");
            }
        }
        assert_eq!(total, t.scaenae_columns);
        assert_eq!(total, 40);
    }

    #[test]
    fn pediments_alternate_over_the_second_storey_the_central_largest() {
        let preset = aspendos();
        let t = &preset.theatre;
        let f = &t.frons;
        let mut m = Mesh::default();
        let xs = frons_x_m(t);
        let built = build(&mut m, t, xs, (-50.0, 50.0));
        let floor = 2.0 * t.stage_height_m / 3.0;
        assert_eq!(built.pediments.len(), 9);
        let x = xs - f.aedicula_depth_m + 0.05;
        let top_at = |z: f32| {
            let (d, part) = probe::first(&m, Vec3::new(x, 40.0, z), -Vec3::Y).unwrap();
            assert_eq!(part, "scaenae_pediments", "z {z}");
            40.0 - d
        };
        let mut kinds = Vec::new();
        for &((z0, z1), apex, segmental) in &built.pediments {
            let zc = 0.5 * (z0 + z1);
            assert!((top_at(zc) - apex).abs() < 0.02);
            // A quarter of the way across: the triangle's rake is at half its rise, the
            // segment's arc above it.
            let q = top_at(0.75 * z0 + 0.25 * z1) - floor;
            let half = 0.5 * (apex - floor);
            if segmental {
                assert!(q > half + 0.05, "{q} {half}");
            } else {
                assert!((q - half).abs() < 0.02, "{q} {half}");
            }
            kinds.push(segmental);
        }
        // The central one: largest, widest, triangular, at the axis.
        let c = &built.pediments[4];
        assert!(!c.2 && (0.5 * (c.0.0 + c.0.1)).abs() < 1e-4);
        assert!(built.pediments.iter().all(|p| p.1 <= c.1));
        assert!(
            built
                .pediments
                .iter()
                .all(|p| p.0.1 - p.0.0 <= c.0.1 - c.0.0)
        );
        // Alternating outwards from the centre, symmetric.
        for k in 0..4 {
            assert_ne!(kinds[k], kinds[k + 1]);
            assert_eq!(kinds[k], kinds[8 - k]);
        }
        assert!(!built.piers.is_empty());
        // The top storey's piers rise to the crown, above any roof springing in that storey.
        let pz = 0.5 * (built.piers[0].0 + built.piers[0].1);
        let (d, _) = probe::first(&m, Vec3::new(xs - 0.3, 40.0, pz), -Vec3::Y).unwrap();
        assert!((40.0 - d - t.stage_height_m).abs() < 1e-3);
        // Blind windows: recessed, not through.
        for &((z0, z1), (y0, y1)) in &built.windows {
            let o = Vec3::new(xs - 0.5, 0.5 * (y0 + y1), 0.5 * (z0 + z1));
            let (d, _) = probe::first(&m, o, Vec3::X).unwrap();
            assert!((d - 0.5 - f.window_depth_m).abs() < 1e-3);
        }
    }
}
