//! Fault injection for the reliability tests (docs/reliability.md). Off unless the
//! `ASCENT_WORKER_FAULTS` environment variable is set; a production worker never sets it, and
//! then [`before_batch`] costs one initialised-once check.
//!
//! `ASCENT_WORKER_FAULTS` is a comma-separated list of rules `ACTION-if-x0-below=T`: when a
//! batch holds a vector whose first component is below `T`, before evaluating it the worker
//! - `abort`: aborts the process (`std::process::abort`, as a simulator crash would): a poison
//!   vector that kills every worker it reaches;
//! - `hang`: never answers this call (the handling thread parks forever, as a deadlocked
//!   evaluation would; other calls, such as probes, are still answered on other threads);
//! - `error`: fails the call (the handler panics, so the call ends with an error and the
//!   process keeps serving).
//!
//! A rule `delay-ms=N` makes every non-empty batch take N ms longer (an asynchronous sleep
//! before it is evaluated, as a slow simulator would, without using a CPU): the pace of a job
//! is then set by the delay, not by the machine's load (tests/tests/netns.rs).
//!
//! Example: `ASCENT_WORKER_FAULTS=abort-if-x0-below=0.001`. An invalid value ends the worker
//! with exit status 2 and a message at its first batch.

use std::sync::OnceLock;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Action {
    Abort,
    Hang,
    Error,
    /// `delay-ms=N`: every non-empty batch waits N ms (never "fires" as a poison rule).
    Delay(u64),
}

#[derive(Debug, Clone, PartialEq)]
struct Rule {
    action: Action,
    x0_below: f64,
}

/// Why `ASCENT_WORKER_FAULTS` was refused (the message names the rule).
#[derive(Debug, Clone, PartialEq)]
enum FaultsError {
    Rule(String),
}

/// Parses `ASCENT_WORKER_FAULTS`.
fn parse(text: &str) -> Result<Vec<Rule>, FaultsError> {
    text.split(',')
        .map(str::trim)
        .filter(|r| !r.is_empty())
        .map(|r| {
            let bad = || {
                FaultsError::Rule(format!(
                    "ASCENT_WORKER_FAULTS: rule `{r}` is not ACTION-if-x0-below=T with ACTION one of abort, hang, error and T a finite number, or delay-ms=N with N a whole number of milliseconds"
                ))
            };
            let (name, value) = r.split_once('=').ok_or_else(bad)?;
            if name.trim() == "delay-ms" {
                let ms: u64 = value.trim().parse().map_err(|_| bad())?;
                return Ok(Rule {
                    action: Action::Delay(ms),
                    x0_below: f64::NAN,
                });
            }
            let action = match name.trim() {
                "abort-if-x0-below" => Action::Abort,
                "hang-if-x0-below" => Action::Hang,
                "error-if-x0-below" => Action::Error,
                _ => return Err(bad()),
            };
            let x0_below: f64 = value.trim().parse().map_err(|_| bad())?;
            if !x0_below.is_finite() {
                return Err(bad());
            }
            Ok(Rule { action, x0_below })
        })
        .collect()
}

fn rules() -> &'static [Rule] {
    static RULES: OnceLock<Vec<Rule>> = OnceLock::new();
    RULES.get_or_init(|| match std::env::var("ASCENT_WORKER_FAULTS") {
        Err(_) => vec![],
        Ok(text) => match parse(&text) {
            Ok(r) => {
                tracing::warn!(faults = %text, "fault injection enabled (ASCENT_WORKER_FAULTS)");
                r
            }
            Err(FaultsError::Rule(m)) => {
                eprintln!("{m}");
                std::process::exit(2);
            }
        },
    })
}

/// The first rule that fires for this batch (delays never do).
fn fires(rules: &[Rule], xs: &[Vec<f64>]) -> Option<Action> {
    rules.iter().find_map(|r| {
        if matches!(r.action, Action::Delay(_)) {
            return None;
        }
        xs.iter()
            .any(|x| x.first().is_some_and(|&x0| x0 < r.x0_below))
            .then_some(r.action)
    })
}

/// The added time of a batch of `n` vectors: the sum of the `delay-ms` rules (none for an
/// empty batch, such as the coordinator's probes).
pub fn batch_delay(n: usize) -> Option<std::time::Duration> {
    delay_of(rules(), n)
}

fn delay_of(rules: &[Rule], n: usize) -> Option<std::time::Duration> {
    let ms: u64 = rules
        .iter()
        .map(|r| match r.action {
            Action::Delay(ms) => ms,
            _ => 0,
        })
        .sum();
    (n > 0 && ms > 0).then(|| std::time::Duration::from_millis(ms))
}

/// Called with every batch before it is evaluated. With no fault configured it does nothing.
pub fn before_batch(xs: &[Vec<f64>]) {
    let rules = rules();
    if rules.is_empty() {
        return;
    }
    match fires(rules, xs) {
        None => {}
        Some(Action::Abort) => {
            eprintln!("ASCENT_WORKER_FAULTS: poison vector in batch: aborting");
            std::process::abort();
        }
        Some(Action::Hang) => {
            tracing::warn!("ASCENT_WORKER_FAULTS: poison vector in batch: hanging this call");
            loop {
                std::thread::park();
            }
        }
        Some(Action::Error) => {
            // A panic ends this call with an error; the server keeps serving.
            panic!("ASCENT_WORKER_FAULTS: poison vector in batch: failing the call");
        }
        Some(Action::Delay(_)) => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_parse_and_fire_on_the_first_component() {
        let r = parse("abort-if-x0-below=0.001, error-if-x0-below=0.5").expect("parse");
        assert_eq!(
            r,
            vec![
                Rule {
                    action: Action::Abort,
                    x0_below: 0.001
                },
                Rule {
                    action: Action::Error,
                    x0_below: 0.5
                }
            ]
        );
        assert_eq!(fires(&r, &[vec![0.7, 0.0]]), None);
        assert_eq!(fires(&r, &[vec![0.7], vec![0.2]]), Some(Action::Error));
        assert_eq!(fires(&r, &[vec![0.2], vec![0.0005]]), Some(Action::Abort));
        assert_eq!(fires(&r, &[vec![]]), None);
        assert_eq!(parse("").expect("empty"), vec![]);
        // A delay applies to every non-empty batch and never fires as a poison rule.
        let d = parse("delay-ms=40, error-if-x0-below=0.5").expect("parse");
        assert_eq!(d[0].action, Action::Delay(40));
        assert_eq!(fires(&d, &[vec![0.7]]), None);
        assert_eq!(fires(&d, &[vec![0.2]]), Some(Action::Error));
        assert_eq!(delay_of(&d, 3), Some(std::time::Duration::from_millis(40)));
        assert_eq!(delay_of(&d, 0), None);
        assert_eq!(delay_of(&r, 3), None);
    }

    #[test]
    fn bad_rules_are_refused_naming_the_rule() {
        for bad in [
            "abort",
            "explode-if-x0-below=1",
            "hang-if-x0-below=x",
            "error-if-x0-below=NaN",
            "delay-ms=-1",
            "delay-ms=0.5",
        ] {
            let e = parse(bad).expect_err(bad);
            let FaultsError::Rule(m) = e;
            assert!(m.contains(bad.split('=').next().unwrap_or(bad)), "{m}");
        }
    }
}
