//! The per-agent controller interface and the reference sampled-data controller.
//!
//! [`AgentController`] is what the simulator drives: each sample it hands the agent its
//! measured velocity and the messages it heard ([`Neighbour`]), gets back the control
//! input, and reads the agent's broadcast ([`Broadcast`], `(r_i, ζ_i)`) for its
//! neighbours' next sample.
//!
//! [`ReferenceController`] implements the discrete law of [`coreg_design::discrete`]
//! directly from the design matrices with dense, dynamically sized linear algebra:
//! `E(h) = e^{Ξ h}` and `F(h) = ∫_0^h e^{Ξ s} ds` come from one matrix exponential of the
//! Van Loan block `[[Ξ, I], [0, 0]] h` (nalgebra's Padé scaling-and-squaring), not from
//! the closed-form polynomials the generated code uses — so agreement between the two
//! is a real check of the generated arithmetic.

use coreg_design::design::Design;
use coreg_design::linalg::expm;
use faer::Mat;

/// One message heard this sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Neighbour<'a> {
    /// From the leader (node 0): the path value `r_0`.
    Leader {
        /// Link weight `a_i0 > 0`.
        weight: f64,
        /// `r_0` at this sample (n entries).
        path: &'a [f64],
    },
    /// From agent j.
    Agent {
        /// Link weight `a_ij > 0`.
        weight: f64,
        /// The sender's path estimate `r_j` (n entries).
        path_estimate: &'a [f64],
        /// The sender's pseudo position `ζ_j` (n entries).
        pseudo_position: &'a [f64],
        /// The measured relative position `p_j − p_i` (n entries).
        relative_position: &'a [f64],
    },
}

/// What an agent broadcasts: `(r_i, ζ_i)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Broadcast {
    /// Path estimate `r_i = Π η_i`.
    pub path_estimate: Vec<f64>,
    /// Pseudo position `ζ_i`.
    pub pseudo_position: Vec<f64>,
}

/// The compensator state `(η_i, ζ_i, z_i)`.
#[derive(Debug, Clone, PartialEq)]
pub struct CompensatorState {
    /// Observer state η_i, n(m+1) entries (axis-major).
    pub eta: Vec<f64>,
    /// Pseudo position ζ_i, n entries.
    pub zeta: Vec<f64>,
    /// Internal-model state z_i, n(m+1) entries (axis-major).
    pub z: Vec<f64>,
}

/// Why a controller refused a sample (its state is left unchanged).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StepRejected(pub String);

/// A per-agent controller the simulator can drive.
///
/// The hot-path methods write into caller-provided slices of length n so that a
/// simulation loop allocates nothing per sample.
pub trait AgentController {
    /// Writes the current broadcast `(r_i, ζ_i)` into `path_estimate` and `pseudo_position`.
    fn broadcast_into(&self, path_estimate: &mut [f64], pseudo_position: &mut [f64]);
    /// The current compensator state (allocates; for inspection, not the hot path).
    fn state(&self) -> CompensatorState;
    /// One sample: writes `u_i` (held by the plant until the next sample) into `control`
    /// and advances the compensator by `dt`.
    ///
    /// # Errors
    /// [`StepRejected`] for non-finite inputs or `dt ≤ 0`; the state is unchanged.
    fn step(
        &mut self,
        velocity: &[f64],
        neighbours: &[Neighbour<'_>],
        dt: f64,
        control: &mut [f64],
    ) -> Result<(), StepRejected>;

    /// The current broadcast as owned vectors.
    fn broadcast(&self) -> Broadcast {
        let n = self.state().zeta.len();
        let mut b = Broadcast {
            path_estimate: vec![0.0; n],
            pseudo_position: vec![0.0; n],
        };
        self.broadcast_into(&mut b.path_estimate, &mut b.pseudo_position);
        b
    }
}

/// The discrete law on dense design matrices (see the module docs).
#[derive(Debug, Clone)]
pub struct ReferenceController {
    n: usize,
    big_xi: Mat<f64>,
    big_pi: Mat<f64>,
    observer_gain: Mat<f64>,
    stacked_g1: Mat<f64>,
    stacked_g2: Mat<f64>,
    k1: Mat<f64>,
    k2: Mat<f64>,
    mu: f64,
    mu_prime: f64,
    offset: Mat<f64>,
    eta: Mat<f64>,
    zeta: Mat<f64>,
    z: Mat<f64>,
    cache: Option<(f64, Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>)>,
}

fn column(v: &[f64]) -> Mat<f64> {
    Mat::from_fn(v.len(), 1, |i, _| v[i])
}

fn to_vec(m: &Mat<f64>) -> Vec<f64> {
    (0..m.nrows()).map(|i| m[(i, 0)]).collect()
}

/// `(e^{A h}, ∫_0^h e^{A s} ds)` from the Van Loan block exponential.
fn zoh_pair(a: &Mat<f64>, h: f64) -> (Mat<f64>, Mat<f64>) {
    let k = a.nrows();
    let big = Mat::from_fn(2 * k, 2 * k, |i, j| match (i < k, j < k) {
        (true, true) => a[(i, j)] * h,
        (true, false) => {
            if i + k == j {
                h
            } else {
                0.0
            }
        }
        _ => 0.0,
    });
    let e = expm(big.as_ref());
    (
        e.as_ref().submatrix(0, 0, k, k).to_owned(),
        e.as_ref().submatrix(0, k, k, k).to_owned(),
    )
}

impl ReferenceController {
    /// The controller of agent `agent` (1-based) with initial compensator state.
    ///
    /// Returns `None` if `agent` is out of range or a state vector has the wrong length.
    pub fn new(design: &Design, agent: usize, initial: &CompensatorState) -> Option<Self> {
        let d = design.agents.get(agent.checked_sub(1)?)?;
        let n = design.dimension;
        let nz = n * (design.order + 1);
        if initial.eta.len() != nz || initial.zeta.len() != n || initial.z.len() != nz {
            return None;
        }
        Some(Self {
            n,
            big_xi: design.exosystem.big_xi.clone(),
            big_pi: design.exosystem.big_pi.clone(),
            observer_gain: design.observer_gain.clone(),
            stacked_g1: design.internal_model.stacked_g1.clone(),
            stacked_g2: design.internal_model.stacked_g2.clone(),
            k1: d.state_gain(),
            k2: d.compensator_gain(),
            mu: design.observer_mu,
            mu_prime: design.estimator_mu,
            offset: column(design.offsets.get(agent - 1)?),
            eta: column(&initial.eta),
            zeta: column(&initial.zeta),
            z: column(&initial.z),
            cache: None,
        })
    }

    fn transitions(&mut self, h: f64) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
        match &self.cache {
            Some((dt, a, b, c, e)) if *dt == h => (a.clone(), b.clone(), c.clone(), e.clone()),
            _ => {
                let (e_obs, f_obs) = zoh_pair(&self.big_xi, h);
                let (e_im, f_im) = zoh_pair(&self.stacked_g1, h);
                let g_im = &f_im * &self.stacked_g2;
                self.cache = Some((h, e_obs.clone(), f_obs.clone(), e_im.clone(), g_im.clone()));
                (e_obs, f_obs, e_im, g_im)
            }
        }
    }
}

impl AgentController for ReferenceController {
    fn broadcast_into(&self, path_estimate: &mut [f64], pseudo_position: &mut [f64]) {
        let r = &self.big_pi * &self.eta;
        for (i, (p, z)) in path_estimate
            .iter_mut()
            .zip(pseudo_position.iter_mut())
            .enumerate()
        {
            *p = r[(i, 0)];
            *z = self.zeta[(i, 0)];
        }
    }

    fn state(&self) -> CompensatorState {
        CompensatorState {
            eta: to_vec(&self.eta),
            zeta: to_vec(&self.zeta),
            z: to_vec(&self.z),
        }
    }

    fn step(
        &mut self,
        velocity: &[f64],
        neighbours: &[Neighbour<'_>],
        dt: f64,
        control: &mut [f64],
    ) -> Result<(), StepRejected> {
        let n = self.n;
        if control.len() != n {
            return Err(StepRejected(format!("control buffer must have {n} entries")));
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(StepRejected(format!("sample time must be finite and > 0, got {dt}")));
        }
        let finite = |v: &[f64]| v.len() == n && v.iter().all(|x| x.is_finite());
        if !finite(velocity) {
            return Err(StepRejected("velocity: wrong length or non-finite".into()));
        }
        let r_i = &self.big_pi * &self.eta;
        let mut obs = Mat::<f64>::zeros(n, 1);
        let mut est = Mat::<f64>::zeros(n, 1);
        for (k, msg) in neighbours.iter().enumerate() {
            match *msg {
                Neighbour::Leader { weight, path } => {
                    if !(weight.is_finite() && finite(path)) {
                        return Err(StepRejected(format!("message {k}: non-finite")));
                    }
                    obs += (column(path) - &r_i) * weight;
                }
                Neighbour::Agent {
                    weight,
                    path_estimate,
                    pseudo_position,
                    relative_position,
                } => {
                    if !(weight.is_finite()
                        && finite(path_estimate)
                        && finite(pseudo_position)
                        && finite(relative_position))
                    {
                        return Err(StepRejected(format!("message {k}: non-finite")));
                    }
                    obs += (column(path_estimate) - &r_i) * weight;
                    est += (column(pseudo_position) - &self.zeta - column(relative_position))
                        * weight;
                }
            }
        }
        let v = column(velocity);
        let e_hat = &self.zeta - &r_i - &self.offset;
        let u = &self.k1 * Mat::from_fn(2 * n, 1, |i, _| {
            if i < n {
                self.zeta[(i, 0)]
            } else {
                v[(i - n, 0)]
            }
        }) + &self.k2 * &self.z;
        let (e_obs, f_obs, e_im, g_im) = self.transitions(dt);
        self.eta = &e_obs * &self.eta + &f_obs * (&self.observer_gain * &obs) * self.mu;
        self.zeta = &self.zeta + (&v + &est * self.mu_prime) * dt;
        self.z = &e_im * &self.z + &g_im * &e_hat;
        for (i, c) in control.iter_mut().enumerate() {
            *c = u[(i, 0)];
        }
        Ok(())
    }
}
