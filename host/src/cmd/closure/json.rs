//! The JSON report of one grasp, written straight from fixel-core's results
//! into a reused byte buffer: no intermediate `Vec`s, floats by `zmij` and
//! integers by `itoa`, exactly as `serde_json` writes them (the test
//! `writer_matches_serde` checks this byte for byte against
//! `serde_json::to_vec` of [`Report`](super::Report)). Field names and order
//! are those of [`Report`](super::Report), the CLI contract.
//!
//! Formatting a float is most of the cost, and a report repeats floats: a
//! simplex grasp's `inner_forces` are its `forces`, and the `mmi` values
//! are two of them. So the bytes of the `forces` (or `inner_forces`) are
//! remembered and copied where the same float (bit for bit) comes again:
//! formatting is deterministic, so the output is the same.

use super::{Parts, epsilon_fields, verdict_name, warnings};
use fixel_core::Wrenches;

/// Appends the report of `p` for the wrenches `g` to `out` (no newline).
pub(super) fn write<const W: usize>(out: &mut Vec<u8>, g: &Wrenches<f64, W>, p: &Parts<W>) {
    let n = g.dim();
    let m = g.len();
    let c = p.closure.as_ref();
    let simplex = p.simplex.as_ref();
    let inner = simplex.and_then(Option::as_ref);
    let (epsilon, direction) = epsilon_fields(p.epsilon.as_ref(), n);
    let mut o = Obj::new(out);
    o.str("closure", c.map(|c| verdict_name(c.verdict)));
    o.uint("dim", Some(n));
    o.uint("rank", c.map(|c| c.rank));
    o.bool("c_determinate", c.map(|c| c.c_determinate));
    o.num("margin", c.and_then(|c| c.margin));
    let forces = c.and_then(|c| c.forces.as_ref()).and_then(|f| f.get(..m));
    let mut seen = Seen::default();
    o.key("forces");
    seen.nums(o.out, forces);
    o.bool("simplex", simplex.map(Option::is_some));
    o.key("inner_forces");
    let lambda = inner.and_then(|s| s.lambda.get(..s.len));
    match (lambda, forces) {
        (Some(l), Some(f)) if same_bits(l, f) => o.out.extend_from_within(seen.array.clone()),
        _ => seen.nums(o.out, lambda),
    }
    o.key("mmi");
    match inner {
        Some(s) => {
            o.out.extend_from_slice(b"{\"max\":");
            seen.float(o.out, s.max);
            o.out.extend_from_slice(b",\"min\":");
            seen.float(o.out, s.min);
            o.out.push(b'}');
        }
        None => o.out.extend_from_slice(b"null"),
    }
    o.num("volume", inner.map(|s| s.volume));
    o.num("epsilon", epsilon);
    o.nums("epsilon_direction", direction);
    let sv = p.singular.as_ref();
    o.num("sigma_min", sv.map(|s| s.min));
    o.num("sigma_max", sv.map(|s| s.max));
    o.num("isotropy", sv.map(|s| s.isotropy));
    o.nums(
        "escape_twist",
        c.and_then(|c| c.escape_twist.as_ref())
            .and_then(|d| d.get(..n)),
    );
    o.uint("wrenches", Some(m));
    o.num("torque_scale", Some(g.torque_scale()));
    o.key("warnings");
    o.out.push(b'[');
    for (k, w) in warnings(c, p.epsilon.as_ref()).iter().enumerate() {
        if k > 0 {
            o.out.push(b',');
        }
        // serde_json's string escaping (warnings are rare).
        let _ = serde_json::to_writer(&mut *o.out, w);
    }
    o.out.push(b']');
    o.end();
}

/// A JSON object being written.
struct Obj<'a> {
    out: &'a mut Vec<u8>,
    first: bool,
}

impl<'a> Obj<'a> {
    fn new(out: &'a mut Vec<u8>) -> Self {
        out.push(b'{');
        Obj { out, first: true }
    }

    fn end(self) {
        self.out.push(b'}');
    }

    /// `"name":` (names are plain ASCII identifiers: nothing to escape).
    #[inline(always)]
    fn key(&mut self, name: &str) {
        if !self.first {
            self.out.push(b',');
        }
        self.first = false;
        self.out.push(b'"');
        self.out.extend_from_slice(name.as_bytes());
        self.out.extend_from_slice(b"\":");
    }

    #[inline(always)]
    fn str(&mut self, name: &str, v: Option<&str>) {
        self.key(name);
        match v {
            // The verdict names need no escaping.
            Some(s) => {
                self.out.push(b'"');
                self.out.extend_from_slice(s.as_bytes());
                self.out.push(b'"');
            }
            None => self.out.extend_from_slice(b"null"),
        }
    }

    #[inline(always)]
    fn uint(&mut self, name: &str, v: Option<usize>) {
        self.key(name);
        match v {
            Some(x) => self
                .out
                .extend_from_slice(itoa::Buffer::new().format(x).as_bytes()),
            None => self.out.extend_from_slice(b"null"),
        }
    }

    #[inline(always)]
    fn bool(&mut self, name: &str, v: Option<bool>) {
        self.key(name);
        self.out.extend_from_slice(match v {
            Some(true) => b"true",
            Some(false) => b"false",
            None => b"null",
        });
    }

    #[inline(always)]
    fn num(&mut self, name: &str, v: Option<f64>) {
        self.key(name);
        match v {
            Some(x) => float(self.out, x),
            None => self.out.extend_from_slice(b"null"),
        }
    }

    #[inline(always)]
    fn nums(&mut self, name: &str, v: Option<&[f64]>) {
        self.key(name);
        match v {
            Some(xs) => {
                self.out.push(b'[');
                for (k, &x) in xs.iter().enumerate() {
                    if k > 0 {
                        self.out.push(b',');
                    }
                    float(self.out, x);
                }
                self.out.push(b']');
            }
            None => self.out.extend_from_slice(b"null"),
        }
    }
}

/// Whether two float slices are equal bit for bit.
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// Most array elements [`Seen`] remembers.
const SEEN: usize = 16;

/// Where the floats of the last array written by [`Seen::nums`] are in the
/// output: the whole array (brackets included), and each of its first
/// [`SEEN`] elements.
#[derive(Default)]
struct Seen {
    array: std::ops::Range<usize>,
    bits: [u64; SEEN],
    at: [(usize, usize); SEEN],
    len: usize,
}

impl Seen {
    /// `[x, ...]` or `null`, remembering where each float went.
    fn nums(&mut self, out: &mut Vec<u8>, v: Option<&[f64]>) {
        self.len = 0;
        let Some(xs) = v else {
            self.array = 0..0;
            out.extend_from_slice(b"null");
            return;
        };
        let start = out.len();
        out.push(b'[');
        for (k, &x) in xs.iter().enumerate() {
            if k > 0 {
                out.push(b',');
            }
            let from = out.len();
            float(out, x);
            if let (Some(b), Some(a)) = (self.bits.get_mut(k), self.at.get_mut(k)) {
                *b = x.to_bits();
                *a = (from, out.len());
                self.len = k + 1;
            }
        }
        out.push(b']');
        self.array = start..out.len();
    }

    /// `x` as [`float`] writes it, copied from the last array when it is there.
    fn float(&self, out: &mut Vec<u8>, x: f64) {
        let bits = x.to_bits();
        let hit = self
            .bits
            .iter()
            .zip(&self.at)
            .take(self.len)
            .find(|(b, _)| **b == bits);
        match hit {
            Some((_, &(from, to))) => out.extend_from_within(from..to),
            None => float(out, x),
        }
    }
}

/// A float as serde_json writes it: shortest round-trip digits, `null` if
/// not finite. 1.0 (the usual torque scale) is written without formatting.
fn float(out: &mut Vec<u8>, x: f64) {
    if x == 1.0 {
        out.extend_from_slice(b"1.0");
    } else if x.is_finite() {
        out.extend_from_slice(zmij::Buffer::new().format_finite(x).as_bytes());
    } else {
        out.extend_from_slice(b"null");
    }
}
