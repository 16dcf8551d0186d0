//! `xtask slurm`: the generated scripts.

use super::common::*;

#[test]
fn slurm_scripts_hold_the_array_and_the_dependency() {
    let dir = tmp("slurm");
    let file = workspace().join("data/campaigns/smoke.toml");
    let script = dir.join("smoke.sbatch");
    let results = dir.join("results");
    let o = xtask()
        .arg("slurm")
        .arg(&file)
        .args([
            "--shards",
            "4",
            "--cpus-per-task",
            "6",
            "--time",
            "02:00:00",
            "--partition",
            "normal",
        ])
        .arg("--out")
        .arg(&script)
        .arg("--results")
        .arg(&results)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let array = std::fs::read_to_string(&script).unwrap();
    let report = std::fs::read_to_string(dir.join("smoke.report.sbatch")).unwrap();
    let submit = std::fs::read_to_string(dir.join("smoke.submit.sh")).unwrap();
    for needle in [
        "#!/bin/bash",
        "#SBATCH --array=0-3\n",
        "#SBATCH --cpus-per-task=6\n",
        "#SBATCH --time=02:00:00\n",
        "#SBATCH --job-name=bf-smoke\n",
        "#SBATCH --partition=normal\n",
        "#SBATCH --output=",
        "%A_%a.out",
        "--shard \"${SLURM_ARRAY_TASK_ID}/4\"",
        "--threads \"${SLURM_CPUS_PER_TASK:-6}\"",
        " campaign ",
    ] {
        assert!(
            array.contains(needle),
            "`{needle}` not in the array script:\n{array}"
        );
    }
    assert!(
        array.contains(&format!("--out {}", results.display())),
        "{array}"
    );
    assert!(array.contains(&file.display().to_string()));
    assert!(
        report.contains(&format!(
            " report {} --out {}",
            results.display(),
            results.join("report").display()
        )),
        "{report}"
    );
    assert!(report.contains("#SBATCH --job-name=bf-smoke-report"));
    for needle in [
        "sbatch --parsable",
        "--dependency=afterok:${array}",
        "smoke.report.sbatch",
        "mkdir -p",
    ] {
        assert!(
            submit.contains(needle),
            "`{needle}` not in the submit script:\n{submit}"
        );
    }
    for s in ["smoke.sbatch", "smoke.report.sbatch", "smoke.submit.sh"] {
        let ok = std::process::Command::new("bash")
            .arg("-n")
            .arg(dir.join(s))
            .status()
            .unwrap()
            .success();
        assert!(ok, "{s} is not valid bash");
    }
}
