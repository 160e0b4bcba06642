//! The `raildyn` command line as scripts use it: one test binary (one link instead of six) with a
//! module per family of commands. The option names, JSON keys and exit codes they check are a
//! contract; bad input must name the offending option and value.

mod calibrate;
mod common;
mod contact;
mod criteria;
mod criteria_stability;
mod doe;
mod finite;
mod hunting;
mod mechatronic;
mod plots;
mod rsm;
mod scale;
mod simulate;
mod spectrum;
mod stability;
mod study;
mod track;
