//! The subcommands of the `raildyn` binary, one module each: parse options, call a crate, format.

pub(crate) mod bifurcation;
pub(crate) mod calibrate;
pub(crate) mod conicity;
pub(crate) mod criteria;
pub(crate) mod criteria_plot;
pub(crate) mod curving;
pub(crate) mod doe;
pub(crate) mod filter;
pub(crate) mod hertz;
pub(crate) mod hunting;
pub(crate) mod kalker;
pub(crate) mod nadal;
pub(crate) mod rsm;
pub(crate) mod scale;
pub(crate) mod simulate;
pub(crate) mod simulate_steady;
pub(crate) mod spectrum;
pub(crate) mod stability;
pub(crate) mod study;
pub(crate) mod study_report;
pub(crate) mod track;
