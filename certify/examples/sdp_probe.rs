//! Probe: time one common-Lyapunov SDP of a scenario's first agent at a given scale and rate.
//!
//! `cargo run --release -p coreg-certify --example sdp_probe -- SPEC [SCALE] [ALPHA]`
use coreg_certify::{lmi, vertex};
use coreg_design::design::design;
use coreg_design::scenario::Scenario;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).ok_or("usage: sdp_probe SPEC [SCALE] [ALPHA]")?;
    let scale: f64 = args.get(2).map_or(Ok(1.0), |s| s.parse())?;
    let alpha: f64 = args.get(3).map_or(Ok(1e-4), |s| s.parse())?;
    let scenario = Scenario::from_toml_str(&std::fs::read_to_string(path)?)?;
    let d = design(&scenario)?;
    let a = &d.agents[0];
    let vs = vertex::vertex_closed_loops(&d, a, &a.uncertainty.scaled(scale));
    let t = Instant::now();
    let out = lmi::common_lyapunov(&vs, alpha)?;
    let dt = t.elapsed();
    match &out {
        lmi::LmiOutcome::Certified(c) => println!(
            "certified: rate {:.6} λmin {:.3e} maxv {:.3e} ({:?})",
            c.decay_rate, c.min_eig_p, c.max_vertex_eig, c.solver_status
        ),
        other => println!("{other:?}"),
    }
    println!("k = {}, time {:.3} s", vs[0].nrows(), dt.as_secs_f64());
    Ok(())
}
