//! The fast path for one `--batch` line: a strict reader of the grasp JSON
//! (`{"contacts": [{"p": [..], "n": [..]}, ..], "model": .., "torque_scale": ..,
//! "reference_point": [..]}` or `{"wrenches": [[..], ..]}`) into fixed-size
//! stack arrays, with no allocation.
//!
//! It accepts only well-formed lines whose shape is already valid (known
//! keys, each once; 2 or 3 numbers in every `p` and `n`, all alike; raw
//! wrenches of one dimension in 1..=6; at most [`LINE_CAPACITY`] entries).
//! Anything else, including every malformed line, makes [`parse`] return
//! `None`, and the caller parses the line again with serde into
//! [`GraspIn`](super::GraspIn), which accepts the same grasps and names
//! the offending field when there is one. So the fast path changes speed,
//! never answers or messages. Numbers are read by the JSON grammar and
//! converted exactly (Clinger's fast path) or by `fast_float2`; both round
//! correctly, as serde_json's `float_roundtrip` does.

use super::{
    ModelIn, default_edges, frame_of, planar_wrenches, raw_wrenches, spatial_wrenches, wrench_count,
};
use crate::error::CliError;
use fixel_core::{Contact2, Contact3, MAX_DIM, Wrenches};

/// Most contacts or raw wrenches a line may hold on the fast path (the host
/// wrench capacity; longer lines take the serde path and its error).
pub const LINE_CAPACITY: usize = crate::grasp::CAPACITY;

const ZERO2: Contact2<f64> = Contact2 {
    p: [0.0; 2],
    n: [0.0; 2],
};
const ZERO3: Contact3<f64> = Contact3 {
    p: [0.0; 3],
    n: [0.0; 3],
};

/// What a line gives: planar or spatial contacts, or raw wrenches of `dim` numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Planar,
    Spatial,
    Raw { dim: usize },
}

/// One grasp read from a batch line. It is large (fixed capacity), so one
/// is kept per worker and refilled by [`LineGrasp::parse`] for every line:
/// no allocation, no clearing, no copying per line.
#[derive(Clone, Debug)]
pub struct LineGrasp {
    kind: Kind,
    len: usize,
    planar: [Contact2<f64>; LINE_CAPACITY],
    spatial: [Contact3<f64>; LINE_CAPACITY],
    raw: [[f64; MAX_DIM]; LINE_CAPACITY],
    model: ModelIn,
    torque_scale: Option<f64>,
    reference: Option<([f64; 3], usize)>,
}

impl Default for LineGrasp {
    fn default() -> Self {
        LineGrasp {
            kind: Kind::Planar,
            len: 0,
            planar: [ZERO2; LINE_CAPACITY],
            spatial: [ZERO3; LINE_CAPACITY],
            raw: [[0.0; MAX_DIM]; LINE_CAPACITY],
            model: ModelIn::Frictionless,
            torque_scale: None,
            reference: None,
        }
    }
}

impl LineGrasp {
    /// How many wrenches the grasp generates (for choosing a capacity).
    pub fn wrench_count(&self) -> usize {
        match self.kind {
            Kind::Raw { .. } => self.len,
            Kind::Planar => wrench_count(self.model, false, self.len),
            Kind::Spatial => wrench_count(self.model, true, self.len),
        }
    }

    /// The wrench matrix at capacity `W`, lent to `f`, exactly as
    /// [`GraspIn::with_wrenches`](super::GraspIn::with_wrenches) builds it
    /// (same conversion functions, same errors).
    pub fn with_wrenches<const W: usize, R>(
        &self,
        normalize: bool,
        f: impl FnOnce(&Wrenches<f64, W>) -> R,
    ) -> Result<R, CliError> {
        let n = self.len;
        match self.kind {
            Kind::Raw { dim } => {
                let mut refs: [&[f64]; LINE_CAPACITY] = [&[]; LINE_CAPACITY];
                for (r, row) in refs.iter_mut().zip(self.raw.iter().take(n)) {
                    *r = row.get(..dim).unwrap_or(&[]);
                }
                raw_wrenches(refs.get(..n).unwrap_or(&[]), f)
            }
            Kind::Planar => {
                let cs = self.planar.get(..n).unwrap_or(&[]);
                planar_wrenches(cs, self.model, self.frame()?, normalize, f)
            }
            Kind::Spatial => {
                let cs = self.spatial.get(..n).unwrap_or(&[]);
                spatial_wrenches(cs, self.model, self.frame()?, normalize, f)
            }
        }
    }

    fn frame(&self) -> Result<fixel_core::Frame<f64>, CliError> {
        let reference = self
            .reference
            .as_ref()
            .map(|(c, k)| c.get(..*k).unwrap_or(&[]));
        frame_of(self.torque_scale, reference)
    }

    /// Reads one line on the fast path into `self`; `false` sends the line
    /// to the serde path (and leaves `self` unspecified).
    pub fn parse(&mut self, line: &[u8]) -> bool {
        self.parse_opt(line).is_some()
    }

    fn parse_opt(&mut self, line: &[u8]) -> Option<()> {
        let mut c = Cursor { s: line, i: 0 };
        let (mut contacts, mut wrenches) = (None, None);
        let mut model: Option<ModelIn> = None;
        let mut torque_scale: Option<Option<f64>> = None;
        let mut reference: Option<Option<([f64; 3], usize)>> = None;
        c.eat(b'{').then_some(())?;
        loop {
            match c.key()? {
                b"contacts" if contacts.is_none() => {
                    contacts = Some(!c.null());
                    if contacts == Some(true) {
                        self.contacts(&mut c)?;
                    }
                }
                b"wrenches" if wrenches.is_none() => {
                    wrenches = Some(!c.null());
                    if wrenches == Some(true) {
                        self.wrenches(&mut c)?;
                    }
                }
                b"model" if model.is_none() => model = Some(c.model()?),
                b"torque_scale" if torque_scale.is_none() => {
                    torque_scale = Some(if c.null() { None } else { Some(c.number()?) });
                }
                b"reference_point" if reference.is_none() => {
                    reference = Some(if c.null() {
                        None
                    } else {
                        let mut v = [0.0; 3];
                        let k = c.numbers(&mut v)?;
                        (k == 2 || k == 3).then_some(())?;
                        Some((v, k))
                    });
                }
                _ => return None,
            }
            if !c.eat(b',') {
                c.eat(b'}').then_some(())?;
                break;
            }
        }
        c.ws();
        if c.i != c.s.len() {
            return None;
        }
        // Exactly one of `contacts` and `wrenches`, given and not null.
        match (contacts, wrenches) {
            (Some(true), None | Some(false)) | (None | Some(false), Some(true)) => {}
            _ => return None,
        }
        self.model = model.unwrap_or_default();
        self.torque_scale = torque_scale.flatten();
        self.reference = reference.flatten();
        Some(())
    }

    /// `[{"p": [..], "n": [..]}, ...]`, all planar or all spatial, at least one.
    fn contacts(&mut self, c: &mut Cursor<'_>) -> Option<()> {
        if !c.eat(b'[') {
            return None;
        }
        let mut len = 0;
        loop {
            let (p, n, d) = c.contact()?;
            if len == 0 {
                self.kind = if d == 2 { Kind::Planar } else { Kind::Spatial };
            }
            match self.kind {
                Kind::Planar if d == 2 => {
                    *self.planar.get_mut(len)? = Contact2 {
                        p: [p[0], p[1]],
                        n: [n[0], n[1]],
                    };
                }
                Kind::Spatial if d == 3 => *self.spatial.get_mut(len)? = Contact3 { p, n },
                _ => return None,
            }
            len += 1;
            if !c.eat(b',') {
                c.eat(b']').then_some(())?;
                break;
            }
        }
        self.len = len;
        Some(())
    }

    /// `[[..], ...]`, all of one dimension in 1..=6, at least one.
    fn wrenches(&mut self, c: &mut Cursor<'_>) -> Option<()> {
        if !c.eat(b'[') {
            return None;
        }
        let mut dim = 0;
        let mut len = 0;
        loop {
            let k = c.numbers(self.raw.get_mut(len)?)?;
            if len == 0 {
                dim = k;
            }
            if k != dim || k == 0 {
                return None;
            }
            len += 1;
            if !c.eat(b',') {
                c.eat(b']').then_some(())?;
                break;
            }
        }
        self.kind = Kind::Raw { dim };
        self.len = len;
        Some(())
    }
}

/// A position in the line. The line is read as bytes, with no UTF-8 pass:
/// every token the fast path accepts is ASCII (a key is compared with ASCII
/// names, numbers and whitespace are ASCII), so a line with other bytes is
/// refused here and judged by the serde path.
struct Cursor<'a> {
    s: &'a [u8],
    i: usize,
}

/// 10^0 ..= 10^22: exactly representable in f64.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// The ASCII digits of `s` from `i` on, appended to the decimal `m`
/// (wrapping: `m` is only used while it has at most 19 digits); returns
/// the index after the last digit.
fn digits(s: &[u8], mut i: usize, m: &mut u64) -> usize {
    while let Some(v) = s.get(i..i + 8).and_then(eight_digits) {
        *m = m.wrapping_mul(100_000_000).wrapping_add(v);
        i += 8;
    }
    while let Some(&b) = s.get(i).filter(|b| b.is_ascii_digit()) {
        *m = m.wrapping_mul(10).wrapping_add(u64::from(b - b'0'));
        i += 1;
    }
    i
}

/// The value of 8 bytes if all are ASCII digits (the SWAR reduction of
/// Lemire's fast_float: pairs, then quads, then the eight).
fn eight_digits(b: &[u8]) -> Option<u64> {
    let v = u64::from_le_bytes(b.try_into().ok()?);
    let d = v.wrapping_sub(0x3030_3030_3030_3030);
    if (v.wrapping_add(0x4646_4646_4646_4646) | d) & 0x8080_8080_8080_8080 != 0 {
        return None;
    }
    let d = (d.wrapping_mul(10) + (d >> 8)) & 0x00ff_00ff_00ff_00ff;
    let d = (d.wrapping_mul(100) + (d >> 16)) & 0x0000_ffff_0000_ffff;
    Some((d.wrapping_mul(10_000) + (d >> 32)) & 0xffff_ffff)
}

impl<'a> Cursor<'a> {
    fn ws(&mut self) {
        while let Some(b' ' | b'\t' | b'\n' | b'\r') = self.s.get(self.i) {
            self.i += 1;
        }
    }

    /// Skips whitespace, then consumes `b` if it comes next.
    fn eat(&mut self, b: u8) -> bool {
        self.ws();
        if self.s.get(self.i) == Some(&b) {
            self.i += 1;
            true
        } else {
            false
        }
    }

    fn null(&mut self) -> bool {
        self.ws();
        if self.s.get(self.i..).is_some_and(|r| r.starts_with(b"null")) {
            self.i += 4;
            true
        } else {
            false
        }
    }

    /// A string without escapes; `None` for anything else.
    fn string(&mut self) -> Option<&'a [u8]> {
        if !self.eat(b'"') {
            return None;
        }
        let start = self.i;
        loop {
            match *self.s.get(self.i)? {
                b'"' => break,
                b'\\' | 0..=0x1f => return None,
                _ => self.i += 1,
            }
        }
        let key = self.s.get(start..self.i)?;
        self.i += 1;
        Some(key)
    }

    /// An object key and its colon.
    fn key(&mut self) -> Option<&'a [u8]> {
        let k = self.string()?;
        self.eat(b':').then_some(k)
    }

    fn digits(&mut self) -> usize {
        let start = self.i;
        while self.s.get(self.i).is_some_and(u8::is_ascii_digit) {
            self.i += 1;
        }
        self.i - start
    }

    /// A JSON number (RFC 8259 grammar) as a finite f64, correctly rounded.
    /// The grammar is checked here, and the significand m and exponent e
    /// of m · 10^e are gathered on the way (eight digits at a time). When
    /// m ≤ 2^53 and |e| ≤ 22, both are exact in f64, so one IEEE operation
    /// rounds m · 10^e correctly (Clinger's fast path: most numbers of 16
    /// or fewer digits). Any other number (17 significant digits, as 35 %
    /// of what Python writes) goes to `fast_float2` (Eisel–Lemire with an
    /// exact fallback: correctly rounded, as `str::parse` and serde_json's
    /// `float_roundtrip`), which must read exactly the same text.
    fn number(&mut self) -> Option<f64> {
        self.ws();
        let rest = self.s.get(self.i..)?;
        let neg = rest.first() == Some(&b'-');
        let start = usize::from(neg);
        let mut m = 0u64;
        let int_end = match rest.get(start..)? {
            [b'0', b'0'..=b'9', ..] => return None,
            [b'0', ..] => start + 1,
            [b'1'..=b'9', ..] => digits(rest, start, &mut m),
            _ => return None,
        };
        let mut end = int_end;
        let mut frac = 0;
        if rest.get(end) == Some(&b'.') {
            let f_end = digits(rest, end + 1, &mut m);
            frac = f_end - (end + 1);
            if frac == 0 {
                return None;
            }
            end = f_end;
        }
        let (mut exp, mut small_exp) = (0i64, true);
        if let Some(b'e' | b'E') = rest.get(end) {
            end += 1;
            let neg_exp = rest.get(end) == Some(&b'-');
            if let Some(b'-' | b'+') = rest.get(end) {
                end += 1;
            }
            let mut x = 0u64;
            let e_end = digits(rest, end, &mut x);
            if e_end == end {
                return None;
            }
            // At most 4 digits: |exp| < 10^4 (longer ones go to fast_float2).
            small_exp = e_end - end <= 4;
            if small_exp {
                exp = if neg_exp { -(x as i64) } else { x as i64 };
            }
            end = e_end;
        }
        // Digits in m (leading zeros too: conservative); m is exact up to 19.
        let n = int_end - start + frac;
        let e = exp - frac as i64;
        let v = match POW10.get(e.unsigned_abs() as usize) {
            Some(&p) if small_exp && n <= 19 && m <= 1 << 53 => {
                let x = if e < 0 { m as f64 / p } else { m as f64 * p };
                if neg { -x } else { x }
            }
            _ => {
                let (v, len) = fast_float2::parse_partial::<f64, _>(rest.get(..end)?).ok()?;
                (len == end).then_some(v)?
            }
        };
        self.i += end;
        v.is_finite().then_some(v)
    }

    /// A small unsigned integer (the cone `edges`, a u8).
    fn small_uint(&mut self) -> Option<u8> {
        self.ws();
        let start = self.i;
        let k = self.digits();
        if k == 0 || (k > 1 && self.s.get(start) == Some(&b'0')) {
            return None;
        }
        if k > 3 {
            return None;
        }
        if let Some(b'.' | b'e' | b'E') = self.s.get(self.i) {
            return None;
        }
        let v = self
            .s
            .get(start..self.i)?
            .iter()
            .fold(0u32, |v, &d| v * 10 + u32::from(d - b'0'));
        u8::try_from(v).ok()
    }

    /// `[x, ...]` into `out`; the count, `None` if more than `out` holds.
    fn numbers<const N: usize>(&mut self, out: &mut [f64; N]) -> Option<usize> {
        if !self.eat(b'[') {
            return None;
        }
        if self.eat(b']') {
            return Some(0);
        }
        let mut k = 0;
        loop {
            *out.get_mut(k)? = self.number()?;
            k += 1;
            if !self.eat(b',') {
                return self.eat(b']').then_some(k);
            }
        }
    }

    /// `{"p": [..], "n": [..]}` with 2 or 3 numbers in each, alike.
    fn contact(&mut self) -> Option<([f64; 3], [f64; 3], usize)> {
        if !self.eat(b'{') {
            return None;
        }
        let (mut p, mut n) = ([0.0; 3], [0.0; 3]);
        let (mut kp, mut kn) = (None, None);
        loop {
            match self.key()? {
                b"p" if kp.is_none() => kp = Some(self.numbers(&mut p)?),
                b"n" if kn.is_none() => kn = Some(self.numbers(&mut n)?),
                _ => return None,
            }
            if !self.eat(b',') {
                self.eat(b'}').then_some(())?;
                break;
            }
        }
        match (kp, kn) {
            (Some(a), Some(b)) if a == b && (a == 2 || a == 3) => Some((p, n, a)),
            _ => None,
        }
    }

    /// `"frictionless"`, `{"coulomb": {"mu": .., "edges": ..}}` or
    /// `{"soft_finger": {"mu": .., "edges": .., "torsion": ..}}`.
    fn model(&mut self) -> Option<ModelIn> {
        self.ws();
        if self.s.get(self.i) == Some(&b'"') {
            return (self.string()? == b"frictionless").then_some(ModelIn::Frictionless);
        }
        if !self.eat(b'{') {
            return None;
        }
        let soft = match self.key()? {
            b"coulomb" => false,
            b"soft_finger" => true,
            _ => return None,
        };
        if !self.eat(b'{') {
            return None;
        }
        let (mut mu, mut edges, mut torsion) = (None, None, None);
        if !self.eat(b'}') {
            loop {
                match self.key()? {
                    b"mu" if mu.is_none() => mu = Some(self.number()?),
                    b"edges" if edges.is_none() => edges = Some(self.small_uint()?),
                    b"torsion" if soft && torsion.is_none() => torsion = Some(self.number()?),
                    _ => return None,
                }
                if !self.eat(b',') {
                    self.eat(b'}').then_some(())?;
                    break;
                }
            }
        }
        self.eat(b'}').then_some(())?;
        let mu = mu?;
        let edges = edges.unwrap_or_else(default_edges);
        Some(if soft {
            ModelIn::SoftFinger {
                mu,
                edges,
                torsion: torsion?,
            }
        } else {
            ModelIn::Coulomb { mu, edges }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The whole string as one JSON number on the fast path.
    fn num(s: &str) -> Option<f64> {
        let mut c = Cursor {
            s: s.as_bytes(),
            i: 0,
        };
        let v = c.number()?;
        (c.i == s.len()).then_some(v)
    }

    fn same_as_std(s: &str) {
        let want = s.parse::<f64>().expect("valid");
        assert_eq!(num(s).map(f64::to_bits), Some(want.to_bits()), "{s}");
    }

    #[test]
    fn numbers_are_correctly_rounded() {
        for s in [
            "0",
            "-0",
            "1",
            "-1.5",
            "0.1",
            "0.30000000000000004",
            "1e22",
            "1e23",
            "9007199254740992",
            "9007199254740993",
            "2.2250738585072014e-308",
            "4.9e-324",
            "1.7976931348623157e308",
            "123456789012345678901234",
            "0.000000000000000000000000001",
            "1E5",
            "1e+5",
            "1.5e-3",
            "0.8587667612026093",
            "-0.35043301713143943",
        ] {
            same_as_std(s);
        }
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..100_000 {
            // Shortest round-trip forms, as serde_json and Python write them.
            let x = f64::from_bits(rng.random::<u64>());
            if x.is_finite() {
                let s = serde_json::to_string(&x).expect("finite");
                same_as_std(&s);
                assert_eq!(num(&s), Some(x), "{s}");
            }
            // Random digit strings: up to 25 digits, a point, an exponent.
            let k = rng.random_range(1..=25);
            let mut s: String = (0..k)
                .map(|_| char::from(b'0' + rng.random_range(0..10u8)))
                .collect();
            if s.len() > 1 && s.starts_with('0') {
                s.replace_range(0..1, "0.");
            } else if rng.random_bool(0.7) {
                let at = rng.random_range(1..=s.len());
                if at < s.len() {
                    s.insert(at, '.');
                }
            }
            if rng.random_bool(0.5) {
                s = format!("{s}e{}", rng.random_range(-40..=40));
            }
            if rng.random_bool(0.5) {
                s.insert(0, '-');
            }
            same_as_std(&s);
        }
    }

    #[test]
    fn non_json_numbers_are_refused() {
        for s in [
            "", "-", "01", "-01", "00", "1.", "1.e5", "-.5", ".5", "+1", "1e", "1e+", "1.5e",
            "inf", "-inf", "NaN", "0x10", "1e400", "-1e400", "- 1", "1_0",
        ] {
            assert_eq!(num(s), None, "{s:?}");
        }
    }

    #[test]
    fn lines_of_another_shape_are_refused() {
        let mut g = LineGrasp::default();
        let good = r#"{"contacts":[{"p":[0,0],"n":[1,0]}]}"#;
        assert!(g.parse(good.as_bytes()));
        let many: Vec<String> = (0..=LINE_CAPACITY)
            .map(|_| r#"{"p":[0,0],"n":[1,0]}"#.to_string())
            .collect();
        let too_many = format!(r#"{{"contacts":[{}]}}"#, many.join(","));
        for line in [
            "",
            "{}",
            "[]",
            r#"{"contacts":[]}"#,
            r#"{"contacts":null}"#,
            r#"{"contacts":[{"p":[0,0],"n":[1,0,0]}]}"#,
            r#"{"contacts":[{"p":[0,0,0],"n":[1,0,0]},{"p":[0,0],"n":[1,0]}]}"#,
            r#"{"contacts":[{"p":[0],"n":[1]}]}"#,
            r#"{"contacts":[{"p":[0,0],"n":[1,0]}],"wrenches":[[1]]}"#,
            r#"{"contacts":[{"p":[0,0],"n":[1,0],"q":1}]}"#,
            r#"{"contacts":[{"p":[0,0]}]}"#,
            r#"{"contacts":[{"p":[0,0],"n":[1,0]}],"comment":"x"}"#,
            r#"{"contacts":[{"p":[0,0],"n":[1,0]}],"contacts":[{"p":[0,0],"n":[1,0]}]}"#,
            r#"{"contacts":[{"p":[0,0],"p":[0,0],"n":[1,0]}]}"#,
            r#"{"wrenches":[[1,2],[1]]}"#,
            r#"{"wrenches":[[]]}"#,
            r#"{"wrenches":[[1,2,3,4,5,6,7]]}"#,
            r#"{"contacts":[{"p":[0,0],"n":[1,0]}]} x"#,
            r#"{"contacts":[{"p":[0,0],"n":[1,0]}],}"#,
            r#"{"contacts":[{"p":[0,0],"n":[1,0]},]}"#,
            r#"{"contacts":[{"p":[0,0],"n":[1,0]}],"model":null}"#,
            r#"{"contacts":[{"p":[0,0],"n":[1,0]}],"model":"coulomb"}"#,
            r#"{"contacts":[{"p":[0,0],"n":[1,0]}],"model":{"coulomb":{"mu":0.5,"edges":8.0}}}"#,
            r#"{"contacts":[{"p":[0,0],"n":[1,0]}],"model":{"coulomb":{"mu":0.5,"torsion":1}}}"#,
            r#"{"contacts":[{"p":[0,0],"n":[1,0]}],"model":{"soft_finger":{"mu":0.5}}}"#,
            r#"{"contacts":[{"p":[0,0],"n":[1,0]}],"reference_point":[0]}"#,
            r#"{"contacts":[{"p":[0,0],"n":[1,0]}],"torque_scale":"1"}"#,
            r#"{"cont\u0061cts":[{"p":[0,0],"n":[1,0]}]}"#,
            r#"{"contacts":[{"p":[1e999,0],"n":[1,0]}]}"#,
            too_many.as_str(),
        ] {
            assert!(!g.parse(line.as_bytes()), "{line}");
        }
        assert!(!g.parse(b"{\"contacts\":[{\"p\":[0,0],\"n\":[1,0]}],\"\xff\":1}"));
    }
}
