//! Puts memory.x where the linker finds it (cortex-m-rt's link.x includes
//! it) and builds in the vector file named by FIXEL_VECTORS (none: empty).
use std::path::PathBuf;

fn main() {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    std::fs::copy("memory.x", out.join("memory.x")).expect("memory.x is beside build.rs");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-env-changed=FIXEL_VECTORS");
    let vectors = match std::env::var_os("FIXEL_VECTORS") {
        Some(p) => {
            println!("cargo:rerun-if-changed={}", PathBuf::from(&p).display());
            std::fs::read(&p).expect("FIXEL_VECTORS names a readable file")
        }
        None => Vec::new(),
    };
    std::fs::write(out.join("vectors.bin"), vectors).expect("OUT_DIR is writable");
}
