//! `water-viewer`: the headless `render` command (and, later, the window).

mod cli;
mod render_cmd;
mod setup;

const HELP: &str = "\
water-viewer: planar water renderer

USAGE:
    water-viewer render [OPTIONS]    draw a frame offscreen to a PNG (see `render --help`)
";

fn main() {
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
        Some("-h" | "--help") | None => {
            print!("{HELP}");
            Ok(())
        }
        Some(other) => Err(cli::CliError::Input(format!("unknown command `{other}` (see --help)"))),
    };
    if let Err(e) = result {
        eprintln!("error: {}", e.message());
        std::process::exit(e.exit_code());
    }
}
