//! A stream of random, truncated and oversized frames at a running planner:
//! it must answer every one (an error frame for each bad one), keep answering
//! valid requests correctly in between, and stay up.

use fixel_core::wire::{self, ErrorCode, Frame, MAX_FRAME, Message, Request};
use fixel_tests::ipc::{Domain, Proc, planner_stats};
use iceoryx2::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::{Duration, Instant};

type Client = iceoryx2::port::client::Client<ipc::Service, [u8], (), [u8], ()>;

fn round_trip(client: &Client, bytes: &[u8]) -> Vec<u8> {
    let req = client.loan_slice_uninit(bytes.len()).expect("loan");
    let pending = req.write_from_slice(bytes).send().expect("send");
    let t = Instant::now();
    loop {
        if let Some(r) = pending.receive().expect("receive") {
            return r.payload().to_vec();
        }
        assert!(
            t.elapsed() < Duration::from_secs(5),
            "no answer to a {}-byte frame",
            bytes.len()
        );
        std::thread::yield_now();
    }
}

#[test]
fn ipc_hostile_frames_are_answered_with_errors_and_valid_requests_still_served() {
    let d = Domain::new("hostile");
    let sc = d.scenario("s.json", |_| {});
    let planner = Proc::planner(&d, &sc);

    let config = fixel_link::domain_config(Some(&d.name)).unwrap();
    let node = NodeBuilder::new()
        .config(&config)
        .create::<ipc::Service>()
        .unwrap();
    let service = fixel_link::open_plan_service(&node).unwrap();
    let client = service
        .client_builder()
        .initial_max_slice_len(4 * MAX_FRAME)
        .allocation_strategy(AllocationStrategy::Static)
        .create()
        .unwrap();

    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut buf = [0u8; MAX_FRAME];
    let valid_plan_req = wire::encode(
        &Frame {
            request_id: 5,
            msg: Message::Request(Request::PlanPart { part_id: 7 }),
        },
        &mut buf,
    )
    .unwrap()
    .to_vec();
    let (mut bad, mut good) = (0u64, 0u64);
    let n = 5000u32;
    for i in 0..n {
        let frame: Vec<u8> = match i % 5 {
            0 => (0..rng.random_range(1..64)).map(|_| rng.random()).collect(),
            1 => valid_plan_req[..rng.random_range(1..valid_plan_req.len())].to_vec(),
            2 => {
                let mut v = valid_plan_req.clone();
                let k = rng.random_range(0..v.len());
                v[k] ^= 1 << rng.random_range(0..8);
                v
            }
            3 => vec![1u8; rng.random_range(MAX_FRAME + 1..4 * MAX_FRAME)],
            _ => {
                // A valid heartbeat: it must be answered with an ack echoing it.
                let f = Frame {
                    request_id: i,
                    msg: Message::Request(Request::Heartbeat {
                        t_us: u64::from(i) * 7,
                    }),
                };
                wire::encode(&f, &mut buf).unwrap().to_vec()
            }
        };
        let expect_valid = wire::decode(&frame);
        let answer = round_trip(&client, &frame);
        let a = wire::decode(&answer).expect("the planner's answers always decode");
        match expect_valid {
            Err(e) => {
                bad += 1;
                match a.msg {
                    Message::Error(r) => {
                        assert_eq!(r.code, ErrorCode::BadFrame);
                        assert_eq!(r.detail, e.code());
                    }
                    other => panic!("bad frame {frame:?} answered with {other:?}"),
                }
            }
            Ok(f) => {
                good += 1;
                assert_eq!(a.request_id, f.request_id);
                match (&f.msg, &a.msg) {
                    (Message::Request(Request::Heartbeat { t_us }), Message::Ack(ack)) => {
                        assert_eq!(ack.t_us, *t_us)
                    }
                    (Message::Request(Request::PlanPart { part_id }), Message::Plan(p)) => {
                        assert_eq!(p.part_id, *part_id)
                    }
                    // A mutated frame can be a valid request for another part: an error is right.
                    (Message::Request(Request::PlanPart { .. }), Message::Error(e)) => {
                        assert_eq!(e.code, ErrorCode::UnknownPart)
                    }
                    (Message::Request(_), _) => {}
                    (_, Message::Error(e)) => assert_eq!(e.code, ErrorCode::NotARequest),
                    (q, r) => panic!("{q:?} answered with {r:?}"),
                }
            }
        }
        // Interleave a valid plan request: still answered with the cached plan.
        if i % 250 == 0 {
            let a = wire::decode(&round_trip(&client, &valid_plan_req)).unwrap();
            assert!(
                matches!(a.msg, Message::Plan(ref p) if p.part_id == 7),
                "{a:?}"
            );
        }
    }
    assert!(bad > 3000 && good > 900, "bad {bad} good {good}");
    drop(client);
    drop(service);
    drop(node);
    let (code, lines) = planner.finish(Duration::from_secs(20));
    assert_eq!(code, Some(0), "the planner survived and exited cleanly");
    let p = planner_stats(&lines);
    assert_eq!(p["bad_frames"].as_u64().unwrap(), bad, "{p}");
    assert_eq!(d.wait_clean(), Vec::<std::path::PathBuf>::new());
}
