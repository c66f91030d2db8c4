//! Every bad input gets a typed error, and the small kernels agree with
//! independent computations.

use fixel_core::linalg::symmetric_eigenvalues;
use fixel_core::{
    Contact2, Contact3, ContactModel, Error, Frame, Wrenches, closure, singular_values,
};
use nalgebra::{DMatrix, SVD};

type G = Wrenches<f64, 16>;

fn c3(p: [f64; 3], n: [f64; 3]) -> Contact3<f64> {
    Contact3 { p, n }
}

#[test]
fn nan_and_infinite_numbers_are_rejected_with_the_index() {
    let cs = [
        c3([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        c3([f64::NAN, 0.0, 0.0], [1.0, 0.0, 0.0]),
    ];
    let e = G::from_spatial(&cs, ContactModel::Frictionless, Frame::default()).unwrap_err();
    assert_eq!(e, Error::NonFinite { index: 1 });
    let cs = [c3([0.0, 0.0, 0.0], [f64::INFINITY, 0.0, 0.0])];
    let e = G::from_spatial(&cs, ContactModel::Frictionless, Frame::default()).unwrap_err();
    assert_eq!(e, Error::NonFinite { index: 0 });
    let e = G::from_raw(&[&[1.0, 2.0], &[f64::NAN, 1.0]]).unwrap_err();
    assert_eq!(e, Error::NonFinite { index: 1 });
}

#[test]
fn zero_and_non_unit_normals_are_rejected() {
    let cs = [Contact2 {
        p: [0.0, 0.0],
        n: [0.0, 0.0],
    }];
    let e = G::from_planar(&cs, ContactModel::Frictionless, Frame::default()).unwrap_err();
    assert_eq!(e, Error::ZeroNormal { index: 0 });
    let cs = [
        Contact2 {
            p: [0.0, 0.0],
            n: [1.0, 0.0],
        },
        Contact2 {
            p: [0.0, 0.0],
            n: [0.9, 0.0],
        },
    ];
    let e = G::from_planar(&cs, ContactModel::Frictionless, Frame::default()).unwrap_err();
    assert_eq!(e, Error::NonUnitNormal { index: 1 });
}

/// Issue 15.8: a normal rounded in the writing (length 1.0009) is taken as
/// its direction: the wrenches are those of the unit normal, not scaled by
/// its length.
#[test]
fn nearly_unit_normals_are_used_as_directions() {
    let p = [0.3, -0.2];
    for (model, l) in [
        (ContactModel::Frictionless, 1.0009),
        (ContactModel::Coulomb { mu: 0.5, edges: 4 }, 0.9991),
    ] {
        let a = 0.6f64;
        let unit = [Contact2 {
            p,
            n: [a.cos(), a.sin()],
        }];
        let long = [Contact2 {
            p,
            n: [l * a.cos(), l * a.sin()],
        }];
        let gu = G::from_planar(&unit, model, Frame::default()).unwrap();
        let gl = G::from_planar(&long, model, Frame::default()).unwrap();
        for (x, y) in gu.columns().iter().zip(gl.columns()) {
            for (u, v) in x.iter().zip(y) {
                assert!((u - v).abs() <= 1e-15, "{x:?} vs {y:?}");
            }
        }
    }
}

#[test]
fn too_many_contacts_or_wrenches_are_rejected() {
    let cs = [c3([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]); 17];
    let e = G::from_spatial(&cs, ContactModel::Frictionless, Frame::default()).unwrap_err();
    assert_eq!(
        e,
        Error::TooMany {
            given: 17,
            capacity: 16
        }
    );
    // 3 contacts × 8 edges = 24 > 16
    let cs = [c3([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]); 3];
    let e = G::from_spatial(
        &cs,
        ContactModel::Coulomb { mu: 0.5, edges: 8 },
        Frame::default(),
    )
    .unwrap_err();
    assert_eq!(
        e,
        Error::TooMany {
            given: 24,
            capacity: 16
        }
    );
    let many: Vec<[f64; 2]> = vec![[1.0, 0.0]; 17];
    let refs: Vec<&[f64]> = many.iter().map(|w| &w[..]).collect();
    assert_eq!(
        G::from_raw(&refs).unwrap_err(),
        Error::TooMany {
            given: 17,
            capacity: 16
        }
    );
}

#[test]
fn mixed_or_bad_dimensions_are_rejected() {
    let e = G::from_raw(&[&[1.0, 2.0, 3.0], &[1.0, 2.0]]).unwrap_err();
    assert_eq!(
        e,
        Error::Dimension {
            index: 1,
            expected: 3,
            found: 2
        }
    );
    assert!(matches!(
        G::from_raw(&[&[0.0; 7]]).unwrap_err(),
        Error::Dimension { .. }
    ));
    assert!(matches!(
        G::from_raw(&[&[]]).unwrap_err(),
        Error::Dimension { .. }
    ));
    assert_eq!(G::from_raw(&[]).unwrap_err(), Error::Empty);
}

#[test]
fn bad_model_and_frame_parameters_are_rejected() {
    let cs = [c3([0.0, 0.0, 0.0], [1.0, 0.0, 0.0])];
    for model in [
        ContactModel::Coulomb { mu: -0.1, edges: 4 },
        ContactModel::Coulomb {
            mu: f64::NAN,
            edges: 4,
        },
        ContactModel::Coulomb { mu: 0.5, edges: 2 },
        ContactModel::Coulomb { mu: 0.5, edges: 17 },
        ContactModel::SoftFinger {
            mu: 0.5,
            edges: 4,
            torsion: -1.0,
        },
    ] {
        assert!(matches!(
            G::from_spatial(&cs, model, Frame::default()).unwrap_err(),
            Error::Parameter(_)
        ));
    }
    for l in [0.0, -1.0, f64::INFINITY] {
        let f = Frame {
            reference: [0.0; 3],
            torque_scale: l,
        };
        assert!(matches!(
            G::from_spatial(&cs, ContactModel::Frictionless, f).unwrap_err(),
            Error::Parameter(_)
        ));
    }
    let planar = [Contact2 {
        p: [0.0, 0.0],
        n: [1.0, 0.0],
    }];
    let soft = ContactModel::SoftFinger {
        mu: 0.5,
        edges: 4,
        torsion: 0.1,
    };
    assert_eq!(
        G::from_planar(&planar, soft, Frame::default()).unwrap_err(),
        Error::SoftFingerInPlane
    );
}

#[test]
fn friction_cone_edges_lie_on_the_cone_and_are_symmetric() {
    // One contact at the origin pushing along +z with mu = 0.5, k edges:
    // every edge has normal component 1 and tangential length 0.5, and the
    // edges sum to k·n (they are evenly spread).
    for k in 3..=16u8 {
        let cs = [c3([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])];
        let g = Wrenches::<f64, 16>::from_spatial(
            &cs,
            ContactModel::Coulomb { mu: 0.5, edges: k },
            Frame::default(),
        )
        .unwrap();
        assert_eq!(g.len(), usize::from(k));
        let mut sum = [0.0; 3];
        for w in g.columns() {
            assert!((w[2] - 1.0).abs() < 1e-12);
            assert!(((w[0] * w[0] + w[1] * w[1]).sqrt() - 0.5).abs() < 1e-12);
            for i in 0..3 {
                sum[i] += w[i];
            }
        }
        assert!(
            sum[0].abs() < 1e-9 && sum[1].abs() < 1e-9,
            "k = {k}: {sum:?}"
        );
    }
}

#[test]
fn soft_finger_adds_two_torsion_wrenches() {
    let cs = [c3([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])];
    let g = G::from_spatial(
        &cs,
        ContactModel::SoftFinger {
            mu: 0.5,
            edges: 4,
            torsion: 0.2,
        },
        Frame::default(),
    )
    .unwrap();
    assert_eq!(g.len(), 6);
    let t: Vec<f64> = g.columns()[4..].iter().map(|w| w[5]).collect();
    assert_eq!(t, vec![0.2, -0.2]);
}

#[test]
fn planar_antipodal_pinch_needs_friction() {
    let cs = [
        Contact2 {
            p: [-1.0, 0.0],
            n: [1.0, 0.0],
        },
        Contact2 {
            p: [1.0, 0.0],
            n: [-1.0, 0.0],
        },
    ];
    let g = G::from_planar(&cs, ContactModel::Frictionless, Frame::default()).unwrap();
    assert!(!closure(&g).unwrap().is_form_closed());
    let g = G::from_planar(
        &cs,
        ContactModel::Coulomb { mu: 0.5, edges: 2 },
        Frame::default(),
    )
    .unwrap();
    assert!(closure(&g).unwrap().is_form_closed());
}

#[test]
fn jacobi_eigenvalues_and_singular_values_match_nalgebra_svd() {
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    for n in 1..=6usize {
        for m in [1usize, n, n + 3, 12] {
            let cols: Vec<Vec<f64>> = (0..m).map(|_| (0..n).map(|_| rnd()).collect()).collect();
            let refs: Vec<&[f64]> = cols.iter().map(|c| &c[..]).collect();
            let g = G::from_raw(&refs).unwrap();
            let s = singular_values(&g).unwrap();
            let mat = DMatrix::from_fn(n, m, |i, j| cols[j][i]);
            let sv = SVD::new(mat, false, false).singular_values;
            let max = sv.max();
            let min = if m >= n { sv.min() } else { 0.0 };
            assert!((s.max - max).abs() < 1e-10 * max.max(1.0), "n {n} m {m}");
            assert!(
                (s.min - min).abs() < 1e-7 * max.max(1.0),
                "n {n} m {m}: {} vs {min}",
                s.min
            );
        }
    }
    // A hand case: diag(3, 1, 2) rotated: eigenvalues 3, 2, 1.
    let mut a = [[0.0f64; 6]; 6];
    a[0][0] = 2.0;
    a[1][1] = 2.0;
    a[0][1] = 1.0;
    a[1][0] = 1.0;
    a[2][2] = 2.0;
    let ev = symmetric_eigenvalues(3, a).unwrap();
    assert!(
        (ev[0] - 3.0).abs() < 1e-14 && (ev[1] - 2.0).abs() < 1e-14 && (ev[2] - 1.0).abs() < 1e-14
    );
}
