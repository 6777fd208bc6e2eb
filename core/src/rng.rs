//! Deterministic pseudo-random numbers for the sensor models.
//!
//! **Generator.** xoshiro256++ (Blackman & Vigna 2019), seeded through SplitMix64 so that any
//! 64-bit seed, including 0, gives a well-mixed state. It is fast, passes BigCrush, and is
//! defined here in full so that a seed gives the same stream on every platform and every
//! version of every dependency: a run is repeatable from its seed alone.
//!
//! **Normal deviates.** The Marsaglia polar method: two uniform deviates in (−1, 1)², accepted
//! inside the unit disc, give two independent N(0, 1) deviates; the second is kept for the next
//! call.
//!
//! **Seeds.** Every random source of a run has its own stream: [`derive_seed`] mixes the mission
//! seed with the satellite index and a source number, so adding a star tracker to one satellite
//! does not change the noise of another satellite's gyro.
//!
//! **Limits.** Not cryptographic. Streams of different sources are statistically independent in
//! practice (distinct SplitMix64-mixed seeds), not by construction.

/// SplitMix64 step: advances `state` and returns the next output (Steele, Lea & Flood 2014).
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of random source `source` of satellite `satellite` in a run seeded `seed`.
pub fn derive_seed(seed: u64, satellite: usize, source: u64) -> u64 {
    let mut s = seed;
    let a = splitmix64(&mut s);
    let mut s = a ^ (satellite as u64).wrapping_mul(0xD6E8_FEB8_6659_FD93);
    let b = splitmix64(&mut s);
    let mut s = b ^ source.wrapping_mul(0xA076_1D64_78BD_642F);
    splitmix64(&mut s)
}

/// A xoshiro256++ generator with a cached second normal deviate.
#[derive(Clone, Debug, PartialEq)]
pub struct Rng {
    s: [u64; 4],
    spare: Option<f64>,
}

impl Rng {
    /// A generator seeded from `seed` through SplitMix64.
    pub fn new(seed: u64) -> Self {
        let mut sm = seed;
        let s = [
            splitmix64(&mut sm),
            splitmix64(&mut sm),
            splitmix64(&mut sm),
            splitmix64(&mut sm),
        ];
        Rng { s, spare: None }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// A uniform deviate in [0, 1) with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal deviate N(0, 1).
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        loop {
            let u = 2.0 * self.uniform() - 1.0;
            let v = 2.0 * self.uniform() - 1.0;
            let r2 = u * u + v * v;
            if r2 > 0.0 && r2 < 1.0 {
                let f = (-2.0 * r2.ln() / r2).sqrt();
                self.spare = Some(v * f);
                return u * f;
            }
        }
    }

    /// Three independent standard normal deviates.
    pub fn normal3(&mut self) -> nalgebra::Vector3<f64> {
        nalgebra::Vector3::new(self.normal(), self.normal(), self.normal())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first outputs of xoshiro256++ from the state [1, 2, 3, 4] (reference C code of
    /// Blackman & Vigna, prng.di.unimi.it).
    #[test]
    fn xoshiro_reference_stream() {
        let mut r = Rng {
            s: [1, 2, 3, 4],
            spare: None,
        };
        let got: Vec<u64> = (0..4).map(|_| r.next_u64()).collect();
        assert_eq!(
            got,
            [41943041, 58720359, 3588806011781223, 3591011842654386]
        );
    }

    /// SplitMix64 from state 0: 0xE220A8397B1DCDAF is the published first output.
    #[test]
    fn splitmix_reference() {
        let mut s = 0;
        assert_eq!(splitmix64(&mut s), 0xE220_A839_7B1D_CDAF);
    }

    /// Sample mean, variance, skewness and kurtosis of 10⁶ normal deviates against N(0, 1):
    /// the tolerances are about five standard errors (σ/√n = 0.001 for the mean, √(2/n) = 0.0014
    /// for the variance, √(6/n), √(24/n) for skewness and excess kurtosis).
    #[test]
    fn normal_moments() {
        let mut r = Rng::new(7);
        let n = 1_000_000;
        let (mut m1, mut m2, mut m3, mut m4) = (0.0, 0.0, 0.0, 0.0);
        for _ in 0..n {
            let z = r.normal();
            m1 += z;
            m2 += z * z;
            m3 += z * z * z;
            m4 += z * z * z * z;
        }
        let n = n as f64;
        let (m1, m2, m3, m4) = (m1 / n, m2 / n, m3 / n, m4 / n);
        assert!(m1.abs() < 0.005, "mean {m1}");
        assert!((m2 - 1.0).abs() < 0.007, "variance {m2}");
        assert!(m3.abs() < 0.013, "skewness {m3}");
        assert!((m4 - 3.0).abs() < 0.025, "kurtosis {m4}");
    }

    #[test]
    fn derived_seeds_differ() {
        let mut seen = std::collections::HashSet::new();
        for sat in 0..10 {
            for src in 0..10 {
                assert!(seen.insert(derive_seed(1, sat, src)));
            }
        }
        assert_ne!(derive_seed(1, 0, 0), derive_seed(2, 0, 0));
    }
}
