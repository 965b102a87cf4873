//! Whether the viewer window can open, asked before macroquad starts: miniquad panics when
//! its display or its libraries are missing (`XOpenDisplay() failed!`), and a panic is no
//! answer to give a user.
//!
//! On Linux miniquad uses X11 (under Wayland through XWayland): it loads libX11,
//! libxkbcommon, libXi and libGL (or libEGL) with `dlopen` and opens the display `DISPLAY`
//! names. This probe does the same, without creating a window.

use std::fmt;

/// Why the window cannot open: one sentence, and what would make it open.
#[derive(Debug)]
pub struct NoDisplay {
    pub why: String,
}

impl fmt::Display for NoDisplay {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}; {HOW}", self.why)
    }
}

impl std::error::Error for NoDisplay {}

/// What the window needs, for the message.
#[cfg(target_os = "linux")]
pub const HOW: &str = "the viewer window needs an X11 display (DISPLAY; XWayland under \
                       Wayland) and the libraries libX11, libxkbcommon, libXi and libGL (Debian: \
                       apt install libx11-6 libxkbcommon0 libxi6 libgl1)";
#[cfg(not(target_os = "linux"))]
pub const HOW: &str = "the viewer window needs a display";

/// Checks that the window can open.
pub fn check() -> Result<(), NoDisplay> {
    let set = |v: &str| std::env::var_os(v).is_some_and(|s| !s.is_empty());
    #[cfg(target_os = "linux")]
    {
        if !set("DISPLAY") {
            let why = if set("WAYLAND_DISPLAY") {
                "WAYLAND_DISPLAY is set but DISPLAY is not, and the window opens through X11"
            } else {
                "there is no display (DISPLAY is not set)"
            };
            return Err(NoDisplay { why: why.into() });
        }
        x11::probe().map_err(|why| NoDisplay { why })
    }
    #[cfg(not(target_os = "linux"))]
    {
        if set("DISPLAY") || set("WAYLAND_DISPLAY") || cfg!(any(target_os = "macos", windows)) {
            Ok(())
        } else {
            Err(NoDisplay {
                why: "there is no display (neither DISPLAY nor WAYLAND_DISPLAY is set)".into(),
            })
        }
    }
}

#[cfg(target_os = "linux")]
mod x11 {
    use std::ffi::{CStr, c_char, c_int, c_void};

    /// The libraries miniquad loads, each by the names it tries.
    const LIBRARIES: [(&str, &[&CStr]); 3] = [
        ("libX11", &[c"libX11.so.6", c"libX11.so"]),
        ("libxkbcommon", &[c"libxkbcommon.so.0", c"libxkbcommon.so"]),
        ("libXi", &[c"libXi.so.6", c"libXi.so"]),
    ];
    /// OpenGL through GLX, or EGL.
    const GL: &[&CStr] = &[c"libGL.so.1", c"libGL.so", c"libEGL.so.1", c"libEGL.so"];

    /// A library loaded with `dlopen`, never unloaded (miniquad loads the same ones).
    struct Library(*mut c_void);

    impl Library {
        fn open(names: &[&CStr]) -> Option<Library> {
            names.iter().find_map(|name| {
                // SAFETY: dlopen takes a NUL-terminated name; the result is checked.
                let handle = unsafe { libc::dlopen(name.as_ptr(), libc::RTLD_LAZY) };
                (!handle.is_null()).then_some(Library(handle))
            })
        }

        fn symbol(&self, name: &CStr) -> Option<*mut c_void> {
            // SAFETY: a handle from dlopen and a NUL-terminated name.
            let symbol = unsafe { libc::dlsym(self.0, name.as_ptr()) };
            (!symbol.is_null()).then_some(symbol)
        }
    }

    type OpenDisplay = unsafe extern "C" fn(*const c_char) -> *mut c_void;
    type InitThreads = unsafe extern "C" fn() -> c_int;

    /// Loads what miniquad loads and opens the display `DISPLAY` names.
    pub fn probe() -> Result<(), String> {
        let mut x11 = None;
        for (what, names) in LIBRARIES {
            let Some(library) = Library::open(names) else {
                return Err(format!(
                    "cannot load {what} ({})",
                    names[0].to_string_lossy()
                ));
            };
            if what == "libX11" {
                x11 = Some(library);
            }
        }
        if Library::open(GL).is_none() {
            return Err("cannot load libGL or libEGL".into());
        }
        let x11 = x11.ok_or("cannot load libX11")?;
        let (Some(init), Some(open)) = (x11.symbol(c"XInitThreads"), x11.symbol(c"XOpenDisplay"))
        else {
            return Err("libX11 lacks XOpenDisplay".into());
        };
        // The connection stays open while oprc runs: closing it could leave an X server
        // without clients (Xvfb), which then resets and refuses miniquad's connection while
        // it does. One connection is opened per process, however often this is asked.
        static OPENED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
        // SAFETY: the symbols are libX11's functions of these C signatures. XInitThreads
        // comes first, as Xlib asks of a threaded program (miniquad calls it again, which is
        // harmless).
        let opened = *OPENED.get_or_init(|| unsafe {
            let init: InitThreads = std::mem::transmute(init);
            let open: OpenDisplay = std::mem::transmute(open);
            init();
            !open(std::ptr::null()).is_null()
        });
        if !opened {
            let name = std::env::var("DISPLAY").unwrap_or_default();
            return Err(format!(
                "cannot open the X display {name:?} (no X server answers there)"
            ));
        }
        Ok(())
    }
}
