//! Confidence intervals: each formula once, distributions and quantiles
//! from statrs.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use statrs::distribution::{Beta, ChiSquared, ContinuousCDF, Normal, StudentsT};

/// An interval with the method that produced it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Interval {
    /// The method's name as the tables give it: `t`, `exponential`,
    /// `bootstrap-percentile`, `bootstrap-bca`, `wilson`,
    /// `clopper-pearson` or `bootstrap-difference`.
    pub method: &'static str,
    /// The lower end, in the estimate's unit.
    pub lower: f64,
    /// The upper end, in the estimate's unit.
    pub upper: f64,
    /// The confidence level, 0 to 1.
    pub level: f64,
}

/// The arithmetic mean (NaN for no values).
pub fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// The mean by Neumaier's compensated sum: for the 100 000 samples of a
/// team Monte Carlo, whose plain sum carries about n * 1e-16 of rounding
/// that the last bits of the inputs move around.
pub fn compensated_mean(x: &[f64]) -> f64 {
    let (mut sum, mut carry) = (0.0f64, 0.0f64);
    for &v in x {
        let t = sum + v;
        carry += if sum.abs() >= v.abs() {
            (sum - t) + v
        } else {
            (v - t) + sum
        };
        sum = t;
    }
    (sum + carry) / x.len() as f64
}

/// Sample standard deviation (n - 1).
pub fn sd(x: &[f64]) -> f64 {
    let m = mean(x);
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() as f64 - 1.0)).sqrt()
}

/// Quantile `p` of Student's t with `dof` degrees of freedom.
pub fn t_quantile(p: f64, dof: f64) -> f64 {
    StudentsT::new(0.0, 1.0, dof)
        .expect("dof > 0")
        .inverse_cdf(p)
}

/// Quantile `p` of the chi-square distribution.
pub fn chi_square_quantile(p: f64, dof: f64) -> f64 {
    ChiSquared::new(dof).expect("dof > 0").inverse_cdf(p)
}

/// Mean with a Student t interval ("95 % confidence interval for normal data").
pub fn t_interval(x: &[f64], level: f64) -> Option<Interval> {
    if x.len() < 2 {
        return None;
    }
    let n = x.len() as f64;
    let half = t_quantile(0.5 + level / 2.0, n - 1.0) * sd(x) / n.sqrt();
    let m = mean(x);
    Some(Interval {
        method: "t",
        lower: m - half,
        upper: m + half,
        level,
    })
}

/// Interval for the mean of `offset + E` with E exponential, from the
/// pivot 2 n mean(E) / theta ~ chi-square(2n): distance overhead - 1 is
/// >= 0, so the thesis's exponential intervals use offset 1.
pub fn exponential_interval(x: &[f64], offset: f64, level: f64) -> Option<Interval> {
    if x.is_empty() || x.iter().any(|v| *v < offset) {
        return None;
    }
    let n = x.len() as f64;
    let excess = mean(x) - offset;
    let a = 1.0 - level;
    Some(Interval {
        method: "exponential",
        lower: offset + 2.0 * n * excess / chi_square_quantile(1.0 - a / 2.0, 2.0 * n),
        upper: offset + 2.0 * n * excess / chi_square_quantile(a / 2.0, 2.0 * n),
        level,
    })
}

/// Sorted bootstrap means of `x` (seeded): computed once per sample and
/// shared by the percentile, BCa and difference intervals.
pub fn bootstrap_means(x: &[f64], resamples: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = x.len();
    let mut means: Vec<f64> = (0..resamples)
        .map(|_| (0..n).map(|_| x[rng.random_range(0..n)]).sum::<f64>() / n as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    means
}

/// The `p` quantile of sorted values (linear interpolation, type 7).
pub fn quantile_sorted(sorted: &[f64], p: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * p.clamp(0.0, 1.0);
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// Bootstrap percentile interval of the mean.
pub fn bootstrap_percentile(
    x: &[f64],
    level: f64,
    resamples: usize,
    seed: u64,
) -> Option<Interval> {
    if x.len() < 2 {
        return None;
    }
    percentile_of(&bootstrap_means(x, resamples, seed), level)
}

/// The percentile interval of precomputed sorted bootstrap means.
pub fn percentile_of(means: &[f64], level: f64) -> Option<Interval> {
    if means.is_empty() {
        return None;
    }
    let a = 1.0 - level;
    Some(Interval {
        method: "bootstrap-percentile",
        lower: quantile_sorted(means, a / 2.0),
        upper: quantile_sorted(means, 1.0 - a / 2.0),
        level,
    })
}

/// Bias-corrected and accelerated bootstrap interval of the mean (Efron):
/// z0 from the share of bootstrap means below the mean, acceleration from
/// the jackknife.
pub fn bootstrap_bca(x: &[f64], level: f64, resamples: usize, seed: u64) -> Option<Interval> {
    bca_of(x, &bootstrap_means(x, resamples, seed), level)
}

/// BCa from precomputed sorted bootstrap means of `x`.
pub fn bca_of(x: &[f64], means: &[f64], level: f64) -> Option<Interval> {
    if x.len() < 3 || means.is_empty() {
        return None;
    }
    let m = mean(x);
    let below = means.iter().filter(|v| **v < m).count() as f64;
    let equal = means.iter().filter(|v| **v == m).count() as f64;
    let share = ((below + equal / 2.0) / means.len() as f64).clamp(1e-9, 1.0 - 1e-9);
    let normal = Normal::new(0.0, 1.0).expect("standard normal");
    let z0 = normal.inverse_cdf(share);
    let n = x.len() as f64;
    let total: f64 = x.iter().sum();
    let jack: Vec<f64> = x.iter().map(|v| (total - v) / (n - 1.0)).collect();
    let jm = mean(&jack);
    let num: f64 = jack.iter().map(|j| (jm - j).powi(3)).sum();
    let den: f64 = jack.iter().map(|j| (jm - j).powi(2)).sum::<f64>().powf(1.5);
    let acc = if den > 0.0 { num / (6.0 * den) } else { 0.0 };
    let a = 1.0 - level;
    let adjusted = |alpha: f64| {
        let z = normal.inverse_cdf(alpha);
        normal.cdf(z0 + (z0 + z) / (1.0 - acc * (z0 + z)))
    };
    Some(Interval {
        method: "bootstrap-bca",
        lower: quantile_sorted(means, adjusted(a / 2.0)),
        upper: quantile_sorted(means, adjusted(1.0 - a / 2.0)),
        level,
    })
}

/// Bootstrap percentile interval of mean(a) - mean(b).
pub fn bootstrap_difference(
    a: &[f64],
    b: &[f64],
    level: f64,
    resamples: usize,
    seed: u64,
) -> Option<Interval> {
    if a.len() < 2 || b.len() < 2 {
        return None;
    }
    let ma = bootstrap_means(a, resamples, seed);
    let mb = bootstrap_means(b, resamples, seed.wrapping_add(1));
    difference_of(&ma, &mb, level, seed)
}

/// The difference interval from precomputed bootstrap means of two
/// independent samples.
pub fn difference_of(ma: &[f64], mb: &[f64], level: f64, seed: u64) -> Option<Interval> {
    if ma.is_empty() || ma.len() != mb.len() {
        return None;
    }
    let mut mb = mb.to_vec();
    // Pair independent resamples (both lists are sorted: shuffle one).
    let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_add(2));
    for i in (1..mb.len()).rev() {
        mb.swap(i, rng.random_range(0..=i));
    }
    let mut d: Vec<f64> = ma.iter().zip(&mb).map(|(x, y)| x - y).collect();
    d.sort_by(f64::total_cmp);
    let al = 1.0 - level;
    Some(Interval {
        method: "bootstrap-difference",
        lower: quantile_sorted(&d, al / 2.0),
        upper: quantile_sorted(&d, 1.0 - al / 2.0),
        level,
    })
}

/// Wilson score interval of a success rate.
pub fn wilson(successes: usize, n: usize, level: f64) -> Option<Interval> {
    if n == 0 {
        return None;
    }
    let z = Normal::new(0.0, 1.0)
        .expect("normal")
        .inverse_cdf(0.5 + level / 2.0);
    let (k, n) = (successes as f64, n as f64);
    let p = k / n;
    let centre = (p + z * z / (2.0 * n)) / (1.0 + z * z / n);
    let half = z / (1.0 + z * z / n) * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    Some(Interval {
        method: "wilson",
        lower: (centre - half).max(0.0),
        upper: (centre + half).min(1.0),
        level,
    })
}

/// Clopper-Pearson (exact) interval of a success rate, from beta quantiles.
pub fn clopper_pearson(successes: usize, n: usize, level: f64) -> Option<Interval> {
    if n == 0 {
        return None;
    }
    let a = 1.0 - level;
    let (k, nf) = (successes as f64, n as f64);
    let lower = if successes == 0 {
        0.0
    } else {
        Beta::new(k, nf - k + 1.0)
            .expect("beta")
            .inverse_cdf(a / 2.0)
    };
    let upper = if successes == n {
        1.0
    } else {
        Beta::new(k + 1.0, nf - k)
            .expect("beta")
            .inverse_cdf(1.0 - a / 2.0)
    };
    Some(Interval {
        method: "clopper-pearson",
        lower,
        upper,
        level,
    })
}

/// The Tukey box of the finite `values`: the quartiles (type 7), whiskers
/// at the most extreme data within 1.5 IQR of the box, the values beyond
/// as outliers; `None` without a finite value.
pub fn tukey_box(values: &[f64]) -> Option<charts::BoxSummary> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let q = |p: f64| quantile_sorted(&v, p);
    let (q1, median, q3) = (q(0.25), q(0.5), q(0.75));
    let iqr = q3 - q1;
    let (lo_fence, hi_fence) = (q1 - 1.5 * iqr, q3 + 1.5 * iqr);
    let (inside, outliers): (Vec<f64>, Vec<f64>) = v
        .iter()
        .copied()
        .partition(|x| *x >= lo_fence && *x <= hi_fence);
    Some(charts::BoxSummary {
        q1,
        median,
        q3,
        whisker_low: inside.first().copied().unwrap_or(q1),
        whisker_high: inside.last().copied().unwrap_or(q3),
        outliers,
    })
}
