//! No display, no panic (issue 17, item 2; issue 15, item 4): with `DISPLAY` naming a
//! display where no X server answers, or only `WAYLAND_DISPLAY` set, the window commands
//! give one line and exit 1 (a file is checked before the display), and bare `oprc` shows
//! the terminal demo and exits 0 with one line saying how to get the window.

use std::process::{Command, Output};

use crate::common::{assert_one_line_error, record_hsfp_replay};

/// A display number with no X server: neither its socket file nor its abstract socket
/// exists.
fn dead_display() -> String {
    let abstract_sockets = std::fs::read_to_string("/proc/net/unix").unwrap_or_default();
    (99..200)
        .find(|n| {
            let socket = format!("/tmp/.X11-unix/X{n}");
            !std::path::Path::new(&socket).exists()
                && !abstract_sockets.contains(&format!("@{socket}"))
        })
        .map(|n| format!(":{n}"))
        .expect("a free display number")
}

/// `oprc ARGS` with `DISPLAY` (and no `WAYLAND_DISPLAY`), or only `WAYLAND_DISPLAY`.
fn oprc(display: Option<&str>, wayland: Option<&str>, args: &[&str]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_oprc"));
    command
        .args(args)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY");
    if let Some(d) = display {
        command.env("DISPLAY", d);
    }
    if let Some(w) = wayland {
        command.env("WAYLAND_DISPLAY", w);
    }
    command.output().expect("oprc runs")
}

fn replay(dir: &std::path::Path) -> String {
    let path = dir.join("r.json");
    record_hsfp_replay(&path);
    path.display().to_string()
}

/// Exit 1, one stderr line holding `fragment`, no panic.
fn assert_refused(out: &Output, fragment: &str) {
    assert_one_line_error(out, 1, fragment);
}

#[test]
fn window_commands_on_a_dead_display_give_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let replay = replay(dir.path());
    let dead = dead_display();
    let display = Some(dead.as_str());
    let why = if cfg!(feature = "viewer") {
        "cannot open the X display"
    } else {
        "without the viewer"
    };
    assert_refused(&oprc(display, None, &["view", &replay]), why);
    let map = "environments/thesis-fig3-1-3x3.env";
    assert_refused(&oprc(display, None, &["view", map, "--policy", "lsp"]), why);
    assert_refused(&oprc(display, None, &["play", map]), why);
    let frames = dir.path().join("frames");
    let gl = [
        "export",
        &replay,
        "--out",
        frames.to_str().unwrap(),
        "--renderer",
        "gl",
    ];
    let out = oprc(display, None, &gl);
    assert_eq!(
        out.status.code(),
        Some(if cfg!(feature = "viewer") { 1 } else { 2 })
    );
    assert!(
        !frames.exists(),
        "export made its folder before finding it cannot draw"
    );
    // Only Wayland's variable: the window needs X11 (XWayland).
    if cfg!(feature = "viewer") {
        let wayland = oprc(None, Some("wayland-0"), &["view", &replay]);
        assert_refused(&wayland, "WAYLAND_DISPLAY is set but DISPLAY is not");
    }
}

#[test]
fn view_reads_its_file_before_it_asks_for_the_display() {
    let dead = dead_display();
    let out = oprc(Some(&dead), None, &["view", "nosuch.json"]);
    assert_refused(&out, "nosuch.json");
    assert!(!String::from_utf8_lossy(&out.stderr).contains("display"));
    // So does play, and a bad policy is named before the display too.
    let out = oprc(Some(&dead), None, &["play", "nosuch.env"]);
    assert_refused(&out, "nosuch.env");
    let map = "environments/thesis-fig3-1-3x3.env";
    let out = oprc(Some(&dead), None, &["play", map, "--policy", "teleport"]);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("'teleport'"));
}

#[test]
fn bare_oprc_without_a_display_shows_the_terminal_demo() {
    let dead = dead_display();
    for (display, wayland) in [
        (Some(dead.as_str()), None),
        (None, None),
        (None, Some("w-0")),
    ] {
        let out = oprc(display, wayland, &[]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{stderr}");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.starts_with("oprc demo:"), "{stdout}");
        assert!(stdout.contains("covered in 34 steps"), "{stdout}");
        if cfg!(feature = "viewer") {
            assert_eq!(stderr.lines().count(), 1, "{stderr}");
            assert!(
                stderr.contains("showing the terminal demo") && stderr.contains("apt install"),
                "{stderr}"
            );
        }
    }
}
