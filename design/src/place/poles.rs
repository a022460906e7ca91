//! Validation and bookkeeping of requested pole sets.

use std::cmp::Ordering;

use super::PlaceError;
use crate::linalg::{sort_complex, Complex};

/// Relative tolerance within which `q` is accepted as the conjugate of `p`.
pub(crate) const CONJUGATE_TOLERANCE: f64 = 1e-12;

/// One element of a conjugation-closed pole set: a real pole or a conjugate pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum PoleItem {
    /// A real pole.
    Real(f64),
    /// The pair `re ± i·im` with `im > 0`.
    Pair { re: f64, im: f64 },
}

impl PoleItem {
    /// The member with non-negative imaginary part.
    pub fn upper(self) -> Complex {
        match self {
            PoleItem::Real(x) => Complex::new(x, 0.0),
            PoleItem::Pair { re, im } => Complex::new(re, im),
        }
    }

    /// Number of poles represented (1 or 2).
    pub fn size(self) -> usize {
        match self {
            PoleItem::Real(_) => 1,
            PoleItem::Pair { .. } => 2,
        }
    }

    fn key(self) -> (f64, f64) {
        let z = self.upper();
        (z.re, z.im)
    }
}

fn cmp_items(a: &PoleItem, b: &PoleItem) -> Ordering {
    let (ka, kb) = (a.key(), b.key());
    ka.0.total_cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
}

/// Checks finiteness and conjugate closure and returns the poles as items sorted by
/// (real part, imaginary part). Conjugates are matched within [`CONJUGATE_TOLERANCE`]
/// (relative); the member with positive imaginary part represents the pair.
pub(crate) fn classify(poles: &[Complex]) -> Result<Vec<PoleItem>, PlaceError> {
    if poles.iter().any(|p| !p.re.is_finite() || !p.im.is_finite()) {
        return Err(PlaceError::NonFinite { what: "poles" });
    }
    let mut items = Vec::with_capacity(poles.len());
    let mut upper: Vec<Complex> = Vec::new();
    let mut lower: Vec<Complex> = Vec::new();
    for &p in poles {
        if p.im == 0.0 {
            items.push(PoleItem::Real(p.re));
        } else if p.im > 0.0 {
            upper.push(p);
        } else {
            lower.push(p);
        }
    }
    let by_key = |a: &Complex, b: &Complex| {
        a.re.total_cmp(&b.re)
            .then(a.im.abs().total_cmp(&b.im.abs()))
    };
    upper.sort_by(by_key);
    lower.sort_by(by_key);
    let mut used = vec![false; lower.len()];
    for &p in &upper {
        let mut best: Option<(usize, f64)> = None;
        for (k, q) in lower.iter().enumerate() {
            if used[k] {
                continue;
            }
            let d = (p.re - q.re).hypot(p.im + q.im);
            if best.is_none_or(|(_, bd)| d < bd) {
                best = Some((k, d));
            }
        }
        match best {
            Some((k, d)) if d <= CONJUGATE_TOLERANCE * p.norm().max(lower[k].norm()) => {
                used[k] = true;
                items.push(PoleItem::Pair { re: p.re, im: p.im });
            }
            _ => return Err(PlaceError::NotConjugateClosed { pole: p }),
        }
    }
    if let Some(k) = used.iter().position(|u| !u) {
        return Err(PlaceError::NotConjugateClosed { pole: lower[k] });
    }
    items.sort_by(cmp_items);
    Ok(items)
}

/// The poles of `items` as a list: each pair contributes `upper`, then its conjugate.
pub(crate) fn expand(items: &[PoleItem]) -> Vec<Complex> {
    let mut v = Vec::with_capacity(items.iter().map(|i| i.size()).sum());
    for it in items {
        let z = it.upper();
        v.push(z);
        if it.size() == 2 {
            v.push(z.conj());
        }
    }
    v
}

/// Distinct items of a sorted item list, with multiplicities (exact equality).
pub(crate) fn multiplicities(items: &[PoleItem]) -> Vec<(PoleItem, usize)> {
    let mut out: Vec<(PoleItem, usize)> = Vec::new();
    for &it in items {
        match out.last_mut() {
            Some((last, count)) if *last == it => *count += 1,
            _ => out.push((it, 1)),
        }
    }
    out
}

/// The worst-placed pole of a matching: the requested pole, the achieved pole matched to
/// it, and their relative distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoleMatch {
    /// The requested pole `λ`.
    pub requested: Complex,
    /// The achieved pole `μ` matched to it.
    pub achieved: Complex,
    /// `|μ − λ| / |λ|` (`|λ|` replaced by the largest requested modulus, or 1, when
    /// `λ = 0`); `inf` when it is not a number.
    pub relative_error: f64,
}

/// Matches `achieved` to `requested` and returns the worst match (largest relative
/// error, the first one on ties). Matching is greedy on the sorted lists: each requested
/// pole, in (real, imaginary) order, takes the nearest achieved pole not yet taken. For a
/// requested pole at zero the denominator is the largest requested modulus (or 1 if
/// every requested pole is zero). `None` if the lengths differ or the lists are empty.
pub(crate) fn worst_match(requested: &[Complex], achieved: &[Complex]) -> Option<PoleMatch> {
    if requested.len() != achieved.len() {
        return None;
    }
    let mut req = requested.to_vec();
    sort_complex(&mut req);
    let scale = req.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let scale = if scale > 0.0 { scale } else { 1.0 };
    let mut used = vec![false; achieved.len()];
    let mut worst: Option<PoleMatch> = None;
    for r in &req {
        let mut best: Option<(usize, f64)> = None;
        for (j, a) in achieved.iter().enumerate() {
            if used[j] {
                continue;
            }
            let d = (r - a).norm();
            if best.is_none_or(|(_, bd)| d < bd) {
                best = Some((j, d));
            }
        }
        let (j, d) = best?;
        used[j] = true;
        let den = r.norm();
        let den = if den > 0.0 { den } else { scale };
        let rel = d / den;
        let rel = if rel.is_nan() { f64::INFINITY } else { rel };
        if worst.is_none_or(|w| rel > w.relative_error) {
            worst = Some(PoleMatch {
                requested: *r,
                achieved: achieved[j],
                relative_error: rel,
            });
        }
    }
    worst
}

/// The largest relative error of [`worst_match`]: 0 for empty lists, `inf` if the
/// lengths differ.
pub(crate) fn max_relative_error(requested: &[Complex], achieved: &[Complex]) -> f64 {
    if requested.len() != achieved.len() {
        return f64::INFINITY;
    }
    worst_match(requested, achieved).map_or(0.0, |w| w.relative_error)
}

/// Splits sorted `items` (total size `n_axes · k`) into `n_axes` groups of size `k`,
/// keeping pairs together. See [`super::place_per_axis`] for the rule.
pub(crate) fn split_axes(
    items: &[PoleItem],
    n_axes: usize,
    k: usize,
) -> Result<Vec<Vec<PoleItem>>, PlaceError> {
    let reals: Vec<PoleItem> = items
        .iter()
        .copied()
        .filter(|i| matches!(i, PoleItem::Real(_)))
        .collect();
    let pairs: Vec<PoleItem> = items
        .iter()
        .copied()
        .filter(|i| matches!(i, PoleItem::Pair { .. }))
        .collect();
    let total = reals.len() + 2 * pairs.len();
    if Some(total) != n_axes.checked_mul(k) {
        return Err(PlaceError::CannotSplit {
            reason: format!("{total} poles cannot fill {n_axes} axes of order {k}"),
        });
    }
    let odd = k % 2;
    if reals.len() < n_axes * odd {
        return Err(PlaceError::CannotSplit {
            reason: format!(
                "each axis has odd order {k} and so needs at least one real pole, but only {} \
                 real poles were requested for {n_axes} axes",
                reals.len()
            ),
        });
    }
    // Real-pole counts per axis: `k mod 2` each, then the rest two at a time, round-robin
    // from the first axis. The total is n_axes · k, so the rest is even (n_axes·k and
    // n_axes·(k mod 2) have the parity of reals.len()) and at most n_axes·(k − k mod 2):
    // the round-robin never meets a full axis, and axis g receives
    // ⌊extra/n_axes⌋ (+1 for the first extra mod n_axes) of the extra two-pole shares.
    let extra = (reals.len() - n_axes * odd) / 2;
    let real_count: Vec<usize> = (0..n_axes)
        .map(|g| odd + 2 * (extra / n_axes + usize::from(g < extra % n_axes)))
        .collect();
    let pair_count: Vec<usize> = real_count.iter().map(|&r| (k - r) / 2).collect();
    let mut groups: Vec<Vec<PoleItem>> = vec![Vec::with_capacity(k); n_axes];
    deal(&reals, &real_count, &mut groups)?;
    deal(&pairs, &pair_count, &mut groups)?;
    for grp in groups.iter_mut() {
        grp.sort_by(cmp_items);
    }
    Ok(groups)
}

/// Deals `src` in order round-robin over the groups, skipping full groups: item t goes
/// to the first group at or after the one following item t−1's whose count is below
/// its `capacity`.
///
/// # Errors
/// [`PlaceError::CannotSplit`] if every group is full before `src` is dealt (the
/// capacities sum to less than `src.len()`; [`split_axes`] never asks that).
pub(super) fn deal(
    src: &[PoleItem],
    capacity: &[usize],
    groups: &mut [Vec<PoleItem>],
) -> Result<(), PlaceError> {
    let n = groups.len();
    let mut taken = vec![0usize; n];
    let mut g = 0;
    for &it in src {
        let Some(free) = (0..n)
            .map(|t| (g + t) % n)
            .find(|&c| taken[c] < capacity[c])
        else {
            return Err(PlaceError::CannotSplit {
                reason: "more poles than places on the axes".to_string(),
            });
        };
        groups[free].push(it);
        taken[free] += 1;
        // The search above takes indices mod n.
        g = free + 1;
    }
    Ok(())
}
