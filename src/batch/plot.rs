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

/// The SVG document of the box plot; an error when no group has a completed scenario with a
/// positive lower bound.
pub fn ratio_box_plot(groups: &[GroupSummary]) -> Result<String, String> {
    let plotted: Vec<(String, Quartiles)> = groups
        .iter()
        .filter(|g| !g.ratios.is_empty())
        .map(|g| (label(g), Quartiles::new(&g.ratios)))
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
    let (low, high) = (range.start.min(1.0) as f32, range.end as f32);
    let pad = ((high - low) * 0.05).max(0.05);

    // plotters draws no axis label for a category axis of one value; name it above instead.
    let caption = match &labels[..] {
        [only] => format!("coverage time / lower bound: {only}"),
        _ => "coverage time / lower bound".to_string(),
    };
    let height = 120 + 40 * plotted.len() as u32;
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
                .build_cartesian_2d((low - pad)..(high + pad), labels[..].into_segmented())?;
            chart
                .configure_mesh()
                .x_desc("coverage time / lower bound")
                .y_labels(labels.len() + 1)
                .y_label_formatter(&|v| match v {
                    SegmentValue::Exact(l) | SegmentValue::CenterOf(l) => l.to_string(),
                    SegmentValue::Last => String::new(),
                })
                .label_style(("sans-serif", 16))
                .axis_desc_style(("sans-serif", 16))
                .light_line_style(WHITE)
                .draw()?;
            chart.draw_series(plotted.iter().map(|(l, q)| {
                Boxplot::new_horizontal(SegmentValue::CenterOf(l), q)
                    .width(20)
                    .whisker_width(0.5)
                    .style(BLUE)
            }))?;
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
