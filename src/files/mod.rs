//! The files a user names: every input is read through one bounded reader,
//! every output is written through one atomic writer.
//!
//! - [`read_bounded`] / [`read_text_bounded`] read only regular files (a
//!   directory, device, FIFO or socket is refused before it is opened, and
//!   the file is opened non-blocking so a swapped-in FIFO cannot hang), and
//!   never more than the [`InputKind`]'s limit plus one byte.
//! - Every file read that way is remembered, so [`check_output_path`] can
//!   refuse an output that is one of the run's inputs (same device and
//!   inode, whatever path reached it).
//! - [`OutputFile`] and [`OutputDirectory`] write under an unpredictable
//!   name created with `O_EXCL` beside the target and rename it over the
//!   target when complete; [`remove_temporaries_on_interrupt`] deletes any
//!   still pending on SIGINT/SIGTERM.

mod input;
mod interrupt;
mod output;

pub use input::{
    InputKind, InputRecord, ReadError, ReadFailure, check_input, content_hash, inputs_read,
    read_bounded, read_text_bounded,
};
pub use interrupt::remove_temporaries_on_interrupt;
pub use output::{
    OutputDirectory, OutputError, OutputFailure, OutputFile, check_output_directory_path,
    check_output_path,
};
