//! Three- and four-finger grasps: contact sets drawn by area on the
//! surface, kept when they close the part under the request's contact
//! model (most random sets do not: the attempts bound the search).

use super::{Candidate, Request, stream};
use crate::rigid::analysis::{Only, Options, Verdict};
use crate::rigid::batch::{Batch, Grasps, analyse_batch};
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

/// Whether the contacts close the part (the closure LP alone).
fn closes(solid: &Solid, req: &Request, c: &Candidate) -> bool {
    let points: Vec<f64> = c.contacts.iter().flat_map(|(p, _)| *p).collect();
    let normals: Vec<f64> = c.contacts.iter().flat_map(|(_, n)| *n).collect();
    let batch = Batch {
        grasps: Grasps::Contacts {
            dim: 3,
            points: &points,
            normals: &normals,
        },
        count: 1,
        per_grasp: c.contacts.len(),
        model: super::in_units(req.model, solid.units),
        torque_scale: Some(req.torque_scale),
        reference_point: Some(&solid.com),
        outward_normals: false,
    };
    let opts = Options {
        normalize: true,
        ..Options::default()
    };
    analyse_batch(&batch, &opts, Some(Only::Closure), 1)
        .ok()
        .and_then(|r| r.first().and_then(|r| r.verdict))
        == Some(Verdict::Form)
}
