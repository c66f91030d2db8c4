//! What a scenario expects of its run (`"expect"` in the scenario file),
//! and the check of a run's summary and state events against it.

use serde::Deserialize;
use serde_json::Value;

/// A scenario's expectation. Without one, a run must end holding with no
/// safety violation.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Expect {
    /// The state the run ends in.
    #[serde(default = "hold")]
    pub final_state: String,
    /// The controller must go safe for one of these reasons (a fault scenario).
    #[serde(default)]
    pub safe: Vec<String>,
    /// … not before this time of the run (ms) …
    #[serde(default)]
    pub after_ms: Option<u64>,
    /// … and at most this long after it (ms).
    #[serde(default)]
    pub within_ms: Option<u64>,
    /// … and at most this long after the planner's last answer (ms).
    #[serde(default)]
    pub within_ms_of_last_answer: Option<f64>,
    /// Failed checks expected (default: 1 when `safe` names a check failure, else 0).
    #[serde(default)]
    pub safety_violations: Option<u64>,
}

fn hold() -> String {
    "hold".to_string()
}

impl Default for Expect {
    fn default() -> Self {
        Expect {
            final_state: hold(),
            safe: Vec::new(),
            after_ms: None,
            within_ms: None,
            within_ms_of_last_answer: None,
            safety_violations: None,
        }
    }
}

/// The link reasons: a controller safe for one of these has seen no failed check.
const LINK_REASONS: [&str; 5] = [
    "planner_deadline",
    "planner_gone",
    "plan_expired",
    "plan_rejected",
    "plan_late",
];

impl Expect {
    /// The scenario file's `expect` (the default when it has none).
    pub fn of(scenario: &Value) -> Result<Expect, String> {
        match scenario.get("expect") {
            None => Ok(Expect::default()),
            Some(v) => {
                serde_json::from_value(v.clone()).map_err(|e| format!("field `expect`: {e}"))
            }
        }
    }

    fn violations(&self) -> u64 {
        self.safety_violations.unwrap_or_else(|| {
            let check = self
                .safe
                .iter()
                .any(|r| !LINK_REASONS.contains(&r.as_str()));
            u64::from(check)
        })
    }

    /// One line saying what is expected.
    pub fn describe(&self) -> String {
        let mut s = String::new();
        if !self.safe.is_empty() {
            s += &format!("safe ({})", self.safe.join(" or "));
            if let Some(a) = self.after_ms {
                s += &format!(" from {a} ms");
            }
            if let Some(w) = self.within_ms {
                s += &format!(" within {w} ms");
            }
            if let Some(w) = self.within_ms_of_last_answer {
                s += &format!(" within {w} ms of the planner's last answer");
            }
            s += ", then ";
        }
        s + &format!(
            "{}, {} safety violation(s)",
            self.final_state,
            self.violations()
        )
    }

    /// Checks a run: `Ok` or what differs.
    pub fn check(&self, summary: &Value, events: &[Value]) -> Result<(), String> {
        let fin = summary["final_state"].as_str().unwrap_or("?");
        if fin != self.final_state {
            return Err(format!("ended {fin}, expected {}", self.final_state));
        }
        let v = summary["safety_violations"].as_u64().unwrap_or(u64::MAX);
        if v != self.violations() {
            return Err(format!(
                "{v} safety violation(s), expected {}",
                self.violations()
            ));
        }
        if self.safe.is_empty() {
            return Ok(());
        }
        let safe = events.iter().find(|e| {
            e["event"] == "state"
                && e["to"] == "safe"
                && e["reason"]
                    .as_str()
                    .is_some_and(|r| self.safe.iter().any(|x| x == r))
        });
        let Some(e) = safe else {
            return Err(format!("never safe for {}", self.safe.join(" or ")));
        };
        let t = e["t_ms"].as_u64().unwrap_or(0);
        if let Some(a) = self.after_ms
            && t < a
        {
            return Err(format!("safe at {t} ms, before the fault at {a} ms"));
        }
        if let (Some(a), Some(w)) = (self.after_ms, self.within_ms)
            && t > a + w
        {
            return Err(format!("safe at {t} ms, more than {w} ms after {a} ms"));
        }
        let since = e["since_last_ack_ms"].as_f64().unwrap_or(f64::INFINITY);
        if let Some(w) = self.within_ms_of_last_answer
            && since > w
        {
            return Err(format!(
                "safe {since:.1} ms after the planner's last answer, more than {w} ms"
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn safe_at(t: u64, reason: &str) -> Value {
        json!({"event": "state", "to": "safe", "reason": reason, "t_ms": t, "since_last_ack_ms": 60.0})
    }

    #[test]
    fn a_fault_is_met_only_by_its_reason_in_its_window() {
        let e: Expect = serde_json::from_value(json!({
            "safe": ["elastic_limit"], "after_ms": 1000, "within_ms": 5, "final_state": "safe"
        }))
        .unwrap();
        let s = json!({"final_state": "safe", "safety_violations": 1});
        assert_eq!(e.check(&s, &[safe_at(1003, "elastic_limit")]), Ok(()));
        assert!(e.check(&s, &[safe_at(1006, "elastic_limit")]).is_err());
        assert!(e.check(&s, &[safe_at(999, "elastic_limit")]).is_err());
        assert!(e.check(&s, &[safe_at(1001, "jaw_limit")]).is_err());
        let two = json!({"final_state": "safe", "safety_violations": 2});
        assert!(e.check(&two, &[safe_at(1001, "elastic_limit")]).is_err());
    }

    #[test]
    fn link_faults_expect_no_violation_and_nominal_runs_hold() {
        let e: Expect = serde_json::from_value(json!({
            "safe": ["planner_gone"], "within_ms_of_last_answer": 50.0, "final_state": "safe"
        }))
        .unwrap();
        let s = json!({"final_state": "safe", "safety_violations": 0});
        assert!(e.check(&s, &[safe_at(500, "planner_gone")]).is_err()); // 60 ms > 50
        let e2 = Expect {
            within_ms_of_last_answer: Some(100.0),
            ..e
        };
        assert_eq!(e2.check(&s, &[safe_at(500, "planner_gone")]), Ok(()));
        let nominal = Expect::default();
        assert!(nominal.check(&s, &[]).is_err());
        let held = json!({"final_state": "hold", "safety_violations": 0});
        assert_eq!(nominal.check(&held, &[]), Ok(()));
    }
}
