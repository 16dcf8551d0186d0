//! Section 9: whole samples of this build against a baseline `beamfrac` binary, alternated.
//!
//! The speed figures of `docs/benchmarks.md` are ratios against a baseline commit measured in
//! one run, because the development machines are noisy. This section does what the perf work
//! did by hand: for every run size it runs `beamfrac run -L L -D 4 -s 1 --threads 1 -q` with
//! the baseline binary and with this workspace's release build one after the other, `pairs`
//! times, swapping the order every pair, and takes each run's user + system CPU time from the
//! children's times of `/proc/self/stat` (clock ticks, 10 ms). It reports each pair's ratio
//! (baseline over this build: above 1 means this build is faster), their median, and whether
//! the two binaries wrote byte-identical `events.jsonl` files (the same breaks, the same λ_c
//! bits).
//!
//! Build the baseline beside the workspace, e.g.
//! ```text
//! git worktree add --detach /tmp/base 0f57212
//! cargo build --release --bin beamfrac --manifest-path /tmp/base/Cargo.toml
//! cargo xtask bench --sections 9 --baseline /tmp/base/target/release/beamfrac --run-sizes 12,16
//! ```

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};

use super::Config;
use super::table::{Align, Table, heading};
use super::timing::median_f64;

/// Runs the comparison (section 9).
pub fn section(config: &Config, baseline: &Path, pairs: usize) -> Result<String> {
    let candidate = build_candidate()?;
    let scratch =
        std::env::temp_dir().join(format!("beamfrac-bench-baseline-{}", std::process::id()));
    let mut table = Table::new(&[
        ("L", Align::Right),
        ("breaks", Align::Right),
        ("baseline CPU (s)", Align::Left),
        ("this build CPU (s)", Align::Left),
        ("pair ratios", Align::Left),
        ("median ratio", Align::Right),
        ("events identical", Align::Left),
    ]);
    for &l in &config.sample_sizes {
        let mut base_times = Vec::new();
        let mut cand_times = Vec::new();
        let mut identical = true;
        let mut breaks = 0;
        for pair in 0..pairs {
            let order: [(&Path, bool); 2] = if pair % 2 == 0 {
                [(baseline, true), (&candidate, false)]
            } else {
                [(&candidate, false), (baseline, true)]
            };
            for (bin, is_base) in order {
                let out = scratch.join(if is_base { "base" } else { "this" });
                let t = timed_run(bin, l, &out)?;
                if is_base {
                    base_times.push(t);
                } else {
                    cand_times.push(t);
                }
            }
            let a = std::fs::read(scratch.join("base/events.jsonl"))?;
            let b = std::fs::read(scratch.join("this/events.jsonl"))?;
            identical &= a == b;
            breaks = b.iter().filter(|&&c| c == b'\n').count();
            eprintln!(
                "[bench] baseline L = {l}, pair {}: {:.2} / {:.2} s",
                pair + 1,
                base_times[pair],
                cand_times[pair]
            );
        }
        let ratios: Vec<f64> = base_times
            .iter()
            .zip(&cand_times)
            .map(|(b, c)| b / c)
            .collect();
        let list = |v: &[f64], digits: usize| {
            v.iter()
                .map(|x| format!("{x:.digits$}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        table.push(vec![
            l.to_string(),
            breaks.to_string(),
            list(&base_times, 2),
            list(&cand_times, 2),
            list(&ratios, 3),
            format!("{:.3}×", median_f64(&ratios).expect("at least one pair")),
            if identical { "yes" } else { "**no**" }.to_string(),
        ]);
    }
    std::fs::remove_dir_all(&scratch).ok();
    Ok(format!(
        "{}`beamfrac run -L L -D 4 -s 1 --threads 1 -q`, the baseline `{}` and this build `{}` \
         alternated, {pairs} pairs per size (the order swapped every pair); CPU = user + system \
         time of the run. Ratio = baseline CPU / this build's (above 1: this build is faster).\n\n{}",
        heading("9. Whole samples against a baseline binary"),
        baseline.display(),
        candidate.display(),
        table.markdown()
    ))
}

/// Builds this workspace's release `beamfrac` and returns its path.
fn build_candidate() -> Result<PathBuf> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let root = super::workspace_root();
    let status = Command::new(cargo)
        .current_dir(&root)
        .args(["build", "--release", "--quiet", "--bin", "beamfrac"])
        .status()
        .context("cannot run cargo to build beamfrac")?;
    if !status.success() {
        bail!("cargo build --release --bin beamfrac failed");
    }
    Ok(root.join("target/release/beamfrac"))
}

/// Runs one sample with `bin` into `out` and returns its CPU seconds.
fn timed_run(bin: &Path, l: usize, out: &Path) -> Result<f64> {
    let before = children_cpu_seconds()?;
    let o = Command::new(bin)
        .args(["run", "-L", &l.to_string(), "-D", "4", "-s", "1"])
        .args(["--threads", "1", "-q", "--force", "-o"])
        .arg(out)
        .output()
        .with_context(|| format!("cannot run {}", bin.display()))?;
    if !o.status.success() {
        bail!(
            "{} run -L {l} failed: {}",
            bin.display(),
            String::from_utf8_lossy(&o.stderr).trim()
        );
    }
    Ok(children_cpu_seconds()? - before)
}

/// User + system CPU seconds of this process's waited-for children (`/proc/self/stat`
/// fields 16 and 17, in clock ticks of `USER_HZ` = 1/100 s, as Linux reports them).
fn children_cpu_seconds() -> Result<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat")
        .context("section 9 needs Linux: cannot read /proc/self/stat")?;
    // Fields after the command name, which is in parentheses and may hold spaces.
    let rest = stat
        .rsplit_once(')')
        .map(|(_, r)| r)
        .context("unexpected /proc/self/stat")?;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // `rest` starts at field 3 (state): cutime is field 16, cstime 17.
    let tick = |i: usize| -> Result<f64> {
        let v: f64 = fields
            .get(i - 3)
            .context("short /proc/self/stat")?
            .parse()
            .context("unexpected /proc/self/stat")?;
        Ok(v / 100.0)
    };
    Ok(tick(16)? + tick(17)?)
}

#[cfg(test)]
mod tests {
    #[test]
    fn children_cpu_time_grows_with_a_child_that_works() {
        let Ok(t0) = super::children_cpu_seconds() else {
            return; // not Linux
        };
        let status = std::process::Command::new("sh")
            .args(["-c", "i=0; while [ $i -lt 300000 ]; do i=$((i+1)); done"])
            .status()
            .unwrap();
        assert!(status.success());
        let t1 = super::children_cpu_seconds().unwrap();
        assert!(t1 > t0, "{t0} -> {t1}");
    }
}
