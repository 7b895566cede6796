//! Everything the commands print on stdout goes through here.
//!
//! `println!` panics when stdout is closed (`softleg run | head -1`); these write through a
//! handle that returns the error instead. A closed stdout becomes [`Closed`], which `main`
//! turns into a quiet exit with status 0: the reader has what it wanted.

use std::io::Write;

/// Stdout was closed by its reader (a broken pipe): stop quietly.
#[derive(Debug)]
pub struct Closed;

impl std::fmt::Display for Closed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("stdout was closed")
    }
}

impl std::error::Error for Closed {}

/// Writes formatted text to stdout; a broken pipe becomes [`Closed`].
pub fn write_fmt(args: std::fmt::Arguments<'_>) -> anyhow::Result<()> {
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_fmt(args)
        .and_then(|()| stdout.flush())
        .map_err(|e| {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                anyhow::Error::new(Closed)
            } else {
                anyhow::Error::new(e).context("cannot write to stdout")
            }
        })
}

/// A malformed command line found after clap parsed it (a flag's value that only the command
/// can judge, a flag a mode needs): `main` exits 2 for it, as for clap's own refusals.
#[derive(Debug)]
pub struct Usage(pub String);

impl std::fmt::Display for Usage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Usage {}

/// Returns early with a [`Usage`] error: `usage!("--folds must be ...")`.
macro_rules! usage {
    ($($arg:tt)*) => {
        return Err(anyhow::Error::new($crate::out::Usage(format!($($arg)*))))
    };
}

/// Whether an error is a malformed command line.
pub fn is_usage(err: &anyhow::Error) -> bool {
    err.chain().any(|e| e.is::<Usage>())
}

/// Whether an error is (or was caused by) a closed stdout.
pub fn is_closed(err: &anyhow::Error) -> bool {
    err.chain().any(|e| e.is::<Closed>())
}

/// Like `print!`, but returns the error: `out!("...")?`.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::out::write_fmt(format_args!($($arg)*))
    };
}

/// Like `println!`, but returns the error: `outln!("...")?`.
macro_rules! outln {
    () => {
        $crate::out::write_fmt(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::out::write_fmt(format_args!("{}\n", format_args!($($arg)*)))
    };
}
