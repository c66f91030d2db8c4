//! The control tick without processes: the state machine on a plan, the checks'
//! verdicts, and no heap allocation in the loop (counting global allocator).

use fixel_core::wire::{
    self, Band, Contact, Frame, MAX_FRAME, Message, Model, Plan, PlannedContact, SafeReason, Spec,
    State,
};
use fixel_firmware_sim::counting::{Counting, thread_count};
use fixel_firmware_sim::{Controller, LinkView, Scenario, Sensors, check_grasp};

#[global_allocator]
static GLOBAL: Counting = Counting;

fn scenario(faults: &str) -> Scenario {
    serde_json::from_str(&format!(
        r#"{{"part": {{"id": 7}}, "gripper": {{"open_separation": 2.4, "speed": 2.0, "force_rate": 50.0}},
            "noise": {{"position": 0.001, "normal": 0.002, "force": 0.05, "seed": 3}},
            "faults": {faults}}}"#
    ))
    .unwrap()
}

/// The bundled square grasp, as the planner plans it (t* = 0.25 for this grasp).
fn plan() -> Plan {
    let mut contacts = heapless::Vec::new();
    for (p, n) in [
        ([-1.0, 0.5], [1.0, 0.0]),
        ([1.0, -0.5], [-1.0, 0.0]),
        ([0.5, -1.0], [0.0, 1.0]),
        ([-0.5, 1.0], [0.0, -1.0]),
    ] {
        contacts
            .push(PlannedContact {
                at: Contact {
                    p: [p[0], p[1], 0.0],
                    n: [n[0], n[1], 0.0],
                },
                radius: 0.05,
                min_cos: 0.98,
            })
            .unwrap();
    }
    Plan {
        part_id: 7,
        plan_id: 1,
        dim: 2,
        model: Model::Frictionless,
        torque_scale: 1.0,
        contacts,
        jaw_separation: Band {
            min: 1.98,
            max: 2.02,
        },
        preload: 5.0,
        clamp_force: Band {
            min: 2.0,
            max: 20.0,
        },
        planned_margin: 0.25,
        min_margin: 0.075,
        min_sigma: 0.0,
        valid_ms: 100_000,
        spec: Spec::Grasp,
    }
}

#[test]
fn checks_on_the_nominal_grasp_and_on_broken_ones() {
    let p = plan();
    let nominal: Vec<Contact> = p.contacts.iter().map(|c| c.at).collect();
    let (ck, fail) = check_grasp(&p, &nominal, 5.0, 2.0, true);
    assert_eq!(fail, SafeReason::None);
    assert!(
        (ck.margin - 0.25).abs() < 1e-5,
        "t* of the square grasp is 1/4: {}",
        ck.margin
    );
    // A contact moved out of its region (but the grasp still closed): out_of_region.
    let mut moved = nominal.clone();
    moved[2].p[0] += 0.06;
    let (_, fail) = check_grasp(&p, &moved, 5.0, 2.0, true);
    assert_eq!(fail, SafeReason::OutOfRegion { contact: 2 });
    // One contact lost: three frictionless contacts cannot close a planar part.
    let (ck, fail) = check_grasp(&p, &nominal[..3], 5.0, 2.0, true);
    assert_eq!(fail, SafeReason::ContactLost);
    assert_eq!(ck.margin, 0.0);
    // Force outside its band while holding.
    let (_, fail) = check_grasp(&p, &nominal, 25.0, 2.0, true);
    assert_eq!(fail, SafeReason::ForceLimit);
}

#[test]
fn the_control_loop_reaches_hold_and_never_allocates() {
    let s = scenario("[]");
    let mut ctl = Controller::new(&s);
    let mut world = Sensors::new(&s);
    ctl.set_plan(plan(), 0);
    let mut buf = [0u8; MAX_FRAME];
    let before = thread_count();
    let mut path = heapless::Vec::<State, 8>::new();
    for k in 0..3000u64 {
        let out = ctl.tick(k, LinkView::default(), &mut world);
        if let Some((_, to, _)) = out.transition {
            let _ = path.push(to);
        }
        let t = Frame {
            request_id: k as u32,
            msg: Message::Telemetry(ctl.telemetry(&world, 0)),
        };
        let bytes = wire::encode(&t, &mut buf).unwrap();
        assert!(wire::decode(bytes).is_ok());
    }
    let allocs = thread_count() - before;
    assert_eq!(allocs, 0, "the control loop allocated {allocs} times");
    assert_eq!(
        path.as_slice(),
        &[State::Approach, State::Grasp, State::Hold]
    );
    assert_eq!(ctl.state, State::Hold);
    assert!(
        ctl.worst_margin > 0.2 && ctl.worst_margin < 0.26,
        "{}",
        ctl.worst_margin
    );
}

#[test]
fn link_loss_goes_safe_and_recovers_but_a_failed_check_latches() {
    let s = scenario(r#"[{"kind": "lose_contact", "at_ms": 2000, "contact": 1}]"#);
    let mut ctl = Controller::new(&s);
    let mut world = Sensors::new(&s);
    ctl.set_plan(plan(), 0);
    for k in 0..1000 {
        ctl.tick(k, LinkView::default(), &mut world);
    }
    assert_eq!(ctl.state, State::Hold);
    let gone = LinkView {
        planner_gone: true,
        ..LinkView::default()
    };
    ctl.tick(1000, gone, &mut world);
    assert_eq!(
        (ctl.state, ctl.reason),
        (State::Safe, SafeReason::PlannerGone)
    );
    ctl.tick(1001, LinkView::default(), &mut world);
    assert_eq!(
        ctl.state,
        State::Grasp,
        "link back: re-check before holding"
    );
    ctl.tick(1002, LinkView::default(), &mut world);
    assert_eq!(ctl.state, State::Hold);
    assert_eq!(ctl.safety_violations, 0);
    for k in 1003..2100 {
        ctl.tick(k, LinkView::default(), &mut world);
    }
    assert_eq!(
        (ctl.state, ctl.reason),
        (State::Safe, SafeReason::ContactLost)
    );
    for k in 2100..2200 {
        ctl.tick(k, LinkView::default(), &mut world);
    }
    assert_eq!(ctl.state, State::Safe, "a failed check stays latched");
    assert_eq!(ctl.safety_violations, 1);
}
