//! The controller link's iceoryx2 services, declared once.
//!
//! The planner (`fixel serve`, `fixel bench-link`), the simulated controller
//! (`fixel-firmware-sim`) and the cross-process tests all open the same two
//! services. iceoryx2 refuses to connect ports whose service settings
//! disagree, so every process opens them through these functions, with the
//! limits of [`fixel_core::wire::limits`], and their settings cannot drift
//! apart. The names are [`SERVICE_PLAN`] and [`SERVICE_TELEMETRY`]; each
//! domain (a file-name prefix of every shared resource) is a separate link.

use fixel_core::wire::{MAX_FRAME, PLANNER_NODE, SERVICE_PLAN, SERVICE_TELEMETRY, limits};
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::{publish_subscribe, request_response};

/// The plan service: requests and responses are byte frames (postcard, at
/// most [`fixel_core::wire::MAX_FRAME`] bytes).
pub type PlanService = request_response::PortFactory<ipc::Service, [u8], (), [u8], ()>;

/// The telemetry service: the controller publishes byte frames, the planner
/// subscribes.
pub type TelemetryService = publish_subscribe::PortFactory<ipc::Service, [u8], ()>;

/// A server of byte frames on the plan service.
pub type FrameServer = iceoryx2::port::server::Server<ipc::Service, [u8], (), [u8], ()>;
/// A client of byte frames on the plan service.
pub type FrameClient = iceoryx2::port::client::Client<ipc::Service, [u8], (), [u8], ()>;
/// A publisher of byte frames (telemetry).
pub type FramePublisher = iceoryx2::port::publisher::Publisher<ipc::Service, [u8], ()>;

/// What went wrong opening the link, as iceoryx2 said it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LinkError(pub String);

impl core::fmt::Display for LinkError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "iceoryx2: {}", self.0)
    }
}

impl std::error::Error for LinkError {}

fn link_err(e: impl core::fmt::Debug) -> LinkError {
    LinkError(format!("{e:?}"))
}

/// The iceoryx2 configuration of a domain: `None` is iceoryx2's default
/// prefix. A domain that is not a valid file-name prefix is an error that
/// names it.
pub fn domain_config(domain: Option<&str>) -> Result<Config, LinkError> {
    let mut config = Config::global_config().clone();
    if let Some(d) = domain {
        config.global.prefix = FileName::new(d.as_bytes()).map_err(|e| {
            LinkError(format!(
                "domain `{d}`: not a valid file name prefix ({e:?})"
            ))
        })?;
    }
    Ok(config)
}

/// Opens (or creates) the plan request/response service.
pub fn open_plan_service(node: &Node<ipc::Service>) -> Result<PlanService, LinkError> {
    node.service_builder(&SERVICE_PLAN.try_into().map_err(link_err)?)
        .request_response::<[u8], [u8]>()
        .max_clients(limits::MAX_CLIENTS)
        .max_servers(limits::MAX_SERVERS)
        .max_active_requests_per_client(limits::MAX_ACTIVE_REQUESTS)
        .max_nodes(limits::MAX_NODES)
        .open_or_create()
        .map_err(link_err)
}

/// Opens (or creates) the telemetry publish/subscribe service (no history:
/// a late subscriber sees only new ticks).
pub fn open_telemetry_service(node: &Node<ipc::Service>) -> Result<TelemetryService, LinkError> {
    node.service_builder(&SERVICE_TELEMETRY.try_into().map_err(link_err)?)
        .publish_subscribe::<[u8]>()
        .subscriber_max_buffer_size(limits::TELEMETRY_BUFFER)
        .history_size(0)
        .max_publishers(limits::TELEMETRY_PORTS)
        .max_subscribers(limits::TELEMETRY_PORTS)
        .max_nodes(limits::MAX_NODES)
        .open_or_create()
        .map_err(link_err)
}

/// A server whose responses hold up to [`MAX_FRAME`] bytes, with memory
/// allocated once up front (no reallocation while serving).
pub fn frame_server(service: &PlanService) -> Result<FrameServer, LinkError> {
    service
        .server_builder()
        .initial_max_slice_len(MAX_FRAME)
        .allocation_strategy(AllocationStrategy::Static)
        .create()
        .map_err(link_err)
}

/// A client whose requests hold up to [`MAX_FRAME`] bytes, allocated once.
pub fn frame_client(service: &PlanService) -> Result<FrameClient, LinkError> {
    service
        .client_builder()
        .initial_max_slice_len(MAX_FRAME)
        .allocation_strategy(AllocationStrategy::Static)
        .create()
        .map_err(link_err)
}

/// A publisher of frames of up to [`MAX_FRAME`] bytes, allocated once.
pub fn frame_publisher(service: &TelemetryService) -> Result<FramePublisher, LinkError> {
    service
        .publisher_builder()
        .initial_max_slice_len(MAX_FRAME)
        .allocation_strategy(AllocationStrategy::Static)
        .create()
        .map_err(link_err)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bad_domain_is_named() {
        let e = domain_config(Some("a/b")).unwrap_err();
        assert!(e.0.contains("domain `a/b`"), "{e}");
        assert!(domain_config(Some("fixel_ok")).is_ok());
        assert!(domain_config(None).is_ok());
    }
}

/// Who is in a domain, as far as the planner goes ([`planner_nodes`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PlannerNodes {
    /// A live node named [`PLANNER_NODE`] is there.
    pub alive: bool,
    /// Some node of a process that died is there (to be cleaned up).
    pub dead: bool,
}

/// Lists the nodes of the domain of `config`: is a planner alive, are dead
/// nodes left? The planner asks before it serves (one planner per domain),
/// the controller when the planner misses its deadline.
pub fn planner_nodes(config: &Config) -> PlannerNodes {
    use iceoryx2::node::{NodeState, NodeView};
    let mut out = PlannerNodes::default();
    let _ = Node::<ipc::Service>::list(config, |state| {
        match &state {
            NodeState::Alive(v)
                if v.details()
                    .as_ref()
                    .is_some_and(|d| d.name().as_str() == PLANNER_NODE) =>
            {
                out.alive = true;
            }
            NodeState::Dead(_) => out.dead = true,
            _ => {}
        }
        CallbackProgression::Continue
    });
    out
}
