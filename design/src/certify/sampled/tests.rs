//! Tests of the sampled-data certification (seeded; tolerances derived in comments).

use super::*;
use crate::design::design;
use crate::linalg::expm;
use crate::scenario::Scenario;

const PAPER: &str = include_str!("../../../../specs/paper.toml");
const COMPARATIVE: &str = include_str!("../../../../specs/comparative.toml");
const N2M3: &str = include_str!("../../../../codegen/scenarios/n2m3.toml");

fn design_of(text: &str) -> Design {
    design(&Scenario::from_toml_str(text).unwrap()).unwrap()
}

#[test]
fn probe_one_solve() {
    let d = design_of(PAPER);
    let a = &d.agents[0];
    let opts = SampledOptions::default();
    for h in [0.001, 0.02, 0.04, 0.05, 0.06] {
        let t = std::time::Instant::now();
        let out = certify_sample_time(&d, a, h, 0.0, &opts).unwrap();
        let summary = match &out {
            SampledLmiOutcome::Certified(c) => format!("certified {:?} {:?}", c.solver, c.margins),
            o => format!("{o:?}"),
        };
        eprintln!("h = {h}: {summary} in {:?}", t.elapsed());
    }
}
