//! Helpers of the cross-process link tests (`tests/ipc_*.rs`): locating the
//! built binaries, one iceoryx2 domain per test, planner and controller
//! processes whose stdout lines arrive on a channel, and the leftover check.

use serde_json::Value;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::time::{Duration, Instant};

/// The bundled scenario.
pub const SCENARIO: &str = include_str!("../examples/scenarios/square-block.json");

/// A workspace binary (`fixel`, `fixel-firmware-sim`) in the target dir of this test executable.
pub fn binary(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("current_exe");
    // target/<profile>/deps/<test> → target/<profile>/<name>
    let dir = exe.parent().and_then(Path::parent).expect("target dir");
    let p = dir.join(name);
    assert!(
        p.is_file(),
        "{} not built: run the tests with `cargo test --workspace` (or `cargo build --workspace` first)",
        p.display()
    );
    p
}

/// One iceoryx2 domain (resource prefix) per test, so that parallel tests never meet.
pub struct Domain {
    /// The prefix.
    pub name: String,
    /// Scratch directory for scenario files.
    pub dir: PathBuf,
}

impl Domain {
    /// A fresh domain for a test.
    pub fn new(test: &str) -> Self {
        let name = format!("fxt{}_{}_", std::process::id(), test);
        let dir = std::env::temp_dir().join(format!("fixel-test-{name}"));
        std::fs::create_dir_all(&dir).unwrap();
        Domain { name, dir }
    }

    /// Writes the bundled scenario with `edit` applied; returns its path.
    pub fn scenario(&self, file: &str, edit: impl FnOnce(&mut Value)) -> PathBuf {
        let mut v: Value = serde_json::from_str(SCENARIO).unwrap();
        edit(&mut v);
        let p = self.dir.join(file);
        std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
        p
    }

    /// Files of this domain left in iceoryx2's directories (/dev/shm, /tmp/iceoryx2).
    pub fn leftovers(&self) -> Vec<PathBuf> {
        let mut out = Vec::new();
        for root in ["/dev/shm", "/tmp/iceoryx2"] {
            walk(Path::new(root), &self.name, &mut out);
        }
        out
    }

    /// Waits (up to 2 s) for this domain's resources to disappear, then removes
    /// the domain's one persistent file (iceoryx2's per-domain node counter,
    /// `*.global_mgmt`, which iceoryx2 keeps by design); returns what is left.
    pub fn wait_clean(&self) -> Vec<PathBuf> {
        let t = Instant::now();
        loop {
            let l: Vec<PathBuf> = self
                .leftovers()
                .into_iter()
                .filter(|p| !is_domain_counter(p))
                .collect();
            if !l.is_empty() && t.elapsed() > Duration::from_secs(2) {
                return l;
            }
            if l.is_empty() {
                break;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        for p in self.leftovers() {
            if is_domain_counter(&p) {
                let _ = std::fs::remove_file(&p);
            }
        }
        self.leftovers()
    }
}

/// Where iceoryx2 keeps one directory per node.
const NODES_DIR: &str = "/tmp/iceoryx2/nodes";

fn is_domain_counter(p: &Path) -> bool {
    p.to_string_lossy().ends_with(".global_mgmt")
}

/// Removes whatever the domain's processes left in iceoryx2's directories,
/// and the scratch directory. Drop runs on the success path and when a test
/// panics midway alike (the panic unwinds through it), so a failing test
/// leaves nothing behind for the next run. A test declares its `Domain`
/// first, so that its processes (killed by [`Proc`]'s drop) and iceoryx2
/// ports are gone before this runs. The success path still proves iceoryx2's
/// own cleanup with [`Domain::wait_clean`] before it gets here.
impl Drop for Domain {
    fn drop(&mut self) {
        let mut parents = Vec::new();
        for p in self.leftovers() {
            let _ = if p.is_dir() {
                std::fs::remove_dir_all(&p)
            } else {
                std::fs::remove_file(&p)
            };
            parents.extend(p.parent().map(Path::to_path_buf));
        }
        // A node's directory (/tmp/iceoryx2/nodes/<node id>) is named by its id,
        // not the prefix: remove those this emptied (`remove_dir` fails on any
        // directory that still holds something, such as another test's node).
        let nodes = Path::new(NODES_DIR);
        for d in parents {
            if d.starts_with(nodes) && d != nodes {
                let _ = std::fs::remove_dir(&d);
            }
        }
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn walk(dir: &Path, prefix: &str, out: &mut Vec<PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    for e in rd.flatten() {
        let p = e.path();
        if e.file_name().to_string_lossy().contains(prefix) {
            out.push(p.clone());
        }
        if e.file_type().map(|t| t.is_dir()).unwrap_or(false) {
            walk(&p, prefix, out);
        }
    }
}

/// A child process whose stdout lines (parsed as JSON) arrive on a channel, with arrival times.
pub struct Proc {
    /// The child.
    pub child: Child,
    stdin: Option<ChildStdin>,
    lines: Receiver<(Instant, Value)>,
    /// Lines seen so far.
    pub seen: Vec<(Instant, Value)>,
    cursor: usize,
}

impl Proc {
    fn spawn(mut cmd: Command) -> Proc {
        let mut child = cmd
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("spawn");
        let out = child.stdout.take().unwrap();
        let stdin = child.stdin.take();
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            for line in BufReader::new(out).lines().map_while(Result::ok) {
                if let Ok(v) = serde_json::from_str::<Value>(&line)
                    && tx.send((Instant::now(), v)).is_err()
                {
                    break;
                }
            }
        });
        Proc {
            child,
            stdin,
            lines: rx,
            seen: Vec::new(),
            cursor: 0,
        }
    }

    /// Starts `fixel serve` in a domain and waits until it is ready.
    pub fn planner(d: &Domain, catalog: &Path) -> Proc {
        let mut cmd = Command::new(binary("fixel"));
        cmd.arg("serve").arg("--catalog").arg(catalog).args([
            "--domain",
            &d.name,
            "--until-stdin-eof",
        ]);
        let mut p = Proc::spawn(cmd);
        p.wait_for(Duration::from_secs(20), |v| v["event"] == "ready")
            .expect("planner not ready");
        p
    }

    /// Starts the simulated controller on a scenario.
    pub fn controller(d: &Domain, scenario: &Path, run_ms: u64) -> Proc {
        let mut cmd = Command::new(binary("fixel-firmware-sim"));
        cmd.arg(scenario)
            .args(["--domain", &d.name, "--run-ms", &run_ms.to_string()]);
        Proc::spawn(cmd)
    }

    /// Waits for the next line matching `f` after the previous match (returns
    /// it with its arrival time).
    pub fn wait_for(
        &mut self,
        timeout: Duration,
        f: impl Fn(&Value) -> bool,
    ) -> Option<(Instant, Value)> {
        if let Some(i) = self.seen[self.cursor..].iter().position(|(_, v)| f(v)) {
            self.cursor += i + 1;
            return Some(self.seen[self.cursor - 1].clone());
        }
        self.cursor = self.seen.len();
        let t = Instant::now();
        loop {
            let left = timeout.checked_sub(t.elapsed())?;
            match self.lines.recv_timeout(left) {
                Ok(x) => {
                    self.seen.push(x.clone());
                    self.cursor = self.seen.len();
                    if f(&x.1) {
                        return Some(x);
                    }
                }
                Err(RecvTimeoutError::Timeout) => return None,
                Err(RecvTimeoutError::Disconnected) => return None,
            }
        }
    }

    /// Waits for exit; returns the exit code and every line.
    pub fn finish(mut self, timeout: Duration) -> (Option<i32>, Vec<Value>) {
        drop(self.stdin.take());
        let t = Instant::now();
        let code = loop {
            if let Some(s) = self.child.try_wait().unwrap() {
                break s.code();
            }
            if t.elapsed() > timeout {
                let _ = self.child.kill();
                let _ = self.child.wait();
                panic!("process did not exit within {timeout:?}");
            }
            std::thread::sleep(Duration::from_millis(10));
        };
        while let Ok(x) = self.lines.recv_timeout(Duration::from_millis(500)) {
            self.seen.push(x);
        }
        (
            code,
            std::mem::take(&mut self.seen)
                .into_iter()
                .map(|(_, v)| v)
                .collect(),
        )
    }

    /// SIGKILL.
    pub fn kill(mut self) {
        self.child.kill().unwrap();
        let _ = self.child.wait();
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// The `summary` object among a controller's lines.
pub fn summary(lines: &[Value]) -> Value {
    lines
        .iter()
        .find_map(|v| v.get("summary").cloned())
        .expect("no summary line")
}

/// The `planner` stats object among a planner's lines.
pub fn planner_stats(lines: &[Value]) -> Value {
    lines
        .iter()
        .find_map(|v| v.get("planner").cloned())
        .expect("no planner stats line")
}

/// The shared memory, iceoryx2 files and scenario directory of the demo
/// whose process id is `pid` (its fresh domains are `fixel_demo_<pid>_<k>_`).
pub fn demo_files(pid: u32) -> Vec<std::path::PathBuf> {
    let d = Domain {
        name: format!("fixel_demo_{pid}_"),
        dir: std::env::temp_dir().join(format!("fixel-test-demo-{pid}-none")),
    };
    let mut l = d.leftovers();
    let scenario = std::env::temp_dir().join(format!("fixel-demo-{pid}"));
    if scenario.exists() {
        l.push(scenario);
    }
    // `d` is dropped here: on a failure, the test leaves nothing either
    l
}
