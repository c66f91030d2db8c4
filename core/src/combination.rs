//! k-subsets of `0..n` in lexicographic order: the one subset enumerator of
//! fixel (the epsilon's facet candidates here; polytope vertices, locator
//! and support sets on the host).

/// Advances `comb` (k increasing indices below `n`, starting from
/// `0, 1, …, k − 1`) to the next k-subset of `0..n` in lexicographic order;
/// `false` after the last one, or when k > n.
///
/// ```
/// use fixel_core::combination::next_combination;
/// let mut c = [0, 1];
/// let mut seen = vec![c];
/// while next_combination(&mut c, 4) {
///     seen.push(c);
/// }
/// assert_eq!(seen, [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]]);
/// ```
pub fn next_combination(comb: &mut [usize], n: usize) -> bool {
    let k = comb.len();
    let Some(last_start) = n.checked_sub(k) else {
        return false;
    };
    for i in (0..k).rev() {
        let Some(&v) = comb.get(i) else {
            return false;
        };
        if v < last_start + i {
            for (x, next) in comb.iter_mut().skip(i).zip(v + 1..) {
                *x = next;
            }
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::next_combination;

    /// Every k-subset of 0..n exactly once, in lexicographic order: C(n, k) of them.
    #[test]
    fn enumerates_every_subset_once_in_order() {
        for n in 0..=8usize {
            for k in 0..=n {
                let mut c: [usize; 8] = core::array::from_fn(|i| i);
                let c = &mut c[..k];
                let mut count = 1u64;
                let mut prev = [0usize; 8];
                prev[..k].copy_from_slice(c);
                while next_combination(c, n) {
                    assert!(c.windows(2).all(|w| w[0] < w[1]) && c.iter().all(|&x| x < n));
                    assert!(prev[..k] < *c, "lexicographic order");
                    prev[..k].copy_from_slice(c);
                    count += 1;
                }
                let binom = (0..k as u64).fold(1u64, |b, i| b * (n as u64 - i) / (i + 1));
                assert_eq!(count, binom, "n = {n}, k = {k}");
            }
        }
        assert!(!next_combination(&mut [0, 1, 2], 2), "k > n has no subset");
    }
}
