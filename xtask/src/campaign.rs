//! `cargo xtask campaign` (to be written).

#[derive(Debug, clap::Args)]
pub struct CampaignArgs {}

pub fn run(_: CampaignArgs) -> anyhow::Result<()> {
    anyhow::bail!("not yet written")
}
