//! `cargo xtask variants RESULTS_DIR... --out DIR`: model variants side by side (issue #23):
//! ζ of each failure criterion, sides and notch per disorder over one common window, its
//! difference from the paper's model, and W(L) of every variant in one figure per disorder.
//!
//! - A *model* is what a campaign's hash records beyond its tolerances: the criterion, the
//!   sides and the notch ([`model_label`]). The directories are grouped by model; each group is
//!   analysed exactly as `cargo xtask report` does (W recomputed from the stored heights, one
//!   campaign hash per disorder) and the reports compared by [`scaling::compare`] (the window
//!   rule, Δζ and ζ_loc are described there).
//! - Writes `variants.md`, `variants.json` and `W_L_variants_D{D}.svg`/`.png` into `--out`.
//!
//! ```text
//! cargo xtask variants data/results/d1 data/results/d2 data/results/d4 data/results/d-4 \
//!     data/results/principal data/results/mises --out data/results/variants
//! ```

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use scaling::{ModelReport, Reference, Settings};

use super::REFERENCE;
use super::inputs::analyse;
use super::load::load;
use super::write_figure;
use campaign::Compat;
use campaign::store;

#[derive(Debug, clap::Args)]
pub struct VariantsArgs {
    /// Campaign results directories (each with a campaign.json), of any models.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Bootstrap resamples per size (of the per-model reports).
    #[arg(long, default_value_t = scaling::DEFAULT_RESAMPLES)]
    pub resamples: usize,
    /// Print nothing but errors.
    #[arg(long)]
    pub quiet: bool,
}

/// The model a campaign simulates, in words: the criterion's `--criterion` name, then
/// periodic sides and the notch when there are.
fn model_label(compat: &Compat) -> Result<String> {
    let mut label = compat.criterion_kind()?.flag().to_string();
    if compat.sides.is_periodic() {
        label.push_str(", periodic");
    }
    if compat.notch > 0 {
        write!(label, ", notch {}", compat.notch).ok();
    }
    Ok(label)
}

/// Whether `compat` is the paper's model (criterion `hhr`, open sides, no notch).
fn is_paper_model(compat: &Compat) -> bool {
    compat.criterion == fracture::CriterionKind::default().name()
        && compat.notch == 0
        && !compat.sides.is_periodic()
}

pub fn run(args: VariantsArgs) -> Result<()> {
    let reference: Reference = serde_json::from_str(REFERENCE).context("reference values")?;
    let settings = Settings {
        resamples: args.resamples,
        ..Settings::default()
    };
    // Group the directories by model, in the order given (the paper's model first).
    let mut groups: Vec<(String, bool, Vec<PathBuf>)> = Vec::new();
    for dir in &args.dirs {
        let manifest = store::Manifest::read(dir)?
            .with_context(|| format!("{} has no {}", dir.display(), store::MANIFEST_FILE))?;
        let label = model_label(&manifest.compat).with_context(|| format!("{}", dir.display()))?;
        match groups.iter_mut().find(|(l, _, _)| *l == label) {
            Some((_, _, dirs)) => dirs.push(dir.clone()),
            None => groups.push((label, is_paper_model(&manifest.compat), vec![dir.clone()])),
        }
    }
    groups.sort_by_key(|(_, paper, _)| !paper);
    if groups.len() < 2 {
        bail!("all the directories hold one model: nothing to compare (use `cargo xtask report`)");
    }
    let mut models = Vec::new();
    for (label, paper, dirs) in groups {
        let loaded = load(&dirs, args.quiet)?;
        let report =
            analyse(&loaded, &reference, &settings).with_context(|| format!("model {label}"))?;
        models.push(ModelReport {
            label,
            paper_model: paper,
            report,
        });
    }
    let (comparison, series) = scaling::compare(&models);

    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    for s in &series {
        let reports: Vec<_> = s.reports.iter().collect();
        let figure = render::figures::series_figure(
            &reports,
            &s.names,
            &format!("D = {}: W(L) per model variant", s.disorder),
        )?;
        write_figure(&args.out, &format!("W_L_variants_D{}", s.disorder), &figure)?;
    }
    store::write_atomic(
        &args.out.join("variants.json"),
        serde_json::to_string_pretty(&comparison)?.as_bytes(),
    )?;
    store::write_atomic(
        &args.out.join("variants.md"),
        scaling::variants_markdown(&comparison.rows).as_bytes(),
    )?;
    if !args.quiet {
        print!("{}", scaling::variants_table(&comparison.rows));
        println!("comparison in {}", args.out.display());
    }
    Ok(())
}
