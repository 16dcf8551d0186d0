//! `cargo xtask report` (to be written).

#[derive(Debug, clap::Args)]
pub struct ReportArgs {}

pub fn run(_: ReportArgs) -> anyhow::Result<()> {
    anyhow::bail!("not yet written")
}
