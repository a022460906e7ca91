//! A small, seeded, reproducible pseudo-random generator (no dependency).
//!
//! [`Rng`] is xoshiro256** (Blackman & Vigna, 2018): 256 bits of state, period
//! 2^256 − 1, excellent statistical quality for simulation noise. Its state is filled
//! from a 64-bit seed by SplitMix64 (the seeding procedure the authors recommend), so any
//! seed — including 0 — gives a valid, well-mixed state.
//!
//! Independent streams for independent purposes (initial states, velocity noise,
//! relative-position noise, …) are derived with [`Rng::stream`]: the seed is mixed with
//! a stream number through SplitMix64, so adding draws to one stream never shifts the
//! numbers another stream produces. The output is identical on every platform.

/// SplitMix64, the workspace's one implementation (seeding and stream derivation).
pub use coreg_design::rng::splitmix64;

/// xoshiro256** generator (see the module docs).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rng {
    s: [u64; 4],
}

/// Stream numbers used by the simulator, so every purpose has its own sequence.
pub mod streams {
    /// Controller initial states η_i(0), ζ_i(0), z_i(0).
    pub const INITIAL_STATES: u64 = 1;
    /// Velocity measurement noise.
    pub const VELOCITY_NOISE: u64 = 2;
    /// Relative-position measurement noise.
    pub const RELATIVE_POSITION_NOISE: u64 = 3;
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
        Self { s }
    }

    /// The generator of stream `stream` under `seed` (independent of other streams).
    pub fn stream(seed: u64, stream: u64) -> Self {
        let mut sm = seed ^ stream.wrapping_mul(0xD1B5_4A32_D192_ED03);
        Self::new(splitmix64(&mut sm))
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let result = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        result
    }

    /// A uniform number in `[0, 1)` with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform number in `[lo, hi)` (`lo` when `lo == hi`).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// A uniform integer in `0..n` (`n ≥ 1`; returns 0 for `n = 0`).
    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            return 0;
        }
        // Lemire's multiply-shift; the bias for n ≪ 2^64 is negligible here.
        ((u128::from(self.next_u64()) * n as u128) >> 64) as usize
    }

    /// `true` with probability `p` (clamped to [0, 1]).
    pub fn chance(&mut self, p: f64) -> bool {
        self.next_f64() < p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xoshiro_reference_values() {
        // Reference outputs of xoshiro256** from state [1, 2, 3, 4] (Vigna's xoshiro256starstar.c).
        let mut r = Rng { s: [1, 2, 3, 4] };
        let out: Vec<u64> = (0..4).map(|_| r.next_u64()).collect();
        assert_eq!(out, vec![11520, 0, 1509978240, 1215971899390074240]);
    }

    #[test]
    fn reproducible_and_streams_differ() {
        let a: Vec<u64> = (0..5)
            .map({
                let mut r = Rng::new(7);
                move |_| r.next_u64()
            })
            .collect();
        let b: Vec<u64> = (0..5)
            .map({
                let mut r = Rng::new(7);
                move |_| r.next_u64()
            })
            .collect();
        assert_eq!(a, b);
        let mut s1 = Rng::stream(7, 1);
        let mut s2 = Rng::stream(7, 2);
        assert_ne!(s1.next_u64(), s2.next_u64());
    }

    #[test]
    fn uniform_stays_in_range_and_has_the_right_mean() {
        let mut r = Rng::new(42);
        let mut sum = 0.0;
        for _ in 0..100_000 {
            let x = r.uniform(-2.0, 3.0);
            assert!((-2.0..3.0).contains(&x));
            sum += x;
        }
        // Uniform on [−2, 3): mean 0.5, variance 5²/12; the sample mean of 10⁵ draws has
        // σ = √(25/12/10⁵) ≈ 4.6e-3. A 5σ band (a false alarm once in ~3.5 million
        // seeds; the seed is fixed, so the test is deterministic).
        let sigma = (25.0 / 12.0 / 100_000.0f64).sqrt();
        assert!((sum / 100_000.0 - 0.5).abs() < 5.0 * sigma);
        // below(6): each face of 60,000 draws has expectation 10,000 and
        // σ = √(60000·(1/6)(5/6)) ≈ 91; 5σ per face.
        let mut counts = [0usize; 6];
        for _ in 0..60_000 {
            counts[r.below(6)] += 1;
        }
        let face_sigma = (60_000.0 * (1.0 / 6.0) * (5.0 / 6.0f64)).sqrt();
        for (face, &c) in counts.iter().enumerate() {
            assert!(
                (c as f64 - 10_000.0).abs() < 5.0 * face_sigma,
                "face {face}: {c} draws"
            );
        }
        assert_eq!(r.below(0), 0);
        // chance(0.3) over 10⁵ draws: σ = √(10⁵·0.3·0.7) ≈ 145; 5σ.
        let hits = (0..100_000).filter(|_| r.chance(0.3)).count() as f64;
        assert!((hits - 30_000.0).abs() < 5.0 * (100_000.0 * 0.3 * 0.7f64).sqrt());
    }
}
