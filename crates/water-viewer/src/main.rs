//! `water-viewer`: the window, or the headless `render` command.

use water_viewer::{cli, render_cmd, window};

/// Mesa's Vulkan WSI prints an error line when `XDG_RUNTIME_DIR` is unset;
/// give it a private directory so headless runs print only our own lines.
fn ensure_runtime_dir() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
        return;
    }
    let user = std::env::var("USER").unwrap_or_else(|_| "user".into());
    let dir = std::env::temp_dir().join(format!("water-viewer-runtime-{user}"));
    if std::fs::create_dir_all(&dir).is_ok() {
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
        }
        // SAFETY: called first thing in main, before any other thread exists.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
    }
}

fn main() {
    ensure_runtime_dir();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("render") => match cli::parse_render(&args[1..]) {
            Ok(Some(r)) => render_cmd::run(&r),
            Ok(None) => {
                print!("{}", cli::RENDER_HELP);
                Ok(())
            }
            Err(e) => Err(e),
        },
        _ => match window::parse_window(&args) {
            Ok(Some(w)) => window::run(&w),
            Ok(None) => {
                print!("{}", window::WINDOW_HELP);
                Ok(())
            }
            Err(e) => Err(e),
        },
    };
    if let Err(e) = result {
        eprintln!("error: {}", e.message());
        std::process::exit(e.exit_code());
    }
    std::process::exit(water_viewer::EXIT_CODE.load(std::sync::atomic::Ordering::Relaxed));
}
