//! Timing helpers: warm-up, batching of short calls, median of repetitions, thread pools.

use std::time::{Duration, Instant};

use anyhow::Result;

/// How a micro-benchmark is timed.
///
/// A measurement first runs the closure `warmup` times (the first run also estimates its
/// cost), then takes `reps` samples. Calls shorter than `min_sample` are batched so that one
/// sample lasts at least `min_sample`; the time of a sample is divided by its batch size.
/// Calls longer than `long_call` are timed only `long_reps` times. The result is the median
/// time per call.
#[derive(Debug, Clone, Copy)]
pub struct Timer {
    /// Untimed calls before sampling (at least one: it sizes the batches).
    pub warmup: usize,
    /// Timed samples; their median is reported.
    pub reps: usize,
    /// Shortest duration of one sample.
    pub min_sample: Duration,
    /// Calls at least this long are sampled only `long_reps` times.
    pub long_call: Duration,
    /// Samples of long calls.
    pub long_reps: usize,
}

impl Timer {
    /// Few, short samples (for `--quick`).
    pub fn quick(reps: usize) -> Self {
        Self {
            warmup: 1,
            reps,
            min_sample: Duration::from_millis(10),
            long_call: Duration::from_millis(500),
            long_reps: 1,
        }
    }

    /// The default policy.
    pub fn thorough(reps: usize) -> Self {
        Self {
            warmup: 2,
            reps,
            min_sample: Duration::from_millis(50),
            long_call: Duration::from_secs(2),
            long_reps: 3.min(reps),
        }
    }

    /// Median wall time of one call of `f`.
    pub fn median<F: FnMut()>(&self, f: F) -> Duration {
        self.measure(f).median
    }

    /// Median and fastest sample of the time of one call of `f`.
    pub fn measure<F: FnMut()>(&self, mut f: F) -> Timing {
        let first = time_once(&mut f);
        for _ in 1..self.warmup {
            f();
        }
        let reps = if first >= self.long_call {
            self.long_reps
        } else {
            self.reps
        };
        let batch = batch_size(first, self.min_sample);
        let mut samples: Vec<Duration> = (0..reps.max(1))
            .map(|_| {
                let start = Instant::now();
                for _ in 0..batch {
                    f();
                }
                start.elapsed() / batch
            })
            .collect();
        Timing {
            median: median(&mut samples),
            min: samples[0],
        }
    }
}

/// What [`Timer::measure`] found: the median sample, and the fastest one (on a machine
/// shared with other work, the fastest sample is the better guess of the uncontended cost).
#[derive(Debug, Clone, Copy)]
pub struct Timing {
    /// Median time per call.
    pub median: Duration,
    /// Fastest sample's time per call.
    pub min: Duration,
}

/// Calls per sample so that a sample lasts at least `min_sample`.
fn batch_size(one_call: Duration, min_sample: Duration) -> u32 {
    let nanos = one_call.as_nanos().max(1);
    let batch = min_sample.as_nanos().div_ceil(nanos);
    u32::try_from(batch.clamp(1, 1_000_000)).unwrap_or(1_000_000)
}

/// Wall time of one call.
pub fn time_once<F: FnMut()>(f: &mut F) -> Duration {
    let start = Instant::now();
    f();
    start.elapsed()
}

/// Median of durations (mean of the two middle ones for an even count); sorts `samples`.
pub fn median(samples: &mut [Duration]) -> Duration {
    assert!(!samples.is_empty(), "median of no samples");
    samples.sort_unstable();
    let n = samples.len();
    if n % 2 == 1 {
        samples[n / 2]
    } else {
        (samples[n / 2 - 1] + samples[n / 2]) / 2
    }
}

/// Median of numbers (mean of the two middle ones for an even count); `None` for an empty
/// slice.
pub fn median_f64(values: &[f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

/// Median of integers (mean of the two middle ones for an even count); `None` for an empty
/// slice.
pub fn median_usize(values: &[usize]) -> Option<f64> {
    median_f64(&values.iter().map(|&v| v as f64).collect::<Vec<_>>())
}

/// Runs `f` inside a fresh rayon pool of `threads` threads.
pub fn with_threads<T: Send, F: FnOnce() -> T + Send>(threads: usize, f: F) -> Result<T> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    Ok(pool.install(f))
}

#[cfg(test)]
mod tests {
    #[test]
    fn medians_of_odd_even_and_empty_lists() {
        assert_eq!(super::median_f64(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(super::median_f64(&[4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(super::median_f64(&[]), None);
        assert_eq!(super::median_usize(&[5, 1, 4, 2]), Some(3.0));
    }
}
