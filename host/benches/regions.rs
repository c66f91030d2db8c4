//! Region computation for an ellipse and a 12-term Fourier curve:
//! antipodal points + hk cells, the paper's construction with certification
//! of the ±0.2 boxes, and the maximal certified regions.
//! `cargo bench -p fixel-host --bench regions` (plain timing, no harness).

use fixel_host::part::curve::{Boundary, Fourier};
use fixel_host::regions;
use std::hint::black_box;
use std::time::Instant;

fn time<T>(name: &str, reps: usize, mut f: impl FnMut() -> T) {
    let _ = black_box(f());
    let t = Instant::now();
    for _ in 0..reps {
        black_box(f());
    }
    let dt = t.elapsed().as_secs_f64() / reps as f64;
    println!("{name:<40} {:>10.3} ms", dt * 1e3);
}

fn main() {
    let curves = [
        (
            "ellipse",
            Boundary::new(Box::new(Fourier::ellipse(1.0, 0.6, [0.0, 0.0]))).unwrap(),
        ),
        (
            "fourier12",
            Boundary::new(Box::new(Fourier::new(
                0.0,
                0.0,
                &[1.0, 0.06, 0.03, 0.015, 0.0, 0.0],
                &[0.0, 0.02, 0.0, 0.0, 0.01, 0.0],
                &[0.0, 0.0, 0.02, 0.01, 0.0, 0.0],
                &[0.7, 0.05, 0.03, 0.0, 0.0, 0.008],
            )))
            .unwrap(),
        ),
    ];
    for (name, bd) in &curves {
        time(&format!("{name}: hk cells"), 3, || regions::hk_cells(bd));
        time(&format!("{name}: construct (steps 1-4)"), 20, || {
            regions::construct(bd, 0.8, 2.3).unwrap()
        });
        let c = regions::construct(bd, 0.8, 2.3).unwrap();
        let b = regions::fixed_boxes(&c, 0.2);
        time(&format!("{name}: certify ±0.2 boxes"), 10, || {
            regions::certify(bd, &b, 20_000)
        });
        time(&format!("{name}: maximize"), 1, || {
            regions::maximize(bd, &c, Some(0.2), 20_000)
        });
        let m = regions::maximize(bd, &c, Some(0.2), 20_000).unwrap();
        println!(
            "{name}: maximal regions {:?} (common half-width {:.4}, {} certify calls, certified {})",
            m.boxes
                .map(|r| [(r[0] * 1e4).round() / 1e4, (r[1] * 1e4).round() / 1e4]),
            m.common_half_width,
            m.calls,
            m.certificate.certified
        );
    }
}
