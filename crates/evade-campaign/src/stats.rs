//! Estimates with confidence intervals: weighted proportions with the Wilson
//! score interval, the risk ratio with a paired bootstrap, weighted means and
//! quantiles.

use evade_sim::rng::SplitMix64;
use rayon::prelude::*;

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
    // A method whose events are the reference's (the reference itself,
    // when it is among the methods) has the reference's sum in every
    // replicate: the same weights added in the same order.
    let as_reference: Vec<bool> = events.iter().map(|e| e.as_slice() == reference).collect();
    // What a draw of each encounter adds to the other methods, in one
    // place: its weight and the methods that have the event, in the order
    // of the methods (most encounters have none). A resampled encounter
    // adds its weight to those sums only, in the order the draws come, as
    // a pass over every method would.
    struct Draw {
        weight: f64,
        start: usize,
        count: u32,
    }
    let mut with_event: Vec<usize> = Vec::new();
    let draws: Vec<Draw> = (0..n)
        .map(|i| {
            let start = with_event.len();
            with_event.extend((0..m).filter(|&k| events[k][i] && !as_reference[k]));
            Draw {
                weight: weights[i],
                start,
                count: (with_event.len() - start) as u32,
            }
        })
        .collect();
    // What a draw adds to the reference's sum: its weight, or +0 without
    // the event, added without a branch (the reference has the event in a
    // large share of the encounters, so a branch would be mispredicted
    // often). The same bits as skipping it: the sum starts at +0 and,
    // rounded to nearest, never becomes −0, and s + 0 = s for every other s.
    let reference_adds: Vec<f64> = (0..n)
        .map(|i| if reference[i] { weights[i] } else { 0.0 })
        .collect();
    // Each replicate draws n indices, one SplitMix64 step each: replicate
    // b starts b·n steps into the stream, so the replicates are resampled
    // apart (in parallel) and kept in their order.
    // Most draws add nothing to the other methods: a byte an encounter
    // tells them apart without reading their `Draw`.
    let adds: Vec<bool> = draws.iter().map(|d| d.count > 0).collect();
    let narrow = n <= u32::MAX as usize;
    let (scale, last) = (n as f64, n.saturating_sub(1) as u32);
    let resample = |b: usize| -> Option<Vec<f64>> {
        let mut rng = SplitMix64::new(seed);
        rng.skip((b as u64).wrapping_mul(n as u64));
        let mut r = 0.0;
        let mut sums = vec![0.0; m];
        for _ in 0..n {
            // `rng.below(n)`; while n fits in 32 bits, its float-to-index
            // conversion done in 32 bits (the same index, fewer checks).
            let i = if narrow {
                ((rng.uniform() * scale) as u32).min(last) as usize
            } else {
                rng.below(n)
            };
            r += reference_adds[i];
            if !adds[i] {
                continue;
            }
            let d = &draws[i];
            for &k in &with_event[d.start..d.start + d.count as usize] {
                sums[k] += d.weight;
            }
        }
        (r > 0.0).then(|| {
            (0..m)
                .map(|k| if as_reference[k] { r } else { sums[k] } / r)
                .collect()
        })
    };
    let kept: Vec<Vec<f64>> = if n > 0 {
        (0..replicates)
            .into_par_iter()
            .filter_map(resample)
            .collect()
    } else {
        Vec::new()
    };
    let mut samples: Vec<Vec<f64>> = vec![Vec::with_capacity(kept.len()); m];
    for ratios in &kept {
        for (k, x) in ratios.iter().enumerate() {
            samples[k].push(*x);
        }
    }
    // With no event the bootstrap has nothing to resample: the upper bound
    // is then the exact one-sided 95 % bound of a probability seen zero times
    // in n trials, 1 − 0.05^(1/n) (≈ 3/n, the rule of three), times the
    // largest importance weight, over the reference's estimate.
    let w_max = weights.iter().copied().fold(0.0f64, f64::max);
    let zero_event_high = if ref_total > 0.0 && n > 0 {
        w_max * (1.0 - libm::pow(0.05, 1.0 / n as f64)) * n as f64 / ref_total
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
            (r[0].high - (1.0 - libm::pow(0.05, 1e-3)) * 10.0).abs() < 1e-12,
            "{:?}",
            r[0]
        );
        assert!((r[0].high - 0.02991).abs() < 1e-5);
    }

    /// The bootstrap's samples as one pass over the stream draws them:
    /// replicate after replicate, every method at every draw.
    fn sequential_samples(
        events: &[Vec<bool>],
        reference: &[bool],
        weights: &[f64],
        replicates: usize,
        seed: u64,
    ) -> Vec<Vec<f64>> {
        let (n, m) = (weights.len(), events.len());
        let mut samples = vec![Vec::new(); m];
        let mut rng = SplitMix64::new(seed);
        for _ in 0..replicates {
            let mut r = 0.0;
            let mut sums = vec![0.0; m];
            for _ in 0..n {
                let i = rng.below(n);
                if reference[i] {
                    r += weights[i];
                }
                for (k, e) in events.iter().enumerate() {
                    if e[i] {
                        sums[k] += weights[i];
                    }
                }
            }
            if r > 0.0 {
                for k in 0..m {
                    samples[k].push(sums[k] / r);
                }
            }
        }
        samples
    }

    /// The replicates resampled apart from their place in the stream, over
    /// the methods with an event only, give the intervals of one pass over
    /// the stream bit for bit: 40 encounters with rare reference events
    /// (so that some replicates have none and are left out), unequal
    /// weights, six methods: one with no event, and the reference itself
    /// (whose sums are the reference's, added without a branch).
    #[test]
    fn risk_ratios_resampled_apart_are_the_sequential_ones() {
        let mut state = 11u64;
        let mut next = || {
            state = evade_sim::rng::mix64(state);
            state
        };
        let n = 40;
        let weights: Vec<f64> = (0..n)
            .map(|_| 0.25 + (next() % 100) as f64 / 40.0)
            .collect();
        let reference: Vec<bool> = (0..n).map(|_| next() % 16 == 0).collect();
        let mut events: Vec<Vec<bool>> = (0..4)
            .map(|k| (0..n).map(|_| next() % (3 + 4 * k) == 0).collect())
            .collect();
        events.push(vec![false; n]);
        events.push(reference.clone());
        let (replicates, seed) = (300, 5);
        let samples = sequential_samples(&events, &reference, &weights, replicates, seed);
        assert!(
            samples[0].len() < replicates && samples[0].len() > replicates / 2,
            "some replicates without a reference event: {}",
            samples[0].len()
        );
        let got = risk_ratios(&events, &reference, &weights, replicates, seed);
        let ref_total: f64 = reference
            .iter()
            .zip(&weights)
            .filter(|(f, _)| **f)
            .map(|(_, w)| w)
            .sum();
        for (k, mut s) in samples.into_iter().enumerate() {
            let total: f64 = events[k]
                .iter()
                .zip(&weights)
                .filter(|(f, _)| **f)
                .map(|(_, w)| w)
                .sum();
            if total == 0.0 {
                assert_eq!(got[k].estimate, 0.0);
                continue;
            }
            s.sort_by(f64::total_cmp);
            assert_eq!(got[k].estimate.to_bits(), (total / ref_total).to_bits());
            assert_eq!(
                got[k].low.to_bits(),
                quantile_sorted(&s, 0.025).to_bits(),
                "method {k}"
            );
            assert_eq!(
                got[k].high.to_bits(),
                quantile_sorted(&s, 0.975).to_bits(),
                "method {k}"
            );
        }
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
