//! The `railcurve` command-line tool. See `README.md` for a tour; `railcurve --help` lists the
//! commands. Exit codes: 0 success, 1 a solver did not converge (reported in the output), 2 bad
//! input (the message names the field or token and the fix), 3 the output could not be written.

use clap::Parser;

mod cmd;

fn main() {
    // Behave like other command-line tools when the reader of our output goes away
    // (`railcurve eigen ... | head`): end quietly instead of reporting a broken pipe.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of SIGPIPE at start-up, before any thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let args = cmd::Cli::parse();
    let mut out = cmd::Out::new();
    let code = match cmd::run(args, &mut out) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    };
    let code = match out.flush() {
        Ok(()) => code,
        Err(e) => {
            eprintln!("error: cannot write the output: {e}");
            3
        }
    };
    std::process::exit(code);
}
