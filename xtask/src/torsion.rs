//! `cargo xtask torsion RESULTS_DIR... --out DIR`: the crack morphology of torsion campaigns
//! (issue #36; docs/model.md "Torsion of a cylinder" and "Crack morphology") side by side.
//!
//! - Reads cylinder campaigns only (a cube campaign is refused by name, as `report` refuses
//!   cylinders), merged and deduplicated as `cargo xtask report` does. Each sample's widths
//!   over the chords are recomputed from its stored heights and checked against the stored W
//!   as `report` does ([`crate::report::inputs::checked_surface`]), and its morphology is
//!   recomputed from the heights ([`fracture::surface_morphology`]) and checked against the
//!   recorded one.
//! - Groups the samples by (D, L, model), the model being the campaign's criterion, and hands
//!   their measures to [`scaling::morphology_group`]: means with standard errors, and the
//!   separations of the models in combined standard errors ([`scaling::morphology_markdown`]).
//! - Writes `torsion.md` and `torsion.json` (the groups) into `--out`.
//!
//! ```text
//! cargo xtask torsion data/results/torsion-hhr data/results/torsion-principal \
//!     data/results/torsion-mises --out data/results/torsion
//! ```

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use lattice::Geometry;
use scaling::{MorphologyGroup, MorphologySample, morphology_group, morphology_markdown};

use crate::report::inputs::checked_surface;
use crate::report::load::load_body;
use campaign::store::{self, SampleRecord};

#[derive(Debug, clap::Args)]
pub struct TorsionArgs {
    /// Results directories of cylinder campaigns (each with a campaign.json).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Print nothing but errors.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(args: TorsionArgs) -> Result<()> {
    let loaded = load_body(&args.dirs, args.quiet, Geometry::Cylinder)?;
    // the models in the order of the directories given
    let mut models: Vec<String> = Vec::new();
    let mut hashes: Vec<&str> = Vec::new();
    for m in &loaded.manifests {
        let model = m.compat.criterion_kind()?.flag().to_string();
        match models.iter().position(|x| *x == model) {
            None => {
                models.push(model);
                hashes.push(&m.hash);
            }
            // one model is one physics: two campaigns of one criterion must share their hash
            Some(i) if hashes[i] != m.hash => bail!(
                "two campaigns of criterion `{model}` with different physics (hashes {} and {}): \
                 report them separately",
                &hashes[i][..12],
                &m.hash[..12]
            ),
            Some(_) => {}
        }
    }
    // (D, L, model index) → samples, sorted below by D as numbers, then L, then model
    let mut by_group: Vec<((f64, usize, usize), Vec<MorphologySample>)> = Vec::new();
    for record in loaded.records.values() {
        let manifest = loaded
            .manifests
            .iter()
            .find(|m| m.hash == record.campaign_hash)
            .context("a sample without its campaign's manifest")?;
        let model = manifest.compat.criterion_kind()?.flag();
        let m = models
            .iter()
            .position(|x| x == model)
            .expect("every manifest's model is listed");
        let key = (record.d, record.l, m);
        let sample = sample(record)?;
        match by_group.iter_mut().find(|(k, _)| *k == key) {
            Some((_, samples)) => samples.push(sample),
            None => by_group.push((key, vec![sample])),
        }
    }
    if by_group.is_empty() {
        bail!("no finished sample in {}", list(&args.dirs));
    }
    by_group.sort_by(|((da, la, ma), _), ((db, lb, mb), _)| {
        da.total_cmp(db).then(la.cmp(lb)).then(ma.cmp(mb))
    });
    let groups: Vec<MorphologyGroup> = by_group
        .iter()
        .map(|&((d, l, m), ref samples)| morphology_group(&models[m], d, l, samples))
        .collect();
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let mut md = String::from(
        "# Torsion of a cylinder: crack morphology per criterion\n\n\
         Written by `cargo xtask torsion` from the campaigns in ",
    );
    md.push_str(&list(&args.dirs));
    md.push_str(
        ". The measures are those of docs/model.md \"Crack morphology\": θ the mean inclination \
         of the local mean surface to the axis, ψ the mean signed helix angle (+45° for the \
         principal-stress helicoid of the positive twist, 0 without a helical sense), w_⊥ the \
         roughness about the local mean surface, h̄/(L − 1) the crack's mean height over the rod's \
         height (0 at the clamped bottom, 1 at the turned top), and the fraction of breaks whose largest \
         share of the failure index is each channel's. Each entry is the mean over the samples \
         ± its standard error (sample standard deviation / √n). The torque and the twist are \
         in the lattice's units (beam constants of docs/model.md), the twist in radians.\n\n",
    );
    md.push_str(&morphology_markdown(&groups));
    store::write_atomic(&args.out.join("torsion.md"), md.as_bytes())?;
    let json = serde_json::to_string_pretty(&groups)? + "\n";
    store::write_atomic(&args.out.join("torsion.json"), json.as_bytes())?;
    if !args.quiet {
        print!("{md}");
        eprintln!("wrote {}/torsion.md and torsion.json", args.out.display());
    }
    Ok(())
}

/// One record's measures, its widths and morphology checked against its heights.
fn sample(r: &SampleRecord) -> Result<MorphologySample> {
    let what = || r.sample().to_string();
    let s = &r.summary;
    let (heights, lattice, _) = checked_surface(r)?;
    let m = s.morphology.with_context(|| {
        format!(
            "{}: no morphology recorded (a sample written before issue #36)",
            what()
        )
    })?;
    let again = fracture::surface_morphology(&lattice, &heights);
    if again != m.surface {
        bail!(
            "{}: the recorded morphology differs from its height map's",
            what()
        );
    }
    Ok(MorphologySample {
        inclination_deg: m.surface.inclination_deg,
        helix_angle_deg: m.surface.helix_angle_deg,
        w_normal: m.surface.w_normal,
        height_fraction: fracture::mean_crack_height(&lattice, &heights) / (r.l - 1) as f64,
        broken_by: [
            m.broken_by.axial,
            m.broken_by.bending,
            m.broken_by.shear_torsion,
        ],
        peak_force: s.peak_force,
        lambda_at_peak: s.lambda_at_peak,
        w: s.w,
        broken: s.broken,
    })
}

fn list(dirs: &[PathBuf]) -> String {
    dirs.iter()
        .map(|d| format!("`{}`", d.display()))
        .collect::<Vec<_>>()
        .join(", ")
}
