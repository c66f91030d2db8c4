//! The fast path for one `--batch` line: a strict reader of the grasp JSON
//! (`{"contacts": [{"p": [..], "n": [..]}, ..], "model": .., "torque_scale": ..,
//! "reference_point": [..]}` or `{"wrenches": [[..], ..]}`) into fixed-size
//! stack arrays, with no allocation.
//!
//! It accepts only well-formed lines whose shape is already valid (known
//! keys, each once; 2 or 3 numbers in every `p` and `n`, all alike; raw
//! wrenches of one dimension in 1..=6; at most [`LINE_CAPACITY`] entries).
//! Anything else, including every malformed line, makes [`LineGrasp::parse`] return
//! `None`, and the caller parses the line again with serde into
//! [`GraspIn`](crate::rigid::grasp::GraspIn), which accepts the same grasps and names
//! the offending field when there is one. So the fast path changes speed,
//! never answers or messages. Numbers are checked against the JSON grammar
//! in the same single pass that gathers their digits. The `0.…` fractions
//! that make up most coordinates are read sixteen bytes at once with SIMD
//! and converted by an Eisel–Lemire step specialized to their exponents
//! (`fraction`, `fraction_value`, whose four powers of five a test derives
//! by exact arithmetic); other numbers by Clinger's fast path
//! (`decimal_to_f64`), and the rest from their text by the public parser of
//! `lexical-parse-float`. All round correctly, as serde_json's
//! `float_roundtrip` does.

use crate::rigid::grasp::{
    Frames, GraspError, ModelIn, contact_wrenches, default_edges, frame_of, lend_contacts,
    raw_wrenches, wrench_count,
};
use fixel_core::{Contact2, Contact3, MAX_DIM, Wrenches};
use wide::{i16x8, u8x16};

/// Most contacts or raw wrenches a line may hold on the fast path (the host
/// wrench capacity; longer lines take the serde path and its error).
pub const LINE_CAPACITY: usize = crate::rigid::grasp::CAPACITY;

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
    /// Negates every contact normal (the line's normals point out of the
    /// part, as Dex-Net's do); raw wrenches are left as they are.
    pub fn flip_normals(&mut self) {
        for c in self.planar.iter_mut().take(self.len) {
            c.n = c.n.map(|x| -x);
        }
        for c in self.spatial.iter_mut().take(self.len) {
            c.n = c.n.map(|x| -x);
        }
    }

    /// How many wrenches the grasp generates (for choosing a capacity).
    pub fn wrench_count(&self) -> usize {
        match self.kind {
            Kind::Raw { .. } => self.len,
            Kind::Planar => wrench_count(self.model, false, self.len),
            Kind::Spatial => wrench_count(self.model, true, self.len),
        }
    }

    /// The wrench matrix at capacity `W`, lent to `f`, exactly as
    /// [`GraspIn::with_wrenches`](crate::rigid::grasp::GraspIn::with_wrenches) builds it
    /// (same conversion functions, same errors).
    pub fn with_wrenches<const W: usize, R>(
        &self,
        normalize: bool,
        f: impl FnOnce(&Wrenches<f64, W>) -> R,
    ) -> Result<R, GraspError> {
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
                contact_wrenches(cs, self.model, self.frame()?, normalize, f)
            }
            Kind::Spatial => {
                let cs = self.spatial.get(..n).unwrap_or(&[]);
                contact_wrenches(cs, self.model, self.frame()?, normalize, f)
            }
        }
    }

    /// [`crate::rigid::grasp::WrenchSource::with_centred`] for a batch line.
    pub fn with_centred<const W: usize, R>(
        &self,
        normalize: bool,
        f: impl FnOnce(&Wrenches<f64, W>, Frames) -> R,
    ) -> Result<Option<R>, GraspError> {
        let n = self.len;
        match self.kind {
            Kind::Raw { .. } => Ok(None),
            Kind::Planar => {
                let cs = self.planar.get(..n).unwrap_or(&[]);
                lend_contacts(cs, self.model, self.frame()?, normalize, true, f)
            }
            Kind::Spatial => {
                let cs = self.spatial.get(..n).unwrap_or(&[]);
                lend_contacts(cs, self.model, self.frame()?, normalize, true, f)
            }
        }
    }

    fn frame(&self) -> Result<fixel_core::Frame<f64>, GraspError> {
        let reference = self
            .reference
            .as_ref()
            .map(|(c, k)| c.get(..*k).unwrap_or(&[]));
        frame_of(self.torque_scale, None, reference)
    }

    /// Reads one line on the fast path into `self`; `false` sends the line
    /// to the serde path (and leaves `self` unspecified).
    pub fn parse(&mut self, line: &[u8]) -> bool {
        self.parse_opt(line).is_some()
    }

    fn parse_opt(&mut self, line: &[u8]) -> Option<()> {
        let mut c = Cursor { s: line };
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
            if !c.more(b'}')? {
                break;
            }
        }
        c.skip_ws();
        if !c.s.is_empty() {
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
                    let [p0, p1, _] = p;
                    let [n0, n1, _] = n;
                    *self.planar.get_mut(len)? = Contact2 {
                        p: [p0, p1],
                        n: [n0, n1],
                    };
                }
                Kind::Spatial if d == 3 => *self.spatial.get_mut(len)? = Contact3 { p, n },
                _ => return None,
            }
            len += 1;
            if !c.more(b']')? {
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
            if !c.more(b']')? {
                break;
            }
        }
        self.kind = Kind::Raw { dim };
        self.len = len;
        Some(())
    }
}

/// The rest of the line, consumed from the front. The line is read as
/// bytes, with no UTF-8 pass: every token the fast path accepts is ASCII
/// (a key is compared with ASCII names, numbers and whitespace are ASCII),
/// so a line with other bytes is refused here and judged by the serde path.
/// Lines written without whitespace (Python's `json.dumps(..,
/// separators=(",", ":"))`) never enter the whitespace loop: each token
/// looks at the next byte first.
struct Cursor<'a> {
    s: &'a [u8],
}

/// 10^0 ..= 10^22: exactly representable in f64 (Clinger's fast path).
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// 10^0 ..= 10^7: the scale of a group of fewer than eight digits.
const POW10_INT: [u64; 8] = [1, 10, 100, 1_000, 10_000, 100_000, 1_000_000, 10_000_000];

/// The significand of a number with at most this many significant digits
/// is exact in a u64 (10^19 < 2^64).
const EXACT_DIGITS: usize = 19;

/// The run of ASCII digits at the start of `s`, appended to the decimal `m`
/// (wrapping: `m` is only used while it has at most [`EXACT_DIGITS`]
/// significant digits): the number of digits and what follows them.
///
/// Eight bytes are classified at once ([`leading_digits`], SWAR as in
/// Lemire's fast_float): a group of eight digits is reduced in three
/// multiplications, and the first non-digit of a group ends the run, its
/// leading digits reduced the same way after shifting them to the top of
/// the word.
#[inline(always)]
fn digits<'s>(mut s: &'s [u8], m: &mut u64) -> (usize, &'s [u8]) {
    let mut n = 0;
    loop {
        let (d, k) = leading_digits(word(s));
        if k == 8 {
            *m = m.wrapping_mul(100_000_000).wrapping_add(eight_digits(d));
            n += 8;
            s = s.get(8..).unwrap_or_default();
            continue;
        }
        if k > 0 {
            // The k digits to the top, zeros below: their value alone.
            let top = d << (64 - 8 * k as u32);
            *m = m
                .wrapping_mul(POW10_INT[k & 7])
                .wrapping_add(eight_digits(top));
        }
        return (n + k, s.get(k..).unwrap_or_default());
    }
}

/// The leading ASCII digits of the eight bytes `v` (the first character in
/// the lowest byte): the bytes' digit values and how many digits lead
/// (0..=8). A borrow of the subtraction runs only upward, from the first
/// non-digit on, so every value below it is exact, and the first
/// non-digit's high bit is set in one of the two terms.
#[inline(always)]
fn leading_digits(v: u64) -> (u64, usize) {
    let d = v.wrapping_sub(0x3030_3030_3030_3030);
    let non_digits = (v.wrapping_add(0x4646_4646_4646_4646) | d) & 0x8080_8080_8080_8080;
    (d, (non_digits.trailing_zeros() / 8) as usize)
}

/// The first eight bytes of `s` as a little-endian word; at the end of the
/// line the missing bytes read as 0, which is no digit.
#[inline(always)]
fn word(s: &[u8]) -> u64 {
    match s.first_chunk::<8>() {
        Some(w) => u64::from_le_bytes(*w),
        None => {
            let mut w = [0; 8];
            for (b, &c) in w.iter_mut().zip(s) {
                *b = c;
            }
            u64::from_le_bytes(w)
        }
    }
}

/// The decimal value of eight digit values (one per byte, the first
/// character in the lowest byte): pairs, then quads, then the eight.
#[inline(always)]
fn eight_digits(d: u64) -> u64 {
    let d = (d.wrapping_mul(10).wrapping_add(d >> 8)) & 0x00ff_00ff_00ff_00ff;
    let d = (d.wrapping_mul(100).wrapping_add(d >> 16)) & 0x0000_ffff_0000_ffff;
    (d.wrapping_mul(10_000).wrapping_add(d >> 32)) & 0xffff_ffff
}

/// The value of the decimal `m · 10^e`, correctly rounded, or `None` when
/// it takes the complete parser. When m ≤ 2^53 and |e| ≤ 22 both factors
/// are exact in f64, so one IEEE operation rounds correctly (Clinger's fast
/// path: most numbers of 16 or fewer digits). The others (17 significant
/// digits and |x| ≥ 1, or large exponents) are read again from their text
/// by [`number_slow`].
#[inline(always)]
fn decimal_to_f64(m: u64, e: i64) -> Option<f64> {
    if m <= 1 << 53
        && let Some(&p) = POW10.get(e.unsigned_abs() as usize)
    {
        return Some(if e < 0 { m as f64 / p } else { m as f64 * p });
    }
    None
}

/// 5^q for q = −19..=−16 (the exponents [`fraction_value`] meets),
/// normalized to 128 bits with the top bit set and rounded up, as (high,
/// low) words: the entries of the Eisel–Lemire table (`lexical-parse-float`
/// and `fast_float` use the same ones). The test
/// `powers_of_five_are_exact` derives them by long division.
const POW5_FRACTION: [(u64, u64); 4] = [
    (0xec1e_4a7d_b695_61a5, 0x2b31_e9e3_d06c_32e6), // 5^-19
    (0x9392_ee8e_921d_5d07, 0x3aff_322e_6243_9fd0), // 5^-18
    (0xb877_aa32_36a4_b449, 0x09be_feb9_fad4_87c3), // 5^-17
    (0xe695_94be_c44d_e15b, 0x4c2e_be68_7989_a9b4), // 5^-16
];

/// `KEEP[k]`: all ones in the first k of sixteen bytes, zeros after.
const KEEP: [[u8; 16]; 17] = {
    let mut t = [[0; 16]; 17];
    let mut k = 0;
    while k <= 16 {
        let mut i = 0;
        while i < k {
            t[k][i] = 0xff;
            i += 1;
        }
        k += 1;
    }
    t
};

/// The value of `0.` followed by `rest` when `rest` starts with at most
/// 19 digits and no exponent follows them (every |x| in [1e-4, 1) as
/// Python, Rust and serde write it), and what follows the digits; `None`
/// sends the number to the general reader.
///
/// The first 16 bytes are read as one SIMD vector (`wide`: SSE2 here,
/// NEON on ARM, plain arrays elsewhere): the digits are found with one
/// comparison, the bytes after the last of them are cleared, and the
/// sixteen digit values are reduced to pairs, groups of four and groups of
/// eight with multiply-adds, which leaves one scalar step. The cleared bytes
/// read as trailing zeros, so the value is d · 10^(16−k) for the k digits
/// d, and the number is that significand times 10^−16: the same number.
#[inline(always)]
fn fraction(rest: &[u8]) -> Option<(f64, &[u8])> {
    let chars = u8x16::new(*rest.first_chunk::<16>()?);
    // A byte is a digit when its distance above b'0' is at most 9 (the
    // others wrap to 10..=255).
    let d = chars - u8x16::splat(b'0');
    let digit = d.min(u8x16::splat(9)).simd_eq(d).to_bitmask();
    let k = (!digit).trailing_zeros() as usize;
    let d = d & u8x16::new(*KEEP.get(k)?);
    let ten = i16x8::new([10, 1, 10, 1, 10, 1, 10, 1]);
    let hundred = i16x8::new([100, 1, 100, 1, 100, 1, 100, 1]);
    let ten_thousand = i16x8::new([10_000, 1, 10_000, 1, 10_000, 1, 10_000, 1]);
    let pairs = [
        i16x8::from_u8x16_low(d).dot(ten),
        i16x8::from_u8x16_high(d).dot(ten),
    ];
    let quads = i16x8::from_i32x8_saturate(wide::bytemuck::cast(pairs)).dot(hundred);
    // Groups of eight (each at most 99,999,999, so an i32): both halves.
    let eights = i16x8::from_i32x8_saturate(wide::bytemuck::cast([quads, quads])).dot(ten_thousand);
    let [hi, lo, _, _] = eights.to_array().map(|x| x as u64);
    let m = hi * 100_000_000 + lo;
    if k == 0 {
        return None;
    }
    // A full window of sixteen digits may be followed by up to three more
    // (Python writes 17 significant digits at most; more than 19 in all,
    // leading zeros included, may not be exact). They are classified in
    // the next eight bytes at once ([`leading_digits`]), and taken with no
    // branch on their number nor on k: both vary at random from number to
    // number, so a branch would be mispredicted.
    let (d, more) = leading_digits(word(rest.get(16..)?));
    let j = if k == 16 { more } else { 0 };
    if j > EXACT_DIGITS - 16 {
        return None;
    }
    // The value of the first j of them (the later bytes of d may be
    // anything, but only the exact ones below the first non-digit are
    // picked).
    let [d0, d1, d2, ..] = d.to_le_bytes().map(u64::from);
    let tail = [0, d0, d0 * 10 + d1, (d0 * 10 + d1) * 10 + d2];
    let m = m * POW10_INT.get(j)? + tail.get(j)?;
    let (e, after) = (-16 - j as i64, rest.get(k + j..)?);
    if let Some(b'e' | b'E') = after.first() {
        return None;
    }
    Some((fraction_value(m, e)?, after))
}

/// m · 10^q correctly rounded, for what [`fraction`] reads: m < 10^19 and
/// −19 ≤ q ≤ −16, so a nonzero value lies in [10^−19, 1), far from
/// subnormals and overflow. This is the Eisel–Lemire step, with its
/// 128-bit powers of five ([`POW5_FRACTION`]), without the branches this
/// range never takes:
/// - the 128-bit product always decides the rounding for −27 ≤ q ≤ 55
///   (Mushtak & Lemire, "Fast number parsing without fallback", 2023), so
///   there is no undecided case;
/// - there are no ties: m · 10^q halfway between two doubles needs m to be
///   a multiple of 5^−q times a 54-bit odd number, more than 2^64 for q ≤ −5.
///
/// It takes two multiplications at most and no division, where Clinger's
/// fast path would divide by 10^16 (the costliest instruction of the
/// reader) and a 17-digit significand would call the general step.
#[inline(always)]
fn fraction_value(m: u64, q: i64) -> Option<f64> {
    if m == 0 {
        return Some(0.0);
    }
    let index = usize::try_from(q + 19).ok()?;
    // 5^q normalized to 128 bits (the top bit set): high and low words.
    let &(hi5, lo5) = POW5_FRACTION.get(index)?;
    let lz = m.leading_zeros();
    let w = m << lz;
    let first = u128::from(w) * u128::from(hi5);
    let (mut lo, mut hi) = (first as u64, (first >> 64) as u64);
    // Of the high word, 55 bits are kept (53, a round bit and one that
    // may be zero); when the 9 below them are all ones, the low word of
    // 5^q may carry into them, so its product is added.
    const BELOW: u64 = u64::MAX >> 55;
    if hi & BELOW == BELOW {
        let second = ((u128::from(w) * u128::from(lo5)) >> 64) as u64;
        lo = lo.wrapping_add(second);
        if second > lo {
            hi += 1;
        }
    }
    let upper = (hi >> 63) as u32;
    let mut mantissa = hi >> (upper + 9);
    // The binary exponent of 10^q (⌊q·log2 10⌋ + 63, as the table is
    // scaled), biased for f64.
    let power = ((q as i32).wrapping_mul(152_170 + 65_536) >> 16) + 63;
    let mut exp = power + upper as i32 - lz as i32 + 1023;
    // Round on the last bit kept (never a tie, see above).
    mantissa += mantissa & 1;
    mantissa >>= 1;
    if mantissa >= 1 << 53 {
        mantissa = 1 << 52;
        exp += 1;
    }
    let exp = u64::try_from(exp)
        .ok()
        .filter(|&e| (1..0x7ff).contains(&e))?;
    Some(f64::from_bits((mantissa & !(1 << 52)) | exp << 52))
}

/// A number, already checked against the JSON grammar, that the one-pass
/// reader does not convert itself: `lexical-parse-float`'s complete
/// (correctly rounding) parser reads it from its text. Its public API
/// only: it measured 233 instructions a number here, `fast_float2` 200 and
/// `str::parse` 407 (bench/README.md).
#[cold]
#[inline(never)]
fn number_slow(text: &[u8]) -> Option<f64> {
    let v: f64 = lexical_parse_float::FromLexical::from_lexical(text).ok()?;
    v.is_finite().then_some(v)
}

/// `s` without its leading JSON whitespace. Only the first byte is tested
/// inline, with one comparison: every JSON whitespace byte is at most
/// b' ', and so are only control bytes, which [`ws`] leaves in place for
/// the caller to refuse. Compact lines never enter the loop.
#[inline(always)]
fn skip_ws(s: &[u8]) -> &[u8] {
    match s.first() {
        Some(&b) if b <= b' ' => ws(s),
        _ => s,
    }
}

#[cold]
#[inline(never)]
fn ws(mut s: &[u8]) -> &[u8] {
    while let [b' ' | b'\t' | b'\n' | b'\r', rest @ ..] = s {
        s = rest;
    }
    s
}

/// The JSON number (RFC 8259 grammar) at the start of `text` as a finite
/// f64, correctly rounded as by `str::parse` and serde_json's
/// `float_roundtrip`, and what follows it. The grammar is checked in one
/// pass that also gathers the significand m (eight digits at a time; the
/// leading zeros of the fraction of `0.…` are skipped, so they do not
/// count as digits) and the exponent e of m · 10^e; [`decimal_to_f64`]
/// converts them. `0.…` fractions take [`fraction`] first. A number it
/// does not convert (more than
/// [`EXACT_DIGITS`] significant digits, an exponent of more than 4
/// digits, or a significand Clinger's fast path cannot take) goes to
/// [`number_slow`] with its text.
#[inline(always)]
fn number(text: &[u8]) -> Option<(f64, &[u8])> {
    let (neg, s) = match text {
        [b'-', rest @ ..] => (true, rest),
        _ => (false, text),
    };
    if let [b'0', b'.', rest @ ..] = s {
        if let Some((v, rest)) = fraction(rest) {
            // v ≥ +0, so setting the sign bit negates it (−0 too), with no
            // branch on the sign (half the numbers, at random).
            return Some((f64::from_bits(v.to_bits() | u64::from(neg) << 63), rest));
        }
    }
    let mut m = 0u64;
    // Digits after the point, and significant digits gathered in m.
    let (mut frac, sig);
    let s = match s {
        [b'0', b'.', rest @ ..] => {
            let mut rest = rest;
            let mut zeros = 0;
            while let [b'0', r @ ..] = rest {
                zeros += 1;
                rest = r;
            }
            let (k, rest) = digits(rest, &mut m);
            (frac, sig) = (zeros + k, k);
            if frac == 0 {
                return None;
            }
            rest
        }
        [b'0', b'0'..=b'9', ..] => return None,
        [b'0', rest @ ..] => {
            (frac, sig) = (0, 0);
            rest
        }
        [b'1'..=b'9', ..] => {
            let (k, rest) = digits(s, &mut m);
            frac = 0;
            match rest {
                [b'.', rest @ ..] => {
                    let (f, rest) = digits(rest, &mut m);
                    if f == 0 {
                        return None;
                    }
                    (frac, sig) = (f, k + f);
                    rest
                }
                _ => {
                    sig = k;
                    rest
                }
            }
        }
        _ => return None,
    };
    // More than 4 exponent digits go to the complete parser.
    let (mut exp, mut long_exp, mut s) = (0i64, false, s);
    if let [b'e' | b'E', rest @ ..] = s {
        let (neg_exp, rest) = match rest {
            [b'-', r @ ..] => (true, r),
            [b'+', r @ ..] => (false, r),
            _ => (false, rest),
        };
        let mut x = 0u64;
        let (k, rest) = digits(rest, &mut x);
        if k == 0 {
            return None;
        }
        long_exp = k > 4;
        exp = if neg_exp { -(x as i64) } else { x as i64 };
        s = rest;
    }
    let converted = if sig <= EXACT_DIGITS && !long_exp {
        decimal_to_f64(m, exp - frac as i64)
    } else {
        None
    };
    let v = match converted {
        Some(v) => {
            if neg {
                -v
            } else {
                v
            }
        }
        None => number_slow(text.get(..text.len() - s.len())?)?,
    };
    Some((v, s))
}

impl<'a> Cursor<'a> {
    #[inline(always)]
    fn skip_ws(&mut self) {
        self.s = skip_ws(self.s);
    }

    /// Skips whitespace, then consumes `b` if it comes next.
    #[inline]
    fn eat(&mut self, b: u8) -> bool {
        self.skip_ws();
        match self.s.split_first() {
            Some((&c, rest)) if c == b => {
                self.s = rest;
                true
            }
            _ => false,
        }
    }

    /// After a member or an element: `true` for a comma (another one
    /// follows), `false` for the closing `close`, `None` for anything else.
    #[inline]
    fn more(&mut self, close: u8) -> Option<bool> {
        self.skip_ws();
        let (&c, rest) = self.s.split_first()?;
        self.s = rest;
        if c == b',' {
            Some(true)
        } else {
            (c == close).then_some(false)
        }
    }

    fn null(&mut self) -> bool {
        self.skip_ws();
        match self.s.strip_prefix(b"null") {
            Some(rest) => {
                self.s = rest;
                true
            }
            None => false,
        }
    }

    /// The bytes of a string up to its closing quote. Escapes are not
    /// decoded: every string the fast path takes is compared with a name
    /// that has none, so a string with one (or any non-ASCII byte) simply
    /// matches no name and the line is refused.
    fn string(&mut self) -> Option<&'a [u8]> {
        self.skip_ws();
        let rest = self.s.strip_prefix(b"\"")?;
        let end = rest.iter().position(|&b| b == b'"')?;
        let (text, after) = rest.split_at_checked(end)?;
        self.s = after.get(1..)?;
        Some(text)
    }

    /// An object key and its colon.
    fn key(&mut self) -> Option<&'a [u8]> {
        let k = self.string()?;
        self.eat(b':').then_some(k)
    }

    /// A JSON number ([`number`]).
    fn number(&mut self) -> Option<f64> {
        let (v, rest) = number(skip_ws(self.s))?;
        self.s = rest;
        Some(v)
    }

    /// A small unsigned integer (the cone `edges`, a u8).
    fn small_uint(&mut self) -> Option<u8> {
        self.skip_ws();
        if let [b'0', b'0'..=b'9', ..] = self.s {
            return None;
        }
        let mut v = 0u64;
        let (k, rest) = digits(self.s, &mut v);
        if k == 0 || k > 3 {
            return None;
        }
        if let Some(b'.' | b'e' | b'E') = rest.first() {
            return None;
        }
        self.s = rest;
        u8::try_from(v).ok()
    }

    /// `[x, ...]` into `out`; the count, `None` if more than `out` holds.
    /// The rest of the line is kept in a local while the numbers are read
    /// (in registers), and stored back once.
    fn numbers<const N: usize>(&mut self, out: &mut [f64; N]) -> Option<usize> {
        if !self.eat(b'[') {
            return None;
        }
        if self.eat(b']') {
            return Some(0);
        }
        let mut s = self.s;
        let mut k = 0;
        loop {
            let (v, rest) = number(skip_ws(s))?;
            *out.get_mut(k)? = v;
            k += 1;
            let (&c, rest) = skip_ws(rest).split_first()?;
            match c {
                b',' => s = rest,
                b']' => {
                    self.s = rest;
                    return Some(k);
                }
                _ => return None,
            }
        }
    }

    /// `{"p": [..], "n": [..]}` with 2 or 3 numbers in each, alike.
    fn contact(&mut self) -> Option<([f64; 3], [f64; 3], usize)> {
        let (mut p, mut n) = ([0.0; 3], [0.0; 3]);
        // Compact JSON (`{"p":[..],"n":[..]}`, as written with no spaces)
        // is matched literally; any other spelling is read from the start
        // of the contact again, key by key.
        let start = self.s;
        if self.s.starts_with(b"{\"p\":[") {
            self.s = self.s.get(5..)?;
            let kp = self.numbers(&mut p)?;
            if let Some(rest) = self.s.strip_prefix(b",\"n\":") {
                self.s = rest;
                let kn = self.numbers(&mut n)?;
                if let Some(rest) = self.s.strip_prefix(b"}") {
                    self.s = rest;
                    return (kp == kn && (kp == 2 || kp == 3)).then_some((p, n, kp));
                }
            }
            self.s = start;
        }
        if !self.eat(b'{') {
            return None;
        }
        let (mut kp, mut kn) = (None, None);
        loop {
            match self.key()? {
                b"p" if kp.is_none() => kp = Some(self.numbers(&mut p)?),
                b"n" if kn.is_none() => kn = Some(self.numbers(&mut n)?),
                _ => return None,
            }
            if !self.more(b'}')? {
                break;
            }
        }
        match (kp, kn) {
            (Some(a), Some(b)) if a == b && (a == 2 || a == 3) => Some((p, n, a)),
            _ => None,
        }
    }

    /// `"frictionless"`, `{"coulomb": {"mu": .., "edges": ..}}`,
    /// `{"soft_finger": {"mu": .., "edges": .., "torsion": ..}}` or
    /// `{"soft_patch": {"mu": .., "edges": .., "radius": ..}}`, each with an
    /// optional `"axis": [x, y, z]`.
    fn model(&mut self) -> Option<ModelIn> {
        self.skip_ws();
        if self.s.first() == Some(&b'"') {
            return (self.string()? == b"frictionless").then_some(ModelIn::Frictionless);
        }
        if !self.eat(b'{') {
            return None;
        }
        // the extra parameter's key: none (coulomb), torsion or radius
        let extra: Option<&[u8]> = match self.key()? {
            b"coulomb" => None,
            b"soft_finger" => Some(b"torsion"),
            b"soft_patch" => Some(b"radius"),
            _ => return None,
        };
        if !self.eat(b'{') {
            return None;
        }
        let (mut mu, mut edges, mut value, mut axis) = (None, None, None, None);
        if !self.eat(b'}') {
            loop {
                match self.key()? {
                    b"mu" if mu.is_none() => mu = Some(self.number()?),
                    b"edges" if edges.is_none() => edges = Some(self.small_uint()?),
                    b"axis" if axis.is_none() => {
                        let mut v = [0.0; 3];
                        (self.numbers(&mut v)? == 3).then_some(())?;
                        axis = Some(v);
                    }
                    k if Some(k) == extra && value.is_none() => value = Some(self.number()?),
                    _ => return None,
                }
                if !self.more(b'}')? {
                    break;
                }
            }
        }
        self.eat(b'}').then_some(())?;
        let mu = mu?;
        let edges = edges.unwrap_or_else(default_edges);
        Some(match extra {
            None => ModelIn::Coulomb { mu, edges, axis },
            Some(b"torsion") => ModelIn::SoftFinger {
                mu,
                edges,
                torsion: value?,
                axis,
            },
            Some(_) => ModelIn::SoftPatch {
                mu,
                edges,
                radius: value?,
                axis,
            },
        })
    }
}
#[cfg(test)]
mod tests {
    use super::*;

    /// [`POW5_FRACTION`] is ⌈2^b / 5^k⌉ for k = 19..=16, with b such that
    /// the quotient has exactly 128 bits, by exact long division.
    #[test]
    fn powers_of_five_are_exact() {
        for (entry, k) in POW5_FRACTION.iter().zip([19u32, 18, 17, 16]) {
            let d = 5u128.pow(k);
            // 2^b / d bit by bit: the quotient grows until it has 128 bits
            let (mut q, mut r) = (0u128, 1u128);
            let mut bits = 0;
            while bits < 128 {
                r <<= 1;
                let bit = r >= d;
                if bit {
                    r -= d;
                }
                if q != 0 || bit {
                    q = (q << 1) | u128::from(bit);
                    bits += 1;
                }
            }
            let ceil = q + u128::from(r != 0);
            assert_eq!(*entry, ((ceil >> 64) as u64, ceil as u64), "5^-{k}");
        }
    }
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The whole string as one JSON number on the fast path.
    fn num(s: &str) -> Option<f64> {
        let mut c = Cursor { s: s.as_bytes() };
        let alone = c.number().filter(|_| c.s.is_empty());
        // The same number inside a line, with more than 16 bytes after it,
        // so that the 16-byte read of `0.…` fractions sees it: the same
        // value, and it stops at the same byte.
        let rest = ",0.25,0.5,0.125]}";
        let line = format!("{s}{rest}");
        let mut c = Cursor { s: line.as_bytes() };
        let in_line = c.number().filter(|_| c.s == rest.as_bytes());
        assert_eq!(alone.map(f64::to_bits), in_line.map(f64::to_bits), "{s}");
        alone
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
            let mut s = random_significand(&mut rng, 0.7);
            if rng.random_bool(0.5) {
                s = format!("{s}e{}", rng.random_range(-40..=40));
            }
            if rng.random_bool(0.5) {
                s.insert(0, '-');
            }
            same_as_std(&s);
        }
    }

    /// The division-free conversion of the 16-byte fraction read, against
    /// `str::parse` on a million significands of every size (and the
    /// powers of two and their neighbours, where rounding turns) at each of
    /// its four exponents.
    #[test]
    fn fraction_values_are_correctly_rounded() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let check = |m: u64, q: i64| {
            let want: f64 = format!("{m}e{q}").parse().expect("valid");
            assert_eq!(
                fraction_value(m, q).map(f64::to_bits),
                Some(want.to_bits()),
                "{m}e{q}"
            );
        };
        for q in -19..=-16 {
            for b in 0..64 {
                let p = 1u64 << b;
                for m in [p - 1, p, p + 1, p.wrapping_mul(3) / 2] {
                    if m < 10u64.pow(19) {
                        check(m, q);
                    }
                }
            }
            for _ in 0..250_000 {
                let digits = rng.random_range(1..=19u32);
                check(rng.random_range(0..10u64.pow(digits)), q);
            }
        }
    }

    #[test]
    fn non_json_numbers_are_refused() {
        for s in [
            "",
            "-",
            "01",
            "-01",
            "00",
            "1.",
            "1.e5",
            "-.5",
            ".5",
            "+1",
            "1e",
            "1e+",
            "1.5e",
            "inf",
            "-inf",
            "NaN",
            "0x10",
            "1e400",
            "-1e400",
            "- 1",
            "1_0",
            "1e-",
            "1E",
            "--1",
            "-+1",
            "0.",
            "-0.",
            "00.5",
            "1.5.5",
            "1e5e5",
            "1e1.5",
            "e5",
            "E5",
            ".",
            "-.",
            "nan",
            "Infinity",
            "-Infinity",
            "true",
            "null",
            "\"1\"",
            "1,5",
            "1 ",
            "0x1p3",
            "\u{663}",
            "1\u{0}",
            "1e99999",
            "123456789012345678901234567890e300",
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

    /// `s` must read as `str::parse` reads it, bit for bit (an infinite
    /// value must be refused: the fast path takes finite numbers only).
    fn check_std(s: &str) {
        let want = s.parse::<f64>().expect("valid");
        let got = num(s).map(f64::to_bits);
        if want.is_finite() {
            assert_eq!(got, Some(want.to_bits()), "{s}");
        } else {
            assert_eq!(got, None, "{s}");
        }
    }

    /// A random digit string of `k` digits.
    fn digit_string(rng: &mut ChaCha8Rng, k: usize) -> String {
        (0..k)
            .map(|_| char::from(b'0' + rng.random_range(0..10u8)))
            .collect()
    }

    /// 1 to 25 random digits as a JSON significand: a leading zero becomes
    /// `0.` (JSON has no leading zeros), otherwise a point goes anywhere
    /// inside with probability `point`.
    fn random_significand(rng: &mut ChaCha8Rng, point: f64) -> String {
        let k = rng.random_range(1..=25);
        let mut d = digit_string(rng, k);
        if d.len() > 1 && d.starts_with('0') {
            d.replace_range(0..1, "0.");
        } else if rng.random_bool(point) {
            let at = rng.random_range(1..=d.len());
            if at < d.len() {
                d.insert(at, '.');
            }
        }
        d
    }

    /// `digits · 10^e` with an exponent in one of the forms JSON allows.
    fn decimal_form(rng: &mut ChaCha8Rng, digits: &str, e: i64) -> String {
        let mark = if rng.random_bool(0.5) { 'e' } else { 'E' };
        let sign = if e < 0 {
            "-"
        } else if rng.random_bool(0.3) {
            "+"
        } else {
            ""
        };
        let zeros = "0".repeat(rng.random_range(0..3));
        format!("{digits}{mark}{sign}{zeros}{}", e.unsigned_abs())
    }

    /// Numbers of every kind the one-pass reader distinguishes, each read
    /// as `str::parse` reads it: random 1–25-digit significands with a
    /// point anywhere and exponents of every form (`e`/`E`, signs,
    /// leading zeros, 5 digits), subnormals, values past the largest
    /// finite one, -0, the limits of Clinger's fast path (2^53, 10^22),
    /// 19- and 20-digit significands, exact ties and near-halfway cases
    /// (where the Eisel–Lemire step must defer to the complete parser).
    #[test]
    fn numbers_read_as_std_reads_them() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for s in [
            "-0",
            "-0.0",
            "0e0",
            "-0e-999",
            "0.000e00000",
            "1e-400",
            "-1e-400",
            "1e99999",
            "1.7976931348623157e308",
            "1.7976931348623158e308",
            "1.7976931348623159e308",
            "179769313486231580793728971405303415079934132710037826936173778980444968292764750946649017977587207096330286416692887910946555547851940402630657488671505820681908902000708383676273854845817711531764475730270069855571366959622842914819860834936475292719074168444365510704342711559699508093042880177904174497792",
            "2.2250738585072011e-308",
            "2.2250738585072012e-308",
            "2.4703282292062327e-324",
            "2.4703282292062328e-324",
            "4.9406564584124654e-324",
            "5e-324",
            "9007199254740991",
            "9007199254740992",
            "9007199254740993",
            "9007199254740994",
            "9007199254740995",
            "9007199254740993e-22",
            "9007199254740993e22",
            "9007199254740992e-23",
            "9007199254740992e23",
            "1e22",
            "1e23",
            "1e-22",
            "1e-23",
            "9999999999999999999",
            "10000000000000000000",
            "18446744073709551615",
            "18446744073709551616",
            "1844674407370955161.5",
            "0.1844674407370955161",
            "0.00000000000000000000000000000000000000001234567890123456789",
            "0.00012345678901234567",
            "123456789012345678901234567890e-30",
            "7.038531e-26",
            "1.00000000000000011102230246251565404236316680908203125",
            "1.00000000000000011102230246251565404236316680908203124",
            "1.00000000000000011102230246251565404236316680908203126",
            // The 16-byte fraction read: short, exactly 16, 17..=19 and 20
            // digits, a significand above 2^53, all zeros, leading zeros,
            // an exponent after it.
            "0.5",
            "0.123456789012345",
            "0.1234567890123456",
            "0.9999999999999999",
            "-0.9007199254740993",
            "0.12345678901234567",
            "0.99999999999999999",
            "0.999999999999999999",
            "0.9999999999999999999",
            "0.99999999999999999999",
            "0.0000000000000000",
            "-0.0000000000000000000",
            "0.0000000000000001234",
            "0.00000000000000000001",
            "0.0016319173947686861",
            "0.1234567890123456e5",
            "0.123e-5",
            "0.12345678901234567E+2",
        ] {
            check_std(s);
        }
        for _ in 0..200_000 {
            // A random significand with a point anywhere and any exponent.
            let d = random_significand(&mut rng, 0.6);
            let s = match rng.random_range(0..4) {
                0 => d,
                1 => {
                    let e = rng.random_range(-30..=30);
                    decimal_form(&mut rng, &d, e)
                }
                2 => {
                    let e = rng.random_range(-350..=330);
                    decimal_form(&mut rng, &d, e)
                }
                _ => {
                    let e = rng.random_range(-99_999..=99_999);
                    decimal_form(&mut rng, &d, e)
                }
            };
            let s = if rng.random_bool(0.5) {
                format!("-{s}")
            } else {
                s
            };
            check_std(&s);

            // Any finite double (subnormals included) in the forms Rust,
            // serde_json and Python write, and with 17 and 21 digits.
            let x = if rng.random_bool(0.2) {
                f64::from_bits(rng.random_range(0..1u64 << 52))
            } else {
                f64::from_bits(rng.random::<u64>())
            };
            if x.is_finite() {
                for s in [
                    serde_json::to_string(&x).expect("finite"),
                    format!("{x:e}"),
                    format!("{x:E}"),
                    format!("{x:.16e}"),
                    format!("{x:.20e}"),
                ] {
                    check_std(&s);
                    if s.len() < 26 {
                        assert_eq!(num(&s).map(f64::to_bits), Some(x.to_bits()), "{s}");
                    }
                }
            }
            let y: f64 = rng.random_range(-1.0..1.0);
            check_std(&format!("{y}"));

            // Near-halfway: the midpoint of two neighbouring doubles to 30
            // digits, rounded to 16..=25 significant digits, and one unit
            // of the last digit either side.
            let x = f64::from_bits(rng.random_range(1..0x7fe0_0000_0000_0000u64));
            let y = f64::from_bits(x.to_bits() + 1);
            let (sx, sy) = (format!("{x:.29e}"), format!("{y:.29e}"));
            let (mx, ex) = sx.split_once('e').expect("exponent");
            let (my, ey) = sy.split_once('e').expect("exponent");
            if ex == ey {
                let a: u128 = mx.replace('.', "").parse().expect("digits");
                let b: u128 = my.replace('.', "").parse().expect("digits");
                let mid = (a + b) / 2;
                let e: i64 = ex.parse().expect("exponent");
                let keep = rng.random_range(16..=25);
                let cut = 10u128.pow(30 - keep);
                for t in [mid / cut - 1, mid / cut, mid / cut + 1] {
                    let e = e - (keep as i64 - 1);
                    check_std(&format!("{t}e{e}"));
                }
            }
            // Exact ties: odd integers between 2^53 and 2^54 (halfway
            // between two doubles), scaled by small powers of two, and
            // divided by them (all their digits written out).
            let m = (1u64 << 53) + 2 * rng.random_range(0..1u64 << 52) + 1;
            let j = rng.random_range(0..=10u32);
            check_std(&(u128::from(m) << j).to_string());
            let exact = u128::from(m) * 5u128.pow(j);
            let text = format!("{exact:0>width$}", width = j as usize + 1);
            let (int, frac) = text.split_at(text.len() - j as usize);
            check_std(&if j == 0 {
                int.to_string()
            } else {
                format!("{int}.{frac}")
            });
        }
    }

    /// Every string the reader takes is a JSON number (serde_json reads
    /// it, to the same bits), and every finite JSON number is taken: over
    /// random strings of number characters.
    #[test]
    fn the_reader_takes_exactly_the_json_numbers() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let alphabet = b"0123456789000.-+eE";
        for _ in 0..200_000 {
            let k = rng.random_range(1..=12);
            let s: String = (0..k)
                .map(|_| char::from(alphabet[rng.random_range(0..alphabet.len())]))
                .collect();
            let json = serde_json::from_str::<f64>(&s)
                .ok()
                .filter(|x| x.is_finite());
            assert_eq!(num(&s).map(f64::to_bits), json.map(f64::to_bits), "{s:?}");
        }
    }

    /// The grasp a fast-path read gives, as the serde type (to compare the
    /// two readers field by field).
    fn as_grasp_in(g: &LineGrasp) -> crate::rigid::grasp::GraspIn {
        use crate::rigid::grasp::{ContactIn, GraspIn};
        fn ins<const D: usize>(cs: impl Iterator<Item = ([f64; D], [f64; D])>) -> Vec<ContactIn> {
            cs.map(|(p, n)| ContactIn {
                p: p.to_vec(),
                n: n.to_vec(),
            })
            .collect()
        }
        let n = g.len;
        let (contacts, wrenches) = match g.kind {
            Kind::Planar => (Some(ins(g.planar[..n].iter().map(|c| (c.p, c.n)))), None),
            Kind::Spatial => (Some(ins(g.spatial[..n].iter().map(|c| (c.p, c.n)))), None),
            Kind::Raw { dim } => (
                None,
                Some(g.raw[..n].iter().map(|r| r[..dim].to_vec()).collect()),
            ),
        };
        GraspIn {
            contacts,
            wrenches,
            model: g.model,
            torque_scale: g.torque_scale,
            torque_scaling: None,
            reference_point: g.reference.map(|(c, k)| c[..k].to_vec()),
        }
    }

    /// Random batch lines: every shape the fast path takes, numbers in
    /// every form Rust, serde_json and Python write (and with 21 digits),
    /// keys in any order, compact or with JSON whitespace anywhere.
    struct Lines {
        rng: ChaCha8Rng,
        spaced: bool,
    }

    impl Lines {
        fn ws(&mut self) -> &'static str {
            if self.spaced && self.rng.random_bool(0.3) {
                [" ", "\t", "\n", "\r", "  \n "][self.rng.random_range(0..5)]
            } else {
                ""
            }
        }

        fn number(&mut self) -> String {
            let r = &mut self.rng;
            let x: f64 = match r.random_range(0..6) {
                0 => f64::from_bits(r.random::<u64>()),
                1 => f64::from_bits(r.random_range(0..1u64 << 52)),
                2 => f64::from(r.random_range(-3..=3i8)),
                3 => -0.0,
                _ => r.random_range(-1.0..1.0),
            };
            let x = if x.is_finite() { x } else { 0.5 };
            match r.random_range(0..6) {
                0 => serde_json::to_string(&x).expect("finite"),
                1 => format!("{x:e}"),
                2 => format!("{x:E}").replace("E", "E+").replace("E+-", "E-"),
                3 => format!("{x:.20e}"),
                // Python's repr for numbers of ordinary size.
                _ if (1e-4..1e16).contains(&x.abs()) => format!("{x}"),
                _ => format!("{x:.16e}"),
            }
        }

        fn array(&mut self, k: usize) -> String {
            let items: Vec<String> = (0..k)
                .map(|_| format!("{}{}{}", self.ws(), self.number(), self.ws()))
                .collect();
            format!("[{}]", items.join(","))
        }

        fn member(&mut self, key: &str, value: &str) -> String {
            let (a, b, c) = (self.ws(), self.ws(), self.ws());
            format!("{a}\"{key}\"{b}:{c}{value}")
        }

        fn object(&mut self, mut members: Vec<String>) -> String {
            for i in (1..members.len()).rev() {
                members.swap(i, self.rng.random_range(0..=i));
            }
            let end = self.ws();
            format!("{{{}{end}}}", members.join(","))
        }

        fn line(&mut self) -> String {
            let mut top = Vec::new();
            if self.rng.random_bool(0.2) {
                let dim = self.rng.random_range(1..=6);
                let k = self.rng.random_range(1..=LINE_CAPACITY);
                let rows: Vec<String> = (0..k).map(|_| self.array(dim)).collect();
                top.push(self.member("wrenches", &format!("[{}]", rows.join(","))));
                if self.rng.random_bool(0.2) {
                    top.push(self.member("contacts", "null"));
                }
            } else {
                let d = self.rng.random_range(2..=3);
                let k = if self.rng.random_bool(0.1) {
                    LINE_CAPACITY
                } else {
                    self.rng.random_range(1..=12)
                };
                let cs: Vec<String> = (0..k)
                    .map(|_| {
                        let (p, n) = (self.array(d), self.array(d));
                        let members = vec![self.member("p", &p), self.member("n", &n)];
                        self.object(members)
                    })
                    .collect();
                top.push(self.member("contacts", &format!("[{}]", cs.join(","))));
                if self.rng.random_bool(0.2) {
                    top.push(self.member("wrenches", "null"));
                }
            }
            if self.rng.random_bool(0.5) {
                let model = match self.rng.random_range(0..4) {
                    0 => "\"frictionless\"".to_string(),
                    kind => {
                        let mu = self.number();
                        let mut ms = vec![self.member("mu", &mu)];
                        if self.rng.random_bool(0.7) {
                            let edges = self.rng.random_range(0..=255u8).to_string();
                            ms.push(self.member("edges", &edges));
                        }
                        let name = ["coulomb", "soft_finger", "soft_patch"][kind - 1];
                        if kind >= 2 {
                            let value = self.number();
                            let key = if kind == 2 { "torsion" } else { "radius" };
                            ms.push(self.member(key, &value));
                        }
                        if self.rng.random_bool(0.3) {
                            let axis = self.array(3);
                            ms.push(self.member("axis", &axis));
                        }
                        let inner = self.object(ms);
                        let outer = vec![self.member(name, &inner)];
                        self.object(outer)
                    }
                };
                top.push(self.member("model", &model));
            }
            if self.rng.random_bool(0.4) {
                let t = if self.rng.random_bool(0.2) {
                    "null".to_string()
                } else {
                    self.number()
                };
                top.push(self.member("torque_scale", &t));
            }
            if self.rng.random_bool(0.4) {
                let r = if self.rng.random_bool(0.2) {
                    "null".to_string()
                } else {
                    let k = self.rng.random_range(2..=3);
                    self.array(k)
                };
                top.push(self.member("reference_point", &r));
            }
            let (a, b) = (self.ws(), self.ws());
            format!("{a}{}{b}", self.object(top))
        }
    }

    /// Random lines of every shape the fast path takes: it takes each one
    /// and reads exactly what serde reads from it (every number to the
    /// bit: the grasps are compared through their shortest round-trip
    /// serialization, which tells every two doubles apart, -0 from 0).
    #[test]
    fn random_lines_read_as_serde_reads_them() {
        let mut g = LineGrasp::default();
        for (seed, spaced) in [(21, false), (22, true)] {
            let mut lines = Lines {
                rng: ChaCha8Rng::seed_from_u64(seed),
                spaced,
            };
            for _ in 0..3_000 {
                let line = lines.line();
                assert!(g.parse(line.as_bytes()), "fast path refused {line}");
                let serde: crate::rigid::grasp::GraspIn =
                    serde_json::from_str(&line).expect("serde reads it");
                assert_eq!(
                    serde_json::to_string(&as_grasp_in(&g)).expect("serializes"),
                    serde_json::to_string(&serde).expect("serializes"),
                    "{line}"
                );
            }
        }
    }

    /// Random lines with random bytes deleted, doubled or replaced: any
    /// line the fast path still takes is valid JSON that serde reads to
    /// the same grasp (the others go to serde, which judges them).
    #[test]
    fn damaged_lines_are_taken_only_as_serde_reads_them() {
        let mut g = LineGrasp::default();
        let mut lines = Lines {
            rng: ChaCha8Rng::seed_from_u64(23),
            spaced: true,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(24);
        let noise = b"{}[],:\"0123456789.-+eE \tnul\\xp\x80";
        let mut taken = 0;
        for _ in 0..20_000 {
            let mut line = lines.line().into_bytes();
            for _ in 0..rng.random_range(1..=2) {
                let at = rng.random_range(0..line.len());
                let b = noise[rng.random_range(0..noise.len())];
                match rng.random_range(0..3) {
                    0 => {
                        line.remove(at);
                    }
                    1 => line.insert(at, b),
                    _ => line[at] = b,
                }
            }
            if g.parse(&line) {
                taken += 1;
                let serde: crate::rigid::grasp::GraspIn = serde_json::from_slice(&line)
                    .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&line)));
                assert_eq!(
                    serde_json::to_string(&as_grasp_in(&g)).expect("serializes"),
                    serde_json::to_string(&serde).expect("serializes"),
                    "{}",
                    String::from_utf8_lossy(&line)
                );
            }
        }
        // Many damaged lines are still valid (a digit for a digit, a
        // space for a space): the check above has had work to do.
        assert!(taken > 1_000, "{taken}");
    }
}
