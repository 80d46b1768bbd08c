//! Helpers shared by the shared crate's examples (sim_bench, eval_profile).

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
