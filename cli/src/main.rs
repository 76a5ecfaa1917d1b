//! The `railcurve` command-line tool. See `README.md` for a tour; `railcurve --help` lists the
//! commands. Exit codes: 0 success, 1 a solver did not converge (reported in the output), 2 bad
//! input (the message names the field or token and the fix), 3 the output could not be written.

use clap::{CommandFactory, FromArgMatches};

mod cmd;

/// Stack of the thread the command runs on: model files are compiled recursively (to the
/// limits `railcurve_codegen::parse::MAX_NESTING` and `lower::MAX_LET_CHAIN`, which need more
/// than the main thread's 8 MiB in a debug build). Reserved, not committed, memory.
const STACK_BYTES: usize = 256 << 20;

fn main() {
    // Behave like other command-line tools when the reader of our output goes away
    // (`railcurve eigen ... | head`): end quietly instead of reporting a broken pipe.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of SIGPIPE at start-up, before any thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let code = match std::thread::Builder::new()
        .name("railcurve".into())
        .stack_size(STACK_BYTES)
        .spawn(run)
    {
        Ok(handle) => handle.join().unwrap_or(101),
        Err(e) => {
            eprintln!("error: cannot start the command thread: {e}");
            101
        }
    };
    std::process::exit(code);
}

fn run() -> i32 {
    let args = match cmd::Cli::from_arg_matches(&command().get_matches()) {
        Ok(args) => args,
        Err(e) => e.exit(),
    };
    let mut out = cmd::Out::new();
    let code = match cmd::run(args, &mut out) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            e.exit_code()
        }
    };
    match out.flush() {
        Ok(()) => code,
        Err(e) => {
            eprintln!("error: cannot write the output: {e}");
            3
        }
    }
}

/// The command line, with every option's value allowed to be a negative number. `--v-max-mps -3`
/// then reaches the option's own validation, which names the field and the valid range, instead
/// of clap reading `-3` as an unknown flag and suggesting `-- -3`.
fn command() -> clap::Command {
    fn allow_negative(cmd: clap::Command) -> clap::Command {
        cmd.mut_args(|arg| {
            if arg.get_action().takes_values() {
                arg.allow_negative_numbers(true)
            } else {
                arg
            }
        })
        .mut_subcommands(allow_negative)
    }
    allow_negative(cmd::Cli::command())
}
