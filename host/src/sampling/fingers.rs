//! Three- and four-finger grasps: contact sets drawn by area on the
//! surface, kept when they close the part under the request's contact
//! model (most random sets do not: the attempts bound the search).

use super::{Candidate, Request, stream};
use crate::rigid::analysis::{Only, Verdict};
use crate::solid::{Solid, norm, scale, sub};
use rand::Rng;

/// One attempt: attempt `k`'s contact set if it closes the part.
pub fn attempt(solid: &Solid, req: &Request, k: usize) -> Option<Candidate> {
    let mut rng = stream(req.seed, k as u64);
    let mut contacts = Vec::with_capacity(req.fingers);
    for _ in 0..req.fingers {
        let h = solid.sample(rng.random());
        let apart = contacts
            .iter()
            .all(|(p, _)| norm(sub(h.point, *p)) > 1e-6 * solid.diagonal);
        if !solid.has_normal(h.face) || !apart {
            return None;
        }
        contacts.push((h.point, scale(h.normal, -1.0)));
    }
    let c = Candidate {
        attempt: k,
        contacts,
        jaw: None,
    };
    closes(solid, req, &c).then_some(c)
}

/// Whether the contacts close the part (the closure LP alone, on this thread).
fn closes(solid: &Solid, req: &Request, c: &Candidate) -> bool {
    let one = Request {
        threads: 1,
        ..req.clone()
    };
    let sets = [Some(c.contacts.clone())];
    super::rank::evaluate(solid, &one, req.model, &sets, Some(Only::Closure))
        .ok()
        .and_then(|rows| rows.first().copied().flatten())
        .and_then(|r| r.verdict)
        == Some(Verdict::Form)
}
