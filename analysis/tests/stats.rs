//! Golden values from published tables and independent references.

use analysis::*;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn quantiles_match_published_tables() {
    assert!(close(t_quantile(0.975, 9.0), 2.262157163, 1e-8));
    assert!(close(t_quantile(0.975, 29.0), 2.045229642, 1e-8));
    assert!(close(chi_square_quantile(0.025, 20.0), 9.590777, 1e-5));
    assert!(close(chi_square_quantile(0.975, 20.0), 34.169607, 1e-5));
}

#[test]
fn clopper_pearson_7_of_10() {
    let i = clopper_pearson(7, 10, 0.95).unwrap();
    assert!(close(i.lower, 0.3475471, 1e-6), "{i:?}");
    assert!(close(i.upper, 0.9332605, 1e-6), "{i:?}");
    let all = clopper_pearson(10, 10, 0.95).unwrap();
    assert_eq!(all.upper, 1.0);
}

#[test]
fn wilson_7_of_10() {
    // Computed independently (Python statistics.NormalDist): centre 0.6444934, half 0.2477153.
    let i = wilson(7, 10, 0.95).unwrap();
    assert!(
        close(i.lower, 0.3967781, 1e-6) && close(i.upper, 0.8922087, 1e-6),
        "{i:?}"
    );
}

#[test]
fn t_and_exponential_intervals_by_hand() {
    let x = [1.1, 1.3, 1.2, 1.5, 1.4, 1.2, 1.6, 1.3, 1.1, 1.3];
    // mean 1.3, sd 0.163299..., t(0.975, 9) = 2.262157
    let t = t_interval(&x, 0.95).unwrap();
    let half = 2.262157163 * 0.16329931618554522 / 10f64.sqrt();
    assert!(close(t.lower, 1.3 - half, 1e-9) && close(t.upper, 1.3 + half, 1e-9));
    // Exponential on d_o - 1: 2 n (mean - 1) / chi2 quantiles of 20 dof.
    let e = exponential_interval(&x, 1.0, 0.95).unwrap();
    assert!(close(e.lower, 1.0 + 20.0 * 0.3 / 34.169607, 1e-6), "{e:?}");
    assert!(close(e.upper, 1.0 + 20.0 * 0.3 / 9.590777, 1e-6), "{e:?}");
    assert!(exponential_interval(&[0.9, 1.2], 1.0, 0.95).is_none());
}

#[test]
fn bootstrap_intervals_are_seeded_and_cover_the_mean() {
    let x: Vec<f64> = (0..40)
        .map(|i| 1.0 + ((i * 37) % 17) as f64 / 20.0)
        .collect();
    let a = bootstrap_percentile(&x, 0.95, 9999, 1).unwrap();
    let b = bootstrap_percentile(&x, 0.95, 9999, 1).unwrap();
    assert_eq!(a, b);
    let m = x.iter().sum::<f64>() / x.len() as f64;
    assert!(a.lower < m && m < a.upper);
    // For a near-symmetric sample the percentile and t intervals agree closely.
    let t = t_interval(&x, 0.95).unwrap();
    assert!(
        close(a.lower, t.lower, 0.02) && close(a.upper, t.upper, 0.02),
        "{a:?} {t:?}"
    );
    let bca = bootstrap_bca(&x, 0.95, 9999, 1).unwrap();
    assert!(bca.lower < m && m < bca.upper);
    let d = bootstrap_difference(
        &x,
        &x.iter().map(|v| v + 0.5).collect::<Vec<_>>(),
        0.95,
        9999,
        3,
    )
    .unwrap();
    assert!(d.lower < -0.4 && d.upper > -0.6 && d.upper < 0.0, "{d:?}");
}

#[test]
fn team_success_matches_table_3_3() {
    for (s, n2, n5) in [(0.66, 0.884, 0.995), (0.78, 0.952, 0.999)] {
        assert!(close(expected_team_success(s, 2), n2, 6e-4));
        assert!(close(expected_team_success(s, 5), n5, 6e-4));
    }
}

#[test]
fn tukey_whiskers_stop_at_the_data() {
    // By hand (quartiles of type 7): 1..9 and 100: q1 3.25, median 5.5,
    // q3 7.75, IQR 4.5, fences -3.5 and 14.5: whiskers at the data 1 and 9
    // (not at the fences), 100 an outlier.
    let mut v: Vec<f64> = (1..=9).map(f64::from).collect();
    v.push(100.0);
    let b = tukey_box(&v).unwrap();
    assert_eq!((b.q1, b.median, b.q3), (3.25, 5.5, 7.75));
    assert_eq!((b.whisker_low, b.whisker_high), (1.0, 9.0));
    assert_eq!(b.outliers, vec![100.0]);
    assert_eq!(tukey_box(&[f64::NAN]), None);
}
