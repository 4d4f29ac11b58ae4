//! Estimates with confidence intervals: weighted proportions with the Wilson
//! score interval, the risk ratio with a paired bootstrap, weighted means and
//! quantiles.

use evade_sim::rng::SplitMix64;

/// z for a two-sided 95% interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval of a proportion `p` estimated from `n`
/// (effective) samples, at normal quantile `z`. `n = 0` gives [0, 1].
pub fn wilson(p: f64, n: f64, z: f64) -> (f64, f64) {
    if n.is_nan() || n <= 0.0 {
        return (0.0, 1.0);
    }
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).max(0.0).sqrt() / denom;
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// A weighted proportion: estimate p = Σw·x/Σw and its Wilson 95% interval
/// at the effective sample size n = p(1 − p)/V, V = Σw²(x − p)²/(Σw)² the
/// linearised variance of the ratio estimator (equal to n for unit weights);
/// without events (p ∈ {0, 1}) Kish's (Σw)²/Σw².
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Proportion {
    /// Σw·x/Σw.
    pub estimate: f64,
    /// Lower end of the 95% interval.
    pub low: f64,
    /// Upper end of the 95% interval.
    pub high: f64,
    /// Number of samples with x = 1 (unweighted).
    pub count: u64,
}

/// The weighted proportion of `flags` with weights `weights`.
pub fn proportion(flags: &[bool], weights: &[f64]) -> Proportion {
    let (mut sw, mut sw2, mut sx) = (0.0, 0.0, 0.0);
    let mut count = 0;
    for (&f, &w) in flags.iter().zip(weights) {
        sw += w;
        sw2 += w * w;
        if f {
            sx += w;
            count += 1;
        }
    }
    let p = if sw > 0.0 { sx / sw } else { 0.0 };
    let var_sum: f64 = flags
        .iter()
        .zip(weights)
        .map(|(&f, &w)| {
            let e = f64::from(u8::from(f)) - p;
            w * w * e * e
        })
        .sum();
    let n_eff = if p > 0.0 && p < 1.0 && var_sum > 0.0 {
        p * (1.0 - p) * sw * sw / var_sum
    } else if sw2 > 0.0 {
        sw * sw / sw2
    } else {
        0.0
    };
    let (low, high) = wilson(p, n_eff, Z95);
    Proportion {
        estimate: p,
        low,
        high,
        count,
    }
}

/// A ratio with its 95% interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ratio {
    /// The point estimate; NaN when the reference has no event.
    pub estimate: f64,
    /// 2.5% percentile of the bootstrap; NaN when undefined.
    pub low: f64,
    /// 97.5% percentile of the bootstrap; NaN when undefined.
    pub high: f64,
}

/// Risk ratios Σw·x_m / Σw·x_ref of every method `m` in `events` against
/// `reference`, with percentile intervals from `replicates` paired bootstrap
/// resamples of the encounters (the same resample for every method, drawn
/// from a SplitMix64 seeded with `seed`). Replicates in which the reference
/// has no event are left out.
pub fn risk_ratios(
    events: &[Vec<bool>],
    reference: &[bool],
    weights: &[f64],
    replicates: usize,
    seed: u64,
) -> Vec<Ratio> {
    let n = weights.len();
    let m = events.len();
    let total = |x: &[bool], idx: Option<&[usize]>| -> f64 {
        match idx {
            None => {
                x.iter()
                    .zip(weights)
                    .filter(|(f, _)| **f)
                    .map(|(_, w)| w)
                    .sum::<f64>()
                    + 0.0
            }
            Some(ix) => {
                ix.iter()
                    .filter(|&&i| x[i])
                    .map(|&i| weights[i])
                    .sum::<f64>()
                    + 0.0
            }
        }
    };
    let ref_total = total(reference, None);
    let estimates: Vec<f64> = events
        .iter()
        .map(|e| {
            if ref_total > 0.0 {
                total(e, None) / ref_total
            } else {
                f64::NAN
            }
        })
        .collect();
    let mut samples: Vec<Vec<f64>> = vec![Vec::with_capacity(replicates); m];
    if n > 0 {
        let mut rng = SplitMix64::new(seed);
        let mut sums = vec![0.0; m];
        for _ in 0..replicates {
            let mut r = 0.0;
            sums.iter_mut().for_each(|s| *s = 0.0);
            for _ in 0..n {
                let i = rng.below(n);
                let w = weights[i];
                if reference[i] {
                    r += w;
                }
                for (k, e) in events.iter().enumerate() {
                    if e[i] {
                        sums[k] += w;
                    }
                }
            }
            if r > 0.0 {
                for k in 0..m {
                    samples[k].push(sums[k] / r);
                }
            }
        }
    }
    // With no event the bootstrap has nothing to resample: the upper bound
    // is then the exact one-sided 95 % bound of a probability seen zero times
    // in n trials, 1 − 0.05^(1/n) (≈ 3/n, the rule of three), times the
    // largest importance weight, over the reference's estimate.
    let w_max = weights.iter().copied().fold(0.0f64, f64::max);
    let zero_event_high = if ref_total > 0.0 && n > 0 {
        w_max * (1.0 - 0.05f64.powf(1.0 / n as f64)) * n as f64 / ref_total
    } else {
        f64::NAN
    };
    estimates
        .into_iter()
        .zip(samples)
        .map(|(estimate, mut s)| {
            if s.is_empty() || !estimate.is_finite() {
                return Ratio {
                    estimate,
                    low: f64::NAN,
                    high: f64::NAN,
                };
            }
            if estimate == 0.0 {
                return Ratio {
                    estimate,
                    low: 0.0,
                    high: zero_event_high,
                };
            }
            s.sort_by(f64::total_cmp);
            Ratio {
                estimate,
                low: quantile_sorted(&s, 0.025),
                high: quantile_sorted(&s, 0.975),
            }
        })
        .collect()
}

/// The `q` quantile of sorted values (linear interpolation).
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = pos.ceil() as usize;
    let f = pos - lo as f64;
    sorted[lo] * (1.0 - f) + sorted[hi] * f
}

/// Weighted mean Σw·x/Σw (NaN without weight).
pub fn weighted_mean(x: &[f64], w: &[f64]) -> f64 {
    let sw: f64 = w.iter().sum();
    (x.iter().zip(w).map(|(a, b)| a * b).sum::<f64>() + 0.0) / sw
}

/// Weighted `q` quantile: the smallest x whose cumulative weight reaches q·Σw.
pub fn weighted_quantile(x: &[f64], w: &[f64], q: f64) -> f64 {
    let mut pairs: Vec<(f64, f64)> = x.iter().copied().zip(w.iter().copied()).collect();
    if pairs.is_empty() {
        return f64::NAN;
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f64 = pairs.iter().map(|p| p.1).sum();
    let target = q * total;
    let mut acc = 0.0;
    for (v, wi) in &pairs {
        acc += wi;
        if acc >= target {
            return *v;
        }
    }
    pairs[pairs.len() - 1].0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_events_have_the_rule_of_three_upper_bound() {
        // 1,000 equal-weight encounters, the reference has 100 events, the
        // method none: 0.05^(1/1000) = 0.997009; bound 0.002991·1000/100.
        let reference: Vec<bool> = (0..1000).map(|i| i % 10 == 0).collect();
        let events = vec![vec![false; 1000]];
        let r = risk_ratios(&events, &reference, &vec![1.0; 1000], 200, 1);
        assert_eq!(r[0].estimate, 0.0);
        assert!(
            (r[0].high - (1.0 - 0.05f64.powf(1e-3)) * 10.0).abs() < 1e-12,
            "{:?}",
            r[0]
        );
        assert!((r[0].high - 0.02991).abs() < 1e-5);
    }

    #[test]
    fn wilson_known_value() {
        // 10 of 100: Wilson 95% ≈ [0.0552, 0.1744].
        let (lo, hi) = wilson(0.1, 100.0, Z95);
        assert!((lo - 0.0552).abs() < 1e-4, "{lo}");
        assert!((hi - 0.1744).abs() < 1e-4, "{hi}");
    }

    #[test]
    fn quantiles() {
        assert_eq!(quantile_sorted(&[1.0, 2.0, 3.0], 0.5), 2.0);
        assert_eq!(
            weighted_quantile(&[3.0, 1.0, 2.0], &[1.0, 1.0, 1.0], 0.5),
            2.0
        );
    }
}
