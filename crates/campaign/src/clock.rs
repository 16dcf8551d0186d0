//! The CPU time of the calling thread, so that a sample's cost is recorded apart from the
//! load of the machine it ran on (wall time counts the time a busy machine kept it waiting).
//!
//! Linux only, read from `/proc/thread-self/schedstat` (its first field: nanoseconds the thread
//! spent on a CPU); `None` elsewhere or when the file cannot be read. This kernel counter is
//! the one file the crate reads outside [`crate::store`].

/// Seconds of CPU time the calling thread has used so far.
pub fn thread_cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns as f64 * 1e-9)
}

#[cfg(test)]
mod tests {
    #[test]
    fn cpu_time_grows_with_work() {
        let Some(t0) = super::thread_cpu_seconds() else {
            return; // not Linux: nothing to measure
        };
        let mut x = 0u64;
        for i in 0..50_000_000u64 {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(i);
        }
        std::hint::black_box(x);
        let t1 = super::thread_cpu_seconds().expect("readable once");
        assert!(t1 > t0, "{t0} -> {t1}");
    }
}
