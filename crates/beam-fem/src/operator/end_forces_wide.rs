//! The element arithmetic of the sweeps in lanes, generic over the register type: four
//! `f64` lanes (`sweep_f64x4`) or eight `f32` lanes (`sweep_f32x8`). Both sweeps compute a
//! beam's end forces with [`forces`], the same operations in the same order as
//! [`end_forces`](crate::end_forces), so the four-lane sweep keeps the bits of the
//! node-by-node one; the wrap beams of periodic sides go through it too (`wrap_planes`).

use safe_arch::{
    add_m256, add_m256d, bitand_m256, bitand_m256d, bitxor_m256, bitxor_m256d, m256, m256d,
    mul_m256, mul_m256d, set_splat_m256, set_splat_m256d, sub_m256, sub_m256d, zeroed_m256,
    zeroed_m256d,
};

use crate::{ElementStiffness, element::global_component};

/// A register of lanes with the arithmetic the element needs.
pub(super) trait Lanes: Copy {
    fn add(self, other: Self) -> Self;
    fn sub(self, other: Self) -> Self;
    fn mul(self, other: Self) -> Self;
    /// The lanes where `mask` is all ones, `+0.0` in the others.
    fn and(self, mask: Self) -> Self;
    /// The sign flipped.
    fn neg(self) -> Self;
    fn zero() -> Self;
    /// `v` (rounded to the lane type) in every lane.
    fn splat(v: f64) -> Self;
}

impl Lanes for m256d {
    #[inline(always)]
    fn add(self, other: Self) -> Self {
        add_m256d(self, other)
    }
    #[inline(always)]
    fn sub(self, other: Self) -> Self {
        sub_m256d(self, other)
    }
    #[inline(always)]
    fn mul(self, other: Self) -> Self {
        mul_m256d(self, other)
    }
    #[inline(always)]
    fn and(self, mask: Self) -> Self {
        bitand_m256d(self, mask)
    }
    #[inline(always)]
    fn neg(self) -> Self {
        bitxor_m256d(self, set_splat_m256d(-0.0))
    }
    #[inline(always)]
    fn zero() -> Self {
        zeroed_m256d()
    }
    #[inline(always)]
    fn splat(v: f64) -> Self {
        set_splat_m256d(v)
    }
}

impl Lanes for m256 {
    #[inline(always)]
    fn add(self, other: Self) -> Self {
        add_m256(self, other)
    }
    #[inline(always)]
    fn sub(self, other: Self) -> Self {
        sub_m256(self, other)
    }
    #[inline(always)]
    fn mul(self, other: Self) -> Self {
        mul_m256(self, other)
    }
    #[inline(always)]
    fn and(self, mask: Self) -> Self {
        bitand_m256(self, mask)
    }
    #[inline(always)]
    fn neg(self) -> Self {
        bitxor_m256(self, set_splat_m256(-0.0))
    }
    #[inline(always)]
    fn zero() -> Self {
        zeroed_m256()
    }
    #[inline(always)]
    fn splat(v: f64) -> Self {
        set_splat_m256(v as f32)
    }
}

/// The element coefficients, one per lane.
pub(super) struct Coefficients<V> {
    axial: V,
    torsion: V,
    transverse: V,
    coupling: V,
    minus_coupling: V,
    own_moment: V,
    far_moment: V,
}

impl<V: Lanes> Coefficients<V> {
    pub(super) fn new(k: &ElementStiffness) -> Self {
        Self {
            axial: V::splat(k.axial),
            torsion: V::splat(k.torsion),
            transverse: V::splat(k.transverse),
            coupling: V::splat(k.coupling),
            minus_coupling: V::splat(-k.coupling),
            own_moment: V::splat(k.own_moment),
            far_moment: V::splat(k.far_moment),
        }
    }
}

/// `acc ← acc + v`, component by component.
#[inline(always)]
pub(super) fn add_to<V: Lanes>(acc: &mut [V; 6], v: &[V; 6]) {
    for (a, b) in acc.iter_mut().zip(v) {
        *a = a.add(*b);
    }
}

/// [`nodal_forces`](crate::nodal_forces) of one beam along axis `A` per lane (lower ends
/// `ui`, upper ends `uj`, one register per DOF component), the lanes outside `links`
/// cleared: `(lower ends, upper ends)`. The same operations in the same order as
/// [`end_forces`](crate::end_forces).
#[inline(always)]
pub(super) fn forces<const A: usize, V: Lanes>(
    k: &Coefficients<V>,
    ui: &[V; 6],
    uj: &[V; 6],
    links: V,
) -> ([V; 6], [V; 6]) {
    let (c0, c1, c2) = (
        global_component(A, 0),
        global_component(A, 1),
        global_component(A, 2),
    );
    let du0 = ui[c0].sub(uj[c0]);
    let dv = ui[c1].sub(uj[c1]);
    let dw = ui[c2].sub(uj[c2]);
    let twist = ui[3 + c0].sub(uj[3 + c0]);
    let (rzi, rzj) = (ui[3 + c2], uj[3 + c2]);
    let (ryi, ryj) = (ui[3 + c1], uj[3 + c1]);
    let n1 = k.axial.mul(du0);
    let vy1 = k.transverse.mul(dv).add(k.coupling.mul(rzi.add(rzj)));
    let vz1 = k.transverse.mul(dw).sub(k.coupling.mul(ryi.add(ryj)));
    let t1 = k.torsion.mul(twist);
    let cw = k.minus_coupling.mul(dw);
    let cv = k.coupling.mul(dv);
    // `c + a · ra + b · rb`, left to right
    let moment = |c: V, a: V, ra: V, b: V, rb: V| c.add(a.mul(ra)).add(b.mul(rb));
    let (own, far) = (k.own_moment, k.far_moment);
    let (my1, mz1) = (
        moment(cw, own, ryi, far, ryj),
        moment(cv, own, rzi, far, rzj),
    );
    let (my2, mz2) = (
        moment(cw, far, ryi, own, ryj),
        moment(cv, far, rzi, own, rzj),
    );
    let m = |v: V| v.and(links);
    let (n1, vy1, vz1, t1) = (m(n1), m(vy1), m(vz1), m(t1));
    let mut lo = [V::zero(); 6];
    let mut hi = [V::zero(); 6];
    (lo[c0], lo[c1], lo[c2]) = (n1, vy1, vz1);
    (lo[3 + c0], lo[3 + c1], lo[3 + c2]) = (t1, m(my1), m(mz1));
    (hi[c0], hi[c1], hi[c2]) = (n1.neg(), vy1.neg(), vz1.neg());
    (hi[3 + c0], hi[3 + c1], hi[3 + c2]) = (t1.neg(), m(my2), m(mz2));
    (lo, hi)
}
