//! A bare-metal image for thumbv7em-none-eabihf that runs fixel-core's
//! controller checks in f32 and f64. If any panic path is reachable, the panic
//! handler's call to an undefined symbol makes the link fail.

#![no_std]
#![no_main]

use core::panic::PanicInfo;
use fixel_core::elastic::{Capacity, Elastic};
use fixel_core::planar4::planar4;
use fixel_core::vgrip::{self, Notch};
use fixel_core::wire;
use fixel_core::{
    Contact2, Contact3, ContactModel, Frame, Options, Real, Wrenches, analyze, closure, epsilon,
    simplex_grasp, singular_values,
};

unsafe extern "C" {
    /// Deliberately undefined: referenced only if a panic can happen.
    fn fixel_core_must_not_panic() -> !;
}

#[panic_handler]
fn panic(_: &PanicInfo) -> ! {
    // SAFETY: never called in a panic-free image; the link fails otherwise.
    unsafe { fixel_core_must_not_panic() }
}

fn check<T: Real>(raw: &[[T; 6]; 7]) -> i32 {
    let mut contacts = [Contact3 { p: [T::zero(); 3], n: [T::zero(); 3] }; 7];
    for (c, r) in contacts.iter_mut().zip(raw.iter()) {
        c.p = [r[0], r[1], r[2]];
        c.n = [r[3], r[4], r[5]];
    }
    let model = ContactModel::Coulomb { mu: T::c(0.5), edges: 8 };
    let Ok(g) = Wrenches::<T, 64>::from_spatial(&contacts, model, Frame::default()) else {
        return -1;
    };
    match analyze(&g, &Options::default()) {
        Ok(a) => {
            if a.closure.is_form_closed() {
                1
            } else {
                0
            }
        }
        Err(_) => -2,
    }
}

fn check_planar_and_raw<T: Real>(raw: &[[T; 4]; 4]) -> i32 {
    let mut contacts = [Contact2 { p: [T::zero(); 2], n: [T::zero(); 2] }; 4];
    for (c, r) in contacts.iter_mut().zip(raw.iter()) {
        c.p = [r[0], r[1]];
        c.n = [r[2], r[3]];
    }
    let mut score = 0;
    if let Ok(g) = Wrenches::<T, 16>::from_planar(&contacts, ContactModel::Frictionless, Frame::default()) {
        if let Ok(c) = closure(&g) {
            score += i32::from(c.is_form_closed());
        }
        if let Ok(Some(s)) = simplex_grasp(&g) {
            score += i32::from(s.is_closed());
        }
        if let Ok(e) = epsilon(&g, 1000) {
            score += i32::from(e.value > T::zero());
        }
    }
    let rows: [&[T]; 4] = [&raw[0][..3], &raw[1][..3], &raw[2][..3], &raw[3][..3]];
    if let Ok(g) = Wrenches::<T, 16>::from_raw(&rows) {
        if let Ok(s) = singular_values(&g) {
            score += i32::from(s.min > T::zero());
        }
    }
    score
}

/// The other controller checks: elastic load capacity, the four-finger
/// test, the v-grip test and the wire decoder.
fn check_more<T: Real>(raw: &[[T; 4]; 4], bytes: &[u8]) -> i32 {
    let mut contacts = [Contact2 { p: [T::zero(); 2], n: [T::zero(); 2] }; 4];
    for (c, r) in contacts.iter_mut().zip(raw.iter()) {
        c.p = [r[0], r[1]];
        c.n = [r[2], r[3]];
    }
    let mut score = 0;
    if let Ok(g) = Wrenches::<T, 16>::from_planar(&contacts, ContactModel::Frictionless, Frame::default()) {
        let k = [T::one(); 4];
        if let Ok(e) = Elastic::new(&g, &k) {
            if let Ok(pre) = e.auto_preload(T::one()) {
                let limit = [T::c(4.0); 4];
                if let Ok(env) = e.envelope(&pre[..4], &limit, None) {
                    let u = [T::one(), T::zero(), T::zero()];
                    if let Ok(Capacity::Limited { .. }) = env.capacity(&u) {
                        score += 1;
                    }
                    if let Ok(m) = env.load_membership(&u) {
                        score += i32::from(m.all());
                    }
                }
            }
            if let Ok(e2) = e.with_support(&[T::one(), T::zero(), T::zero()], T::one()) {
                score += i32::from(e2.len() == 5);
            }
        }
    }
    if let Ok(p) = planar4(&contacts) {
        score += i32::from(p.form_closed);
    }
    let (a, b) = (raw[0], raw[1]);
    if let (Ok(na), Ok(nb)) = (
        Notch::new([a[0], a[1]], [a[2], a[3]], [a[3], a[2]], T::zero()),
        Notch::new([b[0], b[1]], [b[2], b[3]], [b[3], b[2]], T::zero()),
    ) {
        if let Ok(t) = vgrip::test(&na, &nb) {
            score += i32::from(t.kind.is_some());
        }
    }
    if let Ok(f) = wire::decode(bytes) {
        score += i32::from(f.request_id > 0);
    }
    score
}

/// The reset entry point: reads a grasp from a fixed RAM address so the
/// optimizer cannot fold the computation away.
#[unsafe(no_mangle)]
pub extern "C" fn Reset() -> ! {
    let p32 = 0x2000_0000 as *const [[f32; 6]; 7];
    let p64 = 0x2000_1000 as *const [[f64; 6]; 7];
    // SAFETY: a fixed SRAM address on the target; this image is only linked, never run.
    let (a, b) = unsafe { (core::ptr::read_volatile(p32), core::ptr::read_volatile(p64)) };
    let p32 = 0x2000_3000 as *const [[f32; 4]; 4];
    let p64 = 0x2000_4000 as *const [[f64; 4]; 4];
    // SAFETY: as above.
    let (c, d) = unsafe { (core::ptr::read_volatile(p32), core::ptr::read_volatile(p64)) };
    let p8 = 0x2000_5000 as *const [u8; 64];
    // SAFETY: as above.
    let frame = unsafe { core::ptr::read_volatile(p8) };
    let r = check::<f32>(&a)
        + check::<f64>(&b)
        + check_planar_and_raw(&c)
        + check_planar_and_raw(&d)
        + check_more(&c, &frame)
        + check_more(&d, &frame);
    // SAFETY: as above.
    unsafe { core::ptr::write_volatile(0x2000_2000 as *mut i32, r) };
    loop {}
}
