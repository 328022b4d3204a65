//! The sensor model's planar arithmetic, made cheap for per-pixel and per-cell loops: a rigid
//! transform with its rotation evaluated once, and `atan2` and rounding without libm calls.

use tlo2m_core::Se2;

/// An [`Se2`] with its rotation evaluated once: `Se2::transform_point` takes a `sin_cos` per call,
/// which per pixel and per cell would cost more than the rest of the sensor model.
#[derive(Clone, Copy)]
pub(crate) struct Rigid2 {
    cos: f64,
    sin: f64,
    x: f64,
    z: f64,
}

impl Rigid2 {
    pub(crate) fn new(t: &Se2) -> Self {
        let (sin, cos) = t.yaw.sin_cos();
        Self { cos, sin, x: t.x, z: t.z }
    }

    /// The rotation only, as `Se2::rotate`.
    #[inline]
    pub(super) fn rotate(&self, v: [f64; 2]) -> [f64; 2] {
        [v[0] * self.cos + v[1] * self.sin, -v[0] * self.sin + v[1] * self.cos]
    }

    /// As `Se2::transform_point`.
    #[inline]
    pub(crate) fn transform_point(&self, p: [f64; 2]) -> [f64; 2] {
        let r = self.rotate(p);
        [r[0] + self.x, r[1] + self.z]
    }
}

/// `atan2(y, x)` to within 1e-7 rad (Abramowitz & Stegun 4.4.49 on [0, 1], by octant), for the
/// per-cell sector lookup: a column is 2.5e-2 rad wide, and the fast path and its reference use
/// this same function, so the approximation cannot make them disagree.
#[inline]
pub(crate) fn fast_atan2(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, PI};
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = if ax < ay { (ax, ay) } else { (ay, ax) };
    if hi == 0.0 {
        return 0.0;
    }
    let a = lo / hi;
    let s = a * a;
    let mut r = ((((((((0.0028662257 * s - 0.0161657367) * s + 0.0429096138) * s - 0.0752896400) * s
        + 0.1065626393)
        * s
        - 0.1420889944)
        * s
        + 0.1999355085)
        * s
        - 0.3333314528)
        * s
        + 1.0)
        * a;
    if ay > ax {
        r = FRAC_PI_2 - r;
    }
    if x < 0.0 {
        r = PI - r;
    }
    if y < 0.0 { -r } else { r }
}

/// `y.round() as i64` (halves away from zero) without the libm call, exact for `|y| < 2⁵²`
/// (`y − trunc(y)` is exact there); NaN gives 0, as the cast does.
#[inline]
pub(super) fn round_to_i64(y: f64) -> i64 {
    let t = y as i64;
    let f = y - t as f64;
    t + i64::from(f >= 0.5) - i64::from(f <= -0.5)
}
