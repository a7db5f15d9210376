//! Axis-aligned bounding boxes.

use glam::Vec3;

/// Axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lowest corner: the smallest x, y and z inside the box.
    pub min: Vec3,
    /// Highest corner: the largest x, y and z inside the box.
    pub max: Vec3,
}

impl Aabb {
    /// The box from `min` to `max` (empty where any `min` exceeds `max`).
    pub fn new(min: Vec3, max: Vec3) -> Self {
        Self { min, max }
    }

    /// The empty box: `include` of any point gives that point.
    pub const EMPTY: Aabb = Aabb {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    /// Grows the box to contain `p`.
    pub fn include(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    /// The smallest box containing both boxes.
    pub fn union(&self, other: &Aabb) -> Aabb {
        Aabb::new(self.min.min(other.min), self.max.max(other.max))
    }

    /// True when the box holds no point: `min` exceeds `max` on some axis
    /// (or either is NaN), as for [`Aabb::EMPTY`].
    pub fn is_empty(&self) -> bool {
        !(self.min.x <= self.max.x && self.min.y <= self.max.y && self.min.z <= self.max.z)
    }

    /// The middle of the box.
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// Extent along each axis, `max - min`.
    pub fn size(&self) -> Vec3 {
        self.max - self.min
    }

    /// The eight corners; bit 0 of the index picks max x, bit 1 max y,
    /// bit 2 max z.
    pub fn corners(&self) -> [Vec3; 8] {
        let (a, b) = (self.min, self.max);
        [
            Vec3::new(a.x, a.y, a.z),
            Vec3::new(b.x, a.y, a.z),
            Vec3::new(a.x, b.y, a.z),
            Vec3::new(b.x, b.y, a.z),
            Vec3::new(a.x, a.y, b.z),
            Vec3::new(b.x, a.y, b.z),
            Vec3::new(a.x, b.y, b.z),
            Vec3::new(b.x, b.y, b.z),
        ]
    }
}

impl Aabb {
    /// The point of the box nearest to `p` (`p` itself when inside).
    pub fn closest_point(&self, p: Vec3) -> Vec3 {
        p.clamp(self.min, self.max)
    }

    /// The box around this one moved by `m` (its eight corners).
    pub fn transformed(&self, m: &glam::Mat4) -> Aabb {
        if self.is_empty() {
            return *self;
        }
        let mut out = Aabb::EMPTY;
        for c in self.corners() {
            out.include(m.transform_point3(c));
        }
        out
    }

    /// Distance from `p` to the box (0 inside).
    pub fn distance_to(&self, p: Vec3) -> f32 {
        if self.is_empty() {
            return f32::INFINITY;
        }
        self.closest_point(p).distance(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_is_zero_inside_and_euclidean_outside() {
        let b = Aabb::new(Vec3::ZERO, Vec3::ONE);
        assert_eq!(b.distance_to(Vec3::splat(0.5)), 0.0);
        assert!((b.distance_to(Vec3::new(4.0, 0.5, 5.0)) - 5.0).abs() < 1e-6);
        assert_eq!(Aabb::EMPTY.distance_to(Vec3::ZERO), f32::INFINITY);
    }
}
