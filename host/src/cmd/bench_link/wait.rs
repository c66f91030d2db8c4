//! How each end of a benchmarked link waits for the other's message.

use crate::service::{Backoff, Poll};
use std::time::{Duration, Instant};

/// A waiting strategy of the benchmark: one of the link's [`Poll`]
/// strategies, a blocking kernel wait (UDP's `recv`), or an iceoryx2 event
/// (a `Listener` woken by a `Notifier`, beside the request/response ports).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wait {
    /// Poll, then back off by this strategy.
    Poll(Poll),
    /// Block in the kernel (UDP only).
    Block,
    /// iceoryx2 event wake-up (iceoryx2 only).
    Event,
}

impl std::str::FromStr for Wait {
    type Err = String;
    /// `block`, `event`, or a [`Poll`] (`yield`, `spin:N`).
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "block" => Ok(Wait::Block),
            "event" => Ok(Wait::Event),
            _ => s.parse().map(Wait::Poll),
        }
    }
}

impl std::fmt::Display for Wait {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Wait::Poll(p) => write!(f, "{p}"),
            Wait::Block => write!(f, "block"),
            Wait::Event => write!(f, "event"),
        }
    }
}

/// How long a round trip may take before the benchmark gives up.
pub const GIVE_UP: Duration = Duration::from_secs(5);

/// Calls `f` until it yields a value, backing off by `poll` after every
/// empty call; `None` after [`GIVE_UP`].
pub fn poll_until<T, E>(
    poll: Poll,
    mut f: impl FnMut() -> Result<Option<T>, E>,
) -> Result<Option<T>, E> {
    let t0 = Instant::now();
    let mut b = Backoff::new(poll);
    loop {
        if let Some(x) = f()? {
            return Ok(Some(x));
        }
        if t0.elapsed() > GIVE_UP {
            return Ok(None);
        }
        b.wait();
    }
}
