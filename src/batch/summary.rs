//! `oprc summarize`: result lines grouped by policy (with its parameters), drone count and
//! dropout, with the figures a comparison of policies needs. The order of the lines does not
//! matter.

use std::cmp::Ordering;

use crate::formats::result_line::ResultLine;

/// The figures of one group of result lines. Times, ratios and wall times are over the
/// completed scenarios only; `None` when none completed.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupSummary {
    /// The policy's name, followed by its parameters when it has any.
    pub policy: String,
    pub drones: u32,
    pub dropout: f64,
    pub total: usize,
    pub completed: usize,
    pub mean_time: Option<f64>,
    pub median_time: Option<f64>,
    /// Mean of coverage time / lower bound, over completed lines with a positive bound.
    pub mean_ratio: Option<f64>,
    pub mean_wall_ms: Option<f64>,
    /// Every coverage time / lower bound of the group, in ascending order (for box plots).
    pub ratios: Vec<f64>,
}

/// How a line's policy is named in a summary: `name`, or `name k=v …` with its parameters.
pub fn policy_label(line: &ResultLine) -> String {
    let mut label = line.policy.clone();
    for (k, v) in &line.params {
        let v = v
            .as_str()
            .map(str::to_string)
            .unwrap_or_else(|| v.to_string());
        label.push_str(&format!(" {k}={v}"));
    }
    label
}

/// Groups lines by policy label, drones and dropout, in that sort order.
///
/// ```
/// use oprc::batch::summary::summarize;
/// use oprc::formats::result_line::ResultLine;
/// let line = |time, completed| ResultLine { policy: "lsp".into(), drones: 1, completed, time,
///     lower_bound: Some(10), ..ResultLine::default() };
/// let groups = summarize(&[line(30, true), line(10, true), line(50, false)]);
/// assert_eq!((groups[0].completed, groups[0].total), (2, 3));
/// assert_eq!(groups[0].median_time, Some(20.0));
/// assert_eq!(groups[0].mean_ratio, Some(2.0));
/// ```
pub fn summarize(lines: &[ResultLine]) -> Vec<GroupSummary> {
    let mut keyed: Vec<(String, &ResultLine)> =
        lines.iter().map(|l| (policy_label(l), l)).collect();
    let order = |a: &(String, &ResultLine), b: &(String, &ResultLine)| -> Ordering {
        a.0.cmp(&b.0)
            .then(a.1.drones.cmp(&b.1.drones))
            .then(a.1.dropout.total_cmp(&b.1.dropout))
    };
    keyed.sort_by(order);
    keyed
        .chunk_by(|a, b| order(a, b) == Ordering::Equal)
        .map(|group| {
            let lines: Vec<&ResultLine> = group.iter().map(|(_, l)| *l).collect();
            summarize_group(group[0].0.clone(), &lines)
        })
        .collect()
}

fn summarize_group(policy: String, lines: &[&ResultLine]) -> GroupSummary {
    let completed: Vec<&ResultLine> = lines.iter().copied().filter(|l| l.completed).collect();
    let mut times: Vec<f64> = completed.iter().map(|l| l.time as f64).collect();
    times.sort_by(f64::total_cmp);
    let mut ratios: Vec<f64> = completed
        .iter()
        .filter_map(|l| match l.lower_bound {
            Some(b) if b > 0 => Some(l.time as f64 / b as f64),
            _ => None,
        })
        .collect();
    ratios.sort_by(f64::total_cmp);
    let walls: Vec<f64> = completed.iter().map(|l| l.wall_ms).collect();
    GroupSummary {
        policy,
        drones: lines[0].drones,
        dropout: lines[0].dropout,
        total: lines.len(),
        completed: completed.len(),
        mean_time: mean(&times),
        median_time: median(&times),
        mean_ratio: mean(&ratios),
        mean_wall_ms: mean(&walls),
        ratios,
    }
}

fn mean(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
}

/// The median of sorted values: the middle one, or the mean of the two middle ones.
fn median(sorted: &[f64]) -> Option<f64> {
    let n = sorted.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(sorted[n / 2]),
        _ => Some((sorted[n / 2 - 1] + sorted[n / 2]) / 2.0),
    }
}

/// The groups as an aligned text table: text left-aligned, numbers right-aligned, `-` where a
/// group has no completed scenario.
pub fn table(groups: &[GroupSummary]) -> String {
    let header = [
        "policy",
        "drones",
        "dropout",
        "completed",
        "mean time",
        "median time",
        "time/bound",
        "wall ms",
    ];
    let fixed = |v: Option<f64>, digits: usize| match v {
        Some(v) => format!("{v:.digits$}"),
        None => "-".to_string(),
    };
    let rows: Vec<[String; 8]> = groups
        .iter()
        .map(|g| {
            [
                g.policy.clone(),
                g.drones.to_string(),
                g.dropout.to_string(),
                format!("{}/{}", g.completed, g.total),
                fixed(g.mean_time, 1),
                fixed(g.median_time, 1),
                fixed(g.mean_ratio, 3),
                fixed(g.mean_wall_ms, 3),
            ]
        })
        .collect();
    let mut widths = header.map(str::len);
    for row in &rows {
        for (w, cell) in widths.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let mut out = String::new();
    let mut push_row = |cells: &[String]| {
        let mut line = String::new();
        for (i, (cell, w)) in cells.iter().zip(widths).enumerate() {
            if i > 0 {
                line.push_str("  ");
            }
            let pad = " ".repeat(w - cell.chars().count());
            if i == 0 {
                line.push_str(cell);
                line.push_str(&pad);
            } else {
                line.push_str(&pad);
                line.push_str(cell);
            }
        }
        out.push_str(line.trim_end());
        out.push('\n');
    };
    push_row(&header.map(str::to_string));
    for row in &rows {
        push_row(row);
    }
    out
}
