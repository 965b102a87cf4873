//! Timings of the viewer's headless half (issues 3 and 18). Ignored by default (they
//! measure, they do not check); run them in release:
//!
//!     cargo test --release --test it render_speed:: -- --ignored --nocapture

use std::sync::Arc;
use std::time::Instant;

use oprc::formats::env_file;
use oprc::formats::replay::Replay;
use oprc::policy::{PolicyContext, PolicySpec, build};
use oprc::render::{
    CpuRenderer, Layout, RunInfo, RunView, ScreenOptions, Timeline, compose, encode_png,
};
use oprc::world::{Scenario, ScenarioConfig, Time};

fn nominal_replay(drones: u32, limit: Time) -> Replay {
    dataset_replay("nominal/testMixed1.env", drones, limit)
}

fn dataset_replay(name: &str, drones: u32, limit: Time) -> Replay {
    let text = std::fs::read_to_string(format!("environments/oprc_env/{name}"))
        .expect("the dataset is beside the crate");
    let env = env_file::parse(&text).unwrap();
    let config = ScenarioConfig {
        drones,
        dropout: 0.00002,
        time_limit: limit,
        ..ScenarioConfig::default()
    };
    let spec = PolicySpec::named("random");
    let policy = build(&spec, &PolicyContext { drones, seed: 0 }).unwrap();
    let (outcome, _) = Scenario::new(Arc::new(env.clone()), policy, &config)
        .unwrap()
        .run();
    Replay::record(&env, &config, spec, &outcome)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

#[test]
#[ignore = "a measurement; run with --release --ignored --nocapture"]
fn seek_time_in_a_100_000_step_replay() {
    let replay = nominal_replay(5, 100_000);
    let clock = Instant::now();
    let timeline = Timeline::new(&replay).unwrap();
    let build = ms(clock);
    assert_eq!(timeline.end(), 100_000);
    let mut state = 1u64;
    let mut times = Vec::new();
    for _ in 0..2000 {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let t = (state >> 33) % 100_001;
        let clock = Instant::now();
        let f = timeline.frame_at(t);
        times.push(ms(clock));
        assert_eq!(f.time, t);
    }
    let mut sorted = times.clone();
    sorted.sort_by(f64::total_cmp);
    println!(
        "timeline of {} steps, {} history entries: built in {build:.1} ms; frame_at over 2000 \
         random seeks: median {:.3} ms, 99th percentile {:.3} ms, max {:.3} ms",
        timeline.end(),
        replay.history.len(),
        median(times),
        sorted[sorted.len() * 99 / 100],
        sorted[sorted.len() - 1]
    );
}

/// A `side × side` map, one cell in five Close in a fixed pattern, flown by `drones`
/// random drones for `steps` steps.
fn square_replay(side: usize, drones: u32, steps: Time) -> Replay {
    let mut text = String::new();
    for y in 0..side {
        for x in 0..side {
            text.push(if (x * 7 + y * 13) % 5 == 0 { 'H' } else { 'L' });
        }
        text.push('\n');
    }
    let env = env_file::parse(&text).unwrap();
    let config = ScenarioConfig {
        drones,
        time_limit: steps,
        ..ScenarioConfig::default()
    };
    let spec = PolicySpec::named("random");
    let policy = build(&spec, &PolicyContext { drones, seed: 0 }).unwrap();
    let (outcome, _) = Scenario::new(Arc::new(env.clone()), policy, &config)
        .unwrap()
        .run();
    Replay::record(&env, &config, spec, &outcome)
}

/// The headless half of a frame, map by map: re-simulating to it, composing its scene (what
/// the window draws too), drawing it on the CPU and encoding it (what `oprc export` adds).
#[test]
#[ignore = "a measurement; run with --release --ignored --nocapture"]
fn frame_times_at_50_200_and_500_cells_a_side() {
    for (side, drones) in [(50, 3), (200, 20), (500, 100)] {
        let steps = 2000;
        let replay = square_replay(side, drones, steps);
        let clock = Instant::now();
        let timeline = Timeline::new(&replay).unwrap();
        let build = ms(clock);
        let info = RunInfo::of_replay(&replay, &timeline, "square");
        let layout = Layout::new(1280, 720);
        let env_image = Arc::new(oprc::render::map::environment_image(timeline.env(), 0));
        let mut renderer = CpuRenderer::new();
        let (mut frame_ms, mut scene_ms, mut draw_ms, mut png_ms) =
            (vec![], vec![], vec![], vec![]);
        let mut commands = 0;
        for t in (0..=steps).step_by(100) {
            let clock = Instant::now();
            let frame = timeline.frame_at(t);
            frame_ms.push(ms(clock));
            let clock = Instant::now();
            let views = [RunView {
                info: &info,
                frame: &frame,
                record: timeline.record(),
                events: timeline.events(),
                history: timeline.history(),
            }];
            let options = ScreenOptions {
                time: t,
                ..ScreenOptions::default()
            };
            let screen = compose(&layout, &views, Arc::clone(&env_image), &options);
            scene_ms.push(ms(clock));
            commands = screen.scene.commands.len();
            let clock = Instant::now();
            let image = renderer.render(&screen.scene);
            draw_ms.push(ms(clock));
            let clock = Instant::now();
            encode_png(&image);
            png_ms.push(ms(clock));
        }
        let total: Vec<f64> = (0..frame_ms.len())
            .map(|i| frame_ms[i] + scene_ms[i] + draw_ms[i] + png_ms[i])
            .collect();
        println!(
            "{side}x{side}, {drones} drones, 1280x720: timeline of {steps} steps built in \
             {build:.0} ms; medians: frame_at {:.2} ms, scene {:.2} ms ({commands} commands), \
             CPU draw {:.2} ms, PNG {:.2} ms; one exported frame {:.1} ms (max {:.1})",
            median(frame_ms),
            median(scene_ms),
            median(draw_ms),
            median(png_ms),
            median(total.clone()),
            total.iter().copied().fold(0.0, f64::max),
        );
    }
}
