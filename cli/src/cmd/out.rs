//! The command's standard output, collected and written at the end, so that a write error (a
//! full device) is reported as such instead of panicking mid-output.

use std::fmt::Write as _;
use std::io::Write as _;

/// Collected standard output.
#[derive(Debug, Default)]
pub struct Out {
    buf: String,
}

impl Out {
    /// An empty output.
    pub fn new() -> Self {
        Self::default()
    }

    /// Append formatted text (formatting into a `String` cannot fail).
    pub fn write_fmt(&mut self, args: std::fmt::Arguments<'_>) {
        let _ = self.buf.write_fmt(args);
    }

    /// Append a string.
    pub fn push(&mut self, s: &str) {
        self.buf.push_str(s);
    }

    /// Write everything to standard output.
    pub fn flush(self) -> std::io::Result<()> {
        let mut o = std::io::stdout().lock();
        o.write_all(self.buf.as_bytes())?;
        o.flush()
    }
}

/// `outln!(out, "...", args)`: append a line to an [`Out`].
#[macro_export]
macro_rules! outln {
    ($out:expr) => {
        $out.push("\n")
    };
    ($out:expr, $($t:tt)*) => {{
        $out.write_fmt(format_args!($($t)*));
        $out.push("\n");
    }};
}
