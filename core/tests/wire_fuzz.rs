//! Fuzzing the frame decoder: more than 10^6 random and mutated frames.
//!
//! Every input must decode to a valid frame or a typed error, never panic;
//! every accepted frame must pass validation again, re-encode, and decode to
//! itself (so nothing out of range slips through the decoder).

use fixel_core::wire::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn unit(rng: &mut ChaCha8Rng, dim: u8) -> [f32; 3] {
    loop {
        let mut v = [
            rng.random_range(-1.0f32..1.0),
            rng.random_range(-1.0f32..1.0),
            0.0,
        ];
        if dim == 3 {
            v[2] = rng.random_range(-1.0f32..1.0);
        }
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if l > 0.1 {
            return [v[0] / l, v[1] / l, v[2] / l];
        }
    }
}

fn contact(rng: &mut ChaCha8Rng, dim: u8) -> Contact {
    let mut p = [0.0f32; 3];
    for x in p.iter_mut().take(dim as usize) {
        *x = rng.random_range(-2.0f32..2.0);
    }
    Contact {
        p,
        n: unit(rng, dim),
    }
}

fn model(rng: &mut ChaCha8Rng, dim: u8) -> Model {
    match rng.random_range(0..3) {
        0 => Model::Frictionless,
        1 => Model::Coulomb {
            mu: rng.random_range(0.0f32..1.0),
            edges: rng.random_range(3..=16),
        },
        _ if dim == 3 => Model::SoftFinger {
            mu: rng.random_range(0.0f32..1.0),
            edges: rng.random_range(3..=16),
            torsion: rng.random_range(0.0f32..0.1),
        },
        _ => Model::Frictionless,
    }
}

/// A spec of a random kind for a random plan, with the plan made to fit it
/// (planar, the spec's contact count, frictionless for regions, bands in order).
fn with_spec(rng: &mut ChaCha8Rng, mut p: Plan) -> Plan {
    let kind = rng.random_range(0..6);
    if kind == 0 {
        return p;
    }
    if kind == 4 {
        let supports = rng.random_range(0..p.contacts.len()) as u8;
        p.spec = Spec::Fixture { supports };
        return p;
    }
    let n = if kind == 2 { 2 } else { 4 };
    p.dim = 2;
    p.model = Model::Frictionless;
    p.contacts.clear();
    for _ in 0..n {
        p.contacts
            .push(PlannedContact {
                at: contact(rng, 2),
                radius: rng.random_range(0.001f32..1.0),
                min_cos: rng.random_range(-1.0f32..1.0),
            })
            .unwrap();
    }
    let mut pt = || {
        [
            rng.random_range(-2.0f32..2.0),
            rng.random_range(-2.0f32..2.0),
        ]
    };
    p.spec = match kind {
        1 => {
            let mut arcs = heapless::Vec::new();
            for _ in 0..4 {
                let mut points = heapless::Vec::new();
                for _ in 0..MAX_ARC_POINTS {
                    points.push(pt()).unwrap();
                }
                let arc = Arc {
                    points,
                    tol: 0.01,
                    min_cos: 0.9,
                };
                arcs.push(arc).unwrap();
            }
            Spec::Regions(arcs)
        }
        2 => {
            let b = p.jaw_separation;
            Spec::Jaws(Jaws {
                sigma0: b.max + 1.0,
                sigma_star: 0.5 * (b.min + b.max),
                elastic_limit: 0.5 * b.min,
                stiffness: 3.0,
                quality_fraction: 0.9,
            })
        }
        3 => Spec::VGrip(VGrip {
            vertices: [pt(), pt()],
            centres: [pt(), pt()],
            radius: 0.1,
            seat_tol: 0.05,
            sensitivity: 2.0,
        }),
        _ => Spec::Sheet {
            jaws: VGrip {
                vertices: [pt(), pt()],
                centres: [pt(), pt()],
                radius: 0.1,
                seat_tol: 0.05,
                sensitivity: 2.0,
            },
            supports: (0..MAX_SUPPORTS).map(|_| pt()).collect(),
            support_tol: 0.2,
        },
    };
    p
}

fn valid_frame(rng: &mut ChaCha8Rng) -> Frame {
    let dim = if rng.random_bool(0.5) { 2 } else { 3 };
    let n = rng.random_range(1..=MAX_CONTACTS);
    let msg = match rng.random_range(0..9) {
        0 => Message::Request(Request::PlanPart {
            part_id: rng.random(),
        }),
        1 => {
            let mut contacts = heapless::Vec::new();
            for _ in 0..n {
                contacts.push(contact(rng, dim)).unwrap();
            }
            Message::Request(Request::PlanContacts(ContactSet {
                dim,
                model: model(rng, dim),
                torque_scale: rng.random_range(0.1f32..10.0),
                contacts,
            }))
        }
        2 => Message::Request(Request::Replan {
            part_id: rng.random(),
            reason: [
                ReplanReason::Expired,
                ReplanReason::CheckFailed,
                ReplanReason::Reconnect,
            ][rng.random_range(0..3)],
        }),
        3 => Message::Request(Request::Heartbeat { t_us: rng.random() }),
        4 => {
            let mut contacts = heapless::Vec::new();
            for _ in 0..n {
                contacts
                    .push(PlannedContact {
                        at: contact(rng, dim),
                        radius: rng.random_range(0.001f32..1.0),
                        min_cos: rng.random_range(-1.0f32..1.0),
                    })
                    .unwrap();
            }
            let lo = rng.random_range(0.0f32..10.0);
            let hi = lo + rng.random_range(0.0f32..10.0);
            let plan = Plan {
                part_id: rng.random(),
                plan_id: rng.random(),
                dim,
                model: model(rng, dim),
                torque_scale: 1.0,
                contacts,
                jaw_separation: Band { min: 0.5, max: 2.0 },
                preload: (lo + hi) / 2.0,
                clamp_force: Band { min: lo, max: hi },
                planned_margin: rng.random_range(0.0f32..0.5),
                min_margin: rng.random_range(0.0f32..0.5),
                min_sigma: rng.random_range(0.0f32..1.0),
                valid_ms: rng.random_range(1..10_000),
                spec: Spec::Grasp,
            };
            Message::Plan(with_spec(rng, plan))
        }
        7 => Message::Pending(Pending {
            part_id: rng.random(),
            retry_ms: rng.random_range(1..1000),
            elapsed_ms: rng.random(),
        }),
        5 => Message::Ack(Ack {
            t_us: rng.random(),
            cached_plans: rng.random(),
        }),
        6 => {
            let mut sensed = heapless::Vec::new();
            for _ in 0..n {
                sensed.push(contact(rng, dim)).unwrap();
            }
            let state = State::ALL[rng.random_range(0..5)];
            Message::Telemetry(Telemetry {
                tick: rng.random(),
                state,
                reason: if state == State::Safe {
                    [
                        SafeReason::OutOfRegion {
                            contact: rng.random_range(0..MAX_CONTACTS as u8),
                        },
                        SafeReason::NotSeated {
                            jaw: rng.random_range(0..2),
                        },
                        SafeReason::ElasticLimit,
                        SafeReason::CrossCheck,
                        SafeReason::PlanLate,
                        SafeReason::SupportLost {
                            contact: rng.random_range(0..MAX_CONTACTS as u8),
                        },
                    ][rng.random_range(0..6)]
                } else {
                    SafeReason::None
                },
                plan_id: rng.random(),
                jaw: rng.random_range(0.0f32..3.0),
                sensed,
                checks: Checks {
                    verdict: Verdict::Relative {
                        rank: rng.random_range(1..=6),
                    },
                    margin: rng.random_range(0.0f32..0.5),
                    margin_slack: rng.random_range(-0.5f32..0.5),
                    sigma_min: rng.random_range(0.0f32..2.0),
                    region_slack: rng.random_range(-1.0f32..1.0),
                    force: rng.random_range(0.0f32..50.0),
                },
                deadline_misses: rng.random(),
            })
        }
        _ => Message::Error(ErrorReply {
            code: ErrorCode::BadFrame,
            detail: rng.random(),
        }),
    };
    Frame {
        request_id: rng.random(),
        msg,
    }
}

fn mutate(rng: &mut ChaCha8Rng, bytes: &mut Vec<u8>) {
    for _ in 0..rng.random_range(1..=4) {
        match rng.random_range(0..6) {
            0 if !bytes.is_empty() => {
                let i = rng.random_range(0..bytes.len());
                bytes[i] ^= 1 << rng.random_range(0..8);
            }
            1 if !bytes.is_empty() => {
                let i = rng.random_range(0..bytes.len());
                bytes[i] = rng.random();
            }
            2 => {
                let k = rng.random_range(0..=bytes.len());
                bytes.truncate(k);
            }
            3 => {
                let i = rng.random_range(0..=bytes.len());
                bytes.insert(i, rng.random());
            }
            4 if !bytes.is_empty() => {
                // Interesting values: 0xff (varint continuation), 0x80, NaN / inf bytes.
                let i = rng.random_range(0..bytes.len());
                bytes[i] = [0x00, 0x7f, 0x80, 0xff, 0xc0][rng.random_range(0..5)];
            }
            _ if bytes.len() > 1 => {
                let i = rng.random_range(0..bytes.len());
                bytes.remove(i);
            }
            _ => {}
        }
    }
}

/// Whatever `decode` accepted must be valid and round-trip exactly.
fn check_accepted(f: &Frame) {
    f.msg.validate().expect("accepted frame fails validation");
    let mut buf = [0u8; MAX_FRAME];
    let bytes = encode(f, &mut buf).expect("accepted frame does not re-encode");
    assert!(bytes.len() <= MAX_FRAME);
    assert_eq!(&decode(bytes).expect("re-encoded frame rejected"), f);
}

#[test]
fn one_million_random_and_mutated_frames_never_panic() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_f1e1);
    let mut buf = [0u8; MAX_FRAME];
    let (mut accepted, mut rejected) = (0u64, 0u64);
    let total = 1_200_000u64;
    for i in 0..total {
        let bytes: Vec<u8> = if i % 3 == 0 {
            // Pure random bytes: mostly short, sometimes with a valid header in front.
            let len = rng.random_range(0..64usize);
            let mut v: Vec<u8> = (0..len).map(|_| rng.random()).collect();
            if rng.random_bool(0.5) && !v.is_empty() {
                v[0] = PROTOCOL_VERSION as u8;
                if v.len() > 1 {
                    // a kind code, or a byte next to one
                    let codes = [1u8, 2, 3, 4, 16, 17, 18, 32, 48, 0, 5, 15, 19, 33];
                    v[1] = codes[rng.random_range(0..codes.len())];
                }
            }
            v
        } else {
            let f = valid_frame(&mut rng);
            let enc = encode(&f, &mut buf)
                .expect("generated frame must encode")
                .to_vec();
            assert_eq!(decode(&enc).as_ref(), Ok(&f), "valid frame must round-trip");
            let mut v = enc;
            mutate(&mut rng, &mut v);
            v
        };
        match decode(&bytes) {
            Ok(f) => {
                accepted += 1;
                check_accepted(&f);
            }
            Err(e) => {
                rejected += 1;
                // Every error has a stable code.
                assert!((1..=7).contains(&e.code()));
            }
        }
    }
    assert_eq!(accepted + rejected, total);
    // Mutations of valid frames keep a fair share decodable (bit flips in floats),
    // and random bytes are mostly rejected: both paths were exercised.
    assert!(accepted > 10_000, "accepted {accepted}");
    assert!(rejected > 100_000, "rejected {rejected}");
}

#[test]
fn oversized_and_every_truncation_of_a_full_plan() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut buf = [0u8; MAX_FRAME];
    let mut biggest = 0;
    for _ in 0..2000 {
        let f = valid_frame(&mut rng);
        let bytes = encode(&f, &mut buf).unwrap().to_vec();
        biggest = biggest.max(bytes.len());
        for k in 0..bytes.len() {
            match decode(&bytes[..k]) {
                Err(WireError::Truncated) => {}
                // A prefix can be a complete smaller frame only if the body ends there; it cannot
                // here since every body is decoded to its end, so anything else is a bug.
                other => panic!("prefix {k} of {} bytes: {other:?}", bytes.len()),
            }
        }
    }
    assert!(biggest <= MAX_FRAME, "largest frame {biggest}");
    let mut long = vec![PROTOCOL_VERSION as u8; MAX_FRAME + 1];
    long[1] = 0;
    assert_eq!(decode(&long), Err(WireError::TooLong));
}
