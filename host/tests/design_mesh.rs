//! Fixture design on a mesh: 3-2-1 datums found on a chamfered box and a
//! one-clamp fixture through the chamfer, checked by fixel's closure LP on
//! the chosen contacts; refused with the reason on a plain box; the same
//! design on the part moved and turned.

use fixel_host::elastic::sites::{Layout, MeshDesign, design_on_mesh, flat_faces};
use fixel_host::rigid::analysis::{Options, Verdict, analyse};
use fixel_host::rigid::grasp::{ContactIn, GraspIn};
use fixel_host::solid::shapes::{chamfered_box, cuboid};
use fixel_host::solid::{Solid, Soup, Units};

fn ask() -> MeshDesign {
    MeshDesign {
        layout: Layout::ThreeTwoOne,
        seed: 0,
        loads: vec![],
        clamp_force: None,
        supports: None,
    }
}

fn solid(s: Soup) -> Solid {
    Solid::new(s, Units::Mm).unwrap()
}

#[test]
fn chamfered_box_gets_a_3_2_1_fixture_clamped_through_the_chamfer() {
    let s = solid(chamfered_box([40.0, 25.0, 15.0], 12.0));
    let r = design_on_mesh(&s, "chamfered", &ask()).unwrap();
    let d = r.design.design.as_ref().expect("a fixture");
    // datums: z− (80 × 50), y− (80 × 30), x− (50 × 30), outward normals
    let normals: Vec<[f64; 3]> = r.datums.iter().map(|f| f.normal).collect();
    assert_eq!(
        normals,
        vec![[0.0, 0.0, -1.0], [0.0, -1.0, 0.0], [-1.0, 0.0, 0.0]]
    );
    // 3 locators on the primary, 2 on the secondary, 1 on the tertiary
    let on = |k: usize| {
        d.locators
            .iter()
            .filter(|&&i| r.candidates[i].n[k] == 1.0)
            .count()
    };
    assert_eq!((on(2), on(1), on(0)), (3, 2, 1), "{:?}", d.locators);
    // the clamp pushes into the corner of the datums
    let c = &r.candidates[d.clamp].n;
    let third = -1.0 / 3f64.sqrt();
    assert!(c.iter().all(|x| (x - third).abs() < 1e-9), "{c:?}");
    // locators and clamp are form closed by the closure LP (frictionless)
    let grasp = GraspIn {
        contacts: Some(
            d.locators
                .iter()
                .chain(std::iter::once(&d.clamp))
                .map(|&i| ContactIn {
                    p: r.candidates[i].p.clone(),
                    n: r.candidates[i].n.clone(),
                })
                .collect(),
        ),
        torque_scale: Some(s.radius),
        reference_point: Some(s.com.to_vec()),
        ..GraspIn::default()
    };
    let a = analyse(
        &grasp,
        &Options {
            normalize: true,
            ..Options::default()
        },
    )
    .unwrap();
    assert_eq!(a.closure, Verdict::Form);
}

#[test]
fn plain_box_has_no_one_clamp_3_2_1_fixture_and_says_why() {
    let s = solid(cuboid([40.0, 25.0, 15.0]));
    let r = design_on_mesh(&s, "box", &ask()).unwrap();
    assert!(r.design.design.is_none());
    assert!(r.design.reason.as_ref().unwrap().contains("chamfer"));
    assert_eq!(flat_faces(&s).len(), 6);
}

#[test]
fn the_design_moves_and_turns_with_the_part() {
    let base = chamfered_box([40.0, 25.0, 15.0], 12.0);
    let mut moved = base.clone();
    // a quarter turn about z (x → y, y → −x), then a shift
    for v in &mut moved.vertices {
        *v = [-v[1] + 500.0, v[0] - 20.0, v[2] + 7.0];
    }
    let (a, b) = (solid(base), solid(moved));
    let (ra, rb) = (
        design_on_mesh(&a, "a", &ask()).unwrap(),
        design_on_mesh(&b, "b", &ask()).unwrap(),
    );
    let (da, db) = (ra.design.design.unwrap(), rb.design.design.unwrap());
    assert_eq!((&da.locators, da.clamp), (&db.locators, db.clamp));
    assert!((da.locating_score - db.locating_score).abs() < 1e-9 * da.locating_score);
}

#[test]
fn sampled_sites_stay_within_the_design_capacity() {
    let s = solid(chamfered_box([40.0, 25.0, 15.0], 12.0));
    let mut q = ask();
    q.layout = Layout::Sampled(64);
    let r = design_on_mesh(&s, "s", &q).unwrap();
    assert_eq!(r.candidates.len(), 64);
    assert_eq!(r.layout, "sampled");
}

/// Sites on regions the user gives: locators on three datum patches, the
/// clamp on the chamfer; every site lies on the surface within its
/// region's radius, with its role; a bad region is named.
#[test]
fn user_regions_give_the_sites() {
    use fixel_host::elastic::design::Role;
    use fixel_host::elastic::sites::RegionIn;
    let s = solid(chamfered_box([40.0, 25.0, 15.0], 12.0));
    let region = |point: [f64; 3], radius: f64, role: Role, sites: usize| RegionIn {
        point,
        radius,
        role,
        sites,
    };
    let regions = vec![
        region([0.0, 0.0, -15.0], 30.0, Role::Locator, 4),
        region([0.0, -25.0, 0.0], 25.0, Role::Locator, 3),
        region([-40.0, 0.0, 0.0], 15.0, Role::Locator, 2),
        region([36.0, 21.0, 11.0], 4.0, Role::Clamp, 2),
    ];
    let mut q = ask();
    q.layout = Layout::Regions(regions.clone());
    let r = design_on_mesh(&s, "regions", &q).unwrap();
    assert_eq!(r.layout, "regions");
    assert_eq!(r.candidates.len(), 11);
    let mut k = 0;
    for g in &regions {
        for c in &r.candidates[k..k + g.sites] {
            assert_eq!(c.role, g.role);
            let p = [c.p[0], c.p[1], c.p[2]];
            let on = s.closest(p).unwrap();
            assert!(on.distance < 1e-9, "{p:?} is off the surface");
            let d: f64 = (0..3)
                .map(|j| (p[j] - g.point[j]).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(d <= g.radius + 12.0, "{p:?} is far from {:?}", g.point);
        }
        k += g.sites;
    }
    let d = r.design.design.expect("a fixture");
    assert!(
        d.clamp >= 9,
        "the clamp is from the chamfer region: {}",
        d.clamp
    );
    let mut bad = ask();
    bad.layout = Layout::Regions(vec![region([0.0; 3], -1.0, Role::Any, 3)]);
    let e = design_on_mesh(&s, "bad", &bad).err().unwrap();
    assert!(e.contains("regions[0]"), "{e}");
}

/// A UV sphere's facets are flat but too small to locate on: 3-2-1 is
/// refused with what to do instead.
#[test]
fn a_sphere_has_no_3_2_1_datums() {
    let s = solid(fixel_host::solid::shapes::sphere(25.0, 24, 48));
    let e = design_on_mesh(&s, "sphere", &ask()).err().unwrap();
    assert!(
        e.contains("1 % of the surface") && e.contains("regions"),
        "{e}"
    );
}
