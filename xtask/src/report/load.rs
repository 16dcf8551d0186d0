//! Reading the inputs: results directories (manifests and sample files, merged and
//! deduplicated) and the paper's reference values.
//!
//! Contract: every `DIR/campaign.json` must exist; sample files that are not valid records of
//! that campaign are skipped with a warning (unless `quiet`) and counted; the same sample
//! (campaign hash, D, L, index) found twice counts once and must be identical, or loading
//! fails.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};

use super::{REFERENCE, ReportArgs};
use campaign::store::{self, Manifest, SampleRecord};
use lattice::Geometry;
use scaling::{Reference, SourceRow};

/// Sample key for deduplication: (campaign hash, D bits, L, index).
type Key = (String, u64, usize, usize);

/// Everything read from the results directories.
pub struct Loaded {
    /// The distinct manifests (campaigns with different disorders can share a hash: the hash
    /// covers the physics, not the plan).
    pub manifests: Vec<Manifest>,
    /// Distinct samples.
    pub records: BTreeMap<Key, SampleRecord>,
    /// One row per directory.
    pub sources: Vec<SourceRow>,
    /// Sample files found more than once.
    pub duplicates: usize,
}

/// Two manifests of the same campaign (shards, or one directory given twice), wherever its
/// file was given from.
fn same_campaign(a: &Manifest, b: &Manifest) -> bool {
    a.hash == b.hash
        && a.name == b.name
        && a.disorders == b.disorders
        && a.sizes == b.sizes
        && a.fit == b.fit
}

pub fn load(dirs: &[PathBuf], quiet: bool) -> Result<Loaded> {
    load_body(dirs, quiet, Geometry::Cube)
}

/// [`load`] of campaigns on the body `body` only: the cube's report recomputes every width
/// over the whole L × L map, which is no measurement on a cylinder (docs/model.md "Torsion of
/// a cylinder"), so each command refuses the other body's campaigns by name.
pub fn load_body(dirs: &[PathBuf], quiet: bool, body: Geometry) -> Result<Loaded> {
    let mut loaded = Loaded {
        manifests: Vec::new(),
        records: BTreeMap::new(),
        sources: Vec::new(),
        duplicates: 0,
    };
    for dir in dirs {
        let results = store::read_results(dir)?;
        let manifest = results.manifest;
        let geometry = manifest.compat.geometry;
        if geometry != body {
            let command = match geometry {
                Geometry::Cube => "`cargo xtask report` or `cargo xtask variants`",
                Geometry::Cylinder => "`cargo xtask torsion`",
            };
            bail!(
                "{}: campaign `{}` runs on the {geometry}, this command reads {body} campaigns; \
                 report it with {command}",
                dir.display(),
                manifest.name
            );
        }
        let (mut files, mut invalid, mut recovered) = (0, 0, 0);
        for skipped in &results.skipped {
            invalid += 1;
            if !quiet {
                eprintln!("skipping {}: {}", skipped.path.display(), skipped.reason);
            }
        }
        for record in results.records {
            let path = store::sample_path(dir, &record.sample());
            files += 1;
            recovered += usize::from(record.provenance.solver_recoveries > 0);
            let key = (
                record.campaign_hash.clone(),
                record.d.to_bits(),
                record.l,
                record.index,
            );
            match loaded.records.get(&key) {
                Some(old) if old.summary == record.summary => loaded.duplicates += 1,
                Some(_) => bail!(
                    "{} differs from another copy of the same sample (campaign {}, D = {}, L = {}, index {}): \
                     results are not reproducible or were edited",
                    path.display(),
                    record.campaign,
                    record.d,
                    record.l,
                    record.index
                ),
                None => {
                    loaded.records.insert(key, record);
                }
            }
        }
        loaded.sources.push(SourceRow {
            dir: dir.display().to_string(),
            campaign: manifest.name.clone(),
            hash: manifest.hash.clone(),
            files,
            invalid,
            recovered,
        });
        if !loaded.manifests.iter().any(|m| same_campaign(m, &manifest)) {
            loaded.manifests.push(manifest);
        }
    }
    Ok(loaded)
}

pub fn reference(args: &ReportArgs) -> Result<Reference> {
    let text = match &args.reference {
        Some(p) => {
            std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?
        }
        None => REFERENCE.to_string(),
    };
    serde_json::from_str(&text).context("invalid reference file")
}
