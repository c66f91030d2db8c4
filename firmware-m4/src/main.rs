//! fixel-core's controller checks on an emulated Cortex-M4F (QEMU
//! mps2-an386), in f32. Over semihosting it prints `CAL <runs> <ticks of an
//! empty run> <ticks of 1000 NOPs>` and `FLASH <bytes of the image>`, then
//! for every record of the vector file built in (see build.rs) one line
//!
//! `R <check> <index> <verdict> <v0..v5 as f32 bits> <word> <instructions> <stack bytes>`
//!
//! then `END`. The record is decoded into the check's typed input first (as
//! a controller holds its sensed contacts); only the check itself is
//! measured. Instructions come from SysTick under `-icount shift=0` (one
//! instruction per nanosecond of virtual time; SysTick runs at the 25 MHz
//! system clock, one tick per 40 instructions), so each check runs 40 times
//! between two reads and the tick count is its instruction count, the
//! loop's own cost measured on an empty run and taken off. Stack: the 16
//! KiB below the stack pointer are painted before one run and the deepest
//! word it changed is its depth (the call into the check included).

// The firmware is outside the workspace and its `unsafe` lint: it needs
// `unsafe` to paint the stack, read the linker's symbols and run NOPs.

#![no_std]
#![no_main]

use cortex_m::peripheral::{SYST, syst::SystClkSource};
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use fixel_firmware_m4::{Input, Out, decode, records, run, tick_check, wire_check};

static VECTORS: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/vectors.bin"));

/// `FIXEL_ONLY=<tag>` at build time links that check alone (`none`: no
/// check), so that the flash each check adds can be measured.
const ONLY: Option<u8> = match option_env!("FIXEL_ONLY") {
    None => None,
    Some(s) => Some(tag(s.as_bytes())),
};

/// A decimal tag (`none`, or anything else not a number, is 255: no check).
const fn tag(s: &[u8]) -> u8 {
    let mut v: u32 = 0;
    let mut i = 0;
    while i < s.len() {
        let d = s[i];
        if !d.is_ascii_digit() || v > 25 {
            return 255;
        }
        v = v * 10 + (d - b'0') as u32;
        i += 1;
    }
    if s.is_empty() { 255 } else { v as u8 }
}

unsafe extern "C" {
    /// cortex-m-rt's link.x: the end of .rodata (flash starts at 0) and the
    /// .data image stored in flash after it.
    static __erodata: u32;
    static __sdata: u32;
    static __edata: u32;
}

/// Bytes of flash the image takes: code, constants and initialized data.
fn flash_bytes() -> usize {
    let end = core::ptr::addr_of!(__erodata) as usize;
    let data = core::ptr::addr_of!(__edata) as usize - core::ptr::addr_of!(__sdata) as usize;
    end + data
}

/// Runs per measurement: 40 instructions per tick make the tick count of
/// 40 runs the instruction count of one.
const RUNS: u32 = 40;
/// Bytes painted below the stack pointer to find a check's stack depth.
const PAINT: usize = 16 * 1024;
const PATTERN: u32 = 0xC0DE_F00D;

/// Waits for ever (after semihosting's exit, which ends QEMU).
fn halt() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    hprintln!("PANIC");
    debug::exit(debug::EXIT_FAILURE);
    halt()
}

/// The input of a record, decoded before it is measured. A tick record
/// holds its plan as a wire frame: decoding it links the wire decoder, so
/// it is decoded only where a tick check is linked (the decoder's flash is
/// then counted as the tick check's, as a controller needs it).
fn input_of(id: u8, payload: &[u8]) -> Option<Input<'_, f32>> {
    let tick = (10..=12).contains(&id);
    if tick && ONLY.is_some_and(|k| !(10..=12).contains(&k)) {
        return None;
    }
    decode::<f32>(id, payload)
}

fn check(id: u8, input: &Input<'_, f32>) -> Option<Out<f32>> {
    match ONLY {
        Some(k) if k != id => None,
        Some(k) => dispatch(k, input),
        None => dispatch(id, input),
    }
}

#[inline(always)]
fn dispatch(id: u8, input: &Input<'_, f32>) -> Option<Out<f32>> {
    match input {
        Input::Bytes(b) if id == 7 => Some(wire_check(b)),
        Input::Tick(t) if (10..=12).contains(&id) => Some(tick_check(t)),
        _ => run::<f32>(id, input),
    }
}

/// SysTick ticks (24-bit, counting down) over `RUNS` runs of `f`.
fn ticks(syst: &mut SYST, mut f: impl FnMut()) -> u32 {
    syst.clear_current();
    let start = SYST::get_current();
    for _ in 0..RUNS {
        f();
    }
    let end = SYST::get_current();
    start.wrapping_sub(end) & 0x00FF_FFFF
}

/// The deepest stack use of one run of `f`, in bytes below the current stack pointer.
fn stack_depth(f: impl FnOnce()) -> usize {
    let sp = cortex_m::register::msp::read() as usize;
    let low = sp - PAINT;
    // SAFETY: [low, sp − 8) is below the stack pointer (unused stack: the
    // 4 MiB RAM holds only statics at its bottom), this loop keeps its
    // state in registers, and nothing else runs (no interrupts are enabled).
    unsafe {
        for a in (low..sp - 8).step_by(4) {
            core::ptr::write_volatile(a as *mut u32, PATTERN);
        }
    }
    f();
    // SAFETY: as above; the words are read after `f` returned.
    let first = (low..sp - 8)
        .step_by(4)
        .find(|a| unsafe { core::ptr::read_volatile(*a as *const u32) } != PATTERN);
    first.map_or(0, |a| sp - a)
}

#[entry]
fn main() -> ! {
    let Some(mut cp) = cortex_m::Peripherals::take() else {
        debug::exit(debug::EXIT_FAILURE);
        halt()
    };
    let syst = &mut cp.SYST;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(0x00FF_FFFF);
    syst.enable_counter();
    let none = Input::Bytes(&[]);
    let empty = ticks(syst, || {
        core::hint::black_box(check(core::hint::black_box(255), &none));
    });
    // a known cost: 1000 NOPs a run
    let nops = ticks(syst, || {
        // SAFETY: NOPs touch no state.
        unsafe { core::arch::asm!(".rept 1000", "nop", ".endr") }
    });
    hprintln!("CAL {} {} {}", RUNS, empty, nops);
    hprintln!("FLASH {}", flash_bytes());
    let mut index = [0u32; 16];
    for (id, payload) in records(VECTORS) {
        let Some(input) = input_of(id, payload) else {
            hprintln!("BAD {}", id);
            continue;
        };
        let input = core::hint::black_box(input);
        let mut out = None;
        let n = ticks(syst, || {
            out = core::hint::black_box(check(core::hint::black_box(id), &input));
        });
        let stack = stack_depth(|| {
            core::hint::black_box(check(core::hint::black_box(id), &input));
        });
        let Some(o) = out else {
            hprintln!("BAD {}", id);
            continue;
        };
        let k = index.get(usize::from(id)).copied().unwrap_or(0);
        if let Some(slot) = index.get_mut(usize::from(id)) {
            *slot += 1;
        }
        let v = o.values.map(f32::to_bits);
        hprintln!(
            "R {} {} {} {:08x} {:08x} {:08x} {:08x} {:08x} {:08x} {} {} {}",
            id,
            k,
            o.verdict,
            v[0],
            v[1],
            v[2],
            v[3],
            v[4],
            v[5],
            o.word,
            n.saturating_sub(empty),
            stack
        );
    }
    hprintln!("END");
    debug::exit(debug::EXIT_SUCCESS);
    halt()
}
