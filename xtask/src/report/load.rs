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
use campaign::store::{self, Manifest, SAMPLE_FORMAT, SampleRecord};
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
    let mut loaded = Loaded {
        manifests: Vec::new(),
        records: BTreeMap::new(),
        sources: Vec::new(),
        duplicates: 0,
    };
    for dir in dirs {
        let manifest = Manifest::read(dir)?.with_context(|| {
            format!(
                "{} has no {}: not a campaign results directory",
                dir.display(),
                store::MANIFEST_FILE
            )
        })?;
        let (mut files, mut invalid, mut recovered) = (0, 0, 0);
        for path in store::result_files(dir)? {
            let parsed = std::fs::read(&path)
                .map_err(anyhow::Error::from)
                .and_then(|t| Ok(serde_json::from_slice::<SampleRecord>(&t)?));
            let record = match parsed {
                Ok(r) if r.format == SAMPLE_FORMAT && r.campaign_hash == manifest.hash => r,
                Ok(r) => {
                    invalid += 1;
                    if !quiet {
                        eprintln!(
                            "skipping {}: not a result of this campaign (hash {})",
                            path.display(),
                            r.campaign_hash
                        );
                    }
                    continue;
                }
                Err(e) => {
                    invalid += 1;
                    if !quiet {
                        eprintln!("skipping {}: {e:#}", path.display());
                    }
                    continue;
                }
            };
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
