//! A whole picture of one or two runs: the header, the map panels (the environment, then
//! each run's knowledge map with its drones), the side panel and the time line. The window
//! draws it with its overlays on top; `oprc export` writes it as it is.

use std::ops::Range;
use std::sync::Arc;

use crate::world::{Drone, Environment, MoveHistory, Time};

use super::font;
use super::frame::Frame;
use super::header::{self, RunInfo, run_letter};
use super::icons;
use super::layout::{Layout, Regions, size};
use super::legend::Marks;
use super::map::{self, DroneOptions, Trails};
use super::palette::{self, HALO, INK};
use super::record::RunRecord;
use super::scene::{Anchor, CellImage, Point, Rect, Scene};
use super::side::{self, Hit, SideOptions, SideRun};
use super::timebar;
use super::timeline::Event;

/// One run as the picture shows it, at the time shown (or its end, if sooner).
pub struct RunView<'a> {
    pub info: &'a RunInfo,
    pub frame: &'a Frame,
    pub record: &'a RunRecord,
    pub events: &'a [Event],
    pub history: &'a MoveHistory,
}

/// How the picture is drawn besides its layout.
#[derive(Clone, Debug, PartialEq)]
pub struct ScreenOptions {
    /// The time shown, with the fraction of a step for drones in motion.
    pub time: Time,
    pub sub_step: f32,
    pub selected: Option<(usize, Drone)>,
    pub annotations: bool,
    pub trails: Trails,
    /// Show the true environment beside the knowledge maps.
    pub environment: bool,
    pub legend: bool,
    pub plot: bool,
    /// The mouse over a map: that cell is outlined on every map.
    pub hover: Option<Point>,
    /// Play state for the status line (`None` in exported frames).
    pub transport: Option<String>,
    pub drones_scroll: usize,
    pub events_scroll: usize,
    /// Drones waiting for the user's command (manual sessions).
    pub waiting: Vec<Drone>,
}

impl Default for ScreenOptions {
    fn default() -> ScreenOptions {
        ScreenOptions {
            time: 0,
            sub_step: 0.0,
            selected: None,
            annotations: false,
            trails: Trails::Selected,
            environment: true,
            legend: true,
            plot: true,
            hover: None,
            transport: None,
            drones_scroll: 0,
            events_scroll: 0,
            waiting: Vec::new(),
        }
    }
}

/// A composed picture: the scene, where clicks land, and what its maps drew.
pub struct Screen {
    pub scene: Scene,
    pub regions: Regions,
    /// Clickable areas, later ones on top.
    pub hits: Vec<(Rect, Hit)>,
    /// The marks the maps and the time line drew (each has a legend entry when the legend
    /// is shown).
    pub marks: Marks,
    /// The commands of each map panel in `scene.commands`, in panel order.
    pub map_commands: Vec<Range<usize>>,
    /// The time line's tracks (`None` when it is not drawn).
    pub timeline: Option<Rect>,
}

/// Which run's map a panel shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PanelKind {
    Environment,
    Knowledge(usize),
}

/// The panels for `runs` runs.
pub fn panel_kinds(runs: usize, environment: bool) -> Vec<PanelKind> {
    let mut kinds = Vec::new();
    if environment {
        kinds.push(PanelKind::Environment);
    }
    kinds.extend((0..runs).map(PanelKind::Knowledge));
    kinds
}

/// Lines of title above each panel: one, or two when comparing (each run's own header).
pub fn title_lines(runs: usize) -> usize {
    if runs > 1 { 2 } else { 1 }
}

/// The regions of a picture of `runs` runs of `env`.
pub fn regions(layout: &Layout, env: &Environment, runs: usize, environment: bool) -> Regions {
    let kinds = panel_kinds(runs, environment);
    layout.regions(env.grid(), kinds.len(), title_lines(runs))
}

/// The picture of recorded runs (one, or two of the same map) at `t`, each shown at `t` or
/// at its end, if sooner: what `oprc export` draws, without its batching.
pub fn of_timelines(
    layout: &Layout,
    runs: &[(&super::Timeline, &RunInfo)],
    options: &ScreenOptions,
) -> Screen {
    let frames: Vec<Frame> = runs
        .iter()
        .map(|(timeline, _)| timeline.frame_at(options.time.min(timeline.end())))
        .collect();
    let views: Vec<RunView<'_>> = runs
        .iter()
        .zip(&frames)
        .map(|((timeline, info), frame)| RunView {
            info,
            frame,
            record: timeline.record(),
            events: timeline.events(),
            history: timeline.history(),
        })
        .collect();
    let env_image = Arc::new(map::environment_image(runs[0].0.env(), 0));
    compose(layout, &views, env_image, options)
}

/// Draws `runs` (one, or two of the same map) laid out by `layout`.
pub fn compose(
    layout: &Layout,
    runs: &[RunView<'_>],
    env_image: Arc<CellImage>,
    options: &ScreenOptions,
) -> Screen {
    let env = Arc::clone(&runs[0].frame.env);
    let kinds = panel_kinds(runs.len(), options.environment);
    let regions = layout.regions(env.grid(), kinds.len(), title_lines(runs.len()));
    let mut scene = Scene::new(layout.width, layout.height, palette::BACKGROUND);
    scene.commands.reserve(4096);
    let ui = layout.ui();
    let mut marks = Marks::new();
    let mut hits = Vec::new();
    let mut map_commands = Vec::new();
    let hover_cell = options.hover.and_then(|p| {
        let i = regions.panels.iter().position(|r| r.contains(p))?;
        regions.maps[i].cell_at(p)
    });
    for (i, kind) in kinds.iter().enumerate() {
        let map = regions.maps[i];
        scene.rect(map.clip, palette::PANEL);
        let start = scene.commands.len();
        match *kind {
            PanelKind::Environment => {
                map::environment(&mut scene, &map, &env, Arc::clone(&env_image), &mut marks)
            }
            PanelKind::Knowledge(k) => {
                let run = &runs[k];
                let drones = DroneOptions {
                    sub_step: if run.frame.time == options.time {
                        options.sub_step
                    } else {
                        0.0
                    },
                    selected: options.selected.filter(|s| s.0 == k).map(|s| s.1),
                    annotations: options.annotations,
                    trails: options.trails,
                    waiting: options.waiting.clone(),
                    labels: true,
                };
                let image = Arc::new(map::knowledge_image(run.frame, 1 + k as u32));
                map::knowledge(
                    &mut scene, &map, run.frame, run.record, image, &drones, ui, &mut marks,
                );
            }
        }
        if let Some(cell) = hover_cell {
            let r = map.cell_square(cell);
            scene.clipped(map.clip, |scene| {
                icons::outline(scene, r.inset(-1.0), 3.0, HALO);
                icons::outline(scene, r.inset(-1.0), 1.5, INK);
            });
        }
        map_commands.push(start..scene.commands.len());
        scene.frame(map.clip.inset(-1.0), 1.0, palette::FRAME);
        title(&mut scene, layout, regions.titles[i], *kind, runs);
    }
    if let Some(h) = regions.header {
        let infos: Vec<&RunInfo> = runs.iter().map(|r| r.info).collect();
        header::draw(&mut scene, layout, h, &infos);
    }
    let span = runs.iter().map(|r| r.info.end).max().unwrap_or(0);
    let now = options.time as f64 + options.sub_step as f64;
    let timeline = layout.chrome.timeline.then(|| {
        let bar = timebar::bar_rect(layout, regions.bottom, runs.len());
        let tracks: Vec<timebar::Track<'_>> = runs
            .iter()
            .enumerate()
            .map(|(k, r)| timebar::Track {
                end: r.info.end,
                events: r.events,
                color: (runs.len() > 1).then_some(palette::RUN_COLORS[k % 2]),
            })
            .collect();
        scene.rect(regions.bottom, palette::PANEL);
        scene.rect(
            Rect::new(0.0, regions.bottom.y, regions.bottom.w, 1.0),
            palette::FRAME,
        );
        timebar::draw(&mut scene, layout, bar, span, now, &tracks, &mut marks);
        hits.push((bar.inset(-4.0 * ui), Hit::Timeline { span }));
        bar
    });
    status_line(&mut scene, layout, regions.bottom, runs, options);
    if let Some(side_rect) = regions.side {
        let side_runs: Vec<SideRun<'_>> = runs
            .iter()
            .map(|r| SideRun {
                info: r.info,
                frame: r.frame,
                record: r.record,
                events: r.events,
                history: r.history,
            })
            .collect();
        let side_options = SideOptions {
            plot: options.plot,
            legend: options.legend,
            selected: options.selected,
            drones_scroll: options.drones_scroll,
            events_scroll: options.events_scroll,
            now,
        };
        side::draw(
            &mut scene,
            layout,
            side_rect,
            &side_runs,
            &side_options,
            &marks,
            &mut hits,
        );
    }
    Screen {
        scene,
        regions,
        hits,
        marks,
        map_commands,
        timeline,
    }
}

fn title(scene: &mut Scene, layout: &Layout, r: Rect, kind: PanelKind, runs: &[RunView<'_>]) {
    let (lines, accent) = match kind {
        PanelKind::Environment if runs.len() > 1 => (
            vec!["Environment".to_string(), "the true map".to_string()],
            None,
        ),
        PanelKind::Environment => (vec!["Environment".to_string()], None),
        PanelKind::Knowledge(_) if runs.len() == 1 => (vec!["Knowledge map".to_string()], None),
        PanelKind::Knowledge(k) => {
            let info = runs[k].info;
            (
                vec![
                    format!(
                        "{} · {} · {}",
                        run_letter(k),
                        info.policy_text(),
                        info.setup_text()
                    ),
                    info.short_result_text(),
                ],
                Some(palette::RUN_COLORS[k % 2]),
            )
        }
    };
    header::panel_title(scene, layout, r, &lines, accent);
}

/// The line above the time line: play state, the time, and the coverage of each run.
fn status_line(
    scene: &mut Scene,
    layout: &Layout,
    bottom: Rect,
    runs: &[RunView<'_>],
    options: &ScreenOptions,
) {
    let ui = layout.ui();
    let pad = (size::PAD * ui).round();
    let text = (size::TEXT * ui).round();
    let span = runs.iter().map(|r| r.info.end).max().unwrap_or(0);
    let mut parts = Vec::new();
    if let Some(t) = &options.transport {
        parts.push(t.clone());
    }
    parts.push(format!("t = {} of {span}", options.time));
    for (k, run) in runs.iter().enumerate() {
        let c = &run.frame.coverage;
        let tag = if runs.len() > 1 {
            format!("{}: ", run_letter(k))
        } else {
            String::new()
        };
        parts.push(format!(
            "{tag}Close {:.1}% ({}/{}) · Far {:.1}% ({}/{}) · all {:.1}%",
            c.close_percent(),
            c.close_observed,
            c.close_cells,
            c.far_percent(),
            c.far_observed,
            c.far_cells,
            c.total_percent()
        ));
    }
    let line = parts.join("   ");
    let y = bottom.y + pad * 0.5 + (layout.line() - text) / 2.0;
    if !layout.chrome.timeline {
        scene.rect(bottom, palette::PANEL);
    }
    scene.text(
        &font::fit(&line, text, bottom.w - 2.0 * pad),
        Point::new(pad * 2.0, y.round()),
        Anchor::TopLeft,
        text,
        INK,
    );
}
