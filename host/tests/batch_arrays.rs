//! Batches of grasps as flat arrays (`fixel_host::rigid::batch`, what the
//! Python package calls) against the single-grasp analysis, and whole
//! catalogs (`fixel_host::service::catalog`) against part-by-part planning.

use fixel_host::io::load_catalog;
use fixel_host::rigid::analysis::{Only, Options, Verdict, analyse};
use fixel_host::rigid::batch::{Batch, Grasps, analyse_batch};
use fixel_host::rigid::grasp::{ContactIn, GraspError, GraspIn, ModelIn};
use fixel_host::service::catalog::{plan_all, plan_row};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `count` grasps of `m` spatial contacts, flat: points on the unit
/// sphere, inward normals tilted at random (a mix of closed and open).
fn random(count: usize, m: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut p, mut n) = (Vec::new(), Vec::new());
    for _ in 0..count * m {
        let u: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let l = u.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-9);
        let tilt: [f64; 3] = std::array::from_fn(|_| rng.random_range(-0.3..0.3));
        let v: [f64; 3] = std::array::from_fn(|k| -u[k] / l + tilt[k]);
        let lv = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        p.extend(u.map(|x| x / l));
        n.extend(v.map(|x| x / lv));
    }
    (p, n)
}

fn batch<'a>(p: &'a [f64], n: &'a [f64], count: usize, m: usize, model: ModelIn) -> Batch<'a> {
    Batch {
        grasps: Grasps::Contacts {
            dim: 3,
            points: p,
            normals: n,
        },
        count,
        per_grasp: m,
        model,
        torque_scale: None,
        reference_point: None,
        outward_normals: false,
    }
}

fn grasp_of(p: &[f64], n: &[f64], k: usize, m: usize, model: ModelIn) -> GraspIn {
    let contacts = (0..m)
        .map(|i| {
            let at = (k * m + i) * 3;
            ContactIn {
                p: p[at..at + 3].to_vec(),
                n: n[at..at + 3].to_vec(),
            }
        })
        .collect();
    GraspIn {
        contacts: Some(contacts),
        model,
        ..GraspIn::default()
    }
}

#[test]
fn batch_rows_are_the_single_grasp_reports() {
    let models = [
        (7, ModelIn::Frictionless),
        (
            4,
            ModelIn::Coulomb {
                mu: 0.5,
                edges: 6,
                axis: None,
            },
        ),
    ];
    for (m, model) in models {
        let count = 300;
        let (p, n) = random(count, m, 11);
        let rows = analyse_batch(
            &batch(&p, &n, count, m, model),
            &Options::default(),
            None,
            2,
        )
        .expect("valid batch");
        let mut closed = 0;
        for (k, row) in rows.iter().enumerate() {
            let r = analyse(&grasp_of(&p, &n, k, m, model), &Options::default()).expect("valid");
            assert_eq!(row.verdict, Some(r.closure), "grasp {k}");
            assert_eq!(row.rank, r.rank);
            assert_eq!(row.margin.to_bits(), r.margin.unwrap_or(f64::NAN).to_bits());
            assert_eq!(
                row.epsilon.to_bits(),
                r.epsilon.unwrap_or(f64::NAN).to_bits()
            );
            assert_eq!(row.sigma_min.to_bits(), r.sigma_min.to_bits());
            closed += usize::from(r.closure == Verdict::Form);
        }
        assert!(0 < closed && closed < count, "{closed} of {count} closed");
    }
}

#[test]
fn only_closure_gives_the_full_reports_verdicts() {
    let (p, n) = random(500, 7, 5);
    let b = batch(&p, &n, 500, 7, ModelIn::Frictionless);
    let full = analyse_batch(&b, &Options::default(), None, 1).expect("valid");
    let only = analyse_batch(&b, &Options::default(), Some(Only::Closure), 2).expect("valid");
    for (a, c) in full.iter().zip(&only) {
        assert_eq!((a.verdict, a.rank), (c.verdict, c.rank));
        assert_eq!(a.margin.to_bits(), c.margin.to_bits());
        assert!(c.epsilon.is_nan() && c.sigma_min.is_nan());
    }
}

#[test]
fn the_first_bad_grasp_is_named_whatever_the_threads() {
    let count = 2000;
    let (p, mut n) = random(count, 7, 3);
    for k in [1500usize, 1700, 1234] {
        let at = (k * 7 + 2) * 3;
        n[at..at + 3].copy_from_slice(&[0.0, 0.0, 0.0]);
    }
    for threads in [1, 2, 5] {
        let e = analyse_batch(
            &batch(&p, &n, count, 7, ModelIn::Frictionless),
            &Options::default(),
            None,
            threads,
        )
        .expect_err("a zero normal");
        assert_eq!(e.grasp, Some(1234));
        assert!(
            matches!(&e.error, GraspError::Invalid(m) if m.contains("contacts[2].n")),
            "{e}"
        );
    }
    let short = analyse_batch(
        &batch(&p[..30], &n[..30], count, 7, ModelIn::Frictionless),
        &Options::default(),
        None,
        1,
    )
    .expect_err("too few numbers");
    assert_eq!(short.grasp, None);
}

#[test]
fn a_catalog_planned_at_once_is_planned_part_by_part() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/catalog.json");
    let entries = load_catalog(&path).expect("the bundled catalog");
    let rows = plan_all(&entries, 2, |_, _| {});
    assert_eq!(rows.len(), entries.len());
    for (i, (row, e)) in rows.iter().zip(&entries).enumerate() {
        assert_eq!(*row, plan_row(e, i), "part {}", e.id);
        assert_eq!(row.plan.is_some(), row.error.is_none());
    }
    let kinds: std::collections::BTreeSet<_> = rows.iter().map(|r| r.planner).collect();
    assert_eq!(kinds.len(), 6, "every planner: {kinds:?}");
}
