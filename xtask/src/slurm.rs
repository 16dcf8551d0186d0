//! `cargo xtask slurm` (to be written).

#[derive(Debug, clap::Args)]
pub struct SlurmArgs {}

pub fn run(_: SlurmArgs) -> anyhow::Result<()> {
    anyhow::bail!("not yet written")
}
