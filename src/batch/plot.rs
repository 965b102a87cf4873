//! A box plot of coverage time / lower bound, one box per summary group, drawn as SVG text
//! with plotters (its SVG backend only: no fonts or image codecs needed).

use plotters::data::fitting_range;
use plotters::prelude::*;

use super::summary::GroupSummary;

/// How a group is named on the plot's axis.
fn label(group: &GroupSummary) -> String {
    let mut label = format!(
        "{}, {} drone{}",
        group.policy,
        group.drones,
        if group.drones == 1 { "" } else { "s" }
    );
    if group.dropout > 0.0 {
        label.push_str(&format!(", dropout {}", group.dropout));
    }
    label
}

/// A box plot's figures of one sample (Tukey's): the quartiles, the whiskers at the most
/// extreme data points within 1.5 interquartile ranges of the box, and the points beyond
/// them. Whiskers are data: they never reach a value no scenario had.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxFigures {
    pub q1: f64,
    pub median: f64,
    pub q3: f64,
    pub low: f64,
    pub high: f64,
    pub outliers: Vec<f64>,
}

impl BoxFigures {
    /// The figures of `values` (not empty; any order).
    ///
    /// ```
    /// use oprc::batch::plot::BoxFigures;
    /// let b = BoxFigures::of(&[1.1, 1.2, 1.3, 1.4, 1.5, 4.0]);
    /// assert_eq!((b.low, b.high), (1.1, 1.5));
    /// assert_eq!(b.outliers, vec![4.0]);
    /// ```
    pub fn of(values: &[f64]) -> BoxFigures {
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let (q1, median, q3) = (
            percentile(&v, 0.25),
            percentile(&v, 0.5),
            percentile(&v, 0.75),
        );
        let iqr = q3 - q1;
        let (lo_fence, hi_fence) = (q1 - 1.5 * iqr, q3 + 1.5 * iqr);
        let inside: Vec<f64> = v
            .iter()
            .copied()
            .filter(|&x| x >= lo_fence && x <= hi_fence)
            .collect();
        BoxFigures {
            q1,
            median,
            q3,
            low: inside.first().copied().unwrap_or(q1),
            high: inside.last().copied().unwrap_or(q3),
            outliers: v
                .into_iter()
                .filter(|&x| x < lo_fence || x > hi_fence)
                .collect(),
        }
    }
}

/// The `p`-quantile of sorted `v` by linear interpolation between closest ranks.
fn percentile(v: &[f64], p: f64) -> f64 {
    let rank = p * (v.len() - 1) as f64;
    let (lo, hi) = (rank.floor() as usize, rank.ceil() as usize);
    v[lo] + (v[hi] - v[lo]) * (rank - lo as f64)
}

/// The SVG document of the box plot; an error when no group has a completed scenario with a
/// positive lower bound.
pub fn ratio_box_plot(groups: &[GroupSummary]) -> Result<String, String> {
    let plotted: Vec<(String, BoxFigures)> = groups
        .iter()
        .filter(|g| !g.ratios.is_empty())
        .map(|g| (label(g), BoxFigures::of(&g.ratios)))
        .collect();
    if plotted.is_empty() {
        return Err("no completed scenario with a lower bound to plot".to_string());
    }
    let labels: Vec<String> = plotted.iter().map(|(l, _)| l.clone()).collect();
    let longest = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as u32;
    let all: Vec<f64> = groups
        .iter()
        .flat_map(|g| g.ratios.iter().copied())
        .collect();
    let range = fitting_range(all.iter());
    // The ratio is at least 1 for every valid bound; show 1 so the distance to it reads.
    let (low, high) = (range.start.min(1.0), range.end);
    let pad = ((high - low) * 0.05).max(0.05);

    // The axis names a single group above instead, as a one-row axis draws no label.
    let caption = match &labels[..] {
        [only] => format!("coverage time / lower bound: {only}"),
        _ => "coverage time / lower bound".to_string(),
    };
    let n = plotted.len();
    let height = 120 + 40 * n as u32;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, height)).into_drawing_area();
        let draw = || -> Result<(), Box<dyn std::error::Error + '_>> {
            root.fill(&WHITE)?;
            let mut chart = ChartBuilder::on(&root)
                .margin(15)
                .caption(&caption, ("sans-serif", 26))
                .x_label_area_size(40)
                .y_label_area_size(20 + 9 * longest)
                .build_cartesian_2d((low - pad)..(high + pad), -0.5..(n as f64 - 0.5))?;
            // Row i (from the top) holds group i.
            let row = |i: usize| (n - 1 - i) as f64;
            chart
                .configure_mesh()
                .x_desc("coverage time / lower bound")
                .y_labels(n)
                .y_label_formatter(&|v| {
                    let i = v.round();
                    if (v - i).abs() > 1e-6 || i < 0.0 || i as usize >= n {
                        return String::new();
                    }
                    labels[n - 1 - i as usize].clone()
                })
                .label_style(("sans-serif", 16))
                .axis_desc_style(("sans-serif", 16))
                .light_line_style(WHITE)
                .draw()?;
            for (i, (_, b)) in plotted.iter().enumerate() {
                let y = row(i);
                let (h, cap) = (0.25, 0.12);
                chart.draw_series(std::iter::once(Rectangle::new(
                    [(b.q1, y - h), (b.q3, y + h)],
                    BLUE.stroke_width(1),
                )))?;
                let segments = [
                    [(b.median, y - h), (b.median, y + h)],
                    [(b.low, y), (b.q1, y)],
                    [(b.q3, y), (b.high, y)],
                    [(b.low, y - cap), (b.low, y + cap)],
                    [(b.high, y - cap), (b.high, y + cap)],
                ];
                chart.draw_series(
                    segments
                        .iter()
                        .map(|s| PathElement::new(s.to_vec(), BLUE.stroke_width(2))),
                )?;
                chart.draw_series(
                    b.outliers
                        .iter()
                        .map(|&x| Circle::new((x, y), 3, BLUE.stroke_width(1))),
                )?;
            }
            root.present()?;
            Ok(())
        };
        draw().map_err(|e| format!("cannot draw the plot: {e}"))?;
    }
    Ok(svg)
}

/// The learning curve of a persistent batch as SVG: per seed, coverage time / lower bound of
/// each scenario (dots) and its moving average (a line), against the scenario's number.
pub fn learning_curve(
    rows: &[(u64, usize, crate::formats::result_line::ResultLine)],
) -> Result<String, String> {
    let points: Vec<(u64, usize, f64, f64)> = rows
        .iter()
        .filter_map(|(seed, k, l)| Some((*seed, *k, l.ratio?, l.moving_average?)))
        .collect();
    if points.is_empty() {
        return Err("no completed scenario with a lower bound to plot".to_string());
    }
    let last = points.iter().map(|p| p.1).max().unwrap_or(1);
    let high = points.iter().map(|p| p.2.max(p.3)).fold(1.0, f64::max);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 500)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(&root)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .caption("learning curve", ("sans-serif", 20))
            .build_cartesian_2d(0f64..(last as f64 + 1.0), 0f64..(high * 1.05))
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("scenario")
            .y_desc("coverage time / lower bound")
            .draw()
            .map_err(|e| e.to_string())?;
        let mut seeds: Vec<u64> = points.iter().map(|p| p.0).collect();
        seeds.dedup();
        for (i, seed) in seeds.iter().enumerate() {
            let colour = Palette99::pick(i);
            let mine: Vec<&(u64, usize, f64, f64)> =
                points.iter().filter(|p| p.0 == *seed).collect();
            chart
                .draw_series(
                    mine.iter()
                        .map(|p| Circle::new((p.1 as f64, p.2), 2, colour.filled())),
                )
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    mine.iter().map(|p| (p.1 as f64, p.3)).collect::<Vec<_>>(),
                    colour.stroke_width(2),
                )))
                .map_err(|e| e.to_string())?
                .label(format!("seed {seed}, moving average"));
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

#[cfg(test)]
mod box_tests {
    use super::BoxFigures;

    #[test]
    fn whiskers_end_at_data_inside_the_fences_and_the_rest_are_outliers() {
        // The issue's case in small: every ratio at least 1.076; the fences would reach
        // below it, the whiskers must not.
        let ratios = [1.076, 1.2, 1.25, 1.3, 1.31, 1.4, 1.45, 1.5, 2.844];
        let b = BoxFigures::of(&ratios);
        assert_eq!(b.low, 1.076);
        assert!(
            b.q1 - 1.5 * (b.q3 - b.q1) < 1.076,
            "the fence is below every value"
        );
        assert_eq!(b.high, 1.5);
        assert_eq!(b.outliers, vec![2.844]);
        for x in [b.low, b.high] {
            assert!(ratios.contains(&x), "{x} is a data point");
        }
        let one = BoxFigures::of(&[1.3]);
        assert_eq!((one.low, one.median, one.high), (1.3, 1.3, 1.3));
        assert!(one.outliers.is_empty());
    }
}
