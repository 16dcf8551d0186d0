//! `cargo xtask bench` (to be written).

#[derive(Debug, clap::Args)]
pub struct BenchArgs {}

pub fn run(_: BenchArgs) -> anyhow::Result<()> {
    anyhow::bail!("not yet written")
}
