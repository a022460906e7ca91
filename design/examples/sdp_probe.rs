use coreg_design::certify::{lmi, vertex};
use coreg_design::design::design;
use coreg_design::scenario::Scenario;
fn main() {
    let s = Scenario::from_toml_str(include_str!("../../specs/paper.toml")).unwrap();
    let d = design(&s).unwrap();
    let a = &d.agents[0];
    let vs = vertex::vertex_closed_loops(&d, a, &a.uncertainty);
    for alpha in [1e-4, 1.0, 3.0, 3.3] {
        let t = std::time::Instant::now();
        let r = lmi::common_lyapunov(&vs, alpha).unwrap();
        let kind = match &r { lmi::LmiOutcome::Certified(c) => format!("cert {}", c.decay_rate), o => format!("{o:?}") };
        println!("alpha {alpha}: {:?} {kind}", t.elapsed());
    }
}
