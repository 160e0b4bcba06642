//! The subcommands of the `raildyn` binary, one module each: parse options, call a crate, format.

pub(crate) mod scale;
