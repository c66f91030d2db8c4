//! √x in f32 for fixel-core, correctly rounded everywhere.
//!
//! On a hard-float Arm target (a Cortex-M4F: `thumbv7em-none-eabihf`) it
//! is the FPU's VSQRT instruction. libm's `sqrtf` is its generic software
//! routine there (about 75 instructions, a tenth of a 7-contact closure
//! check), and stable `no_std` Rust has no `f32::sqrt` and no stable
//! intrinsic, so the one way to the instruction is `asm!`. Elsewhere it is
//! libm's `sqrtf`. Both are IEEE 754 square roots, correctly rounded, so a
//! host and a controller get the same bits.

#![no_std]

/// √x, correctly rounded (NaN for x < 0).
#[inline]
pub fn sqrt(x: f32) -> f32 {
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    {
        let y: u32;
        // Stable Rust offers no FPU register operands on this target (the
        // `sreg` class needs the unstable `vfp2` target feature), so the
        // number goes through core registers and s15 is saved and restored.
        // SAFETY: the instructions touch no memory and no stack; s15 holds
        // its old value again at the end, and only FPSCR's cumulative
        // exception bits change, which nothing here reads.
        #[allow(unsafe_code)]
        unsafe {
            core::arch::asm!(
                "vmov {t}, s15",
                "vmov s15, {x}",
                "vsqrt.f32 s15, s15",
                "vmov {y}, s15",
                "vmov s15, {t}",
                x = in(reg) x.to_bits(),
                y = lateout(reg) y,
                t = out(reg) _,
                options(pure, nomem, nostack)
            );
        }
        f32::from_bits(y)
    }
    #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
    {
        libm::sqrtf(x)
    }
}

#[cfg(test)]
mod tests {
    /// Exact squares, a correctly rounded case, and the edges.
    #[test]
    fn square_roots_are_correctly_rounded() {
        assert_eq!(super::sqrt(4.0), 2.0);
        assert_eq!(super::sqrt(0.25), 0.5);
        assert_eq!(super::sqrt(2.0), core::f32::consts::SQRT_2);
        assert_eq!(super::sqrt(0.0), 0.0);
        assert_eq!(super::sqrt(f32::INFINITY), f32::INFINITY);
        assert!(super::sqrt(-1.0).is_nan());
    }
}
