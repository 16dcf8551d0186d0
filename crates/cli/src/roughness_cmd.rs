//! `beamfrac roughness FILE`.

use anyhow::{Context, Result};
use roughness::{Roughness, parse_height_map};

use crate::args::RoughnessArgs;

pub fn roughness(args: RoughnessArgs) -> Result<()> {
    let text = std::fs::read_to_string(&args.file)
        .with_context(|| format!("cannot read {}", args.file.display()))?;
    let map = parse_height_map(&text).with_context(|| format!("in {}", args.file.display()))?;
    let r = Roughness::of(&map);
    if args.json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        println!(
            "{} × {} height map: W_x = {}, W_y = {}, W = {}",
            map.lx(),
            map.ly(),
            r.w_x,
            r.w_y,
            r.w
        );
    }
    Ok(())
}
