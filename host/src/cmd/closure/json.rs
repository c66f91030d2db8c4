//! The JSON report of one grasp, written straight from fixel-core's results
//! into a reused byte buffer: no intermediate `Vec`s, floats by `zmij` and
//! integers by `itoa`, exactly as `serde_json` writes them (the test
//! `writer_matches_serde` checks this byte for byte against
//! `serde_json::to_vec` of [`Report`](super::Report)). Field names and order
//! are those of [`Report`](super::Report), the CLI contract.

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
    o.nums(
        "forces",
        c.and_then(|c| c.forces.as_ref()).and_then(|f| f.get(..m)),
    );
    o.bool("simplex", simplex.map(Option::is_some));
    o.nums("inner_forces", inner.and_then(|s| s.lambda.get(..s.len)));
    o.key("mmi");
    match inner {
        Some(s) => {
            let mut mmi = Obj::new(o.out);
            mmi.num("max", Some(s.max));
            mmi.num("min", Some(s.min));
            mmi.end();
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
    fn key(&mut self, name: &str) {
        if !self.first {
            self.out.push(b',');
        }
        self.first = false;
        self.out.push(b'"');
        self.out.extend_from_slice(name.as_bytes());
        self.out.extend_from_slice(b"\":");
    }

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

    fn uint(&mut self, name: &str, v: Option<usize>) {
        self.key(name);
        match v {
            Some(x) => self
                .out
                .extend_from_slice(itoa::Buffer::new().format(x).as_bytes()),
            None => self.out.extend_from_slice(b"null"),
        }
    }

    fn bool(&mut self, name: &str, v: Option<bool>) {
        self.key(name);
        self.out.extend_from_slice(match v {
            Some(true) => b"true",
            Some(false) => b"false",
            None => b"null",
        });
    }

    fn num(&mut self, name: &str, v: Option<f64>) {
        self.key(name);
        match v {
            Some(x) => float(self.out, x),
            None => self.out.extend_from_slice(b"null"),
        }
    }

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

/// A float as serde_json writes it: shortest round-trip digits, `null` if not finite.
fn float(out: &mut Vec<u8>, x: f64) {
    if x.is_finite() {
        out.extend_from_slice(zmij::Buffer::new().format_finite(x).as_bytes());
    } else {
        out.extend_from_slice(b"null");
    }
}
