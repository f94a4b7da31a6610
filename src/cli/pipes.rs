//! A closed stdout ends the process the Unix way.
//!
//! Rust starts a program with SIGPIPE ignored, so a write to a pipe whose
//! reader has gone (`texl disasm FILE | head`) is an EPIPE error, and
//! `println!` panics on it with a backtrace. Restoring the default
//! disposition makes that write end the process at once and silently,
//! with status 141 in a shell (128 + SIGPIPE), as `cat` and `grep` do.
//! Sockets are unaffected: the standard library sends with
//! `MSG_NOSIGNAL`, so the preview server still sees a vanished browser as
//! a write error it handles. Nothing is half-written by this: outputs are
//! temporaries renamed into place (`texl::files`), and the subcommands
//! that print to stdout hold none while they print.

/// Restores the default SIGPIPE disposition (see the module doc). Called
/// once, first thing in `main`.
pub fn end_quietly_when_stdout_closes() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to SIG_DFL installs no
    // handler and runs before any other thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
