//! Selection helper shared by the methods.

/// Index and key of the smallest key, skipping `None` keys and NaN; the
/// first one wins ties (so selections are deterministic).
pub(crate) fn argmin<T>(
    items: impl IntoIterator<Item = T>,
    key: impl Fn(T) -> Option<f64>,
) -> Option<(usize, f64)> {
    items
        .into_iter()
        .enumerate()
        .filter_map(|(i, t)| key(t).filter(|k| !k.is_nan()).map(|k| (i, k)))
        .fold(None, |acc, (i, k)| match acc {
            Some((_, best)) if best <= k => acc,
            _ => Some((i, k)),
        })
}
