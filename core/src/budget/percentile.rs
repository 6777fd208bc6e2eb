//! The 95 % figures of the pointing budget: the quantile of the norm of a 2-D error across the
//! boresight when it is, at a random instant of the window, that instant's Gaussian.
//!
//! **Equations.** For one Gaussian N(μ, Σ), S = Σ⁻¹, and each direction u: with a = uᵀS u,
//! b = uᵀS μ, c = μᵀS μ, m = b/a, the radial integral is closed form,
//!
//! ```text
//! ∫₀ʳ ρ e^{−½(aρ² − 2bρ + c)} dρ = e^{−½(c − b²/a)} [ (e^{−a m²/2} − e^{−a (r−m)²/2})/a
//!                                   + m √(π/2a) (erf(√(a/2)(r − m)) − erf(−√(a/2) m)) ]
//! ```
//!
//! and P(|v| ≤ r) is its integral over the direction, by the trapezoidal rule (spectrally
//! accurate for a periodic integrand), divided by 2π√det Σ. The mixture's CDF is the mean over
//! the instants; the quantile is found by Newton's method on it (its derivative is the
//! density), safeguarded by bisection.
//!
//! **Units.** Whatever the errors are in (rad, m). **Limits.** At most [`MAX_NODES`] instants
//! enter (evenly spaced); a deterministic error is given a spread 1e-6 of its size.
//!
//! **Memory.** [`norm_quantile`] of N instants reads those at `0, s, 2s, …` with the stride
//! `s = ⌈N / MAX_NODES⌉`. A series whose length N is known before it starts needs to keep only
//! those: [`Nodes`] keeps them as they come (at most [`MAX_NODES`], whatever N), and its
//! quantile is `norm_quantile` of all N instants bit for bit.

use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};

/// A 2-D error across the boresight at one instant: its mean and covariance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    /// Mean \[rad or m\].
    pub mean: Vector2<f64>,
    /// Covariance \[rad² or m²\].
    pub cov: Matrix2<f64>,
}

impl Spread {
    pub(super) fn of(mean: &Vector3<f64>, cov: &Matrix3<f64>) -> Spread {
        Spread {
            mean: Vector2::new(mean.x, mean.y),
            cov: cov.fixed_view::<2, 2>(0, 0).into_owned(),
        }
    }

    pub(super) fn scaled(&self, k: f64) -> Spread {
        Spread {
            mean: self.mean * k,
            cov: self.cov * (k * k),
        }
    }
}

/// At most this many instants enter a percentile (evenly spaced when there are more).
pub const MAX_NODES: usize = 128;
/// Angles of the trapezoidal rule over the direction of the error (spectrally accurate for a
/// periodic integrand).
const ANGLES: usize = 32;

/// The `p` quantile of |v| when v is, with equal weight, each instant's Gaussian (the
/// distribution of a sample taken at a random instant of the window). 0 for no instants.
pub fn norm_quantile(items: &[Spread], p: f64) -> f64 {
    if items.is_empty() {
        return 0.0;
    }
    let stride = items.len().div_ceil(MAX_NODES);
    let nodes: Vec<Gauss2> = items.iter().step_by(stride).map(Gauss2::new).collect();
    let mut hi = nodes.iter().map(|g| g.reach).fold(0.0, f64::max);
    if hi == 0.0 {
        return 0.0;
    }
    let mut lo = 0.0;
    let both = |r: f64| {
        let (mut f, mut d) = (0.0, 0.0);
        for g in &nodes {
            let (gf, gd) = g.cdf_pdf(r);
            f += gf;
            d += gd;
        }
        let n = nodes.len() as f64;
        (f / n, d / n)
    };
    // Safeguarded Newton from the Rayleigh quantile of the mean second moment: the CDF
    // increases, its derivative is the density.
    let second = nodes.iter().map(|g| g.second).sum::<f64>() / nodes.len() as f64;
    let mut r = ((-2.0 * (1.0 - p).ln() * 0.5 * second).sqrt()).clamp(0.0, hi);
    for _ in 0..100 {
        let (f, d) = both(r);
        let f = f - p;
        if f > 0.0 {
            hi = r;
        } else {
            lo = r;
        }
        if f.abs() < 1e-12 || hi - lo <= 1e-12 * hi {
            break;
        }
        let next = r - f / d;
        let step = (next - r).abs();
        r = if d > 0.0 && next > lo && next < hi {
            next
        } else {
            0.5 * (lo + hi)
        };
        if step <= 1e-10 * r {
            break;
        }
    }
    r
}

/// The instants [`norm_quantile`] reads of a series of `expected` instants, kept as they come:
/// those at `0, s, 2s, …` with `s = ⌈expected / MAX_NODES⌉` (every one up to [`MAX_NODES`]).
///
/// **Why the same percentile.** `norm_quantile` of the whole series takes the instants at
/// multiples of that very stride, in order. `⌈N/s⌉ ≤ MAX_NODES` of them are kept, so
/// `norm_quantile` of the kept ones has stride 1 and reads the same instants in the same order:
/// the same sums, the same Newton steps, the same result bit for bit. This holds when exactly
/// `expected` instants are pushed (checked in debug builds).
#[derive(Clone, Debug)]
pub struct Nodes {
    stride: usize,
    expected: usize,
    seen: usize,
    kept: Vec<Spread>,
}

impl Nodes {
    /// Empty, for a series of `expected` instants.
    pub fn new(expected: usize) -> Nodes {
        Nodes {
            stride: expected.div_ceil(MAX_NODES).max(1),
            expected,
            seen: 0,
            kept: Vec::with_capacity(expected.min(MAX_NODES)),
        }
    }

    /// The next instant of the series.
    pub fn push(&mut self, s: Spread) {
        debug_assert!(
            self.seen < self.expected,
            "more than the {} instants expected",
            self.expected
        );
        if self.seen.is_multiple_of(self.stride) {
            self.kept.push(s);
        }
        self.seen += 1;
    }

    /// Whether no instant was pushed.
    pub fn is_empty(&self) -> bool {
        self.seen == 0
    }

    /// The instants kept, in order.
    pub fn kept(&self) -> &[Spread] {
        &self.kept
    }

    /// [`norm_quantile`] of the whole series (see the type's docs).
    pub fn quantile(&self, p: f64) -> f64 {
        debug_assert_eq!(self.seen, self.expected, "instants pushed against expected");
        norm_quantile(&self.kept, p)
    }
}

/// The directions of the trapezoidal rule, (cos φ_k, sin φ_k).
fn directions() -> &'static [Vector2<f64>; ANGLES] {
    static DIRS: std::sync::OnceLock<[Vector2<f64>; ANGLES]> = std::sync::OnceLock::new();
    DIRS.get_or_init(|| {
        std::array::from_fn(|k| {
            let phi = std::f64::consts::TAU * k as f64 / ANGLES as f64;
            Vector2::new(phi.cos(), phi.sin())
        })
    })
}

/// One direction's radial integral, prepared: for u, a = uᵀS u, the centre m = b/a, the
/// prefactor exp(−½(c − b²/a)) and the parts that do not depend on the radius.
#[derive(Clone, Copy)]
struct Ray {
    half_a: f64,
    mid: f64,
    pre: f64,
    h: f64,
    start: f64,
    coef: f64,
    erf0: f64,
    inv_a: f64,
}

/// One 2-D Gaussian prepared for the distribution of its norm.
struct Gauss2 {
    rays: [Ray; ANGLES],
    norm: f64,
    /// E|v|² = tr Σ + |μ|².
    second: f64,
    /// A radius beyond which almost nothing lies (|μ| + 8 σ_max).
    reach: f64,
}

impl Gauss2 {
    fn new(s: &Spread) -> Gauss2 {
        // A deterministic error (zero covariance) is given a spread 1e-6 of its size, so the
        // integrals below stay defined; its norm's distribution is then a step to within that.
        let second = s.cov.trace() + s.mean.norm_squared();
        let cov = s.cov + Matrix2::identity() * (1e-12 * second).max(f64::MIN_POSITIVE);
        let inv = cov.try_inverse().unwrap_or_else(Matrix2::identity);
        let spread = ((cov[(0, 0)] - cov[(1, 1)]).powi(2) + 4.0 * cov[(0, 1)].powi(2)).sqrt();
        let lmax = 0.5 * (cov.trace() + spread);
        let c = s.mean.dot(&(inv * s.mean));
        let sm = inv * s.mean;
        let rays = directions().map(|u| {
            let a = u.dot(&(inv * u));
            let b = u.dot(&sm);
            let mid = b / a;
            let h = (0.5 * a).sqrt();
            Ray {
                half_a: 0.5 * a,
                mid,
                pre: (-0.5 * c + 0.5 * b * b / a).exp(),
                h,
                start: (-0.5 * a * mid * mid).exp() / a,
                coef: mid * (std::f64::consts::PI / (2.0 * a)).sqrt(),
                erf0: libm::erf(-h * mid),
                inv_a: 1.0 / a,
            }
        });
        Gauss2 {
            rays,
            norm: std::f64::consts::TAU
                / ANGLES as f64
                / (std::f64::consts::TAU * cov.determinant().sqrt()),
            second,
            reach: s.mean.norm() + 8.0 * lmax.sqrt(),
        }
    }

    /// P(|v| ≤ r) and its density at r. For each direction u the radial integral
    /// ∫₀ʳ ρ exp(−½(aρ² − 2bρ + c)) dρ in closed form (a = uᵀS u, b = uᵀS μ, c = μᵀS μ,
    /// S = Σ⁻¹), its derivative r·exp(−½(ar² − 2br + c)), then the trapezoidal rule over the
    /// direction (spectrally accurate for a periodic integrand).
    fn cdf_pdf(&self, r: f64) -> (f64, f64) {
        let (mut f, mut d) = (0.0, 0.0);
        for ray in &self.rays {
            let x = r - ray.mid;
            let g = (-ray.half_a * x * x).exp();
            f += ray.pre
                * (ray.start - g * ray.inv_a + ray.coef * (libm::erf(ray.h * x) - ray.erf0));
            d += ray.pre * g;
        }
        ((self.norm * f).clamp(0.0, 1.0), self.norm * r * d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A zero-mean isotropic Gaussian: |v| is Rayleigh, its p quantile σ√(−2 ln(1 − p)).
    #[test]
    fn quantile_of_an_isotropic_gaussian_is_rayleigh() {
        let s = Spread {
            mean: Vector2::zeros(),
            cov: Matrix2::identity() * 4.0,
        };
        for p in [0.5, 0.9, 0.95, 0.99] {
            let q = norm_quantile(&[s], p);
            let exact = 2.0 * (-2.0 * (1.0 - p).ln()).sqrt();
            assert!((q - exact).abs() < 1e-9 * exact, "{p}: {q} vs {exact}");
        }
    }

    /// A non-central, anisotropic Gaussian and a mixture of two: the quantile against a
    /// million-sample Monte Carlo (its 95 % point is good to about 0.3 %).
    #[test]
    fn quantile_of_a_mixture_matches_sampling() {
        let items = [
            Spread {
                mean: Vector2::new(1.0, -0.5),
                cov: Matrix2::new(0.8, 0.3, 0.3, 0.2),
            },
            Spread {
                mean: Vector2::new(0.0, 2.0),
                cov: Matrix2::new(0.1, 0.0, 0.0, 1.5),
            },
        ];
        let mut rng = crate::rng::Rng::new(7);
        let mut norms = Vec::new();
        for k in 0..1_000_000 {
            let s = &items[k % 2];
            let l = s.cov.cholesky().unwrap().l();
            let z = Vector2::new(rng.normal(), rng.normal());
            norms.push((s.mean + l * z).norm());
        }
        norms.sort_by(f64::total_cmp);
        let sampled = norms[(0.95 * norms.len() as f64) as usize];
        let q = norm_quantile(&items, 0.95);
        assert!((q - sampled).abs() < 5e-3 * sampled, "{q} vs {sampled}");
    }

    /// A series of N instants kept by [`Nodes`] against every instant: for N from 1 to 1000
    /// (so the stride runs from 1 to 8, with and without a remainder) the same quantile bit
    /// for bit, from at most MAX_NODES instants.
    #[test]
    fn nodes_give_the_quantile_of_the_whole_series() {
        let mut rng = crate::rng::Rng::new(11);
        let all: Vec<Spread> = (0..1000)
            .map(|_| {
                let (a, b, c) = (rng.normal(), rng.normal(), rng.normal());
                Spread {
                    mean: Vector2::new(a, 0.3 * b),
                    cov: Matrix2::new(1.0 + a * a, 0.2 * c, 0.2 * c, 0.5 + b * b),
                }
            })
            .collect();
        for n in (1..=1000)
            .step_by(37)
            .chain([127, 128, 129, 256, 257, 1000])
        {
            let mut nodes = Nodes::new(n);
            for s in &all[..n] {
                nodes.push(*s);
            }
            assert!(nodes.kept().len() <= MAX_NODES, "{n}");
            assert_eq!(
                nodes.quantile(0.95).to_bits(),
                norm_quantile(&all[..n], 0.95).to_bits(),
                "{n} instants"
            );
        }
    }

    /// A deterministic error: its norm, whatever the level.
    #[test]
    fn quantile_of_a_constant_is_its_norm() {
        let s = Spread {
            mean: Vector2::new(3.0, 4.0),
            cov: Matrix2::zeros(),
        };
        let q = norm_quantile(&[s], 0.95);
        assert!((q - 5.0).abs() < 1e-4, "{q}");
    }
}
