//! What a firmware needs from the scenario, as the generated crates record it: the
//! leader's path polynomial and the switching schedule, checked against the scenario
//! itself and against the simulator's schedule (`coreg_sim::schedule`, what every
//! verification run uses) for every Rust example, f64 and f32.

use super::support::repo;
use coreg_design::scenario::Scenario;
use coreg_sim::schedule::Schedule;

fn scenario(file: &str) -> Scenario {
    let text = std::fs::read_to_string(repo().join(file)).expect("scenario");
    Scenario::from_toml_str(&text).expect("valid scenario")
}

/// The crate's path and schedule equal the scenario's, sample by sample over two
/// periods of the schedule.
macro_rules! mission_test {
    ($test:ident, $krate:ident, $float:ty, $file:literal) => {
        #[test]
        fn $test() {
            use $krate as generated;
            let s = scenario($file);
            let cast = |x: f64| x as $float;
            // The path: the coefficients, and r_0(t) within the rounding of Horner's rule
            // (m additions and m multiplications per axis, each rounded once).
            assert_eq!(generated::PATH_COEFFICIENTS.len(), s.path.len());
            for (ours, theirs) in generated::PATH_COEFFICIENTS.iter().zip(&s.path) {
                let theirs: Vec<$float> = theirs.iter().map(|&x| cast(x)).collect();
                assert_eq!(&ours[..], &theirs[..]);
            }
            let u = f64::from(<$float>::EPSILON) / 2.0;
            let m = generated::ORDER as f64;
            for t in [0.0, 0.5, 3.25, 17.0] {
                let ours = generated::leader_path(cast(t));
                for (a, value) in ours.iter().enumerate() {
                    let (mut exact, mut magnitude, mut power) = (0.0, 0.0, 1.0);
                    for coefficients in &generated::PATH_COEFFICIENTS {
                        exact += f64::from(coefficients[a]) * power;
                        magnitude += f64::from(coefficients[a]).abs() * power;
                        power *= t;
                    }
                    let bound = 2.0 * (2.0 * m + 1.0) * u * magnitude;
                    assert!(
                        (f64::from(*value) - exact).abs() <= bound,
                        "r_0({t})[{a}] = {value}, exact {exact}"
                    );
                }
            }
            // The schedule: the same subgraph at every sample and the same links in it.
            let h = s.control.sample_time;
            let schedule = Schedule::new(&s.network, h);
            assert_eq!(generated::SUBGRAPH_COUNT, schedule.len());
            assert_eq!(generated::SAMPLES_PER_DWELL, s.network.samples_per_dwell(h));
            let samples = (2.0 * s.network.period() / h).round() as usize;
            for k in 0..samples {
                assert_eq!(
                    generated::subgraph_at_sample(k as u64),
                    schedule.index_at_sample(k),
                    "sample {k}"
                );
            }
            for subgraph in 0..schedule.len() {
                let graph = schedule.graph(subgraph);
                for agent in 1..=generated::AGENT_COUNT {
                    let (sources, weights) = graph.incoming(agent);
                    let mut theirs: Vec<(usize, $float)> = sources
                        .iter()
                        .zip(weights)
                        .map(|(&j, &w)| (j, cast(w)))
                        .collect();
                    theirs.sort_by_key(|&(j, _)| j);
                    let ours: Vec<(usize, $float)> = generated::links_into(agent, subgraph)
                        .map(|l| (l.from, l.weight))
                        .collect();
                    assert_eq!(ours, theirs, "subgraph {subgraph}, agent {agent}");
                }
            }
        }
    };
}

mission_test!(
    paper_records_its_path_and_schedule,
    coreg_controller_paper,
    f64,
    "specs/paper.toml"
);
mission_test!(
    comparative_records_its_path_and_schedule,
    coreg_controller_comparative,
    f64,
    "specs/comparative.toml"
);
mission_test!(
    n2m3_records_its_path_and_schedule,
    coreg_controller_n2m3,
    f64,
    "codegen/scenarios/n2m3.toml"
);
mission_test!(
    paper_lmi_records_its_path_and_schedule,
    coreg_controller_paper_lmi,
    f64,
    "specs/paper-lmi.toml"
);
mission_test!(
    paper_f32_records_its_path_and_schedule,
    coreg_controller_paper_f32,
    f32,
    "specs/paper.toml"
);
mission_test!(
    comparative_f32_records_its_path_and_schedule,
    coreg_controller_comparative_f32,
    f32,
    "specs/comparative.toml"
);
mission_test!(
    n2m3_f32_records_its_path_and_schedule,
    coreg_controller_n2m3_f32,
    f32,
    "codegen/scenarios/n2m3.toml"
);
