//! Möller–Trumbore ray–triangle intersection (1997) on triangles stored as (v0, e1, e2):
//! both faces, `0 < t < t_max`. The one test both structures run.

use glam::Vec3;

/// A triangle as vertex 0 and its two edges.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Triangle {
    /// Vertex 0.
    pub v0: Vec3,
    /// v1 − v0.
    pub e1: Vec3,
    /// v2 − v0.
    pub e2: Vec3,
}

impl Triangle {
    /// From three vertices.
    pub fn new(a: Vec3, b: Vec3, c: Vec3) -> Triangle {
        Triangle {
            v0: a,
            e1: b - a,
            e2: c - a,
        }
    }

    /// Bounds (min, max).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let (b, c) = (self.v0 + self.e1, self.v0 + self.e2);
        (self.v0.min(b).min(c), self.v0.max(b).max(c))
    }

    /// Centroid.
    pub fn centroid(&self) -> Vec3 {
        self.v0 + (self.e1 + self.e2) / 3.0
    }

    /// `(t, u, v)` of the hit, if `0 < t < t_max` and inside (edges included).
    #[inline(always)]
    pub fn intersect(&self, o: Vec3, d: Vec3, t_max: f32) -> Option<(f32, f32, f32)> {
        self.intersect_range(o, d, 0.0, t_max)
    }

    /// `(t, u, v)` of the hit, if `t_min < t < t_max` and inside (edges included).
    #[inline(always)]
    pub fn intersect_range(
        &self,
        o: Vec3,
        d: Vec3,
        t_min: f32,
        t_max: f32,
    ) -> Option<(f32, f32, f32)> {
        let p = d.cross(self.e2);
        let det = self.e1.dot(p);
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let inv = 1.0 / det;
        let s = o - self.v0;
        let u = s.dot(p) * inv;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let q = s.cross(self.e1);
        let v = d.dot(q) * inv;
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        let t = self.e2.dot(q) * inv;
        (t > t_min && t < t_max).then_some((t, u, v))
    }
}
