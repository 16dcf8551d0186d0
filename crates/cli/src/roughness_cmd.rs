//! `beamfrac roughness FILE [--local] [--along x|y|both] [--sides open|periodic] [--json]`.
//!
//! Without `--local`: `W_x`, `W_y`, `W` of the map (SPEC "Crack surface and roughness"), as
//! before. With `--local`, the local measures of SPEC "Local roughness and fracture statistics"
//! (the `roughness` crate's `LocalEnsemble`) over the traces chosen by `--along`:
//! `x` = the X traces h(·, y) (CSV columns), `y` = the Y traces h(x, ·) (CSV lines, so a file
//! of measured profiles, one per line, is read with `--along y`), `both` = all.
//!
//! JSON with `--local`: beside `w_x`, `w_y`, `w` an object `local` with `along`, `sides`,
//! `traces`, `points` (length of the shortest trace), `dh`, `w_local`, `kurtosis` as
//! `{"l": [...], "value": [...]}`, `spectrum` as `{"k": [...], "value": [...]}` and `zeta`
//! with `dh`, `w_local`, `spectrum`, each `{"value", "error", "l_min", "l_max"}` (ℓ = 2π/k
//! for the spectrum; `error` is the jackknife error, `null` for a single trace).

use anyhow::{Context, Result};
use roughness::{
    Along, Boundary, FitWindow, HeightMap, LocalCurves, LocalEnsemble, LocalOptions, Measure,
    Roughness, SpectrumDetrend, ZetaFit, parse_height_map,
};
use serde::Serialize;

use crate::args::{AlongChoice, RoughnessArgs, SidesChoice, SpectrumDetrendChoice};

pub fn roughness(args: RoughnessArgs) -> Result<()> {
    let file = args.file.display().to_string();
    let text =
        std::fs::read_to_string(&args.file).with_context(|| format!("cannot read {file}"))?;
    let map = parse_height_map(&text).with_context(|| format!("in {file}"))?;
    let boundary = match args.sides {
        SidesChoice::Open => Boundary::Open,
        SidesChoice::Periodic => Boundary::Periodic,
    };
    let r = Roughness::of_traces(&map, boundary);
    if !args.local {
        if args.json {
            println!("{}", serde_json::to_string(&r)?);
        } else {
            println!("{}", widths_line(&map, &r));
        }
        return Ok(());
    }
    let options = LocalOptions {
        along: match args.along {
            AlongChoice::X => Along::X,
            AlongChoice::Y => Along::Y,
            AlongChoice::Both => Along::Both,
        },
        boundary,
        spectrum_detrend: match args.spectrum_detrend {
            SpectrumDetrendChoice::LeastSquares => SpectrumDetrend::LeastSquares,
            SpectrumDetrendChoice::EndPoints => SpectrumDetrend::EndPoints,
        },
    };
    let local = local_report(&map, options, args.window).with_context(|| format!("in {file}"))?;
    if args.json {
        let out = LocalOutput {
            widths: r,
            local: &local,
        };
        println!("{}", serde_json::to_string(&out)?);
    } else {
        println!("{}", widths_line(&map, &r));
        print!("{}", local_table(&local));
    }
    Ok(())
}

fn widths_line(map: &HeightMap, r: &Roughness) -> String {
    format!(
        "{} × {} height map: W_x = {}, W_y = {}, W = {}",
        map.lx(),
        map.ly(),
        r.w_x,
        r.w_y,
        r.w
    )
}

#[derive(Serialize)]
struct LocalOutput<'a> {
    #[serde(flatten)]
    widths: Roughness,
    local: &'a LocalReport,
}

#[derive(Serialize)]
struct LocalReport {
    along: &'static str,
    sides: &'static str,
    traces: u64,
    points: usize,
    #[serde(flatten)]
    curves: LocalCurves,
    zeta: Zetas,
}

#[derive(Serialize)]
struct Zetas {
    dh: ZetaFit,
    w_local: ZetaFit,
    spectrum: ZetaFit,
}

fn local_report(
    map: &HeightMap,
    options: LocalOptions,
    window: Option<(f64, f64)>,
) -> Result<LocalReport> {
    let e = LocalEnsemble::of(map, options)?;
    let fit = |m: Measure| -> Result<ZetaFit> {
        let f = match window {
            Some((lo, hi)) => e.zeta(m, FitWindow::new(lo, hi)),
            None => e.zeta_default(m),
        };
        f.with_context(|| format!("map too small for a ζ fit of {}", m.name()))
    };
    Ok(LocalReport {
        along: options.along.name(),
        sides: options.boundary.name(),
        traces: e.traces(),
        points: e.shortest_trace().unwrap_or(0),
        zeta: Zetas {
            dh: fit(Measure::Dh)?,
            w_local: fit(Measure::WLocal)?,
            spectrum: fit(Measure::Spectrum)?,
        },
        curves: e.curves()?,
    })
}

/// The short human table: the three ζ, then the measures at ℓ = 1, 2, 4, 8, ….
fn local_table(r: &LocalReport) -> String {
    let mut out = format!(
        "local roughness along {} ({} {} traces, shortest {} points):\n",
        r.along, r.traces, r.sides, r.points
    );
    for (name, f) in [
        ("Δh(ℓ)", &r.zeta.dh),
        ("w(ℓ) ", &r.zeta.w_local),
        ("S(k) ", &r.zeta.spectrum),
    ] {
        let err = f
            .error
            .map_or("(no error: one trace)".to_owned(), |e| format!("± {e:.4}"));
        out.push_str(&format!(
            "  ζ from {name} = {:.4} {err}   fit over ℓ = {} … {} ({} lags{})\n",
            f.value,
            f.l_min,
            f.l_max,
            f.points,
            if name.starts_with('S') {
                ", ℓ = 2π/k"
            } else {
                ""
            }
        ));
    }
    out.push_str("       ℓ         Δh(ℓ)          w(ℓ)      kurtosis       S(2π/ℓ)\n");
    let c = &r.curves;
    let at = |l: &[f64], v: &[f64], x: f64| {
        l.iter()
            .position(|&y| y == x)
            .map_or("-".to_owned(), |i| format!("{:.6}", v[i]))
    };
    let spectrum_at = |ell: f64| {
        c.spectrum
            .k
            .iter()
            .position(|&k| (2.0 * std::f64::consts::PI / k - ell).abs() < 1e-9 * ell)
            .map_or("-".to_owned(), |i| format!("{:.6e}", c.spectrum.value[i]))
    };
    let mut ell = 1.0;
    while ell <= r.points as f64 {
        out.push_str(&format!(
            "{ell:>8} {:>13} {:>13} {:>13} {:>13}\n",
            at(&c.dh.l, &c.dh.value, ell),
            at(&c.w_local.l, &c.w_local.value, ell),
            at(&c.kurtosis.l, &c.kurtosis.value, ell),
            spectrum_at(ell)
        ));
        ell *= 2.0;
    }
    out
}
