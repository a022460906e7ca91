//! The workspace's one deterministic random stream (SplitMix64), for the seeded sample
//! points of the certificate's necessary checks (`coreg-certify`: sampled loops, swarm),
//! the seeding of the simulator's noise generator (`coreg-sim::rng`) and every test's
//! random inputs. Its output is identical on every platform and never depends on a
//! dependency's version (unlike `rand`'s `StdRng`), so seeded tests stay reproducible.

/// One step of SplitMix64 (Steele, Lea & Flood 2014; Vigna's `splitmix64.c`): advances
/// the counter `state` by the golden-ratio increment and returns its mixed value.
pub fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// SplitMix64 as a generator: the field is the counter, so `SplitMix64(seed)` starts a
/// stream. Deterministic from its seed; not for cryptography.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// A generator with this seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        splitmix64(&mut self.0)
    }

    /// Uniform in [0, 1): the top 53 bits of [`Self::next_u64`].
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in the open interval (0, 1) (never 0: safe under `ln`).
    pub fn open_uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform_in(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Uniform in `0..n` (`n ≥ 1`; returns 0 for `n = 0`).
    pub fn below(&mut self, n: usize) -> usize {
        ((self.uniform() * n as f64) as usize).min(n.saturating_sub(1))
    }

    /// A standard normal draw (Box–Muller on two open uniforms).
    pub fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.open_uniform(), self.open_uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_reference_values() {
        // Reference outputs of SplitMix64 from seed 1234567 (Vigna's splitmix64.c).
        let mut s = 1234567u64;
        assert_eq!(splitmix64(&mut s), 6457827717110365317);
        assert_eq!(splitmix64(&mut s), 3203168211198807973);
        let mut g = SplitMix64::new(1234567);
        assert_eq!(g.next_u64(), 6457827717110365317);
    }

    #[test]
    fn draws_stay_in_their_ranges_and_have_the_right_moments() {
        let mut g = SplitMix64::new(1477);
        let n = 100_000;
        let (mut sum, mut sq) = (0.0, 0.0);
        let mut counts = [0usize; 7];
        for _ in 0..n {
            let u = g.uniform();
            assert!((0.0..1.0).contains(&u));
            let o = g.open_uniform();
            assert!(o > 0.0 && o < 1.0);
            let x = g.uniform_in(-2.0, 3.0);
            assert!((-2.0..3.0).contains(&x));
            counts[g.below(7)] += 1;
            let z = g.normal();
            sum += z;
            sq += z * z;
        }
        // Mean and variance of n standard normals: standard errors 1/√n and √(2/n),
        // so 5 of them is a 5σ band (a false alarm once in ~10⁶ seeds).
        let nf = n as f64;
        assert!((sum / nf).abs() <= 5.0 / nf.sqrt(), "mean {}", sum / nf);
        assert!(
            (sq / nf - 1.0).abs() <= 5.0 * (2.0 / nf).sqrt(),
            "variance {}",
            sq / nf
        );
        // Each of 7 bins holds n/7 ± 5σ, σ = √(n·(1/7)(6/7)).
        let sigma = (nf * (1.0 / 7.0) * (6.0 / 7.0)).sqrt();
        for (k, c) in counts.iter().enumerate() {
            assert!((*c as f64 - nf / 7.0).abs() <= 5.0 * sigma, "bin {k}: {c}");
        }
        assert_eq!(SplitMix64::new(1).below(0), 0);
    }
}
