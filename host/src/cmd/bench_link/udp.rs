//! The UDP loopback baseline: a second process answers datagrams (with the
//! same [`Planner`] as `fixel serve`, or by echoing them back), and the client
//! times round trips, each end waiting by the same [`Wait`].
//!
//! [`Wait::Block`] is the conventional way (blocking `recv`, as netperf's
//! `UDP_RR` does); a [`Wait::Poll`] makes the socket non-blocking and polls it
//! exactly as the iceoryx2 ends poll their ports.

use super::wait::{GIVE_UP, Wait, poll_until};
use super::{internal, ready};
use crate::error::CliError;
use crate::service::{Planner, ServerWait};
use fixel_core::wire::MAX_FRAME;
use std::io::ErrorKind;
use std::net::UdpSocket;

/// The answering process: prints its port, answers until an empty datagram.
/// `planner` answers as the planner does; `None` echoes.
pub fn serve(mut planner: Option<Planner>, wait: Wait) -> Result<(), CliError> {
    let sock = UdpSocket::bind("127.0.0.1:0").map_err(internal)?;
    let port = sock.local_addr().map_err(internal)?.port();
    let poll = match wait {
        Wait::Block => None,
        Wait::Poll(p) => Some(p),
        Wait::Event => return Err(internal("UDP has no event wait but blocking recv")),
    };
    sock.set_nonblocking(poll.is_some()).map_err(internal)?;
    ready(serde_json::json!({"port": port}))?;
    let mut inb = [0u8; 2048];
    let mut out = [0u8; MAX_FRAME];
    let mut idle = poll.map(ServerWait::new);
    loop {
        let (n, from) = match sock.recv_from(&mut inb) {
            Ok(x) => x,
            Err(e) if e.kind() == ErrorKind::WouldBlock => {
                if let Some(w) = idle.as_mut() {
                    w.pass(false);
                }
                continue;
            }
            Err(e) => return Err(internal(e)),
        };
        if let Some(w) = idle.as_mut() {
            w.pass(true);
        }
        if n == 0 {
            return Ok(());
        }
        let answer = match planner.as_mut() {
            Some(p) => {
                let m = p.handle(&inb[..n], &mut out);
                &out[..m]
            }
            None => &inb[..n],
        };
        let _ = sock.send_to(answer, from);
    }
}

/// A connected client socket waiting by `wait`.
pub struct Client {
    sock: UdpSocket,
    wait: Wait,
    inb: [u8; 2048],
}

impl Client {
    /// Connects to the answering process on `port`.
    pub fn connect(port: u16, wait: Wait) -> Result<Self, CliError> {
        let sock = UdpSocket::bind("127.0.0.1:0").map_err(internal)?;
        sock.connect(("127.0.0.1", port)).map_err(internal)?;
        match wait {
            Wait::Block => sock.set_read_timeout(Some(GIVE_UP)).map_err(internal)?,
            Wait::Poll(_) => sock.set_nonblocking(true).map_err(internal)?,
            Wait::Event => return Err(internal("UDP has no event wait but blocking recv")),
        }
        Ok(Client {
            sock,
            wait,
            inb: [0; 2048],
        })
    }

    /// One round trip: sends `req`, returns the answer.
    pub fn round_trip(&mut self, req: &[u8]) -> Result<&[u8], CliError> {
        self.sock.send(req).map_err(internal)?;
        let n = match self.wait {
            Wait::Poll(p) => {
                let (sock, inb) = (&self.sock, &mut self.inb);
                poll_until(p, || match sock.recv(inb) {
                    Ok(n) => Ok(Some(n)),
                    Err(e) if e.kind() == ErrorKind::WouldBlock => Ok(None),
                    Err(e) => Err(internal(e)),
                })?
                .ok_or_else(|| internal("no UDP answer in 5 s"))?
            }
            _ => self.sock.recv(&mut self.inb).map_err(internal)?,
        };
        Ok(&self.inb[..n])
    }

    /// Tells the answering process to stop.
    pub fn stop(&self) {
        let _ = self.sock.send(&[]);
    }
}
