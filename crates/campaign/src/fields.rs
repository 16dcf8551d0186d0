//! Helpers of the serde attributes of the campaign's file formats (and of the report's, which
//! follow the same rules).

/// Whether a count is 0, for `skip_serializing_if`: every file of the campaign and report
/// formats leaves its zero counts out, so a count added later leaves the files of before
/// (and the campaign hash) as they were.
pub fn is_zero<T: Default + PartialEq>(n: &T) -> bool {
    *n == T::default()
}
