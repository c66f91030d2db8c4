//! A bare iceoryx2 request/response round trip: a second process echoes each
//! request's bytes back, with no decoding, planning or encoding, so that the
//! link's own cost can be told apart from fixel's work on top of it.
//!
//! Both ends use the same `[u8]` service settings as the plan service, on a
//! service of their own ([`SERVICE`]). With [`Wait::Event`] the ends also
//! notify each other through two iceoryx2 event services (iceoryx2 0.10's
//! request/response ports have no wake-up of their own): the server waits
//! in a `WaitSet` on a `Listener` of [`REQUEST_SENT`], the client on a
//! `Listener` of [`RESPONSE_SENT`].

use super::wait::{GIVE_UP, Wait, poll_until};
use super::{internal, ns_per_call, ready};
use crate::error::CliError;
use crate::service::{Poll, ServerWait, domain_config};
use fixel_link::PlanService;
use iceoryx2::port::client::Client as IxClient;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use std::io::Read;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The echo service.
pub const SERVICE: &str = "fixel/bench/bare";
/// Event: a request was sent (client → server).
pub const REQUEST_SENT: &str = "fixel/bench/bare/request-sent";
/// Event: a response was sent (server → client).
pub const RESPONSE_SENT: &str = "fixel/bench/bare/response-sent";

/// The bare echo: a request/response service of byte frames like the plan
/// service, with iceoryx2's default limits.
fn open(node: &Node<ipc::Service>) -> Result<PlanService, CliError> {
    node.service_builder(&SERVICE.try_into().map_err(internal)?)
        .request_response::<[u8], [u8]>()
        .open_or_create()
        .map_err(internal)
}

fn event(
    node: &Node<ipc::Service>,
    name: &str,
) -> Result<iceoryx2::service::port_factory::event::PortFactory<ipc::Service>, CliError> {
    node.service_builder(&name.try_into().map_err(internal)?)
        .event()
        .open_or_create()
        .map_err(internal)
}

type Topic =
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, [u8], ()>;

/// Requests of the publish/subscribe pair (client → server).
pub const PAIR_OUT: &str = "fixel/bench/bare/pair-out";
/// Answers of the publish/subscribe pair (server → client).
pub const PAIR_BACK: &str = "fixel/bench/bare/pair-back";

fn topic(node: &Node<ipc::Service>, name: &str) -> Result<Topic, CliError> {
    node.service_builder(&name.try_into().map_err(internal)?)
        .publish_subscribe::<[u8]>()
        .open_or_create()
        .map_err(internal)
}

fn publisher(t: &Topic) -> Result<fixel_link::FramePublisher, CliError> {
    fixel_link::frame_publisher(t).map_err(internal)
}

/// Publishes `bytes`.
fn publish(p: &Publisher<ipc::Service, [u8], ()>, bytes: &[u8]) -> Result<(), CliError> {
    p.loan_slice_uninit(bytes.len())
        .map_err(internal)?
        .write_from_slice(bytes)
        .send()
        .map_err(internal)?;
    Ok(())
}

fn node(domain: &str) -> Result<Node<ipc::Service>, CliError> {
    NodeBuilder::new()
        .config(&domain_config(Some(domain))?)
        .create::<ipc::Service>()
        .map_err(internal)
}

/// A flag set when standard input reaches end of file (the parent's stop).
fn stop_on_stdin_eof() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    std::thread::spawn(move || {
        let mut sink = [0u8; 64];
        while matches!(std::io::stdin().read(&mut sink), Ok(n) if n > 0) {}
        flag.store(true, Ordering::Relaxed);
    });
    stop
}

/// The echoing process: runs until its standard input closes.
pub fn serve(domain: &str, wait: Wait) -> Result<(), CliError> {
    let node = node(domain)?;
    let rr = open(&node)?;
    let server = fixel_link::frame_server(&rr).map_err(internal)?;
    let stop = stop_on_stdin_eof();
    // Answers every pending request; true if there was one.
    let echo = || -> Result<bool, CliError> {
        let mut any = false;
        while let Some(req) = server.receive().map_err(internal)? {
            any = true;
            let resp = req
                .loan_slice_uninit(req.payload().len())
                .map_err(internal)?;
            resp.write_from_slice(req.payload())
                .send()
                .map_err(internal)?;
        }
        Ok(any)
    };
    match wait {
        Wait::Poll(p) => {
            ready(serde_json::json!({}))?;
            let mut w = ServerWait::new(p);
            while !stop.load(Ordering::Relaxed) {
                w.pass(echo()?);
            }
        }
        Wait::Event => {
            let listener = event(&node, REQUEST_SENT)?
                .listener_builder()
                .create()
                .map_err(internal)?;
            let notifier = event(&node, RESPONSE_SENT)?
                .notifier_builder()
                .create()
                .map_err(internal)?;
            let ws = WaitSetBuilder::new()
                .create::<ipc::Service>()
                .map_err(internal)?;
            let _guard = ws.attach_notification(&listener).map_err(internal)?;
            ready(serde_json::json!({}))?;
            while !stop.load(Ordering::Relaxed) {
                ws.wait_and_process_once_with_timeout(
                    |_| {
                        // Consume the notification (it is level-triggered).
                        let _ = listener.try_wait(|_| {});
                        CallbackProgression::Continue
                    },
                    Duration::from_millis(10),
                )
                .map_err(internal)?;
                if echo()? {
                    notifier.notify().map_err(internal)?;
                }
            }
        }
        Wait::Block => return Err(internal("iceoryx2 has no blocking receive")),
    }
    Ok(())
}

/// The timing end: a client of the echo service in its own node.
pub struct Client {
    client: IxClient<ipc::Service, [u8], (), [u8], ()>,
    wake: Option<(Notifier<ipc::Service>, Listener<ipc::Service>)>,
    poll: Poll,
    _node: Node<ipc::Service>,
}

impl Client {
    /// Connects in `domain`, waiting by `wait`.
    pub fn connect(domain: &str, wait: Wait) -> Result<Self, CliError> {
        let node = node(domain)?;
        let client = fixel_link::frame_client(&open(&node)?).map_err(internal)?;
        let (wake, poll) = match wait {
            Wait::Poll(p) => (None, p),
            Wait::Event => {
                let n = event(&node, REQUEST_SENT)?
                    .notifier_builder()
                    .create()
                    .map_err(internal)?;
                let l = event(&node, RESPONSE_SENT)?
                    .listener_builder()
                    .create()
                    .map_err(internal)?;
                (Some((n, l)), Poll::Yield)
            }
            Wait::Block => return Err(internal("iceoryx2 has no blocking receive")),
        };
        Ok(Client {
            client,
            wake,
            poll,
            _node: node,
        })
    }

    /// One round trip of `req`: returns when the echo arrived, after
    /// checking that it is `req`.
    pub fn round_trip(&self, req: &[u8]) -> Result<Instant, CliError> {
        let pending = self
            .client
            .loan_slice_uninit(req.len())
            .map_err(internal)?
            .write_from_slice(req)
            .send()
            .map_err(internal)?;
        let resp = match &self.wake {
            None => poll_until(self.poll, || pending.receive())
                .map_err(internal)?
                .ok_or_else(|| internal("no echo in 5 s"))?,
            Some((notifier, listener)) => {
                notifier.notify().map_err(internal)?;
                loop {
                    if let Some(r) = pending.receive().map_err(internal)? {
                        break r;
                    }
                    if listener.timed_wait(|_| {}, GIVE_UP).map_err(internal)? == 0 {
                        return Err(internal("no echo event in 5 s"));
                    }
                }
            }
        };
        let at = Instant::now();
        if resp.payload() != req {
            return Err(internal("the echo differs from the request"));
        }
        Ok(at)
    }
}

/// The cost of iceoryx2's own work in one request/response round trip with
/// no waiting at all: a client and a server in this thread, `k` times
/// loan + send, receive + loan + send, receive. Returns ns per round trip
/// (the floor under any two-process round trip, whatever the waiting).
pub fn in_thread_round_trip_ns(domain: &str, req: &[u8], k: u32) -> Result<f64, CliError> {
    let node = node(domain)?;
    let rr = open(&node)?;
    let server = fixel_link::frame_server(&rr).map_err(internal)?;
    let client = fixel_link::frame_client(&rr).map_err(internal)?;
    let once = || -> Result<(), CliError> {
        let pending = client
            .loan_slice_uninit(req.len())
            .map_err(internal)?
            .write_from_slice(req)
            .send()
            .map_err(internal)?;
        let r = server
            .receive()
            .map_err(internal)?
            .ok_or_else(|| internal("request not visible"))?;
        r.loan_slice_uninit(r.payload().len())
            .map_err(internal)?
            .write_from_slice(r.payload())
            .send()
            .map_err(internal)?;
        drop(r);
        pending
            .receive()
            .map_err(internal)?
            .ok_or_else(|| internal("response not visible"))?;
        Ok(())
    };
    ns_per_call(k, once)
}

/// The same floor for a round trip built from two publish/subscribe services
/// instead of one request/response service (request out on one, answer back
/// on the other): ns per round trip, for comparison.
pub fn in_thread_pubsub_round_trip_ns(domain: &str, req: &[u8], k: u32) -> Result<f64, CliError> {
    let node = node(domain)?;
    let (out, back) = (topic(&node, PAIR_OUT)?, topic(&node, PAIR_BACK)?);
    let (p_out, p_back) = (publisher(&out)?, publisher(&back)?);
    let s_out = out.subscriber_builder().create().map_err(internal)?;
    let s_back = back.subscriber_builder().create().map_err(internal)?;
    ns_per_call(k, || {
        publish(&p_out, req)?;
        let r = s_out
            .receive()
            .map_err(internal)?
            .ok_or_else(|| internal("sample not visible"))?;
        publish(&p_back, r.payload())?;
        drop(r);
        s_back
            .receive()
            .map_err(internal)?
            .ok_or_else(|| internal("answer not visible"))?;
        Ok(())
    })
}

/// The echoing process of the publish/subscribe pair: answers every sample
/// of [`PAIR_OUT`] on [`PAIR_BACK`], polling by `poll`, until its standard
/// input closes.
pub fn serve_pair(domain: &str, poll: Poll) -> Result<(), CliError> {
    let node = node(domain)?;
    let sub = topic(&node, PAIR_OUT)?
        .subscriber_builder()
        .create()
        .map_err(internal)?;
    let back = publisher(&topic(&node, PAIR_BACK)?)?;
    let stop = stop_on_stdin_eof();
    ready(serde_json::json!({}))?;
    let mut w = ServerWait::new(poll);
    while !stop.load(Ordering::Relaxed) {
        let mut any = false;
        while let Some(s) = sub.receive().map_err(internal)? {
            any = true;
            publish(&back, s.payload())?;
        }
        w.pass(any);
    }
    Ok(())
}

/// The timing end of the publish/subscribe pair.
pub struct PairClient {
    out: Publisher<ipc::Service, [u8], ()>,
    back: Subscriber<ipc::Service, [u8], ()>,
    poll: Poll,
    _node: Node<ipc::Service>,
}

impl PairClient {
    /// Connects in `domain`, polling by `poll`.
    pub fn connect(domain: &str, poll: Poll) -> Result<Self, CliError> {
        let node = node(domain)?;
        let out = publisher(&topic(&node, PAIR_OUT)?)?;
        let back = topic(&node, PAIR_BACK)?
            .subscriber_builder()
            .create()
            .map_err(internal)?;
        Ok(PairClient {
            out,
            back,
            poll,
            _node: node,
        })
    }

    /// One round trip of `req`, as [`Client::round_trip`].
    pub fn round_trip(&self, req: &[u8]) -> Result<Instant, CliError> {
        publish(&self.out, req)?;
        let s = poll_until(self.poll, || self.back.receive())
            .map_err(internal)?
            .ok_or_else(|| internal("no echo in 5 s"))?;
        let at = Instant::now();
        if s.payload() != req {
            return Err(internal("the echo differs from the request"));
        }
        Ok(at)
    }
}
