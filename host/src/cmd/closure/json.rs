//! The JSON report of one grasp, written straight from fixel-core's results
//! into the worker's output buffer: no intermediate `Vec`s, floats by `zmij`
//! and integers by `itoa`, exactly as `serde_json` writes them (the test
//! `writer_matches_serde` checks this byte for byte against
//! `serde_json::to_vec` of [`Report`](super::Report)). Field names and order
//! are those of [`Report`](super::Report), the CLI contract.
//!
//! Formatting a float is most of the cost, and a report repeats floats: the
//! margin t* is usually the smallest of the `forces`, a simplex grasp's
//! `inner_forces` are its `forces`, and the `mmi` values are two of them.
//! So the bytes of the margin and of each of the `forces` (or
//! `inner_forces`) are remembered and copied where the same float (bit for
//! bit) comes again: formatting is deterministic, so the output is the same.
//!
//! Everything but the warnings is written through [`Out`], a cursor into
//! room sized once for the longest report of that many wrenches: each key
//! (with its separator) is one fixed-size copy, and no write updates or
//! checks the `Vec`'s length and capacity.

use crate::rigid::analysis::Parts;
use crate::rigid::analysis::{Verdict, epsilon_fields, warnings};
use fixel_core::Wrenches;
use std::ops::Range;

/// Most bytes one float takes: zmij's longest f64 text
/// (`-2.2250738585072014e-308`, its buffer's 24 bytes) and a separator.
const FLOAT_BYTES: usize = 25;

/// Room for everything in a report up to its warnings but the floats: the
/// keys and punctuation take 231 bytes, the other values (verdict, three
/// integers of at most 20 digits, booleans, `null`s) fewer than 150.
const FIXED_BYTES: usize = 384;

/// `,"name":` and the value `o.$put(x)` writes, or `,"name":null` in one
/// copy when the value `$v` is `None`.
macro_rules! field {
    ($o:ident, $name:literal, $v:expr, $put:ident) => {
        match $v {
            Some(x) => {
                $o.lit(concat!(",\"", $name, "\":"));
                $o.$put(x);
            }
            None => $o.lit(concat!(",\"", $name, "\":null")),
        }
    };
}

/// Appends the report of `p` for the wrenches `g` to `out` (no newline).
pub(super) fn write<const W: usize>(out: &mut Vec<u8>, g: &Wrenches<f64, W>, p: &Parts<'_, W>) {
    let n = g.dim();
    let m = g.len();
    let c = p.closure;
    let inner = p.simplex.flatten();
    let (epsilon, direction) = epsilon_fields(p.epsilon, n);
    let forces = c.and_then(|c| c.forces.as_ref()).and_then(|f| f.get(..m));
    let lambda = inner.and_then(|s| s.lambda.get(..s.len));
    let escape = c
        .and_then(|c| c.escape_twist.as_ref())
        .and_then(|d| d.get(..n));
    let sv = p.singular;

    let start = out.len();
    // Floats: the arrays', and at most 9 others (margin, mmi's 2, volume,
    // epsilon, the three singular-value measures, the torque scale).
    let floats = [forces, lambda, direction, escape]
        .iter()
        .map(|a| a.map_or(0, <[f64]>::len))
        .sum::<usize>()
        + 9;
    out.resize(start + FIXED_BYTES + FLOAT_BYTES * floats, 0);
    let mut o = Out {
        buf: out,
        at: start,
    };
    match c {
        Some(c) => {
            o.lit("{\"closure\":\"");
            o.short(Verdict::from(c.verdict).name().as_bytes());
            o.byte(b'"');
        }
        None => o.lit("{\"closure\":null"),
    }
    o.lit(",\"dim\":");
    o.uint(n);
    field!(o, "rank", c.map(|c| c.rank), uint);
    field!(o, "c_determinate", c.map(|c| c.c_determinate), boolean);
    let at = o.at + ",\"margin\":".len();
    let margin = c.and_then(|c| c.margin);
    field!(o, "margin", margin, float);
    let margin = margin.map(|t| (t.to_bits(), at..o.at));
    o.lit(",\"forces\":");
    let mut seen = o.seen_nums::<W>(forces, margin);
    field!(o, "simplex", p.simplex.map(|s| s.is_some()), boolean);
    o.lit(",\"inner_forces\":");
    let copied = match (lambda, &seen) {
        (Some(l), Some(f)) if same_bits(l, f.xs) => {
            o.copy(f.array.clone());
            true
        }
        _ => false,
    };
    if !copied {
        seen = o.seen_nums::<W>(lambda, None);
    }
    match inner {
        Some(s) => {
            o.lit(",\"mmi\":{\"max\":");
            o.seen_float(seen.as_ref(), s.max);
            o.lit(",\"min\":");
            o.seen_float(seen.as_ref(), s.min);
            o.byte(b'}');
        }
        None => o.lit(",\"mmi\":null"),
    }
    field!(o, "volume", inner.map(|s| s.volume), float);
    field!(o, "epsilon", epsilon, float);
    field!(o, "epsilon_direction", direction, floats);
    field!(o, "sigma_min", sv.map(|s| s.min), float);
    field!(o, "sigma_max", sv.map(|s| s.max), float);
    field!(o, "isotropy", sv.map(|s| s.isotropy), float);
    field!(o, "escape_twist", escape, floats);
    o.lit(",\"wrenches\":");
    o.uint(m);
    // 1.0, the usual torque scale, needs no formatting.
    match g.torque_scale() {
        1.0 => o.lit(",\"torque_scale\":1.0"),
        l => {
            o.lit(",\"torque_scale\":");
            o.float(l);
        }
    }
    o.lit(",\"warnings\":[");
    let end = o.at;
    out.truncate(end);
    for (k, w) in warnings(g, c, p.epsilon).iter().enumerate() {
        if k > 0 {
            out.push(b',');
        }
        // serde_json's string escaping (warnings are rare).
        let _ = serde_json::to_writer(&mut *out, w);
    }
    out.extend_from_slice(b"]}");
}

/// Whether two float slices are equal bit for bit.
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// A float array written by [`Out::seen_nums`]: its values, where the
/// whole array is (brackets included) and where each element ends.
struct Seen<'a, const W: usize> {
    xs: &'a [f64],
    array: Range<usize>,
    ends: [usize; W],
}

impl<const W: usize> Seen<'_, W> {
    /// Where the first element with the bits of `x` is.
    fn find(&self, x: f64) -> Option<Range<usize>> {
        let k = self.xs.iter().position(|y| y.to_bits() == x.to_bits())?;
        let from = match k.checked_sub(1) {
            Some(j) => *self.ends.get(j)? + 1,
            None => self.array.start + 1,
        };
        Some(from..*self.ends.get(k)?)
    }
}

/// A cursor into output room sized beforehand for everything written
/// through it (see [`FIXED_BYTES`]). A write past the room panics: that
/// would be a wrong bound, never silently cut output.
struct Out<'a> {
    buf: &'a mut [u8],
    at: usize,
}

impl Out<'_> {
    /// Constant text (keys with their separators, `null`, `true`, ...):
    /// its length is known where this is inlined, so the copy is a few
    /// fixed-size moves.
    #[inline(always)]
    fn lit(&mut self, s: &str) {
        self.buf[self.at..self.at + s.len()].copy_from_slice(s.as_bytes());
        self.at += s.len();
    }

    #[inline(always)]
    fn byte(&mut self, b: u8) {
        self.buf[self.at] = b;
        self.at += 1;
    }

    #[inline(always)]
    fn null(&mut self) {
        self.lit("null");
    }

    /// A few bytes (a number's text, a verdict name).
    #[inline(always)]
    fn short(&mut self, s: &[u8]) {
        copy_short(&mut self.buf[self.at..self.at + s.len()], s);
        self.at += s.len();
    }

    /// Bytes already written (`r` ends at or before the cursor) again.
    #[inline(always)]
    fn copy(&mut self, r: Range<usize>) {
        let len = r.len();
        let (done, rest) = self.buf.split_at_mut(self.at);
        copy_short(&mut rest[..len], &done[r]);
        self.at += len;
    }

    /// An integer as serde_json writes it (one digit without itoa).
    #[inline(always)]
    fn uint(&mut self, x: usize) {
        match u8::try_from(x) {
            Ok(d @ 0..=9) => self.byte(b'0' + d),
            _ => self.short(itoa::Buffer::new().format(x).as_bytes()),
        }
    }

    #[inline(always)]
    fn boolean(&mut self, v: bool) {
        self.lit(if v { "true" } else { "false" });
    }

    /// A float as serde_json writes it: shortest round-trip digits (zmij's
    /// `format_finite`, its fastest entry), `null` if not finite.
    #[inline(always)]
    fn float(&mut self, x: f64) {
        if x.is_finite() {
            self.short(zmij::Buffer::new().format_finite(x).as_bytes());
        } else {
            self.null();
        }
    }

    /// `[x, ...]`.
    #[inline(always)]
    fn floats(&mut self, xs: &[f64]) {
        self.byte(b'[');
        for (k, &x) in xs.iter().enumerate() {
            if k > 0 {
                self.byte(b',');
            }
            self.float(x);
        }
        self.byte(b']');
    }

    /// [`Out::floats`] or `null` (at most `W` floats), remembering where
    /// each went; a float with the bits of `known` is copied from the
    /// bytes it gives.
    #[inline(always)]
    fn seen_nums<'x, const W: usize>(
        &mut self,
        v: Option<&'x [f64]>,
        known: Option<(u64, Range<usize>)>,
    ) -> Option<Seen<'x, W>> {
        let Some(xs) = v else {
            self.null();
            return None;
        };
        let (known, bytes) = known.map_or((None, 0..0), |(b, r)| (Some(b), r));
        let start = self.at;
        let mut ends = [0; W];
        self.byte(b'[');
        for (k, (&x, end)) in xs.iter().zip(&mut ends).enumerate() {
            if k > 0 {
                self.byte(b',');
            }
            if known == Some(x.to_bits()) {
                self.copy(bytes.clone());
            } else {
                self.float(x);
            }
            *end = self.at;
        }
        self.byte(b']');
        Some(Seen {
            xs,
            array: start..self.at,
            ends,
        })
    }

    /// `x` as [`Out::float`] writes it, copied from `seen` when it is there.
    #[inline(always)]
    fn seen_float<const W: usize>(&mut self, seen: Option<&Seen<'_, W>>, x: f64) {
        match seen.and_then(|s| s.find(x)) {
            Some(r) => self.copy(r),
            None => self.float(x),
        }
    }
}

/// `dst.copy_from_slice(src)`; up to 32 bytes (a number's text) as two
/// overlapping fixed-size copies instead of a `memcpy` call.
#[inline(always)]
fn copy_short(dst: &mut [u8], src: &[u8]) {
    let n = src.len();
    if n > 32 {
        dst.copy_from_slice(src);
    } else if n >= 16 {
        dst[..16].copy_from_slice(&src[..16]);
        dst[n - 16..].copy_from_slice(&src[n - 16..]);
    } else if n >= 8 {
        dst[..8].copy_from_slice(&src[..8]);
        dst[n - 8..].copy_from_slice(&src[n - 8..]);
    } else if n >= 4 {
        dst[..4].copy_from_slice(&src[..4]);
        dst[n - 4..].copy_from_slice(&src[n - 4..]);
    } else {
        for (d, s) in dst.iter_mut().zip(src) {
            *d = *s;
        }
    }
}
