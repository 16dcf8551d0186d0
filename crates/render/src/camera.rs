//! A perspective camera looking at a box, and the map from its image plane to pixels.

/// A point or direction in world coordinates (x, y, z = height).
pub type Vec3 = [f64; 3];

pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub fn normalize(a: Vec3) -> Vec3 {
    let n = dot(a, a).sqrt();
    if n == 0.0 { a } else { a.map(|v| v / n) }
}

/// A point seen by the camera: pixel position and inverse depth (larger is nearer).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projected {
    /// Pixel column (may be fractional or outside the image).
    pub x: f64,
    /// Pixel row, downwards.
    pub y: f64,
    /// 1 / distance along the viewing direction.
    pub inv_depth: f64,
}

/// Pinhole camera at `eye` looking at `target` with +z up, its image plane scaled and shifted
/// so that a given box fills a given pixel rectangle.
#[derive(Debug, Clone)]
pub struct Camera {
    eye: Vec3,
    right: Vec3,
    up: Vec3,
    forward: Vec3,
    scale: f64,
    offset: [f64; 2],
}

impl Camera {
    /// The camera at azimuth `azimuth_deg` and elevation `elevation_deg` (as in matplotlib:
    /// azimuth −60°, elevation 30° looks from the front right, +x to the right and +y into
    /// the picture), `distance` box diagonals from the box centre, fitted so that the box
    /// `lo..hi` fills the pixel rectangle `(left, top, width, height)` as far as its shape
    /// allows, centred.
    pub fn looking_at_box(
        lo: Vec3,
        hi: Vec3,
        azimuth_deg: f64,
        elevation_deg: f64,
        distance: f64,
        rect: (f64, f64, f64, f64),
    ) -> Self {
        let centre: Vec3 = std::array::from_fn(|i| 0.5 * (lo[i] + hi[i]));
        let diagonal = dot(sub(hi, lo), sub(hi, lo)).sqrt().max(1e-9);
        let (az, el) = (azimuth_deg.to_radians(), elevation_deg.to_radians());
        let dir = [el.cos() * az.cos(), el.cos() * az.sin(), el.sin()];
        let eye = std::array::from_fn(|i| centre[i] + distance * diagonal * dir[i]);
        let forward = normalize(sub(centre, eye));
        let right = normalize(cross(forward, [0.0, 0.0, 1.0]));
        let up = cross(right, forward);
        let mut cam = Self {
            eye,
            right,
            up,
            forward,
            scale: 1.0,
            offset: [0.0, 0.0],
        };
        let corners = (0..8).map(|k| {
            let pick = |i: usize| if k >> i & 1 == 0 { lo[i] } else { hi[i] };
            cam.project([pick(0), pick(1), pick(2)])
        });
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in corners {
            (x0, x1, y0, y1) = (x0.min(p.x), x1.max(p.x), y0.min(p.y), y1.max(p.y));
        }
        let (left, top, width, height) = rect;
        let scale = (width / (x1 - x0).max(1e-12)).min(height / (y1 - y0).max(1e-12));
        cam.scale = scale;
        cam.offset = [
            left + 0.5 * (width - scale * (x1 - x0)) - scale * x0,
            top + 0.5 * (height - scale * (y1 - y0)) - scale * y0,
        ];
        cam
    }

    /// Where `p` appears.
    pub fn project(&self, p: Vec3) -> Projected {
        let d = sub(p, self.eye);
        let depth = dot(d, self.forward).max(1e-9);
        Projected {
            x: self.offset[0] + self.scale * dot(d, self.right) / depth,
            y: self.offset[1] - self.scale * dot(d, self.up) / depth,
            inv_depth: 1.0 / depth,
        }
    }

    /// The camera position.
    pub fn eye(&self) -> Vec3 {
        self.eye
    }

    /// The same camera drawing into an image `factor` times larger.
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            scale: self.scale * factor,
            offset: self.offset.map(|o| o * factor),
            ..self.clone()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_fits_the_rectangle_and_nearer_is_larger_inverse_depth() {
        let cam = Camera::looking_at_box(
            [0.0; 3],
            [10.0, 10.0, 5.0],
            -60.0,
            30.0,
            2.0,
            (10.0, 20.0, 300.0, 200.0),
        );
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for k in 0..8 {
            let p = cam.project([
                (k & 1) as f64 * 10.0,
                (k >> 1 & 1) as f64 * 10.0,
                (k >> 2 & 1) as f64 * 5.0,
            ]);
            xs.push(p.x);
            ys.push(p.y);
        }
        let span = |v: &[f64]| {
            let lo = v.iter().cloned().fold(f64::MAX, f64::min);
            let hi = v.iter().cloned().fold(f64::MIN, f64::max);
            (lo, hi)
        };
        let ((x0, x1), (y0, y1)) = (span(&xs), span(&ys));
        assert!(x0 >= 10.0 - 1e-9 && x1 <= 310.0 + 1e-9 && y0 >= 20.0 - 1e-9 && y1 <= 220.0 + 1e-9);
        // one direction is filled exactly
        assert!(((x1 - x0) - 300.0).abs() < 1e-6 || ((y1 - y0) - 200.0).abs() < 1e-6);
        // azimuth −60°: +x goes right on the picture, +z goes up
        assert!(cam.project([10.0, 0.0, 0.0]).x > cam.project([0.0, 0.0, 0.0]).x);
        assert!(cam.project([0.0, 0.0, 5.0]).y < cam.project([0.0, 0.0, 0.0]).y);
        // the corner (10, 0, 5) faces the eye: nearer than (0, 10, 0)
        assert!(cam.project([10.0, 0.0, 5.0]).inv_depth > cam.project([0.0, 10.0, 0.0]).inv_depth);
        // perspective: equal lengths look shorter further away
        let near = cam.project([10.0, 0.0, 1.0]).y - cam.project([10.0, 0.0, 0.0]).y;
        let far = cam.project([0.0, 10.0, 1.0]).y - cam.project([0.0, 10.0, 0.0]).y;
        assert!(near.abs() > far.abs() * 1.05, "{near} {far}");
    }
}
