//! `fixel closure --batch`: one grasp per line in, one result per line out,
//! in input order.
//!
//! The workers (the calling thread and `--threads` − 1 more) share the
//! input and the output, not a schedule. Whichever worker is free takes the
//! next block of whole lines from the reader ([`Feed::take`]: the read is
//! serial, but the other workers compute meanwhile), numbers its lines,
//! analyses them into a buffer of its own, and hands the buffer to the
//! output ([`Job::commit`]), where the blocks are written strictly in input
//! order, outside the lock, by one worker at a time; a block finished early
//! waits there for its predecessors. So no
//! worker waits for another except at the very end, and the memory in use
//! stays a few blocks per worker whatever the input's length. A block holds
//! about [`BLOCK_TIME`] of work at most, by the worker's own measure of
//! what its lines cost, so that expensive lines are shared out too.

use super::{Args, emit};
use crate::error::{CliError, input_err};
use crate::io::batch_line as line;
use crate::io::{Format, from_json_str, reject_unknown_keys};
use crate::rigid::grasp::{GRASP_KEYS, GraspIn};
use std::io::{Read, Write};
use std::path::Path;
use std::sync::{Mutex, MutexGuard, PoisonError};

/// Most bytes a worker takes from the input at a time (whole lines: a
/// block grows to hold a line longer than this). Small enough that the
/// buffers stay in the cores' caches, large enough that taking a block
/// (one lock, one read) costs nothing next to analysing it (~270 lines of
/// seven frictionless contacts, half a millisecond).
const BLOCK_BYTES: usize = 1 << 18;

/// Lines in a worker's first block, before it knows what a line costs.
const FIRST_LINES: usize = 16;

/// What a line is guessed to take before any was read (the first read of
/// [`Feed::take`]): a grasp of a few contacts. Too small a guess only makes
/// the first block shorter; too large a one made the first read, which
/// nothing else runs beside, bring in and copy 256 KiB to use 16 lines.
const FIRST_LINE_BYTES: usize = 1 << 10;

/// The longest a batch line may be: 16 MiB, a hundred times a grasp of the
/// largest wrench capacity written with every digit. A longer run of bytes
/// without a newline (a file that is not JSON lines) is refused instead of
/// read into memory whole.
pub const MAX_LINE_BYTES: usize = 1 << 24;

/// Work a block should hold: a worker asks for as many lines as take
/// this long at the mean cost of the lines it has analysed (within
/// [`BLOCK_BYTES`], and at most twice its last block), so that the workers
/// finish within about this much of each other whatever a line costs: a
/// frictionless check takes microseconds, the epsilon of a friction grasp
/// up to milliseconds. (With blocks of a fixed byte size, a batch of 300
/// friction grasps was one block, analysed by one worker.)
const BLOCK_TIME: std::time::Duration = std::time::Duration::from_millis(2);

/// One grasp per line in, one result per line out (same order). A bad line
/// yields `{"error": ..., "line": k}` with `--json` and its message on
/// stderr, and the run ends with exit code 2 after the last line.
pub(super) fn run(path: &Path, args: &Args) -> Result<(), CliError> {
    let place = path.display().to_string();
    let reader: Box<dyn Read + Send> = if path.as_os_str() == "-" {
        Box::new(std::io::stdin())
    } else {
        Box::new(
            std::fs::File::open(path)
                .map_err(|e| input_err(format!("{place}: cannot read: {e}")))?,
        )
    };
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let feed = Mutex::new(Feed::new(reader, place.clone()));
    let output = Mutex::new(Output::default());
    let job = Job {
        feed: &feed,
        output: &output,
        args,
        place: &place,
    };
    let mut me = Worker::default();
    let first = job.feed().take(&mut me.input, FIRST_LINES);
    std::thread::scope(|s| {
        // A second worker only when there is a second block.
        if first.is_some() && job.feed().more() {
            for _ in 1..threads {
                s.spawn(|| job.work(&mut Worker::default(), None));
            }
        }
        job.work(&mut me, first);
    });
    let feed = feed.into_inner().unwrap_or_else(PoisonError::into_inner);
    let output = output.into_inner().unwrap_or_else(PoisonError::into_inner);
    // Output failures first (nothing more could be written), then input.
    if let Some(e) = output.failed.or(feed.failed) {
        return Err(e);
    }
    std::io::stdout()
        .flush()
        .map_err(|e| CliError::Internal(format!("cannot write the output: {e}")))?;
    if output.bad > 0 {
        return Err(input_err(format!(
            "{} line(s) of {place} could not be analysed",
            output.bad
        )));
    }
    Ok(())
}

/// What every worker shares.
struct Job<'a> {
    feed: &'a Mutex<Feed>,
    output: &'a Mutex<Output>,
    args: &'a Args,
    place: &'a str,
}

/// Locks `m`; a worker that panicked while holding it left consistent
/// data (under these locks there are only assignments, pushes and pops;
/// reading, analysing and writing happen outside them).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

impl Job<'_> {
    fn feed(&self) -> MutexGuard<'_, Feed> {
        lock(self.feed)
    }

    /// Hands block `seq` to the output. If no other worker is writing, this
    /// one becomes the writer: it writes every block now due, outside the
    /// lock, and then those due by then, until none is. `false` if the
    /// output failed (nothing more will be written).
    fn commit(&self, seq: usize, done: Done) -> bool {
        let mut out = lock(self.output);
        if out.failed.is_some() {
            return false;
        }
        out.pending.push((seq, done));
        if out.writing {
            return true;
        }
        out.writing = true;
        loop {
            let mut due = out.take_due();
            if due.is_empty() {
                out.due = due;
                out.writing = false;
                return true;
            }
            drop(out);
            let written = write_blocks(&mut due);
            out = lock(self.output);
            match written {
                Ok(bad) => {
                    out.bad += bad;
                    out.spare.append(&mut due);
                    out.due = due;
                }
                Err(e) => {
                    out.failed = Some(e);
                    out.writing = false;
                    return false;
                }
            }
        }
    }

    /// Takes blocks until the input is used up (or the output fails),
    /// starting with `first` if the caller already took one.
    fn work(&self, w: &mut Worker, mut first: Option<Taken>) {
        // What this worker has analysed so far, for the size of its next
        // block: the mean cost of a line (lines differ a hundredfold in a
        // friction batch, so one block says little), and the block grows at
        // most twofold, so that a run of cheap lines does not make the next
        // block too long if dear ones follow.
        let (mut busy, mut lines_done, mut last) = (0.0f64, 0usize, FIRST_LINES / 2);
        loop {
            let lines = if lines_done == 0 {
                FIRST_LINES
            } else {
                let per_line = busy / lines_done as f64;
                let fits = (BLOCK_TIME.as_secs_f64() / per_line.max(1e-9)).min(1e9) as usize;
                fits.clamp(1, 2 * last)
            };
            let Some(taken) = first
                .take()
                .or_else(|| self.feed().take(&mut w.input, lines))
            else {
                return;
            };
            let mut done = lock(self.output).spare.pop().unwrap_or_default();
            // A report is about as long as its line: room up front, so
            // the buffer seldom grows (and copies) mid-block.
            done.out.reserve(w.input.len());
            let start = std::time::Instant::now();
            let n = w.analyse(taken.first_line, self.args, self.place, &mut done);
            busy += start.elapsed().as_secs_f64();
            lines_done += n;
            last = n.max(1);
            if !self.commit(taken.seq, done) {
                // Nothing more can be written: stop every worker.
                self.feed().stop();
                return;
            }
        }
    }
}

/// The input, read block by block by whichever worker is free.
struct Feed {
    reader: Box<dyn Read + Send>,
    place: String,
    /// Bytes read but not yet taken, from `carry_at` on: a partial line
    /// after the last block, or whole lines a block had no room for.
    carry: Vec<u8>,
    carry_at: usize,
    /// Number of the next block.
    seq: usize,
    /// Lines in the blocks taken so far (the line number before the next).
    lines: usize,
    /// Bytes of those lines (with `lines`, the mean length of a line).
    taken_bytes: usize,
    /// Nothing more to read: the input ended or failed, or the output
    /// failed (then `carry` is cleared too).
    eof: bool,
    failed: Option<CliError>,
}

/// A block a worker took: its number and the line number before its first line.
struct Taken {
    seq: usize,
    first_line: usize,
}

impl Feed {
    fn new(reader: Box<dyn Read + Send>, place: String) -> Self {
        Feed {
            reader,
            place,
            carry: Vec::new(),
            carry_at: 0,
            seq: 0,
            lines: 0,
            taken_bytes: 0,
            eof: false,
            failed: None,
        }
    }

    /// Whether a block may follow: the reader is not used up, or lines
    /// read are still waiting.
    fn more(&self) -> bool {
        !self.eof || self.carry_at < self.carry.len()
    }

    /// Takes nothing more (the output failed).
    fn stop(&mut self) {
        self.eof = true;
        self.carry.clear();
        self.carry_at = 0;
    }

    /// The next block into `buf`: the first `max_lines` whole lines of the
    /// input left, or fewer when what one read brings in (about what
    /// `max_lines` lines of the mean length take, at most [`BLOCK_BYTES`])
    /// or the input ends first; `None` when there is no more. The lines
    /// read but not taken wait in `carry` (from `carry_at` on) for the next
    /// blocks, which copy only their own lines out of it.
    fn take(&mut self, buf: &mut Vec<u8>, max_lines: usize) -> Option<Taken> {
        let max_lines = max_lines.max(1);
        buf.clear();
        let waiting = self.carry.get(self.carry_at..).unwrap_or_default();
        let enough = memchr::memchr_iter(b'\n', waiting)
            .nth(max_lines - 1)
            .is_some();
        let newlines = if enough || self.eof {
            // The block is all in `carry`.
            let (cut, newlines) = cut_lines(waiting, max_lines, self.eof);
            buf.extend_from_slice(waiting.get(..cut).unwrap_or_default());
            self.carry_at += cut;
            newlines
        } else {
            // Read on, about what max_lines lines take (with a margin), so
            // that what is read but not taken stays small.
            buf.extend_from_slice(waiting);
            self.carry.clear();
            self.carry_at = 0;
            let per_line = self
                .taken_bytes
                .checked_div(self.lines)
                .unwrap_or(FIRST_LINE_BYTES);
            let room = max_lines
                .saturating_mul(per_line)
                .saturating_add(max_lines.saturating_mul(per_line) / 4 + 4096);
            self.read_lines(buf, room.min(BLOCK_BYTES));
            let (cut, newlines) = cut_lines(buf, max_lines, self.eof);
            self.carry
                .extend_from_slice(buf.get(cut..).unwrap_or_default());
            buf.truncate(cut);
            newlines
        };
        if self.carry_at >= self.carry.len() {
            self.carry.clear();
            self.carry_at = 0;
        }
        if buf.is_empty() {
            return None;
        }
        let taken = Taken {
            seq: self.seq,
            first_line: self.lines,
        };
        self.seq += 1;
        self.lines += newlines + usize::from(buf.last() != Some(&b'\n'));
        self.taken_bytes += buf.len();
        Some(taken)
    }

    /// Reads onto `buf` until it holds `limit` bytes, and on until they
    /// hold a newline or the input ends (a line longer than that: the reads
    /// then double).
    fn read_lines(&mut self, buf: &mut Vec<u8>, limit: usize) {
        loop {
            let want = match limit.checked_sub(buf.len()) {
                Some(room) if room > 0 => room,
                _ => buf.len(),
            };
            // `take` hides the file's size from `read_to_end`: room for
            // the whole block at once, rather than growing as it reads.
            buf.reserve(want);
            match self.reader.by_ref().take(want as u64).read_to_end(buf) {
                Ok(got) if got < want => {
                    self.eof = true;
                    self.refuse_long_line(buf);
                    return;
                }
                Ok(_) if memchr::memrchr(b'\n', buf).is_some() => return,
                Ok(_) if self.refuse_long_line(buf) => return,
                Ok(_) => {} // one line longer than the block so far: read on
                Err(e) => {
                    self.failed = Some(input_err(format!("{}: cannot read: {e}", self.place)));
                    self.stop();
                    buf.clear();
                    return;
                }
            }
        }
    }
    /// When `buf` holds more than [`MAX_LINE_BYTES`] with no newline, stops
    /// the input with an error naming the line, clears `buf` and says so.
    fn refuse_long_line(&mut self, buf: &mut Vec<u8>) -> bool {
        if buf.len() <= MAX_LINE_BYTES || memchr::memchr(b'\n', buf).is_some() {
            return false;
        }
        self.failed = Some(input_err(format!(
            "{}:{}: a line longer than {} MiB (a batch holds one JSON grasp per line)",
            self.place,
            self.lines + 1,
            MAX_LINE_BYTES >> 20
        )));
        self.stop();
        buf.clear();
        true
    }
}

/// Where a block of at most `max_lines` whole lines of `buf` ends, and the
/// newlines before that: after the max_lines-th newline, else after the
/// last one, else (at the end of the input) at the end. One pass.
fn cut_lines(buf: &[u8], max_lines: usize, eof: bool) -> (usize, usize) {
    let (mut newlines, mut last) = (0, None);
    for k in memchr::memchr_iter(b'\n', buf) {
        newlines += 1;
        last = Some(k);
        if newlines == max_lines {
            break;
        }
    }
    match last {
        Some(k) if newlines == max_lines || !eof => (k + 1, newlines),
        _ => (buf.len(), newlines),
    }
}

/// One analysed block: its output lines and error messages, in line order.
#[derive(Default)]
struct Done {
    out: Vec<u8>,
    errors: Vec<String>,
}

/// The output: blocks written in input order, by one worker at a time
/// (the writer) and outside the lock, so that a worker that hands in a
/// block while another writes does not wait for the write.
#[derive(Default)]
struct Output {
    /// Number of the next block to write.
    next: usize,
    /// Blocks analysed before their predecessors (or while a write ran).
    pending: Vec<(usize, Done)>,
    /// A worker is writing blocks now: it writes those handed in meanwhile too.
    writing: bool,
    /// The writer's list of due blocks (kept for its capacity).
    due: Vec<Done>,
    /// Written blocks' buffers, for reuse (no fresh memory per block).
    spare: Vec<Done>,
    /// Lines that could not be analysed.
    bad: usize,
    failed: Option<CliError>,
}

impl Output {
    /// Moves the blocks now due, in order, from `pending` to `due`.
    fn take_due(&mut self) -> Vec<Done> {
        let mut due = std::mem::take(&mut self.due);
        while let Some(i) = self.pending.iter().position(|&(s, _)| s == self.next) {
            let (_, d) = self.pending.swap_remove(i);
            due.push(d);
            self.next += 1;
        }
        due
    }
}

/// Writes `blocks` to stdout and their messages to stderr, in order, and
/// empties them for reuse; the number of messages (lines that could not
/// be analysed).
fn write_blocks(blocks: &mut [Done]) -> Result<usize, CliError> {
    let mut bad = 0;
    let mut stdout = std::io::stdout().lock();
    for d in blocks.iter_mut() {
        stdout
            .write_all(&d.out)
            .map_err(|e| CliError::Internal(format!("cannot write the output: {e}")))?;
        for msg in &d.errors {
            eprintln!("{msg}");
        }
        bad += d.errors.len();
        d.out.clear();
        d.errors.clear();
    }
    Ok(bad)
}

/// One worker's own buffers: the block it took and the grasp it reads
/// each line into (large, fixed capacity: kept, not rebuilt per line).
#[derive(Default)]
struct Worker {
    input: Vec<u8>,
    grasp: Box<line::LineGrasp>,
}

impl Worker {
    /// Analyses the lines of `self.input` (numbered from `first_line` + 1)
    /// into `done`; the number of lines.
    fn analyse(&mut self, first_line: usize, args: &Args, place: &str, done: &mut Done) -> usize {
        let block = self.input.as_slice();
        let end = block.len();
        let ends =
            memchr::memchr_iter(b'\n', block).chain((block.last() != Some(&b'\n')).then_some(end));
        let (mut from, mut lineno) = (0, first_line);
        for to in ends {
            lineno += 1;
            let l = block.get(from..to).unwrap_or_default();
            from = to + 1;
            let l = l.strip_suffix(b"\r").unwrap_or(l);
            if l.trim_ascii().is_empty() {
                continue;
            }
            let start = done.out.len();
            match batch_line(l, lineno, args, &mut self.grasp, &mut done.out) {
                Ok(()) => done.out.push(b'\n'),
                Err(e) => {
                    done.out.truncate(start);
                    let msg = format!("{}", e.at(&format!("{place}:{lineno}")));
                    if args.json {
                        let obj = serde_json::json!({"error": msg, "line": lineno});
                        let _ = serde_json::to_writer(&mut done.out, &obj);
                        done.out.push(b'\n');
                    }
                    done.errors.push(msg);
                }
            }
        }
        lineno - first_line
    }
}

/// One batch line: the fast stack reader first; a line it does not take is
/// parsed with serde, which names the offending field when there is one.
fn batch_line(
    line: &[u8],
    lineno: usize,
    args: &Args,
    fast: &mut line::LineGrasp,
    out: &mut Vec<u8>,
) -> Result<(), CliError> {
    let label = LineLabel(lineno);
    if fast.parse(line) {
        if args.outward_normals {
            fast.flip_normals();
        }
        return crate::rigid::analysis::by_capacity!(
            fast.wrench_count(),
            emit,
            &*fast,
            args,
            &label,
            out
        );
    }
    let text =
        std::str::from_utf8(line).map_err(|e| input_err(format!("the line is not UTF-8: {e}")))?;
    let mut g: GraspIn = from_json_str(text)?;
    reject_unknown_keys(text, Format::Json, &GRASP_KEYS)?;
    if args.outward_normals {
        g.flip_normals();
    }
    crate::rigid::analysis::by_capacity!(g.wrench_count(), emit, &g, args, &label, out)
}

/// "line k", formatted only when needed.
struct LineLabel(usize);

impl std::fmt::Display for LineLabel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}", self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A reader that hands out at most `chunk` bytes per call, as a pipe may.
    struct Trickle {
        data: Vec<u8>,
        at: usize,
        chunk: usize,
    }

    impl Read for Trickle {
        fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
            let rest = self.data.get(self.at..).unwrap_or_default();
            let n = rest.len().min(buf.len()).min(self.chunk);
            buf[..n].copy_from_slice(&rest[..n]);
            self.at += n;
            Ok(n)
        }
    }

    /// Whatever the block sizes asked for, the blocks are whole lines, no
    /// more than asked, in order, and together the input exactly; each
    /// knows the number of the line before it. Lines are of every length
    /// (empty, short, longer than a block), the input may end without a
    /// newline, and the reader may return a few bytes at a time.
    #[test]
    fn blocks_are_whole_lines_of_the_asked_number_in_order() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for round in 0..40 {
            let mut text = Vec::new();
            for _ in 0..rng.random_range(0..400) {
                let len = match rng.random_range(0..20) {
                    0 => 0,
                    1 => rng.random_range(BLOCK_BYTES / 2..2 * BLOCK_BYTES),
                    _ => rng.random_range(1..2000),
                };
                text.extend((0..len).map(|_| b'a' + rng.random_range(0..26u8)));
                text.push(b'\n');
            }
            if rng.random_bool(0.5) {
                text.extend_from_slice(b"last line, no newline");
            }
            let chunk = if round % 3 == 0 { 7 } else { usize::MAX };
            let reader = Trickle {
                data: text.clone(),
                at: 0,
                chunk,
            };
            let mut feed = Feed::new(Box::new(reader), "test".to_string());
            let (mut joined, mut buf, mut seq) = (Vec::new(), Vec::new(), 0);
            loop {
                let asked = match rng.random_range(0..4) {
                    0 => 1,
                    1 => rng.random_range(1..8),
                    2 => rng.random_range(8..300),
                    _ => 1 << 30,
                };
                let Some(taken) = feed.take(&mut buf, asked) else {
                    break;
                };
                assert_eq!(taken.seq, seq, "round {round}");
                seq += 1;
                let whole = buf.last() == Some(&b'\n');
                let lines = memchr::memchr_iter(b'\n', &buf).count() + usize::from(!whole);
                assert!(
                    lines >= 1 && lines <= asked,
                    "round {round}: {lines} of {asked}"
                );
                // Only the input's last line may end a block without a newline.
                assert!(whole || joined.len() + buf.len() == text.len());
                let before = memchr::memchr_iter(b'\n', &joined).count();
                assert_eq!(taken.first_line, before, "round {round}");
                joined.extend_from_slice(&buf);
            }
            assert!(!feed.more());
            assert!(feed.failed.is_none());
            assert!(
                joined == text,
                "round {round}: the blocks are not the input"
            );
        }
    }
}
