//! `lp::minimize_from`: a crash basis changes the path, never the answer.
//! A feasible start reaches [`minimize`]'s optimum; a start that is
//! singular, repeats a column, names a column that does not exist or is
//! infeasible is dropped, and the LP is solved from the artificial basis.

use fixel_core::lp::{Columns, MAX_ROWS, Outcome, minimize, minimize_from};

/// A dense LP, column-major.
struct Dense {
    rows: usize,
    cols: Vec<[f64; MAX_ROWS]>,
    cost: Vec<f64>,
}

impl Columns<f64> for Dense {
    fn rows(&self) -> usize {
        self.rows
    }
    fn cols(&self) -> usize {
        self.cols.len()
    }
    fn column(&self, j: usize, out: &mut [f64; MAX_ROWS]) {
        *out = self.cols[j];
    }
    fn cost(&self, j: usize) -> f64 {
        self.cost[j]
    }
}

fn col(v: &[f64]) -> [f64; MAX_ROWS] {
    let mut c = [0.0; MAX_ROWS];
    c[..v.len()].copy_from_slice(v);
    c
}

/// min −x3 s.t. x0 + x3 + x4 = 1, x1 + x3 + x4 = 2, x2 + x3 = 3, x ≥ 0:
/// the unique optimum is x3 = 1 (x0 = x4 = 0, x1 = 1, x2 = 2), objective −1.
fn lp() -> (Dense, [f64; 3]) {
    let a = Dense {
        rows: 3,
        cols: vec![
            col(&[1.0, 0.0, 0.0]),
            col(&[0.0, 1.0, 0.0]),
            col(&[0.0, 0.0, 1.0]),
            col(&[1.0, 1.0, 1.0]),
            col(&[1.0, 1.0, 0.0]),
        ],
        cost: vec![0.0, 0.0, 0.0, -1.0, 0.0],
    };
    (a, [1.0, 2.0, 3.0])
}

fn optimum(o: Outcome<f64>) -> (f64, f64) {
    match o {
        Outcome::Optimal {
            basis, objective, ..
        } => (objective, basis.value(3)),
        other => panic!("not optimal: {other:?}"),
    }
}

#[test]
fn every_start_gives_the_optimum_of_the_artificial_start() {
    let (a, b) = lp();
    let plain = optimum(minimize(&a, &b).unwrap());
    assert!((plain.0 + 1.0).abs() < 1e-12 && (plain.1 - 1.0).abs() < 1e-12);
    let starts: [&[usize]; 7] = [
        &[0, 1, 2],  // feasible: x = b
        &[3],        // row 0's artificial replaced by x3: x3 = 1, artificials 1, 2
        &[0, 0],     // a repeated column: dropped
        &[0, 1, 4],  // singular (x4 = x0 + x1): dropped
        &[4, 1, 2],  // another feasible basis: x4 = 1, x1 = 1, x2 = 3
        &[1, 0, 2],  // x1 on row 0: x1 = 1, x0 = 2, x2 = 3 (a permuted basis)
        &[0, 1, 99], // no column 99: dropped
    ];
    for s in starts {
        let got = optimum(minimize_from(&a, &b, s).unwrap());
        assert!(
            (got.0 - plain.0).abs() < 1e-12 && (got.1 - plain.1).abs() < 1e-12,
            "start {s:?}: {got:?} against {plain:?}"
        );
    }
}

#[test]
fn an_infeasible_start_is_dropped() {
    // x3 alone on row 2 would be 3, making rows 0 and 1 negative when the
    // basis is {x0, x1, x3}: x3 = 3, x0 = 1 − 3, x1 = 2 − 3.
    let (a, b) = lp();
    let got = optimum(minimize_from(&a, &b, &[0, 1, 3]).unwrap());
    assert!((got.0 + 1.0).abs() < 1e-12 && (got.1 - 1.0).abs() < 1e-12);
}

#[test]
fn a_start_does_not_hide_infeasibility() {
    // x0 + x1 = 1 and x0 + x1 = 2 cannot both hold: a Farkas certificate
    // (yᵀa_j ≤ 0 for every column, bᵀy > 0) whatever the start.
    let a = Dense {
        rows: 2,
        cols: vec![col(&[1.0, 1.0]), col(&[1.0, 1.0])],
        cost: vec![0.0, 0.0],
    };
    let b = [1.0, 2.0];
    for s in [&[][..], &[0], &[1], &[0, 1]] {
        match minimize_from(&a, &b, s).unwrap() {
            Outcome::Infeasible { farkas } => {
                let by = farkas[0] * b[0] + farkas[1] * b[1];
                assert!(by > 0.0, "start {s:?}: bᵀy = {by}");
                for c in &a.cols {
                    assert!(farkas[0] * c[0] + farkas[1] * c[1] <= 1e-12, "start {s:?}");
                }
            }
            other => panic!("start {s:?}: {other:?}"),
        }
    }
}
