//! The fixed input sequence of the firmware test: one agent's velocity and messages for
//! each sample, drawn from a seeded SplitMix64 stream. Shared, by `#[path]`, between the
//! firmware (`src/main.rs`) and the host test that replays it on the host
//! (`tests/firmware/mod.rs`), so both run exactly the same inputs.

/// The seed of the sequence.
pub const SEED: u64 = 1477;
/// Samples the firmware runs (one period of the paper's schedule at h = 1 ms).
pub const STEPS: usize = 600;
/// Position dimension of the paper case.
pub const N: usize = 3;
/// At most this many messages per sample.
pub const MAX_MESSAGES: usize = 2;

/// SplitMix64 (Steele, Lea & Flood 2014), the workspace's stream.
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * unit
    }

    fn vector(&mut self, lo: f64, hi: f64) -> [f64; N] {
        [
            self.uniform(lo, hi),
            self.uniform(lo, hi),
            self.uniform(lo, hi),
        ]
    }
}

/// One message: from the leader (`agent == false`, `path` = r_0) or an agent (`path` =
/// r_j, `pseudo` = ζ_j, `relative` = p_j − p_i).
#[derive(Clone, Copy)]
pub struct Message {
    /// Whether the sender is an agent.
    pub agent: bool,
    /// The link weight.
    pub weight: f64,
    /// r_0 or r_j.
    pub path: [f64; N],
    /// ζ_j.
    pub pseudo: [f64; N],
    /// p_j − p_i.
    pub relative: [f64; N],
}

/// One sample's inputs.
pub struct Sample {
    /// The measured velocity.
    pub velocity: [f64; N],
    /// How many of `messages` were heard.
    pub count: usize,
    /// The messages.
    pub messages: [Message; MAX_MESSAGES],
}

/// Which input sequence.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Sequence {
    /// 0 to 2 messages of random senders and weights each sample: the link weights, so
    /// the coupling responses, change every sample (the controller's worst case).
    Varying,
    /// One agent message of weight 1 every sample (random contents): the coupling
    /// responses are computed once and then cached, as within a dwell of a schedule.
    Steady,
}

/// The next sample of `sequence`.
pub fn next_sample(rng: &mut SplitMix64, sequence: Sequence) -> Sample {
    let varying = sequence == Sequence::Varying;
    let velocity = rng.vector(-2.0, 2.0);
    let draw = rng.next_u64() % (MAX_MESSAGES as u64 + 1);
    let count = if varying { draw as usize } else { 1 };
    let mut message = || Message {
        agent: rng.next_u64() % 4 != 0 || !varying,
        weight: if varying { rng.uniform(0.0, 1.0) } else { 1.0 },
        path: rng.vector(-3.0, 3.0),
        pseudo: rng.vector(-3.0, 3.0),
        relative: rng.vector(-3.0, 3.0),
    };
    let messages = [message(), message()];
    Sample {
        velocity,
        count,
        messages,
    }
}
