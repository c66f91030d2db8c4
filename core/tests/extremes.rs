//! `linalg::extreme_eigenvalues` (Laguerre from the Gershgorin bounds, QL
//! after a bounded number of steps) against the full QL spectrum of
//! `linalg::symmetric_eigenvalues`, on spectra chosen to exercise both paths:
//! distinct eigenvalues, exact and near multiple extremes, zero eigenvalues,
//! diagonal matrices and every dimension 1..=6.

use fixel_core::linalg::{extreme_eigenvalues, symmetric_eigenvalues};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Q diag(ev) Qᵀ for a random orthogonal Q (Gram–Schmidt on Gaussian columns).
fn rotated(rng: &mut ChaCha8Rng, ev: &[f64]) -> [[f64; 6]; 6] {
    let n = ev.len();
    let mut q = vec![[0.0f64; 6]; n];
    for k in 0..n {
        let mut v = [0.0; 6];
        for x in v.iter_mut().take(n) {
            *x = rng.random_range(-1.0..1.0);
        }
        for p in q.iter().take(k) {
            let d: f64 = (0..n).map(|i| p[i] * v[i]).sum();
            for i in 0..n {
                v[i] -= d * p[i];
            }
        }
        let l = (0..n).map(|i| v[i] * v[i]).sum::<f64>().sqrt();
        for x in v.iter_mut().take(n) {
            *x /= l;
        }
        q[k] = v;
    }
    let mut a = [[0.0; 6]; 6];
    for i in 0..n {
        for j in 0..n {
            a[i][j] = (0..n).map(|k| q[k][i] * ev[k] * q[k][j]).sum();
        }
    }
    a
}

fn check(n: usize, a: [[f64; 6]; 6], label: &str) {
    let all = symmetric_eigenvalues(n, a).unwrap();
    let (lo, hi) = extreme_eigenvalues(n, a).unwrap();
    let scale = all[0].abs().max(all[n - 1].abs()).max(1e-300);
    assert!(
        (hi - all[0]).abs() <= 1e-13 * scale,
        "{label}: max {hi} vs QL {}",
        all[0]
    );
    assert!(
        (lo - all[n - 1]).abs() <= 1e-13 * scale,
        "{label}: min {lo} vs QL {}",
        all[n - 1]
    );
}

#[test]
fn extremes_match_the_full_spectrum() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let spectra: &[&[f64]] = &[
        &[1.0, 0.5, 0.3, 0.2, 0.1, 0.05],
        &[1.0, 1.0, 0.5, 0.3, 0.2, 0.1],
        &[1.0, 1.0 + 1e-10, 0.5, 0.3, 0.2, 0.1],
        &[1.0, 1.0, 1.0, 1.0, 1.0, 1e-3],
        &[2.0, 2.0, 2.0, 2.0, 2.0, 2.0],
        &[3.0, 1e-14, 1e-3, 2.0, 2.0, 2.0],
        &[1.0, 0.9999, 0.5, 0.01, 0.01, 0.01],
        &[5.0, 0.0, 0.0, 1.0, 2.0, 3.0],
        &[1e-20, 3e-20, 2e-20],
        &[1e20, 1.0, 3e19, 7e19],
        &[4.0, -1.0],
        &[7.0],
    ];
    for (s, ev) in spectra.iter().enumerate() {
        for trial in 0..20 {
            let a = rotated(&mut rng, ev);
            check(ev.len(), a, &format!("spectrum {s} trial {trial}"));
        }
        // Diagonal (already tridiagonal, zero subdiagonal).
        let mut a = [[0.0; 6]; 6];
        for (i, x) in ev.iter().enumerate() {
            a[i][i] = *x;
        }
        check(ev.len(), a, &format!("spectrum {s} diagonal"));
    }
    for trial in 0..2000 {
        let n = 1 + trial % 6;
        let ev: Vec<f64> = (0..n).map(|_| rng.random_range(0.0..2.0)).collect();
        let a = rotated(&mut rng, &ev);
        check(n, a, &format!("random {trial}"));
    }
}

#[test]
fn zero_matrix_has_zero_extremes() {
    assert_eq!(
        extreme_eigenvalues(6, [[0.0f64; 6]; 6]).unwrap(),
        (0.0, 0.0)
    );
    assert_eq!(
        extreme_eigenvalues(3, [[0.0f32; 6]; 6]).unwrap(),
        (0.0, 0.0)
    );
}
