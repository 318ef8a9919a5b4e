//! Batches of cases run in one process with the FMUs loaded once, and the metrics declared
//! for them (`flexarm run SYSTEM --cases cases.csv --metric 'rms(arm.x, after=1.5)'`).
//!
//! A case is a row of a CSV file: a case id, then `component.variable` values applied like
//! `--set`. Between cases every instance is reset (`fmi2Reset`, or instantiated anew when the
//! FMU refuses), so that a case's result does not depend on the cases before it. A case that
//! fails is recorded with its message and the batch goes on.

use crate::csv::{csv_field, Table};
use crate::ssd::ParamValue;
use crate::system::{Results, RunOptions, System};
use std::io::Write;
use std::path::Path;

/// One case: its id and the values it sets.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    pub id: String,
    pub overrides: Vec<(String, ParamValue)>,
}

/// A value as `--set` reads it: true/false, an integer, or a real.
pub fn parse_value(name: &str, v: &str) -> Result<ParamValue, String> {
    let v = v.trim();
    if v == "true" || v == "false" {
        Ok(ParamValue::Boolean(v == "true"))
    } else if let Ok(i) = v.parse::<i32>() {
        Ok(ParamValue::Integer(i))
    } else {
        v.parse::<f64>()
            .map(ParamValue::Real)
            .map_err(|_| format!("{name}: '{v}' is not a number"))
    }
}

/// Reads a cases file: a header `case,<component.variable>,...`, then one row per case.
pub fn read_cases(path: &Path) -> Result<Vec<Case>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let table = Table::parse(
        &text,
        &path.display().to_string(),
        "case",
        "component.variable",
    )?;
    let header = &table.header;
    for name in &header[1..] {
        if !name.contains('.') {
            return Err(table.at(1, format!("column '{name}' is not component.variable")));
        }
    }
    let mut cases = Vec::new();
    for (k, fields) in &table.rows {
        let id = fields[0].trim().to_string();
        if id.is_empty() || cases.iter().any(|c: &Case| c.id == id) {
            return Err(table.at(*k, format!("case id '{id}' is empty or repeated")));
        }
        let overrides = header[1..]
            .iter()
            .zip(&fields[1..])
            .filter(|(_, v)| !v.trim().is_empty())
            .map(|(n, v)| parse_value(n, v).map(|p| (n.trim().to_string(), p)))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| table.at(*k, e))?;
        cases.push(Case { id, overrides });
    }
    Ok(cases)
}

/// What a metric reduces the recorded samples of its expression to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reduction {
    MaxAbs,
    Max,
    Min,
    Rms,
    Mean,
    Final,
}

/// A declared metric: `reduction(expression[, after=T][, before=T])`, the expression a
/// linear combination of recorded variables and numbers (`a - b`, `2 * a + 0.5`).
#[derive(Clone, Debug, PartialEq)]
pub struct Metric {
    pub text: String,
    pub reduction: Reduction,
    /// `(coefficient, variable)`; `None` is the constant term.
    pub terms: Vec<(f64, Option<String>)>,
    pub after: Option<f64>,
    pub before: Option<f64>,
}

/// Splits at top-level commas (not inside brackets or parentheses).
fn split_args(s: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let (mut depth, mut start) = (0i32, 0);
    for (i, c) in s.char_indices() {
        match c {
            '[' | '(' => depth += 1,
            ']' | ')' => depth -= 1,
            ',' if depth == 0 => {
                out.push(&s[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(&s[start..]);
    out
}

/// A linear expression: terms joined by + and -, each a number, a name, or number * name.
fn parse_linear(s: &str) -> Result<Vec<(f64, Option<String>)>, String> {
    let bytes = s.as_bytes();
    let mut terms = Vec::new();
    let mut i = 0;
    let skip = |i: &mut usize| {
        while *i < bytes.len() && bytes[*i].is_ascii_whitespace() {
            *i += 1;
        }
    };
    let mut sign = 1.0;
    loop {
        skip(&mut i);
        while i < bytes.len() && (bytes[i] == b'-' || bytes[i] == b'+') {
            if bytes[i] == b'-' {
                sign = -sign;
            }
            i += 1;
            skip(&mut i);
        }
        // A factor: a number or a name; then optionally `* factor`.
        let mut coef = sign;
        let mut name: Option<String> = None;
        for factor in 0..2 {
            skip(&mut i);
            let start = i;
            if i < bytes.len() && (bytes[i].is_ascii_alphabetic() || bytes[i] == b'_') {
                let mut depth = 0;
                while i < bytes.len() {
                    let c = bytes[i];
                    match c {
                        b'[' => depth += 1,
                        b']' => depth -= 1,
                        _ => {}
                    }
                    let part = c.is_ascii_alphanumeric()
                        || b"_.[]".contains(&c)
                        || (depth > 0 && c == b',');
                    if !part {
                        break;
                    }
                    i += 1;
                }
                if name.is_some() {
                    return Err(format!("'{s}': a product of two variables is not linear"));
                }
                name = Some(s[start..i].to_string());
            } else {
                while i < bytes.len()
                    && (bytes[i].is_ascii_digit()
                        || bytes[i] == b'.'
                        || bytes[i] == b'e'
                        || bytes[i] == b'E'
                        || ((bytes[i] == b'-' || bytes[i] == b'+')
                            && i > start
                            && (bytes[i - 1] == b'e' || bytes[i - 1] == b'E')))
                {
                    i += 1;
                }
                let x: f64 = s[start..i].parse().map_err(|_| {
                    format!(
                        "'{s}': expected a number or a variable at '{}'",
                        &s[start..]
                    )
                })?;
                coef *= x;
            }
            skip(&mut i);
            if factor == 0 && i < bytes.len() && bytes[i] == b'*' {
                i += 1;
            } else {
                break;
            }
        }
        terms.push((coef, name));
        skip(&mut i);
        if i >= bytes.len() {
            return Ok(terms);
        }
        match bytes[i] {
            b'+' => sign = 1.0,
            b'-' => sign = -1.0,
            _ => return Err(format!("'{s}': unexpected '{}'", &s[i..])),
        }
        i += 1;
    }
}

impl Metric {
    pub fn parse(text: &str) -> Result<Metric, String> {
        let bad = |why: &str| format!("metric '{text}': {why}");
        let t = text.trim();
        let open = t
            .find('(')
            .ok_or_else(|| bad("expected reduction(expression)"))?;
        if !t.ends_with(')') {
            return Err(bad("expected reduction(expression)"));
        }
        let reduction = match t[..open].trim() {
            "max_abs" => Reduction::MaxAbs,
            "max" => Reduction::Max,
            "min" => Reduction::Min,
            "rms" => Reduction::Rms,
            "mean" => Reduction::Mean,
            "final" => Reduction::Final,
            other => {
                return Err(bad(&format!(
                    "unknown reduction '{other}' (max_abs, max, min, rms, mean, final)"
                )))
            }
        };
        let args = split_args(&t[open + 1..t.len() - 1]);
        let terms = parse_linear(args[0]).map_err(|e| bad(&e))?;
        if terms.iter().all(|(_, v)| v.is_none()) {
            return Err(bad("the expression names no variable"));
        }
        let (mut after, mut before) = (None, None);
        for a in &args[1..] {
            let (k, v) = a
                .split_once('=')
                .ok_or_else(|| bad(&format!("'{a}' is not after=T or before=T")))?;
            let v: f64 = v
                .trim()
                .parse()
                .map_err(|_| bad(&format!("'{}' is not a time", v.trim())))?;
            match k.trim() {
                "after" => after = Some(v),
                "before" => before = Some(v),
                other => return Err(bad(&format!("unknown option '{other}'"))),
            }
        }
        Ok(Metric {
            text: t.to_string(),
            reduction,
            terms,
            after,
            before,
        })
    }

    /// The recorded variables the metric reads.
    pub fn variables(&self) -> impl Iterator<Item = &str> {
        self.terms.iter().filter_map(|(_, v)| v.as_deref())
    }

    /// The metric over a run's recorded samples (the row at the start time included).
    pub fn evaluate(&self, r: &Results) -> Result<f64, String> {
        let time = r.column("time").expect("time is recorded");
        let mut cols = Vec::new();
        for (c, v) in &self.terms {
            match v {
                Some(name) => cols.push((
                    *c,
                    Some(
                        r.column(name)
                            .ok_or_else(|| format!("{}: '{name}' is not recorded", self.text))?,
                    ),
                )),
                None => cols.push((*c, None)),
            }
        }
        let values: Vec<f64> = (0..time.len())
            .filter(|&k| {
                self.after.is_none_or(|a| time[k] >= a) && self.before.is_none_or(|b| time[k] <= b)
            })
            .map(|k| {
                cols.iter()
                    .map(|(c, col)| c * col.as_ref().map_or(1.0, |col| col[k]))
                    .sum()
            })
            .collect();
        if values.is_empty() {
            return Err(format!("{}: no samples in its time window", self.text));
        }
        let n = values.len() as f64;
        Ok(match self.reduction {
            Reduction::MaxAbs => values.iter().fold(0.0, |m, x| f64::max(m, x.abs())),
            Reduction::Max => values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            Reduction::Min => values.iter().copied().fold(f64::INFINITY, f64::min),
            Reduction::Rms => (values.iter().map(|x| x * x).sum::<f64>() / n).sqrt(),
            Reduction::Mean => values.iter().sum::<f64>() / n,
            Reduction::Final => *values.last().expect("not empty"),
        })
    }
}

/// How a batch went.
#[derive(Clone, Debug, Default)]
pub struct BatchSummary {
    pub cases: usize,
    pub failed: usize,
}

/// Checks a batch without running it: the metrics' variables and windows, then every case's
/// values set on a fresh system (the FMUs check ranges and causalities). Returns the number
/// of cases checked.
pub fn check_batch(
    sys: &mut System,
    base: &RunOptions,
    cases: &[Case],
    metrics: &[Metric],
) -> crate::Result<usize> {
    let read: Vec<String> = metrics
        .iter()
        .flat_map(|m| m.variables().map(str::to_string))
        .collect();
    let (start, stop) = sys.check(base, &read)?;
    for m in metrics {
        // A window holds at least one recorded row: after < stop, before > start.
        for (what, t, inside) in [
            ("after", m.after, m.after.is_none_or(|t| t < stop)),
            ("before", m.before, m.before.is_none_or(|t| t > start)),
        ] {
            if !inside {
                let t = t.unwrap_or_default();
                return Err(format!(
                    "metric '{}': {what}={t} leaves no time of the run [{start}, {stop}]",
                    m.text
                )
                .into());
            }
        }
        if let (Some(a), Some(b)) = (m.after, m.before) {
            if a > b {
                return Err(
                    format!("metric '{}': after={a} is not before before={b}", m.text).into(),
                );
            }
        }
    }
    for case in cases {
        let mut opts = base.clone();
        opts.overrides.extend(case.overrides.iter().cloned());
        sys.reset()?;
        sys.check(&opts, &read)
            .map_err(|e| e.context(format!("case '{}'", case.id)))?;
    }
    sys.reset()?;
    Ok(cases.len())
}

/// Runs every case on the one system, writing `case,status,message,<metric>...` rows to
/// `out` as each case finishes, and each case's trajectory to `trajectories/<case>.csv` when
/// asked. A case's failure (the FMU's or the master's message) is its row; the batch goes on.
pub fn run_batch(
    sys: &mut System,
    base: &RunOptions,
    cases: &[Case],
    metrics: &[Metric],
    out: &Path,
    trajectories: Option<&Path>,
) -> crate::Result<BatchSummary> {
    // Written beside `out` and renamed into place at the end: a failed batch leaves it as it was.
    let mut w = std::io::BufWriter::new(crate::system::atomic_file(out)?);
    let io = |e: std::io::Error| format!("cannot write {}: {e}", out.display());
    let header: Vec<String> = ["case", "status", "message"]
        .into_iter()
        .map(String::from)
        .chain(metrics.iter().map(|m| m.text.clone()))
        .map(|h| csv_field(&h))
        .collect();
    writeln!(w, "{}", header.join(",")).map_err(io)?;
    if let Some(dir) = trajectories {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    // Record what the metrics read (or, with trajectories, every output).
    let mut wanted: Vec<String> = Vec::new();
    for m in metrics {
        for v in m.variables() {
            if !wanted.iter().any(|w| w == v) {
                wanted.push(v.to_string());
            }
        }
    }
    let outputs = if trajectories.is_some() {
        base.outputs.clone()
    } else {
        Some(wanted)
    };
    let mut summary = BatchSummary::default();
    for case in cases {
        let mut opts = base.clone();
        opts.overrides.extend(case.overrides.iter().cloned());
        opts.outputs = outputs.clone();
        let outcome = sys.reset().and_then(|()| sys.run(&opts)).and_then(|r| {
            if let Some(dir) = trajectories {
                r.write_csv(&dir.join(format!("{}.csv", case.id)))?;
            }
            metrics
                .iter()
                .map(|m| m.evaluate(&r))
                .collect::<Result<Vec<f64>, String>>()
                .map_err(crate::Error::from)
        });
        summary.cases += 1;
        let row: Vec<String> = match outcome {
            Ok(values) => [case.id.clone(), "ok".into(), String::new()]
                .into_iter()
                .chain(
                    values
                        .iter()
                        .map(|v| ryu::Buffer::new().format(*v).to_string()),
                )
                .collect(),
            Err(e) => {
                summary.failed += 1;
                // One line per case: the FMU's log lines joined.
                let e = e.to_string();
                let e = e.lines().map(str::trim).collect::<Vec<_>>().join(" ");
                [case.id.clone(), "error".into(), e]
                    .into_iter()
                    .chain(metrics.iter().map(|_| String::new()))
                    .collect()
            }
        };
        let row: Vec<String> = row.iter().map(|f| csv_field(f)).collect();
        writeln!(w, "{}", row.join(",")).map_err(io)?;
        w.flush().map_err(io)?;
    }
    let file = w.into_inner().map_err(|e| io(e.into_error()))?;
    file.persist(out).map_err(|e| io(e.error))?;
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_parse_and_refuse_clearly() {
        let m = Metric::parse("max_abs(arm.joint[2].angle - reference.joint[2].angle)").unwrap();
        assert_eq!(m.reduction, Reduction::MaxAbs);
        assert_eq!(
            m.terms,
            vec![
                (1.0, Some("arm.joint[2].angle".into())),
                (-1.0, Some("reference.joint[2].angle".into()))
            ]
        );
        let m = Metric::parse("rms(arm.link[2].tip.deflection, after=1.5)").unwrap();
        assert_eq!(
            (m.reduction, m.after, m.before),
            (Reduction::Rms, Some(1.5), None)
        );
        let m = Metric::parse("final(2*a.x - 1e-3 + -0.5 * b.y[1,2])").unwrap();
        assert_eq!(
            m.terms,
            vec![
                (2.0, Some("a.x".into())),
                (-1e-3, None),
                (-0.5, Some("b.y[1,2]".into()))
            ]
        );
        for bad in [
            "median(a.x)",
            "max_abs a.x",
            "max_abs(a.x * b.y)",
            "rms(a.x, since=1)",
            "rms(a.x, after=soon)",
            "final(3)",
            "max(a.x $ 2)",
        ] {
            assert!(Metric::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn metrics_reduce_the_samples() {
        let r = Results {
            names: vec!["a.x".into(), "a.y".into()],
            rows: vec![
                vec![0.0, 1.0, 0.0],
                vec![1.0, -3.0, 1.0],
                vec![2.0, 2.0, 1.0],
            ],
        };
        let v = |t: &str| Metric::parse(t).unwrap().evaluate(&r).unwrap();
        assert_eq!(v("max_abs(a.x)"), 3.0);
        assert_eq!(v("max(a.x - a.y)"), 1.0);
        assert_eq!(v("min(a.x)"), -3.0);
        assert_eq!(v("final(a.x)"), 2.0);
        assert_eq!(v("mean(a.y, after=1)"), 1.0);
        assert_eq!(v("rms(a.x, after=1, before=1)"), 3.0);
        assert!(Metric::parse("max(a.z)").unwrap().evaluate(&r).is_err());
        assert!(Metric::parse("max(a.x, after=5)")
            .unwrap()
            .evaluate(&r)
            .is_err());
    }
}
