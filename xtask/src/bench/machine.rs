//! The report header (machine, date, commit, command) and section 1: memory bandwidth.

use std::hint::black_box;
use std::process::Command;
use std::time::{SystemTime, UNIX_EPOCH};

use anyhow::Result;
use rayon::prelude::*;

use super::Config;
use super::table::{Align, Table, heading, num};
use super::timing::{Timer, with_threads};

/// Bytes in a MiB.
const MIB: usize = 1 << 20;
/// The smallest triad array: 64 MiB, so the three arrays are far larger than private caches.
const MIN_ARRAY_BYTES: usize = 64 * MIB;

/// What the report says about the machine.
#[derive(Debug, Clone)]
pub struct MachineInfo {
    /// `model name` of /proc/cpuinfo.
    pub cpu_model: String,
    /// Logical CPUs listed in /proc/cpuinfo.
    pub logical_cpus: usize,
    /// Threads this process may use.
    pub usable_threads: usize,
    /// Last-level cache in bytes (`cache size` of /proc/cpuinfo), if given.
    pub cache_bytes: Option<usize>,
}

impl MachineInfo {
    /// Reads /proc/cpuinfo (fields stay "unknown" where it cannot be read).
    pub fn probe() -> Self {
        let text = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
        let field = |name: &str| {
            text.lines()
                .find(|l| l.split(':').next().is_some_and(|k| k.trim() == name))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        };
        let cache_bytes = field("cache size").and_then(|v| {
            let kb: usize = v.split_whitespace().next()?.parse().ok()?;
            Some(kb * 1024)
        });
        let logical = text
            .lines()
            .filter(|l| l.split(':').next().is_some_and(|k| k.trim() == "processor"))
            .count();
        Self {
            cpu_model: field("model name").unwrap_or_else(|| "unknown".into()),
            logical_cpus: logical,
            usable_threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            cache_bytes,
        }
    }
}

/// The report's title and header lines.
pub fn header(config: &Config) -> Result<String> {
    let m = MachineInfo::probe();
    let commit = git_commit().unwrap_or_else(|| "unknown".into());
    let command = format!(
        "cargo xtask {}",
        std::env::args()
            .skip(1)
            .map(|a| shell_quote(&a))
            .collect::<Vec<_>>()
            .join(" ")
    );
    let cache = m
        .cache_bytes
        .map_or("unknown".into(), |b| format!("{} MiB", b / MIB));
    let rustc = tool_output("rustc", &["--version"]).unwrap_or_else(|| "unknown".into());
    Ok(format!(
        "# beamfrac benchmarks\n\n\
         - CPU: {} ({} logical CPUs in /proc/cpuinfo, {} usable threads; last-level cache {cache})\n\
         - Date: {}\n\
         - Commit: {commit}\n\
         - Command: `{command}`\n\
         - Build: release profile, `{rustc}`, vector instructions: {} (`.cargo/config.toml`)\n\
         - Mode: {}\n\
         - Load average at the start (1, 5, 15 min): {} (well above 0: other \
           processes were using the cores, and timings are noisier)\n\n\
         Every figure below was measured in this run; ratios compare figures of this run. \
         Times are medians of repeated measurements after warm-up unless said otherwise. \
         \"all threads\" means a rayon pool of {} threads.\n",
        m.cpu_model,
        m.logical_cpus,
        m.usable_threads,
        utc_now(),
        vector_instructions(),
        mode(config),
        load_average(),
        config.threads,
    ))
}

/// The widest vector instruction set this binary was compiled for.
fn vector_instructions() -> &'static str {
    if cfg!(target_feature = "avx512f") {
        "AVX-512"
    } else if cfg!(all(target_feature = "avx2", target_feature = "fma")) {
        "AVX2 + FMA (x86-64-v3)"
    } else if cfg!(target_feature = "avx2") {
        "AVX2"
    } else if cfg!(target_feature = "sse2") {
        "SSE2 (x86-64 baseline)"
    } else {
        "the target's baseline"
    }
}

/// The run's mode: quick or default, repetitions, budget.
fn mode(config: &Config) -> String {
    format!(
        "{}; {} timed repetitions per micro-benchmark; per-sample budget {}",
        if config.quick {
            "quick (small sizes, few repetitions)"
        } else {
            "default"
        },
        config.timer.reps,
        config
            .budget
            .map_or("none".into(), |b| format!("{} s", b.as_secs_f64())),
    )
}

/// The first three fields of /proc/loadavg.
pub fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(", "))
        .unwrap_or_else(|| "unknown".into())
}

/// `git rev-parse --short HEAD`, with `-dirty` when the work tree has changes.
fn git_commit() -> Option<String> {
    let root = super::workspace_root();
    let root = root.to_str()?;
    let hash = tool_output("git", &["-C", root, "rev-parse", "--short", "HEAD"])?;
    let dirty = tool_output(
        "git",
        &["-C", root, "status", "--porcelain", "--untracked-files=no"],
    )
    .is_some_and(|s| !s.is_empty());
    Some(if dirty {
        format!("{hash} (work tree has uncommitted changes)")
    } else {
        hash
    })
}

/// Trimmed standard output of a successful command.
fn tool_output(program: &str, args: &[&str]) -> Option<String> {
    let out = Command::new(program).args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn shell_quote(arg: &str) -> String {
    if arg
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || "-_=.,/:".contains(c))
    {
        arg.to_string()
    } else {
        format!("'{}'", arg.replace('\'', r"'\''"))
    }
}

/// The current time as `YYYY-MM-DD hh:mm:ss UTC`.
pub fn utc_now() -> String {
    let secs = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (y, mo, d) = civil_from_days((secs / 86_400) as i64);
    let s = secs % 86_400;
    format!(
        "{y:04}-{mo:02}-{d:02} {:02}:{:02}:{:02} UTC",
        s / 3600,
        s % 3600 / 60,
        s % 60
    )
}

/// Proleptic Gregorian date of a day count since 1970-01-01 (H. Hinnant's algorithm).
fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

/// Section 1: triad bandwidth `a[i] = b[i] + s·c[i]`.
pub fn section(config: &Config) -> Result<String> {
    let m = MachineInfo::probe();
    let mut sizes = vec![MIN_ARRAY_BYTES];
    // The last-level cache reported by a VM may be the host's and far above 64 MiB: then
    // also measure arrays as large as the whole cache each, so the three surely miss it.
    if let Some(cache) = m.cache_bytes.filter(|&c| c > MIN_ARRAY_BYTES) {
        sizes.push(cache.next_multiple_of(MIB));
    }
    let mut table = Table::new(&[
        ("arrays", Align::Left),
        ("threads", Align::Right),
        ("time per triad (ms)", Align::Right),
        ("bandwidth (GB/s)", Align::Right),
    ]);
    for &bytes in &sizes {
        let len = bytes / size_of::<f64>();
        let (mut a, b, c) = (vec![0.0_f64; len], vec![1.0_f64; len], vec![2.0_f64; len]);
        for threads in config.thread_counts() {
            let t = with_threads(threads, || {
                triad_time(&config.timer, &mut a, &b, &c, threads)
            })?;
            let moved = 3.0 * bytes as f64;
            table.push(vec![
                format!("3 × {} MiB", bytes / MIB),
                threads.to_string(),
                num(t * 1e3),
                num(moved / t / 1e9),
            ]);
        }
        black_box(&a);
    }
    Ok(format!(
        "{}STREAM-like triad `a[i] = b[i] + s·c[i]` on three `f64` arrays; bandwidth counts \
         3 × array bytes per triad (two reads, one write; the write-allocate read of `a` is \
         not counted, as in STREAM). Last-level cache reported: {}.\n\n{}",
        heading("1. Machine: memory bandwidth"),
        m.cache_bytes
            .map_or("unknown".into(), |b| format!("{} MiB", b / MIB)),
        table.markdown()
    ))
}

/// Median seconds of one triad over the whole arrays, split among `threads` tasks.
fn triad_time(timer: &Timer, a: &mut [f64], b: &[f64], c: &[f64], threads: usize) -> f64 {
    let s = black_box(3.0);
    let chunk = a.len().div_ceil(threads * 8).max(4096);
    timer
        .median(|| {
            if threads == 1 {
                triad(a, b, c, s);
            } else {
                a.par_chunks_mut(chunk)
                    .zip(b.par_chunks(chunk))
                    .zip(c.par_chunks(chunk))
                    .for_each(|((a, b), c)| triad(a, b, c, s));
            }
            black_box(&mut *a);
        })
        .as_secs_f64()
}

#[inline(never)]
fn triad(a: &mut [f64], b: &[f64], c: &[f64], s: f64) {
    for ((ai, &bi), &ci) in a.iter_mut().zip(b).zip(c) {
        *ai = bi + s * ci;
    }
}

#[cfg(test)]
mod tests {
    use super::civil_from_days;

    #[test]
    fn dates() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(11_016), (2000, 2, 29));
        assert_eq!(civil_from_days(20_000), (2024, 10, 4));
    }
}
