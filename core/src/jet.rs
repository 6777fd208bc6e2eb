//! Second-order Taylor jets: a value with its first and second time derivatives, carried
//! exactly through +, −, ×, ÷, √, sin and cos (forward-mode differentiation). Guidance uses them
//! to get the rate and acceleration of the desired attitude from the same code that computes
//! the attitude, instead of finite differences.

use std::ops::{Add, Mul, Neg, Sub};

/// `(f, ḟ, f̈)` at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Jet {
    pub v: f64,
    pub d: f64,
    pub dd: f64,
}

impl Jet {
    pub const ZERO: Jet = Jet::constant(0.0);
    pub const ONE: Jet = Jet::constant(1.0);

    pub const fn new(v: f64, d: f64, dd: f64) -> Jet {
        Jet { v, d, dd }
    }

    pub const fn constant(v: f64) -> Jet {
        Jet { v, d: 0.0, dd: 0.0 }
    }

    #[inline]
    pub fn scale(self, k: f64) -> Jet {
        Jet::new(self.v * k, self.d * k, self.dd * k)
    }

    #[inline]
    pub fn recip(self) -> Jet {
        let r = 1.0 / self.v;
        let r2 = r * r;
        Jet::new(r, -self.d * r2, (2.0 * self.d * self.d * r - self.dd) * r2)
    }

    pub fn sqrt(self) -> Jet {
        let s = self.v.sqrt();
        let d = 0.5 * self.d / s;
        Jet::new(s, d, (0.5 * self.dd - d * d) / s)
    }

    /// `atan2(self, x)`: the angle of the point `(x, self)`.
    pub fn atan2(self, x: Jet) -> Jet {
        let y = self;
        let d = x.v * x.v + y.v * y.v;
        let n = x.v * y.d - y.v * x.d;
        let n_dot = x.v * y.dd - y.v * x.dd;
        let d_dot = 2.0 * (x.v * x.d + y.v * y.d);
        Jet::new(y.v.atan2(x.v), n / d, (n_dot * d - n * d_dot) / (d * d))
    }

    pub fn sin_cos(self) -> (Jet, Jet) {
        let (s, c) = self.v.sin_cos();
        let d2 = self.d * self.d;
        (
            Jet::new(s, c * self.d, c * self.dd - s * d2),
            Jet::new(c, -s * self.d, -s * self.dd - c * d2),
        )
    }
}

impl Add for Jet {
    type Output = Jet;
    #[inline]
    fn add(self, o: Jet) -> Jet {
        Jet::new(self.v + o.v, self.d + o.d, self.dd + o.dd)
    }
}

impl Sub for Jet {
    type Output = Jet;
    #[inline]
    fn sub(self, o: Jet) -> Jet {
        Jet::new(self.v - o.v, self.d - o.d, self.dd - o.dd)
    }
}

impl Neg for Jet {
    type Output = Jet;
    #[inline]
    fn neg(self) -> Jet {
        Jet::new(-self.v, -self.d, -self.dd)
    }
}

impl Mul for Jet {
    type Output = Jet;
    #[inline]
    fn mul(self, o: Jet) -> Jet {
        Jet::new(
            self.v * o.v,
            self.d * o.v + self.v * o.d,
            self.dd * o.v + 2.0 * self.d * o.d + self.v * o.dd,
        )
    }
}

/// A 3-vector of jets.
pub(crate) type JVec = [Jet; 3];
/// A 3×3 matrix of jets, row-major: `m[row][col]`.
pub(crate) type JMat = [[Jet; 3]; 3];

pub(crate) fn jvec(v: &nalgebra::Vector3<f64>) -> JVec {
    [Jet::constant(v.x), Jet::constant(v.y), Jet::constant(v.z)]
}

pub(crate) fn jmat(m: &nalgebra::Matrix3<f64>) -> JMat {
    std::array::from_fn(|i| std::array::from_fn(|j| Jet::constant(m[(i, j)])))
}

#[inline]
pub(crate) fn add(a: &JVec, b: &JVec) -> JVec {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline]
pub(crate) fn sub(a: &JVec, b: &JVec) -> JVec {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
pub(crate) fn scale(a: &JVec, k: Jet) -> JVec {
    [a[0] * k, a[1] * k, a[2] * k]
}

#[inline]
pub(crate) fn dot(a: &JVec, b: &JVec) -> Jet {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
pub(crate) fn cross(a: &JVec, b: &JVec) -> JVec {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline]
pub(crate) fn mat_vec(m: &JMat, v: &JVec) -> JVec {
    [dot(&m[0], v), dot(&m[1], v), dot(&m[2], v)]
}

// Written out element by element (no closures): the same products and sums in the same order.
#[inline]
pub(crate) fn mat_mat(a: &JMat, b: &JMat) -> JMat {
    let mut out = [[Jet::ZERO; 3]; 3];
    for (row, a_i) in out.iter_mut().zip(a) {
        for (j, e) in row.iter_mut().enumerate() {
            *e = a_i[0] * b[0][j] + a_i[1] * b[1][j] + a_i[2] * b[2][j];
        }
    }
    out
}

/// `Mᵀ`.
pub(crate) fn transpose(m: &JMat) -> JMat {
    let mut t = *m;
    for (i, row) in m.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            t[j][i] = *v;
        }
    }
    t
}

pub(crate) fn skew(v: &JVec) -> JMat {
    let z = Jet::ZERO;
    [[z, -v[2], v[1]], [v[2], z, -v[0]], [-v[1], v[0], z]]
}

/// `I + a [v×] + b [v×]²`.
#[inline]
pub(crate) fn rodrigues(v: &JVec, a: Jet, b: Jet) -> JMat {
    let k = skew(v);
    rodrigues_of(&k, &mat_mat(&k, &k), a, b)
}

/// [`rodrigues`] from `k = [v×]` and `k2 = k k` already at hand (a fixed axis).
#[inline]
pub(crate) fn rodrigues_of(k: &JMat, k2: &JMat, a: Jet, b: Jet) -> JMat {
    let mut out = [[Jet::ZERO; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, e) in row.iter_mut().enumerate() {
            let id = if i == j { Jet::ONE } else { Jet::ZERO };
            *e = id + k[i][j] * a + k2[i][j] * b;
        }
    }
    out
}

pub(crate) fn split_mat(
    m: &JMat,
) -> (
    nalgebra::Matrix3<f64>,
    nalgebra::Matrix3<f64>,
    nalgebra::Matrix3<f64>,
) {
    (
        nalgebra::Matrix3::from_fn(|i, j| m[i][j].v),
        nalgebra::Matrix3::from_fn(|i, j| m[i][j].d),
        nalgebra::Matrix3::from_fn(|i, j| m[i][j].dd),
    )
}

/// The value, first and second derivative of a jet vector as plain vectors.
pub(crate) fn split_vec(
    v: &JVec,
) -> (
    nalgebra::Vector3<f64>,
    nalgebra::Vector3<f64>,
    nalgebra::Vector3<f64>,
) {
    (
        nalgebra::Vector3::new(v[0].v, v[1].v, v[2].v),
        nalgebra::Vector3::new(v[0].d, v[1].d, v[2].d),
        nalgebra::Vector3::new(v[0].dd, v[1].dd, v[2].dd),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Differentiate `f` at `t` by central differences (step h), for comparison.
    fn fd(f: impl Fn(f64) -> f64, t: f64, h: f64) -> (f64, f64) {
        let (a, b, c) = (f(t - h), f(t), f(t + h));
        ((c - a) / (2.0 * h), (c - 2.0 * b + a) / (h * h))
    }

    #[test]
    fn jet_rules_match_finite_differences() {
        let t = 0.7;
        let x = Jet::new(t, 1.0, 0.0);
        let jf = |x: Jet| {
            let (s, c) = (x * x + Jet::constant(0.3)).sin_cos();
            (s * c.recip() + (x * x * x + Jet::ONE).sqrt()).scale(2.0) - x
                + (x * x).atan2(Jet::ONE - x * x * x)
        };
        let ff = |t: f64| {
            let (s, c) = (t * t + 0.3).sin_cos();
            2.0 * (s / c + (t * t * t + 1.0).sqrt()) - t + (t * t).atan2(1.0 - t * t * t)
        };
        let j = jf(x);
        let (d, dd) = fd(ff, t, 1e-4);
        assert!((j.v - ff(t)).abs() < 1e-14);
        assert!((j.d - d).abs() < 1e-7 * d.abs().max(1.0), "{} {d}", j.d);
        assert!(
            (j.dd - dd).abs() < 1e-5 * dd.abs().max(1.0),
            "{} {dd}",
            j.dd
        );
    }
}
