//! Number and list formatting shared by the tables, the plots and the terminal summary.

/// `0.6213 ± 0.0123` or `0.6213` without an error, `—` without a value.
pub fn pm(v: Option<f64>, e: Option<f64>, digits: usize) -> String {
    match (v, e) {
        (Some(v), Some(e)) => format!("{v:.digits$} ± {e:.digits$}"),
        (Some(v), None) => format!("{v:.digits$}"),
        _ => "—".into(),
    }
}

/// A number with `digits` decimals, or `—`.
pub fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("—".into(), |v| format!("{v:.digits$}"))
}

/// `4, 5, 6`.
pub fn list(sizes: &[usize]) -> String {
    sizes
        .iter()
        .map(|l| l.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Hours, minutes or seconds.
pub fn duration(s: f64) -> String {
    if s >= 3600.0 {
        format!("{:.2} h", s / 3600.0)
    } else if s >= 60.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{s:.1} s")
    }
}

/// File stem of a disorder's plot.
pub fn plot_stem(d: f64) -> String {
    format!("W_L_D{d}")
}

/// File stem of the plot of all disorders.
pub const ALL_PLOT_STEM: &str = "W_L_all";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats() {
        assert_eq!(pm(Some(0.61234), Some(0.0123), 3), "0.612 ± 0.012");
        assert_eq!(pm(Some(0.61234), None, 2), "0.61");
        assert_eq!(pm(None, Some(1.0), 2), "—");
        assert_eq!(opt(None, 2), "—");
        assert_eq!(list(&[4, 5, 6]), "4, 5, 6");
        assert_eq!(duration(7200.0), "2.00 h");
        assert_eq!(duration(90.0), "1.5 min");
        assert_eq!(plot_stem(-4.0), "W_L_D-4");
    }
}
