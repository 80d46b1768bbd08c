//! Helpers shared by the shared crate's examples (sim_bench, eval_profile, cl_convergence,
//! step_divergence, adaptive_steps); each example uses some of them.
#![allow(dead_code)]

/// On-CPU time of this thread, ns: `clock_gettime(CLOCK_THREAD_CPUTIME_ID)` (Linux x86-64/
/// aarch64), which brings the thread's run time up to date when read. (The first field of
/// /proc/thread-self/schedstat, used before, is only updated at scheduler ticks, so a running
/// thread reading it sees 4 ms steps at HZ = 250: its per-trajectory figures were quantised.)
#[cfg(all(target_os = "linux", target_pointer_width = "64"))]
pub fn thread_cpu_ns() -> Option<u64> {
    #[repr(C)]
    struct Timespec {
        tv_sec: i64,
        tv_nsec: i64,
    }
    extern "C" {
        fn clock_gettime(clock_id: i32, tp: *mut Timespec) -> i32;
    }
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
    let mut t = Timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid, writable timespec of the C layout (two 64-bit fields on 64-bit
    // Linux); clock_gettime only writes to it.
    let rc = unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut t) };
    (rc == 0).then(|| t.tv_sec as u64 * 1_000_000_000 + t.tv_nsec as u64)
}

#[cfg(not(all(target_os = "linux", target_pointer_width = "64")))]
pub fn thread_cpu_ns() -> Option<u64> {
    None
}

/// The problem of examples/jobs/acceleration-gamma.toml (the standard acceleration problem with
/// 8 nodes of the closed-loop set `set`) with the given `propagation` settings (JSON), for the
/// examples that re-fly its optimised vectors (cl_convergence, step_divergence, adaptive_steps).
/// `perturbation` is the config's `perturbation` table (JSON null: none).
pub fn gamma_problem(
    set: &str,
    propagation: serde_json::Value,
    perturbation: serde_json::Value,
) -> ascent_shared::ascent::AscentProblem {
    let mut j = serde_json::json!({
        "phase": "acceleration",
        "parameter_set": set,
        "nodes": 8,
        "constraints": { "q_max_pa": 95000.0, "qdot_max_w_m2": 8.0e6, "n_a_max_g": 1.0 },
        "bounds": { "gamma_deg": [0.0, 30.0], "gamma_dot_deg_s": [-1.0, 1.0], "phi": [0.4, 1.0] },
        "propagation": propagation,
    });
    if !perturbation.is_null() {
        j["perturbation"] = perturbation;
    }
    let c: ascent_shared::ascent::AscentConfig = serde_json::from_value(j).expect("config");
    ascent_shared::ascent::AscentProblem::new(c).expect("problem")
}
