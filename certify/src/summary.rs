//! The certificate's conclusions about the deployed controller, as typed figures: what a
//! generated crate records, what `coreg codegen` checks before it writes a crate, and
//! the headline of the report.

/// The part of the scheme that limits a figure (the sample time or the rate).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// An agent's sampled-data loop (plant, held input, internal model).
    AgentLoop,
    /// The distributed observer of the path.
    Observer,
    /// The pseudo-position estimator.
    Estimator,
    /// The interconnection of all of them (the whole swarm).
    Swarm,
}

impl Part {
    /// The part in words.
    pub fn as_str(self) -> &'static str {
        match self {
            Part::AgentLoop => "agent loop",
            Part::Observer => "observer",
            Part::Estimator => "estimator",
            Part::Swarm => "swarm interconnection",
        }
    }
}

/// What the certificate concludes about the controller at its sample time.
#[derive(Debug, Clone, PartialEq)]
pub struct Deployment {
    /// The sample time certified, seconds.
    pub sample_time: f64,
    /// Whether every claim about the deployed discrete controller at `sample_time`
    /// passes (agent loops, observer, estimator, network assumptions, swarm check).
    pub sample_time_certified: bool,
    /// Largest sample time the sufficient conditions prove (agent loops for every
    /// sampling interval up to it; observer and estimator at dwell-commensurate
    /// steps), with the part that limits it; `None` if nothing is proved.
    pub certified_sample_time_max: Option<(f64, Part)>,
    /// Largest sample time at which every checked configuration is still stable (a
    /// necessary bound: beyond it something is refuted), with the limiting part.
    pub necessary_sample_time_bound: Option<(f64, Part)>,
    /// The certified convergence rate at `sample_time` (1/s), the slowest part's, with
    /// that part; `None` if some part has no certified rate.
    pub predicted_rate: Option<(f64, Part)>,
    /// The names of the claims that did not pass.
    pub failed_claims: Vec<String>,
}

impl Deployment {
    /// `certified h_max / necessary h bound`, when both exist: how much the sufficient
    /// conditions give away (1 = tight).
    pub fn tightness(&self) -> Option<f64> {
        match (
            self.certified_sample_time_max,
            self.necessary_sample_time_bound,
        ) {
            (Some((c, _)), Some((n, _))) if n > 0.0 => Some(c / n),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_are_named() {
        let names: Vec<&str> = [
            Part::AgentLoop,
            Part::Observer,
            Part::Estimator,
            Part::Swarm,
        ]
        .iter()
        .map(|p| p.as_str())
        .collect();
        assert_eq!(
            names,
            [
                "agent loop",
                "observer",
                "estimator",
                "swarm interconnection"
            ]
        );
    }

    /// Tightness is the ratio of the two bounds, and only when both exist and the
    /// necessary one is positive.
    #[test]
    fn tightness_is_certified_over_necessary() {
        let d = |c: Option<f64>, n: Option<f64>| Deployment {
            sample_time: 0.001,
            sample_time_certified: true,
            certified_sample_time_max: c.map(|c| (c, Part::AgentLoop)),
            necessary_sample_time_bound: n.map(|n| (n, Part::Observer)),
            predicted_rate: None,
            failed_claims: Vec::new(),
        };
        assert_eq!(d(Some(0.05), Some(0.08)).tightness(), Some(0.05 / 0.08));
        assert_eq!(d(Some(0.05), Some(0.0)).tightness(), None);
        assert_eq!(d(Some(0.05), Some(-1.0)).tightness(), None);
        assert_eq!(d(None, Some(0.08)).tightness(), None);
        assert_eq!(d(Some(0.05), None).tightness(), None);
    }
}
