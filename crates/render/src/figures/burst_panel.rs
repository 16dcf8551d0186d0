//! The burst-size distributions of one disorder: P(s) per size on log-log axes, under
//! displacement control (left) and force control (right), from the logarithmic bins of
//! [`scaling::BurstDistribution`] (each bin at its geometric centre).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::dh_panel::panel;
use super::{Result, fail};
use scaling::BurstDistribution;
use scaling::DisorderReport;

/// (label, points) of the sizes that have bursts.
fn curves(
    d: &DisorderReport,
    pick: impl Fn(&scaling::SizeFracture) -> &BurstDistribution,
) -> Vec<(String, Vec<(f64, f64)>)> {
    d.fracture
        .iter()
        .filter(|s| pick(s).bursts > 0)
        .map(|s| {
            let points = pick(s)
                .bins
                .iter()
                .filter(|b| b.count > 0)
                .map(|b| (((b.s_min * b.s_max) as f64).sqrt(), b.density))
                .collect();
            (format!("L = {}", s.l), points)
        })
        .collect()
}

/// Both panels of disorder `d` on `root` (nothing drawn without bursts).
pub fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &DisorderReport) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let title = format!("D = {}", d.disorder);
    root.fill(&WHITE).map_err(fail(&title))?;
    let (left, right) = root.split_horizontally(root.dim_in_pixel().0 / 2);
    panel(
        &left,
        &format!("{title}: bursts, displacement control"),
        "burst size s",
        "P(s)",
        &curves(d, |s| &s.bursts_displacement),
        SeriesLabelPosition::UpperRight,
    )?;
    panel(
        &right,
        &format!("{title}: bursts, force control"),
        "burst size s",
        "P(s)",
        &curves(d, |s| &s.bursts_force),
        SeriesLabelPosition::UpperRight,
    )
}
