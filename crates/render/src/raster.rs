//! A z-buffered software rasteriser: filled triangles and thick 3D lines on an RGB canvas,
//! drawn at a multiple of the final size and box-filtered down (anti-aliasing).

use crate::camera::Projected;

/// RGB in `[0, 1]` per pixel, with the inverse depth of what is drawn there (0 = nothing).
pub struct Canvas {
    width: usize,
    height: usize,
    color: Vec<[f64; 3]>,
    inv_depth: Vec<f64>,
}

/// Lines win the depth test against surfaces this much (relative) nearer than them, so that
/// an edge lying on a face is seen.
const LINE_DEPTH_BIAS: f64 = 2e-3;

impl Canvas {
    /// A canvas of `width × height` pixels filled with `background`.
    pub fn new(width: usize, height: usize, background: [f64; 3]) -> Self {
        Self {
            width,
            height,
            color: vec![background; width * height],
            inv_depth: vec![0.0; width * height],
        }
    }

    /// Fills the triangle `p` with `shade(w)`, `w` the perspective-correct barycentric
    /// weights of the pixel's point, where it is nearer than what is there.
    pub fn triangle(&mut self, p: [Projected; 3], shade: impl Fn([f64; 3]) -> [f64; 3]) {
        let area = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[2].x - p[0].x) * (p[1].y - p[0].y);
        if area.abs() < 1e-12 || p.iter().any(|q| !(q.x.is_finite() && q.y.is_finite())) {
            return;
        }
        let x0 = p
            .iter()
            .map(|q| q.x)
            .fold(f64::MAX, f64::min)
            .floor()
            .max(0.0) as usize;
        let x1 = p
            .iter()
            .map(|q| q.x)
            .fold(f64::MIN, f64::max)
            .ceil()
            .max(0.0) as usize;
        let y0 = p
            .iter()
            .map(|q| q.y)
            .fold(f64::MAX, f64::min)
            .floor()
            .max(0.0) as usize;
        let y1 = p
            .iter()
            .map(|q| q.y)
            .fold(f64::MIN, f64::max)
            .ceil()
            .max(0.0) as usize;
        let edge = |a: Projected, b: Projected, x: f64, y: f64| {
            (b.x - a.x) * (y - a.y) - (x - a.x) * (b.y - a.y)
        };
        for j in y0..y1.min(self.height) {
            let y = j as f64 + 0.5;
            for i in x0..x1.min(self.width) {
                let x = i as f64 + 0.5;
                let w = [
                    edge(p[1], p[2], x, y) / area,
                    edge(p[2], p[0], x, y) / area,
                    edge(p[0], p[1], x, y) / area,
                ];
                if w.iter().any(|&v| v < -1e-9) {
                    continue;
                }
                let inv: f64 = (0..3).map(|k| w[k] * p[k].inv_depth).sum();
                let k = j * self.width + i;
                if inv <= self.inv_depth[k] {
                    continue;
                }
                let correct: [f64; 3] = std::array::from_fn(|c| w[c] * p[c].inv_depth / inv);
                self.inv_depth[k] = inv;
                self.color[k] = shade(correct);
            }
        }
    }

    /// A line of `radius` pixels from `a` to `b` in `color`, hidden where a surface is nearer.
    pub fn line(&mut self, a: Projected, b: Projected, radius: f64, color: [f64; 3]) {
        if ![a.x, a.y, b.x, b.y].iter().all(|v| v.is_finite()) {
            return;
        }
        let len = ((b.x - a.x).powi(2) + (b.y - a.y).powi(2)).sqrt();
        let steps = (len / (0.5 * radius.max(0.5))).ceil().max(1.0) as usize;
        let r = radius.max(0.5);
        let reach = r.ceil() as isize;
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            let (cx, cy) = (a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
            let inv = (a.inv_depth + t * (b.inv_depth - a.inv_depth)) * (1.0 + LINE_DEPTH_BIAS);
            let (ci, cj) = (cx.floor() as isize, cy.floor() as isize);
            for dj in -reach..=reach {
                for di in -reach..=reach {
                    let (i, j) = (ci + di, cj + dj);
                    if i < 0 || j < 0 || i as usize >= self.width || j as usize >= self.height {
                        continue;
                    }
                    let (px, py) = (i as f64 + 0.5 - cx, j as f64 + 0.5 - cy);
                    if px * px + py * py > r * r {
                        continue;
                    }
                    let k = j as usize * self.width + i as usize;
                    if inv >= self.inv_depth[k] {
                        self.inv_depth[k] = inv;
                        self.color[k] = color;
                    }
                }
            }
        }
    }

    /// The canvas reduced by `factor` (mean of each `factor × factor` block), as sRGB bytes.
    pub fn downsample(&self, factor: usize) -> (usize, usize, Vec<u8>) {
        let (w, h) = (self.width / factor, self.height / factor);
        let mut out = Vec::with_capacity(w * h * 3);
        let n = (factor * factor) as f64;
        for j in 0..h {
            for i in 0..w {
                let mut sum = [0.0; 3];
                for dj in 0..factor {
                    for di in 0..factor {
                        let c = self.color[(j * factor + dj) * self.width + i * factor + di];
                        for k in 0..3 {
                            sum[k] += c[k];
                        }
                    }
                }
                out.extend(sum.map(|v| (v / n * 255.0).round().clamp(0.0, 255.0) as u8));
            }
        }
        (w, h, out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: f64, y: f64, inv_depth: f64) -> Projected {
        Projected { x, y, inv_depth }
    }

    #[test]
    fn nearer_triangle_hides_the_farther_one_whatever_the_order() {
        for near_first in [true, false] {
            let mut c = Canvas::new(20, 20, [1.0; 3]);
            let tri = [at(0.0, 0.0, 0.0), at(20.0, 0.0, 0.0), at(0.0, 20.0, 0.0)];
            let with = |d: f64| tri.map(|p| Projected { inv_depth: d, ..p });
            let (near, far) = (with(0.5), with(0.25));
            if near_first {
                c.triangle(near, |_| [1.0, 0.0, 0.0]);
                c.triangle(far, |_| [0.0, 0.0, 1.0]);
            } else {
                c.triangle(far, |_| [0.0, 0.0, 1.0]);
                c.triangle(near, |_| [1.0, 0.0, 0.0]);
            }
            assert_eq!(c.color[2 * 20 + 2], [1.0, 0.0, 0.0]);
            // outside the triangle: background
            assert_eq!(c.color[19 * 20 + 19], [1.0; 3]);
        }
    }

    #[test]
    fn weights_are_perspective_correct() {
        // inverse depths 1 and 1/3 at the ends of an edge: the screen midpoint lies at a
        // quarter of the 3D segment (depth 1.5 between depths 1 and 3)
        let mut c = Canvas::new(40, 4, [0.0; 3]);
        let tri = [
            at(0.0, -100.0, 1.0),
            at(40.0, 0.0, 1.0 / 3.0),
            at(0.0, 100.0, 1.0),
        ];
        c.triangle(tri, |w| [w[1], 0.0, 0.0]);
        let mid = c.color[2 * 40 + 19][0];
        // pixel centre x = 19.5: screen fraction s = 19.5/40 of the way to vertex 1
        let s: f64 = 19.5 / 40.0;
        let expected = s / 3.0 / ((1.0 - s) + s / 3.0);
        assert!((mid - expected).abs() < 1e-9, "{mid} {expected}");
    }

    #[test]
    fn downsample_averages_blocks() {
        let mut c = Canvas::new(2, 2, [0.0; 3]);
        c.color[0] = [1.0; 3];
        let (w, h, px) = c.downsample(2);
        assert_eq!((w, h), (1, 1));
        assert_eq!(px, vec![64, 64, 64]);
    }
}
