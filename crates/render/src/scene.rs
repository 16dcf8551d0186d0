//! The two pictures: what is drawn where.

use plotters::style::text_anchor::{HPos, VPos};
use roughness::HeightMap;

use crate::annotate::{ColourBar, Label, annotate, nice_ticks, tick_text};
use crate::camera::{Camera, Vec3, cross, dot, normalize, sub};
use crate::colormap::viridis;
use crate::raster::Canvas;
use crate::{BrokenBeam, Image, RenderError, View, check_size};

/// The canvas is drawn at this multiple of the image size, then averaged down.
const SUPERSAMPLE: usize = 3;
/// matplotlib's default 3D view.
const AZIMUTH_DEG: f64 = -60.0;
const ELEVATION_DEG: f64 = 30.0;
/// Camera distance in box diagonals: close enough for a visible perspective.
const DISTANCE: f64 = 2.2;
/// Direction towards the light: from above, a little to the front right, so that both walls
/// facing the camera are lit, the front one more.
const LIGHT: Vec3 = [0.35, -0.55, 1.2];
/// Share of the light that reaches faces turned away from it.
const AMBIENT: f64 = 0.3;
const BACKGROUND: [f64; 3] = [1.0, 1.0, 1.0];
const WALL_GREY: f64 = 0.92;
const FRAME_GREY: [f64; 3] = [0.45, 0.45, 0.45];

/// Pixel rectangles of the picture: the 3D box, the colour bar, the title line.
struct Layout {
    plot: (f64, f64, f64, f64),
    bar: (i32, i32, i32, i32),
    title_y: f64,
    font: f64,
}

fn layout(view: &View) -> Layout {
    let (w, h) = (view.width as f64, view.height as f64);
    let font = (h / 40.0).clamp(11.0, 22.0);
    let top = if view.title.is_empty() {
        0.04 * h
    } else {
        2.2 * font
    };
    let bar_w = (0.025 * w).max(10.0);
    let bar_left = w - 0.12 * w - bar_w;
    let plot_left = 0.12 * w;
    let plot_top = top + 0.06 * h;
    Layout {
        plot: (
            plot_left,
            plot_top,
            bar_left - 0.06 * w - plot_left,
            h - plot_top - 0.13 * h,
        ),
        bar: (
            bar_left as i32,
            (top + 0.12 * h) as i32,
            bar_w as i32,
            (h - top - 0.3 * h) as i32,
        ),
        title_y: 0.6 * font,
        font,
    }
}

/// The camera of a picture of the box `lo..hi` in `view`.
pub(crate) fn camera(lo: Vec3, hi: Vec3, view: &View) -> Camera {
    Camera::looking_at_box(
        lo,
        hi,
        AZIMUTH_DEG,
        ELEVATION_DEG,
        DISTANCE,
        layout(view).plot,
    )
}

/// Lambert shading of a face with normal `n` (turned towards the eye).
fn shade(n: Vec3, towards_eye: Vec3) -> f64 {
    let n = normalize(n);
    let n = if dot(n, towards_eye) < 0.0 {
        n.map(|v| -v)
    } else {
        n
    };
    AMBIENT + (1.0 - AMBIENT) * dot(n, normalize(LIGHT)).max(0.0)
}

/// Draws triangle `p` (world points) with per-vertex `values` mapped through `colour`.
fn fill(
    canvas: &mut Canvas,
    cam: &Camera,
    p: [Vec3; 3],
    values: [f64; 3],
    colour: &dyn Fn(f64) -> [f64; 3],
) {
    let normal = cross(sub(p[1], p[0]), sub(p[2], p[0]));
    let centre: Vec3 = std::array::from_fn(|i| (p[0][i] + p[1][i] + p[2][i]) / 3.0);
    let s = shade(normal, sub(cam.eye(), centre));
    canvas.triangle(p.map(|q| cam.project(q)), |w| {
        let v = w[0] * values[0] + w[1] * values[1] + w[2] * values[2];
        colour(v).map(|c| c * s)
    });
}

/// The edges of the box `lo..hi`, less the three that meet at the corner nearest the eye
/// (as matplotlib draws its 3D axes: they would cross the picture in front of the data).
fn frame(canvas: &mut Canvas, cam: &Camera, lo: Vec3, hi: Vec3, radius: f64) {
    let corner =
        |k: usize| -> Vec3 { std::array::from_fn(|i| if k >> i & 1 == 0 { lo[i] } else { hi[i] }) };
    let nearest = (0..8)
        .max_by(|&a, &b| {
            let (da, db) = (
                cam.project(corner(a)).inv_depth,
                cam.project(corner(b)).inv_depth,
            );
            da.total_cmp(&db)
        })
        .unwrap_or(0);
    for a in 0..8 {
        for i in 0..3 {
            let b = a | 1 << i;
            if b != a && a != nearest && b != nearest {
                canvas.line(
                    cam.project(corner(a)),
                    cam.project(corner(b)),
                    radius,
                    FRAME_GREY,
                );
            }
        }
    }
}

/// Axis ticks and titles on the three front edges of the box `lo..hi`: x along
/// `(·, lo_y, lo_z)`, y along `(hi_x, ·, lo_z)`, the vertical axis along `(lo_x, lo_y, ·)`.
fn axes(
    canvas: &mut Canvas,
    cam: &Camera,
    lo: Vec3,
    hi: Vec3,
    names: [&str; 3],
    font: f64,
    labels: &mut Vec<Label>,
) {
    let size = (0..2).map(|i| hi[i] - lo[i]).fold(0.0, f64::max);
    let off = 0.07 * size;
    let ss = SUPERSAMPLE as f64;
    let scaled = cam.scaled(ss);
    let mut tick = |canvas: &mut Canvas, from: Vec3, to: Vec3, text: String, at: Vec3| {
        canvas.line(
            scaled.project(from),
            scaled.project(to),
            1.2 * ss / 2.0,
            [0.0; 3],
        );
        let p = cam.project(at);
        labels.push(Label {
            text,
            at: (p.x, p.y),
            size: font,
            anchor: (HPos::Center, VPos::Center),
        });
    };
    for v in nice_ticks(lo[0], hi[0], 5) {
        tick(
            canvas,
            [v, lo[1], lo[2]],
            [v, lo[1] - 0.3 * off, lo[2]],
            tick_text(v),
            [v, lo[1] - 1.3 * off, lo[2]],
        );
    }
    for v in nice_ticks(lo[1], hi[1], 5) {
        tick(
            canvas,
            [hi[0], v, lo[2]],
            [hi[0] + 0.3 * off, v, lo[2]],
            tick_text(v),
            [hi[0] + 1.3 * off, v, lo[2]],
        );
    }
    let d = off / std::f64::consts::SQRT_2;
    for v in nice_ticks(lo[2], hi[2], 5) {
        tick(
            canvas,
            [lo[0], lo[1], v],
            [lo[0] - 0.3 * d, lo[1] - 0.3 * d, v],
            tick_text(v),
            [lo[0] - 1.4 * d, lo[1] - 1.4 * d, v],
        );
    }
    let mid: Vec3 = std::array::from_fn(|i| 0.5 * (lo[i] + hi[i]));
    let titles = [
        [mid[0], lo[1] - 2.8 * off, lo[2]],
        [hi[0] + 2.8 * off, mid[1], lo[2]],
        [lo[0] - 2.6 * d, lo[1] - 2.6 * d, mid[2]],
    ];
    for (name, at) in names.iter().zip(titles) {
        let p = cam.project(at);
        labels.push(Label {
            text: name.to_string(),
            at: (p.x, p.y),
            size: 1.25 * font,
            anchor: (HPos::Center, VPos::Center),
        });
    }
}

/// Finishes a picture: averages the canvas down, writes the labels, the colour bar and the
/// title.
fn finish(
    canvas: Canvas,
    view: &View,
    mut labels: Vec<Label>,
    bar: (f64, f64, Vec<f64>, String),
) -> Result<Image, RenderError> {
    let lay = layout(view);
    let (w, h, mut rgb) = canvas.downsample(SUPERSAMPLE);
    debug_assert_eq!((w as u32, h as u32), (view.width, view.height));
    if !view.title.is_empty() {
        labels.push(Label {
            text: view.title.clone(),
            at: (0.5 * view.width as f64, lay.title_y),
            size: 1.2 * lay.font,
            anchor: (HPos::Center, VPos::Top),
        });
    }
    let (lo, hi, ticks, title) = bar;
    annotate(
        &mut rgb,
        (view.width, view.height),
        &labels,
        &ColourBar {
            rect: lay.bar,
            lo,
            hi,
            ticks,
            title,
        },
    )?;
    Ok(Image {
        width: view.width,
        height: view.height,
        rgb,
    })
}

/// The box drawn around a crack surface: `x`, `y` over the map, `h` from a floor below the
/// lowest point (by half the height range, at least 2, not below 0 unless the map is) to the
/// highest point. The lower part below the floor is left out, so that the surface, not the
/// intact block under it, fills the picture.
pub(crate) fn surface_box(heights: &HeightMap) -> (Vec3, Vec3) {
    let values = heights.values();
    let h_min = values.iter().cloned().fold(f64::INFINITY, f64::min);
    let h_max = values.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let depth = (0.5 * (h_max - h_min)).ceil().max(2.0);
    let floor = (h_min - depth).floor().max(h_min.min(0.0));
    let lo = [0.0, 0.0, floor];
    let hi = [
        (heights.lx() - 1) as f64,
        (heights.ly() - 1) as f64,
        h_max.max(floor + 1.0),
    ];
    (lo, hi)
}

/// The lower part of a broken cube in perspective: its top is the crack surface `heights`
/// (`h(x, y)` at `(x, y, h)`, coloured by height over the map's range), its sides grey walls
/// down to a floor below the lowest point (by half the height range, at least 2, not below 0
/// unless the map is); with `x`, `y`, `h` axes in lattice units and a colour bar of `h`.
pub fn crack_surface(heights: &HeightMap, view: &View) -> Result<Image, RenderError> {
    draw_surface(heights, None, view)
}

/// [`crack_surface`] of a body that covers only the columns `(x, y)` where `inside` holds (a
/// cylinder's disk, docs/model.md "Torsion of a cylinder"): only the triangles whose corners
/// are all inside are drawn and coloured over their heights' range, without side walls; the
/// other columns hold no measurement.
pub fn crack_surface_within(
    heights: &HeightMap,
    inside: &dyn Fn(usize, usize) -> bool,
    view: &View,
) -> Result<Image, RenderError> {
    draw_surface(heights, Some(inside), view)
}

fn draw_surface(
    heights: &HeightMap,
    inside: Option<&dyn Fn(usize, usize) -> bool>,
    view: &View,
) -> Result<Image, RenderError> {
    check_size(view)?;
    let (lx, ly) = (heights.lx(), heights.ly());
    if lx < 2 || ly < 2 {
        return Err(RenderError::TooFewPoints { lx, ly });
    }
    let h = |x: usize, y: usize| heights.get(x, y);
    let within = |x: usize, y: usize| inside.is_none_or(|f| f(x, y));
    let values: Vec<f64> = (0..lx * ly)
        .filter(|i| within(i / ly, i % ly))
        .map(|i| heights.values()[i])
        .collect();
    if values.len() < 3 {
        return Err(RenderError::TooFewPoints { lx, ly });
    }
    let h_min = values.iter().cloned().fold(f64::INFINITY, f64::min);
    let h_max = values.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let (bar_lo, bar_hi) = if h_max > h_min {
        (h_min, h_max)
    } else {
        (h_min - 0.5, h_max + 0.5)
    };
    let (lo, hi) = match inside {
        None => surface_box(heights),
        // no walls: the box spans the body's heights only
        Some(_) => (
            [0.0, 0.0, h_min.floor()],
            [
                (lx - 1) as f64,
                (ly - 1) as f64,
                h_max.max(h_min.floor() + 1.0),
            ],
        ),
    };
    let cam = camera(lo, hi, view);
    let ss = SUPERSAMPLE;
    let big = cam.scaled(ss as f64);
    let mut canvas = Canvas::new(
        view.width as usize * ss,
        view.height as usize * ss,
        BACKGROUND,
    );
    let by_height = |v: f64| viridis((v - bar_lo) / (bar_hi - bar_lo));
    let grey = |_: f64| [WALL_GREY; 3];
    let pt = |x: usize, y: usize| [x as f64, y as f64, h(x, y)];
    for x in 0..lx - 1 {
        for y in 0..ly - 1 {
            let corners = [(x, y), (x + 1, y), (x + 1, y + 1), (x, y + 1)];
            let [a, b, c, d] = corners.map(|(x, y)| pt(x, y));
            let [ia, ib, ic, id] = corners.map(|(x, y)| within(x, y));
            let (ha, hb, hc, hd) = (a[2], b[2], c[2], d[2]);
            if ia && ib && ic {
                fill(&mut canvas, &big, [a, b, c], [ha, hb, hc], &by_height);
            }
            if ia && ic && id {
                fill(&mut canvas, &big, [a, c, d], [ha, hc, hd], &by_height);
            }
            // a quad cut by the body's edge along its other diagonal
            if !ia && ib && ic && id {
                fill(&mut canvas, &big, [b, c, d], [hb, hc, hd], &by_height);
            }
            if ia && ib && !ic && id {
                fill(&mut canvas, &big, [a, b, d], [ha, hb, hd], &by_height);
            }
        }
    }
    if inside.is_some() {
        frame(&mut canvas, &big, lo, hi, 0.5 * ss as f64);
        return finish_surface(canvas, &cam, lo, hi, view, (bar_lo, bar_hi));
    }
    // the four sides, from the floor up to the surface
    let floor = lo[2];
    let mut wall = |p: [f64; 2], q: [f64; 2], hp: f64, hq: f64| {
        let (a, b) = ([p[0], p[1], floor], [q[0], q[1], floor]);
        let (c, d) = ([q[0], q[1], hq], [p[0], p[1], hp]);
        fill(&mut canvas, &big, [a, b, c], [0.0; 3], &grey);
        fill(&mut canvas, &big, [a, c, d], [0.0; 3], &grey);
    };
    for x in 0..lx - 1 {
        for y in [0, ly - 1] {
            wall(
                [x as f64, y as f64],
                [(x + 1) as f64, y as f64],
                h(x, y),
                h(x + 1, y),
            );
        }
    }
    for y in 0..ly - 1 {
        for x in [0, lx - 1] {
            wall(
                [x as f64, y as f64],
                [x as f64, (y + 1) as f64],
                h(x, y),
                h(x, y + 1),
            );
        }
    }
    frame(&mut canvas, &big, lo, hi, 0.5 * ss as f64);
    finish_surface(canvas, &cam, lo, hi, view, (bar_lo, bar_hi))
}

/// The axes and the colour bar of `h` of a surface picture.
fn finish_surface(
    mut canvas: Canvas,
    cam: &Camera,
    lo: Vec3,
    hi: Vec3,
    view: &View,
    (bar_lo, bar_hi): (f64, f64),
) -> Result<Image, RenderError> {
    let font = layout(view).font;
    let mut labels = Vec::new();
    axes(&mut canvas, cam, lo, hi, ["x", "y", "h"], font, &mut labels);
    let ticks = nice_ticks(bar_lo, bar_hi, 5);
    finish(canvas, view, labels, (bar_lo, bar_hi, ticks, "h".into()))
}

/// Every broken beam of a cube of `l` nodes a side as a segment from its lower end, coloured
/// by break step (first to last), nearer segments brighter; with `x`, `y`, `z` axes and a
/// colour bar of the step.
pub fn broken_beams(l: usize, beams: &[BrokenBeam], view: &View) -> Result<Image, RenderError> {
    check_size(view)?;
    if l < 2 {
        return Err(RenderError::TooFewPoints { lx: l, ly: l });
    }
    for b in beams {
        let end = [b.x, b.y, b.z];
        if b.axis > 2 || end.iter().any(|&c| c >= l) || end[b.axis] + 1 >= l {
            return Err(RenderError::BeamOutside {
                x: b.x,
                y: b.y,
                z: b.z,
                axis: b.axis,
                l,
            });
        }
    }
    let side = (l - 1) as f64;
    let (lo, hi) = ([0.0; 3], [side; 3]);
    let cam = camera(lo, hi, view);
    let ss = SUPERSAMPLE as f64;
    let big = cam.scaled(ss);
    let mut canvas = Canvas::new(
        view.width as usize * SUPERSAMPLE,
        view.height as usize * SUPERSAMPLE,
        BACKGROUND,
    );
    let first = beams.iter().map(|b| b.step).min().unwrap_or(1);
    let last = beams.iter().map(|b| b.step).max().unwrap_or(1);
    let (bar_lo, bar_hi) = if last > first {
        (first as f64, last as f64)
    } else {
        (first as f64 - 0.5, first as f64 + 0.5)
    };
    // pixels per lattice unit at the centre, for the line width
    let c = cam.project([0.5 * side; 3]);
    let cx = cam.project([0.5 * side + 1.0, 0.5 * side, 0.5 * side]);
    let unit = ((cx.x - c.x).powi(2) + (cx.y - c.y).powi(2)).sqrt();
    let radius = (0.07 * unit).clamp(0.8, 4.0) * ss;
    let ends = |b: &BrokenBeam| {
        let a = [b.x as f64, b.y as f64, b.z as f64];
        let mut e = a;
        e[b.axis] += 1.0;
        (a, e)
    };
    let depths: Vec<f64> = (0..8)
        .map(|k| {
            let p: Vec3 = std::array::from_fn(|i| if k >> i & 1 == 0 { 0.0 } else { side });
            cam.project(p).inv_depth
        })
        .collect();
    let near = depths.iter().cloned().fold(f64::MIN, f64::max);
    let far = depths.iter().cloned().fold(f64::MAX, f64::min);
    for b in beams {
        let (p, q) = ends(b);
        let mid: Vec3 = std::array::from_fn(|i| 0.5 * (p[i] + q[i]));
        let cue = 0.6 + 0.4 * (cam.project(mid).inv_depth - far) / (near - far).max(1e-12);
        let colour = viridis((b.step as f64 - bar_lo) / (bar_hi - bar_lo)).map(|v| v * cue);
        canvas.line(big.project(p), big.project(q), radius, colour);
    }
    frame(&mut canvas, &big, lo, hi, 0.5 * ss);
    let font = layout(view).font;
    let mut labels = Vec::new();
    axes(
        &mut canvas,
        &cam,
        lo,
        hi,
        ["x", "y", "z"],
        font,
        &mut labels,
    );
    let ticks = nice_ticks(bar_lo, bar_hi, 5);
    finish(
        canvas,
        view,
        labels,
        (bar_lo, bar_hi, ticks, "break step".into()),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The colour of the surface point `(x, y, h(x, y))` in a picture of `map`.
    fn colour_at(map: &HeightMap, image: &Image, view: &View, x: f64, y: f64) -> [u8; 3] {
        let (lo, hi) = surface_box(map);
        let cam = camera(lo, hi, view);
        // h is linear in y in these maps
        let h = map.get(0, y.floor() as usize)
            + (y - y.floor()) * (map.get(0, y.ceil() as usize) - map.get(0, y.floor() as usize));
        let p = cam.project([x, y, h]);
        image.pixel(p.x.round() as u32, p.y.round() as u32)
    }

    #[test]
    fn colour_follows_height_not_position() {
        let view = View {
            width: 400,
            height: 300,
            title: String::new(),
        };
        // slopes of 1/4, gentle enough to be seen from 30° above whichever way they fall
        let rising = HeightMap::from_fn(9, 9, |_, y| y as f64 / 4.0).unwrap();
        let falling = HeightMap::from_fn(9, 9, |_, y| (8 - y) as f64 / 4.0).unwrap();
        for (map, high_y, low_y) in [(&rising, 7.5, 0.5), (&falling, 0.5, 7.5)] {
            let image = crack_surface(map, &view).unwrap();
            let high = colour_at(map, &image, &view, 4.0, high_y);
            let low = colour_at(map, &image, &view, 4.0, low_y);
            // viridis: yellow-green at the top (red above blue), blue-purple at the bottom
            assert!(high[0] as i32 > high[2] as i32 + 40, "high {high:?}");
            assert!((low[2] as i32) > low[0] as i32 + 20, "low {low:?}");
            // brighter at the top of the map (one plane, one shade)
            let sum = |c: [u8; 3]| c.iter().map(|&v| v as u32).sum::<u32>();
            assert!(sum(high) > sum(low) + 100, "{high:?} {low:?}");
        }
    }

    /// A body's surface picture does not depend on the heights outside it (they are no
    /// measurement), and differs from the picture of the whole map.
    #[test]
    fn heights_outside_the_body_are_not_drawn() {
        let view = View {
            width: 400,
            height: 300,
            title: String::new(),
        };
        let disk = |x: usize, y: usize| (2 * x as i64 - 8).pow(2) + (2 * y as i64 - 8).pow(2) <= 81;
        let with_outside = |v: f64| {
            HeightMap::from_fn(
                9,
                9,
                |x, y| if disk(x, y) { (x + y) as f64 / 4.0 } else { v },
            )
            .unwrap()
        };
        let a = crack_surface_within(&with_outside(0.0), &disk, &view).unwrap();
        let b = crack_surface_within(&with_outside(1000.0), &disk, &view).unwrap();
        assert_eq!(a.to_png().unwrap(), b.to_png().unwrap());
        let whole = crack_surface(&with_outside(0.0), &view).unwrap();
        assert_ne!(a.to_png().unwrap(), whole.to_png().unwrap());
    }

    #[test]
    fn faces_turned_from_the_light_are_darker() {
        let up = shade([0.0, 0.0, 1.0], [0.0, 0.0, 1.0]);
        let away = shade([-1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]);
        assert!(up > 0.8 && away < 0.5, "{up} {away}");
        // a normal pointing away from the eye is turned round
        assert_eq!(shade([0.0, 0.0, -1.0], [0.0, 0.0, 1.0]), up);
    }

    #[test]
    fn beams_outside_the_cube_are_refused() {
        let view = View::default();
        let inside = BrokenBeam {
            x: 0,
            y: 0,
            z: 2,
            axis: 2,
            step: 1,
        };
        assert!(broken_beams(4, &[inside], &view).is_ok());
        let outside = BrokenBeam { z: 3, ..inside };
        assert!(matches!(
            broken_beams(4, &[outside], &view),
            Err(RenderError::BeamOutside { .. })
        ));
        let small = View {
            width: 100,
            ..View::default()
        };
        assert!(matches!(
            crack_surface(&HeightMap::from_fn(3, 3, |_, _| 0.0).unwrap(), &small),
            Err(RenderError::TooSmall { .. })
        ));
    }
}
