//! The planner's plans of every kind, in process: each equals what its CLI
//! subcommand prints for the same part (run as a subprocess), heavy plans
//! are answered `pending` while they are computed, and what a plan
//! promises holds when checked by an independent method.

use fixel_core::check::{Sensed, check};
use fixel_core::wire::{
    self, Contact, Frame, MAX_FRAME, Message, Plan, Request, SafeReason, Spec, Verdict,
};
use fixel_host::part::{PartFile, Shape};
use fixel_host::service::{PartEntry, Planner};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn example(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(rel)
}

fn catalog(scenario: &str) -> Vec<PartEntry> {
    fixel_host::io::load_catalog(&example(&format!("scenarios/{scenario}.json")))
        .expect("bundled scenario loads")
}

/// `fixel ARGS… --json` on an example part.
fn cli(args: &[&str]) -> Value {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_fixel"))
        .args(args)
        .arg("--json")
        .output()
        .expect("fixel runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("JSON report")
}

fn ask(planner: &mut Planner, msg: Message) -> Message {
    let mut buf = [0u8; MAX_FRAME];
    let mut out = [0u8; MAX_FRAME];
    let req = wire::encode(&Frame { request_id: 5, msg }, &mut buf)
        .expect("encodes")
        .to_vec();
    let n = planner.handle(&req, &mut out);
    wire::decode(&out[..n]).expect("answer decodes").msg
}

/// The plan of the scenario's part: `pending` first for a heavy one, then
/// the plan once the worker is done.
fn plan_of(scenario: &str) -> Plan {
    let parts = catalog(scenario);
    let id = parts[0].id;
    let heavy = parts[0].planned.file().is_some();
    let mut planner = Planner::new(parts);
    let first = ask(
        &mut planner,
        Message::Request(Request::PlanPart { part_id: id }),
    );
    if heavy {
        assert!(
            matches!(first, Message::Pending(p) if p.part_id == id),
            "{first:?}"
        );
        assert!(
            planner.wait(Duration::from_secs(60)),
            "the plan did not come"
        );
    }
    match ask(
        &mut planner,
        Message::Request(Request::PlanPart { part_id: id }),
    ) {
        Message::Plan(p) => {
            assert_eq!(p.part_id, id);
            p
        }
        m => panic!("{scenario}: expected a plan, got {m:?}"),
    }
}

fn f32_eq(a: f32, b: &Value) {
    let b = b.as_f64().expect("a number") as f32;
    assert_eq!(a, b, "{a} vs {b}");
}

#[test]
fn a_jaws_plan_is_fixel_deform_s_optimum_and_its_band() {
    let p = plan_of("jaws-foam-block");
    let r = cli(&[
        "deform",
        example("parts/foam_block.json").to_str().unwrap(),
        "--pair",
        "2,5,12,5",
    ]);
    let Spec::Jaws(j) = p.spec else {
        panic!("{:?}", p.spec)
    };
    f32_eq(j.sigma0, &r["sigma0"]);
    f32_eq(j.sigma_star, &r["sigma_opt"]);
    f32_eq(j.elastic_limit, &r["sigma_l"]);
    f32_eq(j.stiffness, &r["stiffness"]);
    for (c, q) in p
        .contacts
        .iter()
        .zip(r["pair"]["points"].as_array().unwrap())
    {
        f32_eq(c.at.p[0], &q[0]);
        f32_eq(c.at.p[1], &q[1]);
    }
    // The band's ends, asked of the CLI: Q ≥ 0.9 Q* at them, < just past
    // them (unless the end is σ0 or σ_L), and never past the elastic limit.
    let (lo, hi) = (
        f64::from(p.jaw_separation.min),
        f64::from(p.jaw_separation.max),
    );
    let q_star = r["quality"].as_f64().unwrap();
    let past = lo - 1e-3;
    let at = format!("{lo},{hi},{past}");
    let r2 = cli(&[
        "deform",
        example("parts/foam_block.json").to_str().unwrap(),
        "--pair",
        "2,5,12,5",
        "--at",
        &at,
    ]);
    let q = |k: usize| r2["at"][k]["q"].as_f64().unwrap();
    let floor = 0.9 * q_star;
    assert!(
        q(0) >= floor * (1.0 - 1e-5) && q(1) >= floor * (1.0 - 1e-5),
        "{r2}"
    );
    assert!(
        q(2) < floor,
        "Q just below the band, {}: {} ≥ {floor}",
        past,
        q(2)
    );
    assert!(lo >= f64::from(j.elastic_limit) && hi <= f64::from(j.sigma0));
    // The force band is the stiffness's on the separation band, widened by a tenth.
    let k = r["stiffness"].as_f64().unwrap();
    let f_max = k * (r["sigma0"].as_f64().unwrap() - lo);
    assert!((f64::from(p.clamp_force.max) - 1.1 * f_max).abs() < 1e-6 * f_max.max(1e-9));
}

/// A contact sensed on the boundary at parameter `u`, with its true normal.
fn sensed_at(bd: &fixel_host::part::curve::Boundary, u: f64) -> Contact {
    let (q, n) = (bd.point(u), bd.normal(u));
    Contact {
        p: [q[0] as f32, q[1] as f32, 0.0],
        n: [n[0] as f32, n[1] as f32, 0.0],
    }
}

#[test]
fn a_regions_plan_is_fixel_regions_arcs_and_every_grasp_in_them_holds() {
    let p = plan_of("regions-ellipse");
    let r = cli(&["regions", example("parts/ellipse.json").to_str().unwrap()]);
    let Spec::Regions(arcs) = &p.spec else {
        panic!("{:?}", p.spec)
    };
    let pf: PartFile = fixel_host::io::load(&example("parts/ellipse.json")).unwrap();
    let Shape::Curve(bd) = pf.shape().unwrap() else {
        panic!("a curve")
    };
    let names = ["h", "k", "i", "j"];
    let intervals: Vec<[f64; 2]> = names
        .iter()
        .map(|n| {
            let v = &r["regions"][n];
            [v[0].as_f64().unwrap(), v[1].as_f64().unwrap()]
        })
        .collect();
    // Each arc runs between the curve's points at its region's ends, its
    // contact at the middle, every arc point on the curve.
    for (arc, iv) in arcs.iter().zip(&intervals) {
        let ends = [bd.point(iv[0]), bd.point(iv[1])];
        let (first, last) = (arc.points[0], arc.points[arc.points.len() - 1]);
        let near = |a: [f32; 2], b: [f64; 2]| {
            (f64::from(a[0]) - b[0]).hypot(f64::from(a[1]) - b[1]) < 1e-6
        };
        assert!(
            (near(first, ends[0]) && near(last, ends[1]))
                || (near(first, ends[1]) && near(last, ends[0])),
            "{arc:?} vs {ends:?}"
        );
        for q in &arc.points {
            let (x, y) = (f64::from(q[0]), f64::from(q[1]));
            assert!(
                (x * x + (y / 0.6).powi(2) - 1.0).abs() < 1e-6,
                "{q:?} off the ellipse"
            );
        }
    }
    // Random grasps with one contact anywhere in each region (on the true
    // curve, with its true normal): the controller's check passes, and
    // the closure LP in f64 agrees that each holds. A contact past its
    // region's end is out.
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    for _ in 0..500 {
        let mut sensed = [Contact::default(); 4];
        let mut cs = [fixel_core::Contact2 {
            p: [0.0; 2],
            n: [1.0, 0.0],
        }; 4];
        for ((s, c), iv) in sensed.iter_mut().zip(cs.iter_mut()).zip(&intervals) {
            let u = rng.random_range(iv[0]..=iv[1]);
            *s = sensed_at(&bd, u);
            *c = fixel_core::Contact2 {
                p: bd.point(u),
                n: bd.normal(u),
            };
        }
        let s = Sensed {
            contacts: &sensed,
            force: 5.0,
            jaw: 2.0,
        };
        let (ck, reason) = check::<16>(&p, &s, false);
        assert_eq!(
            (reason, ck.verdict),
            (SafeReason::None, Verdict::Form),
            "{sensed:?}"
        );
        let frame = fixel_core::Frame {
            reference: [0.0; 3],
            torque_scale: 1.0,
        };
        let g = fixel_core::Wrenches::<f64, 16>::from_planar(
            &cs,
            fixel_core::ContactModel::Frictionless,
            frame,
        )
        .unwrap();
        assert!(fixel_core::closure(&g).unwrap().is_form_closed());
        let k = rng.random_range(0..4);
        let iv = intervals[k];
        let mut out = sensed;
        out[k] = sensed_at(&bd, iv[1] + 0.15 * (iv[1] - iv[0]));
        let s = Sensed {
            contacts: &out,
            force: 5.0,
            jaw: 2.0,
        };
        assert_eq!(
            check::<16>(&p, &s, false).1,
            SafeReason::OutOfRegion { contact: k as u8 }
        );
    }
}

#[test]
fn a_vgrip_plan_is_fixel_vgrip_s_best_contracting_grip() {
    let p = plan_of("vgrip-star");
    let r = cli(&["vgrip", example("parts/vgrip_star.toml").to_str().unwrap()]);
    let g = r["grips"]
        .as_array()
        .unwrap()
        .iter()
        .find(|g| g["kind"] == "contracting")
        .unwrap();
    let Spec::VGrip(v) = p.spec else {
        panic!("{:?}", p.spec)
    };
    for k in 0..2 {
        let ab = ["a", "b"][k];
        f32_eq(v.vertices[k][0], &g[ab][0]);
        f32_eq(v.vertices[k][1], &g[ab][1]);
        f32_eq(v.centres[k][0], &g["jaw_centres"][k][0]);
        f32_eq(v.centres[k][1], &g["jaw_centres"][k][1]);
    }
    f32_eq(v.sensitivity, &g["quality"]);
    // The opening band: the jaws may relax by (1° / R) before the part turns by 1°.
    let (d, rz) = (
        g["distance"].as_f64().unwrap(),
        g["quality"].as_f64().unwrap(),
    );
    let relax = 1f64.to_radians() / rz;
    assert!((f64::from(p.jaw_separation.max) - (d + relax)).abs() < 1e-5);
    // Seated where planned: the four contacts pass the check; closure agrees.
    let sensed: Vec<Contact> = p.contacts.iter().map(|c| c.at).collect();
    let s = Sensed {
        contacts: &sensed,
        force: 5.0,
        jaw: d as f32,
    };
    let (ck, reason) = check::<16>(&p, &s, true);
    assert_eq!((reason, ck.verdict), (SafeReason::None, Verdict::Form));
}

#[test]
fn a_grasp_plan_keeps_fixel_closure_s_margin() {
    let p = plan_of("square-block");
    let r = cli(&[
        "closure",
        example("grasps/square_four_planar.toml").to_str().unwrap(),
    ]);
    f32_eq(p.planned_margin, &r["margin"]);
    assert_eq!(p.spec, Spec::Grasp);
}

#[test]
fn a_fixture_plan_is_fixel_design_s_fixture() {
    let p = plan_of("fixture-box");
    let file = example("design/box.json");
    let r = cli(&["design", file.to_str().unwrap()]);
    let input: Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let fixture = r["fixture"].as_array().unwrap();
    assert_eq!(p.contacts.len(), fixture.len());
    for (c, i) in p.contacts.iter().zip(fixture) {
        let cand = &input["candidates"][i.as_u64().unwrap() as usize];
        for k in 0..2 {
            f32_eq(c.at.p[k], &cand["p"][k]);
            f32_eq(c.at.n[k], &cand["n"][k]);
        }
    }
    let supports = r["supports"].as_array().unwrap().len() as u8;
    assert_eq!(p.spec, Spec::Fixture { supports });
    // The clamp's preload (after the locators in the design's preload list).
    let locators = r["locators"].as_array().unwrap().len();
    f32_eq(p.preload, &r["preload"][locators]);
    // Every contact where planned: held; the last support gone: named.
    let sensed: Vec<Contact> = p.contacts.iter().map(|c| c.at).collect();
    let s = Sensed {
        contacts: &sensed,
        force: p.preload,
        jaw: 1.0,
    };
    assert_eq!(check::<16>(&p, &s, true).1, SafeReason::None);
    let s = Sensed {
        contacts: &sensed[..sensed.len() - 1],
        force: p.preload,
        jaw: 1.0,
    };
    let last = (sensed.len() - 1) as u8;
    assert_eq!(
        check::<16>(&p, &s, true).1,
        SafeReason::SupportLost { contact: last }
    );
}

#[test]
fn a_sheet_plan_is_fixel_unilateral_s_fixture() {
    let p = plan_of("sheet-bracket");
    let file = example("parts/sheet_small_bracket.json");
    let r = cli(&["unilateral", file.to_str().unwrap(), "--quiet"]);
    let Spec::Sheet { jaws, supports, .. } = &p.spec else {
        panic!("{:?}", p.spec)
    };
    let primary = &r["primary"];
    for k in 0..2 {
        f32_eq(jaws.centres[k][0], &primary["jaw_centres"][k][0]);
        f32_eq(jaws.centres[k][1], &primary["jaw_centres"][k][1]);
    }
    f32_eq(jaws.vertices[0][0], &primary["a"][0]);
    f32_eq(jaws.vertices[1][1], &primary["b"][1]);
    for (c, q) in p
        .contacts
        .iter()
        .zip(primary["contacts"].as_array().unwrap())
    {
        f32_eq(c.at.p[0], &q[0]);
        f32_eq(c.at.p[1], &q[1]);
    }
    let want = r["supports"].as_array().unwrap();
    assert_eq!(supports.len(), want.len());
    for (s, q) in supports.iter().zip(want) {
        f32_eq(s[0], &q[0]);
        f32_eq(s[1], &q[1]);
    }
    // Sensed as planned, the supports pressing up under the sheet: held.
    let mut sensed: Vec<Contact> = p.contacts.iter().map(|c| c.at).collect();
    sensed.extend(supports.iter().map(|q| Contact {
        p: [q[0], q[1], 0.0],
        n: [0.0, 0.0, 1.0],
    }));
    let s = Sensed {
        contacts: &sensed,
        force: p.preload,
        jaw: 1.0,
    };
    let (ck, reason) = check::<16>(&p, &s, true);
    assert_eq!((reason, ck.verdict), (SafeReason::None, Verdict::Form));
}

/// A deform plan goes to a controller only when its barrier persisted on
/// the finer mesh: a part whose mesh is given (no size to refine) is
/// refused, though `fixel deform` finds a barrier on it.
#[test]
fn a_jaws_plan_on_an_unrefinable_mesh_is_refused() {
    let dir = std::env::temp_dir().join(format!("fixel-unrefined-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let foam = example("parts/foam_block.json");
    let m = fixel_host::io::part_file::load_mesh(&foam, None, &[]).unwrap();
    let mut part: Value = serde_json::from_str(&std::fs::read_to_string(&foam).unwrap()).unwrap();
    part["mesh"] = serde_json::json!({"nodes": m.mesh.nodes, "triangles": m.mesh.tris});
    let file = dir.join("foam_inline.json");
    std::fs::write(&file, part.to_string()).unwrap();
    let r = cli(&["deform", file.to_str().unwrap(), "--pair", "2,5,12,5"]);
    assert_eq!(r["verdict"], "unrefined", "{}", r["verdict"]);
    let mut parts = catalog("jaws-foam-block");
    if let fixel_host::service::Planned::Jaws(j) = &mut parts[0].planned {
        j.file = file.clone();
    }
    let id = parts[0].id;
    let mut planner = Planner::new(parts);
    ask(
        &mut planner,
        Message::Request(Request::PlanPart { part_id: id }),
    );
    assert!(planner.wait(Duration::from_secs(60)));
    let a = ask(
        &mut planner,
        Message::Request(Request::PlanPart { part_id: id }),
    );
    assert!(
        matches!(a, Message::Error(e) if e.code == wire::ErrorCode::NotClosed),
        "{a:?}"
    );
    let t = &planner.stats.plan_times[0];
    assert!(
        !t.ok && t.error.as_deref().is_some_and(|m| m.contains("Unrefined")),
        "{t:?}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// While a heavy plan is computed, heartbeats are answered at once and
/// plan requests get `pending`; a changed part file is replanned.
#[test]
fn heavy_plans_are_pending_meanwhile_and_replanned_when_their_file_changes() {
    let dir = std::env::temp_dir().join(format!("fixel-service-plans-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let part = dir.join("foam_block.json");
    std::fs::copy(example("parts/foam_block.json"), &part).unwrap();
    let mut parts = catalog("jaws-foam-block");
    if let fixel_host::service::Planned::Jaws(j) = &mut parts[0].planned {
        j.file = part.clone();
    }
    let id = parts[0].id;
    let mut planner = Planner::new(parts);
    assert_eq!(planner.precompute(), 1);
    let t0 = Instant::now();
    let mut worst = Duration::ZERO;
    while planner.computing() > 0 {
        let t = Instant::now();
        let a = ask(
            &mut planner,
            Message::Request(Request::Heartbeat { t_us: 1 }),
        );
        worst = worst.max(t.elapsed());
        assert!(matches!(a, Message::Ack(_)), "{a:?}");
        if planner.computing() > 0 {
            let a = ask(
                &mut planner,
                Message::Request(Request::PlanPart { part_id: id }),
            );
            assert!(
                matches!(a, Message::Pending(_)) || matches!(a, Message::Plan(_)),
                "{a:?}"
            );
        }
        assert!(t0.elapsed() < Duration::from_secs(60));
        std::thread::sleep(Duration::from_millis(2));
    }
    // A heartbeat costs microseconds; 50 ms would be a stall behind the plan.
    assert!(worst < Duration::from_millis(50), "{worst:?}");
    let Message::Plan(first) = ask(
        &mut planner,
        Message::Request(Request::PlanPart { part_id: id }),
    ) else {
        panic!("no plan")
    };
    assert_eq!(planner.replan_changed(), 0);
    // Touch the file (a later modification time): replanned, pending meanwhile.
    std::thread::sleep(Duration::from_millis(20));
    let text = std::fs::read_to_string(&part).unwrap();
    std::fs::write(&part, text + "\n").unwrap();
    let f = std::fs::File::options().append(true).open(&part).unwrap();
    f.set_modified(std::time::SystemTime::now() + Duration::from_secs(1))
        .unwrap();
    assert_eq!(planner.replan_changed(), 1);
    let a = ask(
        &mut planner,
        Message::Request(Request::PlanPart { part_id: id }),
    );
    assert!(matches!(a, Message::Pending(_)), "{a:?}");
    assert!(planner.wait(Duration::from_secs(60)));
    let Message::Plan(second) = ask(
        &mut planner,
        Message::Request(Request::PlanPart { part_id: id }),
    ) else {
        panic!("no plan")
    };
    assert_ne!(second.plan_id, first.plan_id);
    assert_eq!(second.spec, first.spec);
    assert_eq!(planner.stats.replanned_files, 1);
    assert_eq!(planner.stats.plan_times.len(), 2);
    std::fs::remove_dir_all(&dir).unwrap();
}
