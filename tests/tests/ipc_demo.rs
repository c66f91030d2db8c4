//! `fixel demo` on every bundled scenario, with real processes: in a test
//! binary of its own, so that no other link test loads the machine while
//! its controllers keep their 1 kHz ticks.

use fixel_tests::ipc::demo_files;
use serde_json::{Value, json};

/// `fixel demo` runs every bundled scenario, one per plan kind and their
/// faults, each with real processes in a fresh domain, and each ends as its
/// scenario expects: nominal runs hold with no safety violation; each fault
/// reaches safe for its own reason within its deadline (issue 16). Nothing
/// is left behind.
#[test]
fn demo_runs_every_bundled_scenario_as_expected() {
    let demo = std::process::Command::new(fixel_tests::ipc::binary("fixel"))
        .args(["demo", "--json"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let pid = demo.id();
    let o = demo.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    let rows: Value = serde_json::from_slice(&o.stdout).unwrap_or(Value::Null);
    assert!(o.status.success(), "{err}\n{rows:#}");
    let rows = rows.as_array().expect("a list of runs");
    let names: Vec<&str> = rows
        .iter()
        .map(|r| r["scenario"].as_str().unwrap())
        .collect();
    assert_eq!(rows.len(), 14, "{names:?}");
    for r in rows {
        assert_eq!(r["expected"], true, "{r:#}");
        for k in [
            "ticks",
            "deadline_misses",
            "worst_margin",
            "states",
            "rtt_us",
            "safety_violations",
        ] {
            assert!(r.get(k).is_some(), "{k} missing: {r}");
        }
    }
    let kinds: std::collections::BTreeSet<&str> = rows
        .iter()
        .map(|r| r["plan_kind"].as_str().unwrap())
        .collect();
    assert_eq!(
        kinds.into_iter().collect::<Vec<_>>(),
        ["fixture", "grasp", "jaws", "regions", "sheet", "vgrip"]
    );
    let by = |name: &str| rows.iter().find(|r| r["scenario"] == name).unwrap();
    // The heavy plans were computed while the controller waited: it was
    // answered `pending` and never missed a heartbeat deadline for it.
    let jaws = by("jaws-foam-block");
    assert!(jaws["pending_answers"].as_u64().unwrap() >= 1, "{jaws}");
    assert!(jaws["plan_ms"].as_u64().unwrap() > 0, "{jaws}");
    let late = by("plan-slower-than-deadline");
    assert_eq!(late["safe_reasons"], json!(["plan_late"]), "{late}");
    assert_eq!(late["final_state"], "hold");
    for name in [
        "square-block-contact-drifts-out",
        "jaws-squeeze-past-elastic-limit",
        "vgrip-jaw-unseated",
        "regions-contact-drifts-out",
        "fixture-support-lost",
        "sheet-support-lost",
    ] {
        assert_eq!(by(name)["safety_violations"], 1, "{name}");
    }
    assert_eq!(demo_files(pid), Vec::<std::path::PathBuf>::new());
}
