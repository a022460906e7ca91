//! The C back end in closed loop: `generated/paper-c` compiled at test time into a shared
//! library (`cc -std=c99 -O2 -ffp-contract=off -shared -fPIC`), loaded with `libloading`,
//! and driven by the simulator through the same [`AgentController`] interface as the
//! Rust crates. The paper's run with the four C controllers must equal the run with the
//! Rust crate `generated/paper` **bit for bit**, every recorded value of the trace
//! (positions, velocities, controls, estimates, metrics); that run is the one
//! `closed_loop.rs` checks to converge at the certified rate, so the C controllers do too.
//!
//! Without a C compiler the test says so and passes, unless `COREG_REQUIRE_TOOLS=1`.

use super::common::{paper, run_controllers};
use super::generated;
use coreg_sim::controller::{AgentController, CompensatorState, Neighbour, StepRejected};
use coreg_sim::distributed::initial_compensator_states;
use coreg_sim::SimConfig;
use std::ffi::c_int;
use std::path::Path;
use std::process::Command;
use std::sync::Arc;

const N: usize = 3;
const L: usize = 6;

/// `coreg_controller_paper_message` (n = 3).
#[repr(C)]
#[derive(Clone, Copy)]
struct CMessage {
    /// 0: leader, 1: agent (a C enum, `int`-sized).
    sender: c_int,
    weight: f64,
    path: [f64; N],
    pseudo_position: [f64; N],
    relative_position: [f64; N],
}

/// `coreg_controller_paper_coupling` (m = 1).
#[repr(C)]
struct CCoupling {
    key: [u64; 3],
    observer: [f64; 2],
    estimator: f64,
}

/// `coreg_controller_paper_controller`.
#[repr(C)]
struct CController {
    agent: usize,
    gain_set: usize,
    eta: [f64; L],
    zeta: [f64; N],
    z: [f64; L],
    eta_carry: [f64; L],
    zeta_carry: [f64; N],
    z_carry: [f64; L],
    coupling: CCoupling,
}

type InitFn =
    unsafe extern "C" fn(*mut CController, usize, *const f64, *const f64, *const f64) -> c_int;
type StepFn = unsafe extern "C" fn(
    *mut CController,
    *const f64,
    *const CMessage,
    usize,
    f64,
    *mut f64,
    *mut usize,
) -> c_int;
type ReadFn = unsafe extern "C" fn(*const CController, *mut f64, *mut f64);
type StateFn = unsafe extern "C" fn(*const CController, *mut f64, *mut f64, *mut f64);

/// The loaded library and its functions (valid while `_library` lives).
struct CLibrary {
    _library: libloading::Library,
    init: InitFn,
    step: StepFn,
    broadcast: ReadFn,
    state: StateFn,
}

impl CLibrary {
    fn load(path: &Path) -> Self {
        // SAFETY: the library is the generated C of the paper, whose functions have the
        // signatures declared above (its header, n = 3, m = 1); loading runs no
        // initialisers (the C has none).
        unsafe {
            let library = libloading::Library::new(path).expect("load the C controller");
            let init = *library
                .get::<InitFn>(b"coreg_controller_paper_init")
                .expect("init");
            let step = *library
                .get::<StepFn>(b"coreg_controller_paper_step")
                .expect("step");
            let broadcast = *library
                .get::<ReadFn>(b"coreg_controller_paper_broadcast")
                .expect("broadcast");
            let state = *library
                .get::<StateFn>(b"coreg_controller_paper_state")
                .expect("state");
            Self {
                _library: library,
                init,
                step,
                broadcast,
                state,
            }
        }
    }
}

/// One agent's C controller behind the simulator's interface.
struct CAgent {
    library: Arc<CLibrary>,
    controller: Box<CController>,
    messages: Vec<CMessage>,
}

impl CAgent {
    fn for_config(library: &Arc<CLibrary>, config: &SimConfig) -> Vec<Self> {
        initial_compensator_states(config)
            .into_iter()
            .enumerate()
            .map(|(i, s)| {
                let mut controller = Box::new(std::mem::MaybeUninit::<CController>::uninit());
                // SAFETY: `init` writes every field of the struct (or fails, checked);
                // the state slices have the sizes the header declares.
                let controller = unsafe {
                    let status = (library.init)(
                        controller.as_mut_ptr(),
                        i + 1,
                        s.eta.as_ptr(),
                        s.zeta.as_ptr(),
                        s.z.as_ptr(),
                    );
                    assert_eq!(status, 0, "init of agent {}", i + 1);
                    Box::from_raw(Box::into_raw(controller).cast::<CController>())
                };
                Self {
                    library: Arc::clone(library),
                    controller,
                    messages: Vec::new(),
                }
            })
            .collect()
    }
}

fn three(v: &[f64]) -> [f64; N] {
    core::array::from_fn(|a| v[a])
}

impl AgentController for CAgent {
    fn broadcast_into(&self, path_estimate: &mut [f64], pseudo_position: &mut [f64]) {
        assert_eq!((path_estimate.len(), pseudo_position.len()), (N, N));
        // SAFETY: both buffers hold n entries.
        unsafe {
            (self.library.broadcast)(
                &*self.controller,
                path_estimate.as_mut_ptr(),
                pseudo_position.as_mut_ptr(),
            );
        }
    }

    fn state(&self) -> CompensatorState {
        let mut s = CompensatorState {
            eta: vec![0.0; L],
            zeta: vec![0.0; N],
            z: vec![0.0; L],
        };
        // SAFETY: the buffers hold n(m+1), n and n(m+1) entries.
        unsafe {
            (self.library.state)(
                &*self.controller,
                s.eta.as_mut_ptr(),
                s.zeta.as_mut_ptr(),
                s.z.as_mut_ptr(),
            );
        }
        s
    }

    fn step(
        &mut self,
        velocity: &[f64],
        neighbours: &[Neighbour<'_>],
        dt: f64,
        control: &mut [f64],
    ) -> Result<(), StepRejected> {
        self.messages.clear();
        for m in neighbours {
            self.messages.push(match *m {
                Neighbour::Leader { weight, path } => CMessage {
                    sender: 0,
                    weight,
                    path: three(path),
                    pseudo_position: [0.0; N],
                    relative_position: [0.0; N],
                },
                Neighbour::Agent {
                    weight,
                    path_estimate,
                    pseudo_position,
                    relative_position,
                } => CMessage {
                    sender: 1,
                    weight,
                    path: three(path_estimate),
                    pseudo_position: three(pseudo_position),
                    relative_position: three(relative_position),
                },
            });
        }
        let velocity = three(velocity);
        let mut u = [0.0; N];
        let mut index = 0;
        // SAFETY: every pointer is to an array of the size the header declares; the
        // messages are `self.messages.len()` valid structs.
        let status = unsafe {
            (self.library.step)(
                &mut *self.controller,
                velocity.as_ptr(),
                self.messages.as_ptr(),
                self.messages.len(),
                dt,
                u.as_mut_ptr(),
                &mut index,
            )
        };
        if status != 0 {
            return Err(StepRejected(format!("C status {status} (message {index})")));
        }
        control.copy_from_slice(&u);
        Ok(())
    }
}

#[test]
fn the_c_controllers_run_the_paper_closed_loop_bit_for_bit_like_the_rust_crate() {
    let Some(cc) = crate::codegen::support::c_compiler() else {
        return;
    };
    let tmp = crate::codegen::support::TempDir::new("c-closed-loop");
    std::fs::create_dir_all(tmp.path()).expect("temp dir");
    let source = crate::codegen::support::repo().join("generated/paper-c/coreg_controller_paper.c");
    let library = tmp.path().join("libcoreg_controller_paper.so");
    let out = Command::new(&cc)
        .args([
            "-std=c99",
            "-O2",
            "-ffp-contract=off",
            "-shared",
            "-fPIC",
            "-o",
        ])
        .arg(&library)
        .arg(&source)
        .output()
        .expect("the compiler runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let library = Arc::new(CLibrary::load(&library));
    let case = paper();
    let config = case.config(super::closed_loop::PAPER_HORIZON);
    let c_run = run_controllers(CAgent::for_config(&library, &config), &config);
    let rust_run = run_controllers(generated::Paper::for_config(&config), &config);
    assert_eq!(c_run.trace.rows(), rust_run.trace.rows());
    for r in 0..c_run.trace.rows() {
        let (ours, theirs) = (c_run.trace.row(r), rust_run.trace.row(r));
        for (c, (x, y)) in ours.iter().zip(theirs).enumerate() {
            assert!(
                x.to_bits() == y.to_bits(),
                "row {r}, column {c}: C {x:e} against Rust {y:e}"
            );
        }
    }
    eprintln!(
        "the C controllers' paper run equals the Rust crate's bit for bit ({} rows)",
        c_run.trace.rows()
    );
}
