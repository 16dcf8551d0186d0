//! The crack's morphology (docs/model.md "Crack morphology"): how steep the crack surface is,
//! whether it winds as the helix a twist calls for, how rough it is about its own mean surface,
//! and which channel of the failure criterion broke its beams.
//!
//! Use [`crack_morphology`] on a finished run (a cylinder's `summary.json` records it as
//! `morphology`); [`surface_morphology`] takes only a height map, and [`channel_shares`] one
//! break. Everything is computed from what a run's files hold (the heights, the events and the
//! thresholds), so a resumed or a replayed run gives the same numbers.
//!
//! ```
//! use fracture::{surface_morphology, CriterionKind, channel_shares, BreakEvent, Threshold};
//! use lattice::{Geometry, Lattice, Sides};
//! use roughness::HeightMap;
//!
//! // a plane rising along x with unit slope: 45° to the axis everywhere
//! let lattice = Lattice::with_geometry(12, Sides::Open, Geometry::Cylinder).unwrap();
//! let heights: Vec<f64> = (0..144).map(|i| (i / 12) as f64).collect();
//! let map = HeightMap::new(12, 12, heights).unwrap();
//! let s = surface_morphology(&lattice, &map);
//! assert!((s.inclination_deg - 45.0).abs() < 1e-9);
//! assert!(s.w_normal < 1e-12);
//!
//! // a break of the paper's criterion: (λA/t_A)² + λ|M|/t_M = 1 with λ = 1, A = 0.6, |M| = 0.64
//! let t = Threshold { axial: 1.0, bending: 1.0, shear: 1.0, torsion: 1.0 };
//! let event = BreakEvent { step: 1, beam: 0, x: 0, y: 0, z: 0, axis: 2, lambda: 1.0,
//!     force: 1.0, a: 0.6, m: 0.64, iterations: None, residual: None, recovery: None };
//! let shares = channel_shares(CriterionKind::Hhr, &event, &t);
//! assert!((shares.axial - 0.36).abs() < 1e-12 && (shares.bending - 0.64).abs() < 1e-12);
//! ```
//!
//! # Reference
//! The measures are this project's (docs/model.md "Crack morphology"); the torsion paper,
//! Skjetne & Hansen, arXiv:1808.06245 (Front. Phys. 2019), names the morphology it compares.
//! The channel shares split the criteria of Skjetne, Helle & Hansen (2014), Eqs. 23–24, and of
//! docs/model.md "Failure criteria".

use lattice::{Geometry, Lattice};
use roughness::HeightMap;
use serde::{Deserialize, Serialize};

use crate::{BreakEvent, CriterionKind, FractureError, Threshold, ThresholdSet};

/// The part of the failure index a channel of the criterion carries, or (in
/// [`CrackMorphology::broken_by`]) the fraction of breaks each channel broke.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ChannelShares {
    /// Axial force, `A/t_A` (`A₊/t_A` for the criteria that ignore compression).
    pub axial: f64,
    /// Bending moment, `m/t_M`.
    pub bending: f64,
    /// Shear force and torque together, `τ = |V|/t_V + |T|/t_T` (only `principal`, `mises`).
    pub shear_torsion: f64,
}

/// A channel of a failure criterion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    /// The axial force.
    Axial,
    /// The bending moment.
    Bending,
    /// The shear force and the torque.
    ShearTorsion,
}

impl ChannelShares {
    /// The channel with the largest share (on ties the first of axial, bending, shear and
    /// torsion).
    pub fn dominant(&self) -> Channel {
        let mut best = (Channel::Axial, self.axial);
        for c in [
            (Channel::Bending, self.bending),
            (Channel::ShearTorsion, self.shear_torsion),
        ] {
            if c.1 > best.1 {
                best = c;
            }
        }
        best.0
    }
}

/// How a break's failure index, 1 at `λ_c`, splits over the criterion's channels
/// (docs/model.md "Crack morphology", the table): the shares are non-negative and add up to 1
/// within rounding. For `principal` and `mises` the shear-and-torsion share follows from λ_c,
/// A and m, since τ is the same at both ends of a beam.
pub fn channel_shares(
    criterion: CriterionKind,
    event: &BreakEvent,
    threshold: &Threshold,
) -> ChannelShares {
    let (lambda, a, m) = (event.lambda, event.a, event.m);
    let tension = a.max(0.0) / threshold.axial;
    let bending = m / threshold.bending;
    match criterion {
        CriterionKind::Hhr | CriterionKind::HhrVector => ChannelShares {
            axial: (lambda * a / threshold.axial).powi(2),
            bending: lambda * bending,
            shear_torsion: 0.0,
        },
        CriterionKind::LinearTension => ChannelShares {
            axial: lambda * tension,
            bending: lambda * bending,
            shear_torsion: 0.0,
        },
        CriterionKind::Principal => {
            // g² = σg + τ²: the shares σ/g (split as its terms) and τ²/g²
            let g = 1.0 / lambda;
            ChannelShares {
                axial: tension / g,
                bending: bending / g,
                shear_torsion: (1.0 - (tension + bending) / g).max(0.0),
            }
        }
        CriterionKind::Mises => {
            // g² = σ² + 3τ²: the shares σ²/g² (split as the terms of σ) and 3τ²/g²
            let g = 1.0 / lambda;
            let sigma = tension + bending;
            ChannelShares {
                axial: tension * sigma / (g * g),
                bending: bending * sigma / (g * g),
                shear_torsion: (1.0 - (sigma / g).powi(2)).max(0.0),
            }
        }
    }
}

/// The measures of a crack surface alone ([`surface_morphology`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SurfaceMorphology {
    /// Radius ρ of the local plane fits, `max(L/4, 1)` lattice units.
    pub fit_radius: f64,
    /// Mean angle between the local mean surface's normal and the axis, degrees.
    pub inclination_deg: f64,
    /// Mean signed helix angle `atan(−g · e_φ)`, degrees: +45 for the principal-stress
    /// helicoid of a positive twist, about 0 for a crack without a helical sense.
    pub helix_angle_deg: f64,
    /// Root mean square distance of the surface from its local mean planes, along their
    /// normals.
    pub w_normal: f64,
}

/// What `summary.json` records as a cylinder's `morphology`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CrackMorphology {
    /// The surface's measures.
    #[serde(flatten)]
    pub surface: SurfaceMorphology,
    /// The fraction of the breaks each channel broke (the channel of a break is its largest
    /// share, [`ChannelShares::dominant`]).
    pub broken_by: ChannelShares,
}

/// The morphology of a finished run: its crack surface `map` (over the body of the thresholds'
/// lattice) and the channels of its `events` under `criterion`.
///
/// # Errors
/// [`FractureError::BadThresholds`] when an event names a beam without thresholds (events of
/// another lattice).
pub fn crack_morphology(
    thresholds: &ThresholdSet,
    criterion: CriterionKind,
    events: &[BreakEvent],
    map: &HeightMap,
) -> Result<CrackMorphology, FractureError> {
    let surface = surface_morphology(thresholds.lattice(), map);
    let mut counts = [0usize; 3];
    for e in events {
        let t = thresholds.get(e.beam).ok_or_else(|| {
            FractureError::BadThresholds(format!(
                "break {} names beam {}, which has no thresholds",
                e.step, e.beam
            ))
        })?;
        counts[channel_shares(criterion, e, &t).dominant() as usize] += 1;
    }
    let n = events.len().max(1) as f64;
    Ok(CrackMorphology {
        surface,
        broken_by: ChannelShares {
            axial: counts[0] as f64 / n,
            bending: counts[1] as f64 / n,
            shear_torsion: counts[2] as f64 / n,
        },
    })
}

/// The inclination, helix angle and roughness about the local mean surface of a crack
/// surface over the body of `lattice` (its L² columns for the cube, the disk's for a
/// cylinder), from least-squares planes through the columns within ρ = max(L/4, 1) of each
/// column (docs/model.md "Crack morphology"). The axis is the vertical line through the
/// centre of the cross-section for either body.
///
/// # Panics
/// If `map` is not L × L (a crack surface of `lattice` always is).
pub fn surface_morphology(lattice: &Lattice, map: &HeightMap) -> SurfaceMorphology {
    let l = lattice.size();
    assert_eq!(
        map.len(),
        l * l,
        "the crack surface of an L = {l} lattice is L × L"
    );
    let g = lattice.geometry();
    let inside = |x: i64, y: i64| {
        x >= 0
            && y >= 0
            && x < l as i64
            && y < l as i64
            && g.contains_column(l, x as usize, y as usize)
    };
    // 16 |q − p|² ≤ max(L, 4)²: ρ = max(L/4, 1) in integers
    let reach2 = (l.max(4) * l.max(4)) as i64;
    let span = (l.max(4) / 4) as i64;
    let centre = (l as f64 - 1.0) / 2.0;
    let (mut tilt, mut helix, mut helix_n, mut dist2, mut n) = (0.0, 0.0, 0usize, 0.0, 0usize);
    for px in 0..l as i64 {
        for py in 0..l as i64 {
            if !inside(px, py) {
                continue;
            }
            let Some((a, b, c)) = local_plane(map, px, py, span, reach2, &inside) else {
                continue;
            };
            let slope = b.hypot(c);
            tilt += slope.atan();
            let d = (map.get(px as usize, py as usize) - a) / (1.0 + slope * slope).sqrt();
            dist2 += d * d;
            n += 1;
            let (rx, ry) = (px as f64 - centre, py as f64 - centre);
            let r = rx.hypot(ry);
            if r > 0.0 {
                // e_φ = (−ry, rx)/r
                helix += (-(-b * ry + c * rx) / r).atan();
                helix_n += 1;
            }
        }
    }
    let mean = |sum: f64, count: usize| if count == 0 { 0.0 } else { sum / count as f64 };
    SurfaceMorphology {
        fit_radius: (l as f64 / 4.0).max(1.0),
        inclination_deg: mean(tilt, n).to_degrees(),
        helix_angle_deg: mean(helix, helix_n).to_degrees(),
        w_normal: mean(dist2, n).sqrt(),
    }
}

/// The least-squares plane `h ≈ a + b dx + c dy` through the columns q of the body with
/// `16 |q − p|² ≤ reach2`, centred on p; `None` when they are collinear.
fn local_plane(
    map: &HeightMap,
    px: i64,
    py: i64,
    span: i64,
    reach2: i64,
    inside: &impl Fn(i64, i64) -> bool,
) -> Option<(f64, f64, f64)> {
    // normal equations of (1, dx, dy): sums of the moments and of h times them
    let (mut s, mut sx, mut sy, mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let (mut h, mut hx, mut hy) = (0.0, 0.0, 0.0);
    for dx in -span..=span {
        for dy in -span..=span {
            if 16 * (dx * dx + dy * dy) > reach2 || !inside(px + dx, py + dy) {
                continue;
            }
            let z = map.get((px + dx) as usize, (py + dy) as usize);
            let (fx, fy) = (dx as f64, dy as f64);
            s += 1.0;
            sx += fx;
            sy += fy;
            sxx += fx * fx;
            sxy += fx * fy;
            syy += fy * fy;
            h += z;
            hx += z * fx;
            hy += z * fy;
        }
    }
    // Cramer's rule on the symmetric 3 × 3 system
    let det3 = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let m = [[s, sx, sy], [sx, sxx, sxy], [sy, sxy, syy]];
    let det = det3(m);
    // the moments are integers, so a collinear neighbourhood gives exactly 0
    if det.abs() < 0.5 {
        return None;
    }
    let rhs = [h, hx, hy];
    let solve = |k: usize| {
        let mut mk = m;
        for (row, r) in mk.iter_mut().zip(rhs) {
            row[k] = r;
        }
        det3(mk) / det
    };
    Some((solve(0), solve(1), solve(2)))
}

/// Whether a body records its morphology in `summary.json` (the cylinder; the cube's summary
/// stays as it was).
pub(crate) fn records_morphology(g: Geometry) -> bool {
    g != Geometry::Cube
}
