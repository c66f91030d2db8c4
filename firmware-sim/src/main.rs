//! fixel-firmware-sim: a simulated gripper controller.
//!
//! For now it runs the controller's per-tick check, in f32 and with no heap,
//! on a fixed grasp and reports the verdict; the iceoryx2 link to the planner
//! comes with the controller-link issue.

use fixel_core::{Contact2, ContactModel, Frame, Wrenches, closure};

fn main() {
    // A square held by four frictionless fingers, two on opposite faces with
    // offsets so that rotation is also blocked.
    let contacts = [
        Contact2 {
            p: [-1.0f32, 0.5],
            n: [1.0, 0.0],
        },
        Contact2 {
            p: [1.0, -0.5],
            n: [-1.0, 0.0],
        },
        Contact2 {
            p: [0.5, -1.0],
            n: [0.0, 1.0],
        },
        Contact2 {
            p: [-0.5, 1.0],
            n: [0.0, -1.0],
        },
    ];
    match Wrenches::<f32, 16>::from_planar(&contacts, ContactModel::Frictionless, Frame::default())
        .and_then(|g| closure(&g))
    {
        Ok(c) => println!("verdict {:?}, margin {:?}", c.verdict, c.margin),
        Err(e) => {
            eprintln!("check failed: {e}");
            std::process::exit(1);
        }
    }
}
