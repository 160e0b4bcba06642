//! The instruction set of raildyn's own vector kernels, chosen once per process at run time,
//! and the switch `RAILDYN_SIMD` that pins it.
//!
//! raildyn's kernels that use vectors — the track synthesis' four components, the simulator's
//! force-element and contact lanes and RK4's sums (`raildyn-simulation`), the eigenvalue QR of
//! one or eight matrices (`raildyn-vehicle`) — are written once and compiled twice: for AVX2
//! (pulp's `V3`: AVX, AVX2, FMA, BMI1/2, LZCNT) and for any x86-64 (or other) processor. Each
//! asks this crate which to run. The two give the same IEEE operations in the same order, never
//! a fused multiply–add, so the same bits; the tests hold each vector path to its scalar one.
//!
//! # The switch
//! | `RAILDYN_SIMD` | our kernels run | when the processor lacks it |
//! | --- | --- | --- |
//! | unset, empty or `native` | the widest level the processor has ([`Level::Avx2`] or [`Level::Scalar`]) | — |
//! | `avx2` | [`Level::Avx2`] | [`SimdError::Unavailable`] |
//! | `scalar` | [`Level::Scalar`] | — |
//!
//! Any other value is [`SimdError::UnknownLevel`]. The level is read once, at the first
//! dispatch; [`check`] reads it the same way and reports a bad value, so that a program (the
//! `raildyn` binary, `cargo xtask`) refuses it before any work. A library user who never calls
//! [`check`] gets the native level for a value that [`check`] would refuse (nothing else is
//! possible without a panic); [`selected`] says which level ran.
//!
//! # What the switch does not reach
//! The dependencies choose their own: faer's kernels (through pulp, AVX2 at most in this
//! workspace; its matrix products through `private-gemm-x86`, AVX-512 where the processor has
//! it) and glibc's libm (FMA variants of `exp`, `sin`, `pow`… where the processor has FMA). To
//! run *everything* at a level, run the process on an emulated processor of that level
//! (`qemu-x86_64 -cpu Nehalem` for scalar, `-cpu max` for AVX2 without AVX-512), as CI does
//! (`ci/simd-levels.sh`).
//!
//! # AVX-512
//! Not used by our kernels. pulp 0.22.3's AVX-512 level (`V4`, cargo feature `x86-v4`) returns
//! the wrong lane from `first_true_m64s` (the `leading_zeros` of its 8-bit mask: lane 7 − i for
//! lane i), which faer's full-pivoting LU uses to pick its pivot: on an AVX-512 processor the
//! feature made `raildyn curving` print NaN (issue 26). The feature is off in the workspace, so
//! neither faer nor we take that path (the root `Cargo.toml` gives the evidence).
//!
//! # Example
//! ```
//! use raildyn_simd::{Level, selected};
//!
//! // Whatever the processor, the level is one of the two and stays the same for the process.
//! let level = selected();
//! assert!(matches!(level, Level::Scalar | Level::Avx2));
//! assert_eq!(selected(), level);
//! ```

use std::sync::OnceLock;

/// The environment variable that pins the level of raildyn's own kernels.
pub const ENV: &str = "RAILDYN_SIMD";

/// The instruction sets raildyn's own kernels are compiled for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Level {
    /// Plain `f64` arithmetic, four lanes as four scalars: any processor.
    Scalar,
    /// 256-bit vectors (x86-64-v3: AVX, AVX2, FMA, BMI1, BMI2, LZCNT).
    Avx2,
}

impl Level {
    /// The level's name as `RAILDYN_SIMD` spells it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Scalar => "scalar",
            Self::Avx2 => "avx2",
        }
    }
}

impl std::fmt::Display for Level {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A bad `RAILDYN_SIMD`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum SimdError {
    /// A value that names no level.
    #[error("RAILDYN_SIMD must be scalar, avx2 or native, got '{0}'")]
    UnknownLevel(String),
    /// A level this processor cannot run.
    #[error("RAILDYN_SIMD={0}: this processor does not have it (it has {1})")]
    Unavailable(Level, Level),
}

/// The widest level this processor runs.
#[must_use]
pub fn native() -> Level {
    #[cfg(target_arch = "x86_64")]
    if pulp::x86::V3::try_new().is_some() {
        return Level::Avx2;
    }
    Level::Scalar
}

/// The level that a value of `RAILDYN_SIMD` asks for (`None`: unset), on a processor whose
/// widest level is `native`.
///
/// # Errors
/// [`SimdError::UnknownLevel`] for a value that names no level, [`SimdError::Unavailable`] for a
/// level wider than `native`.
pub fn parse(value: Option<&str>, native: Level) -> Result<Level, SimdError> {
    match value.map(str::trim) {
        None | Some("" | "native") => Ok(native),
        Some("scalar") => Ok(Level::Scalar),
        Some("avx2") if native == Level::Avx2 => Ok(Level::Avx2),
        Some("avx2") => Err(SimdError::Unavailable(Level::Avx2, native)),
        Some(other) => Err(SimdError::UnknownLevel(other.to_owned())),
    }
}

/// The level that `RAILDYN_SIMD` asks for on this processor.
///
/// # Errors
/// As [`parse`]; also [`SimdError::UnknownLevel`] for a value that is not Unicode.
pub fn check() -> Result<Level, SimdError> {
    match std::env::var(ENV) {
        Ok(v) => parse(Some(&v), native()),
        Err(std::env::VarError::NotPresent) => parse(None, native()),
        Err(std::env::VarError::NotUnicode(v)) => {
            Err(SimdError::UnknownLevel(v.to_string_lossy().into_owned()))
        }
    }
}

/// The level raildyn's kernels run at in this process: [`check`]'s, read once (the native level
/// where [`check`] fails; see the crate docs).
#[must_use]
pub fn selected() -> Level {
    static LEVEL: OnceLock<Level> = OnceLock::new();
    *LEVEL.get_or_init(|| check().unwrap_or_else(|_| native()))
}

/// pulp's AVX2 token where the selected level is [`Level::Avx2`], `None` at [`Level::Scalar`]:
/// the dispatch of every kernel with an AVX2 path (`if let Some(v3) = raildyn_simd::v3()`).
#[cfg(target_arch = "x86_64")]
#[must_use]
pub fn v3() -> Option<pulp::x86::V3> {
    match selected() {
        Level::Avx2 => pulp::x86::V3::try_new(),
        Level::Scalar => None,
    }
}

/// Runs `op` compiled for the selected level: pulp's `V3` at [`Level::Avx2`], pulp's `Scalar`
/// otherwise (the generic kernels of `raildyn-vehicle`, whose arithmetic the compiler
/// vectorises for the target it is given).
pub fn dispatch<Op: pulp::WithSimd>(op: Op) -> Op::Output {
    #[cfg(target_arch = "x86_64")]
    if let Some(v3) = v3() {
        return pulp::Simd::vectorize(v3, op);
    }
    pulp::Simd::vectorize(pulp::Scalar::new(), op)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_switch_names_the_levels() {
        for native in [Level::Scalar, Level::Avx2] {
            assert_eq!(parse(None, native), Ok(native));
            assert_eq!(parse(Some(""), native), Ok(native));
            assert_eq!(parse(Some("native"), native), Ok(native));
            assert_eq!(parse(Some(" scalar "), native), Ok(Level::Scalar));
        }
        assert_eq!(parse(Some("avx2"), Level::Avx2), Ok(Level::Avx2));
    }

    #[test]
    fn a_level_the_processor_lacks_or_an_unknown_name_is_refused() {
        assert_eq!(
            parse(Some("avx2"), Level::Scalar),
            Err(SimdError::Unavailable(Level::Avx2, Level::Scalar))
        );
        let e = parse(Some("avx512"), Level::Avx2).unwrap_err();
        assert_eq!(e, SimdError::UnknownLevel("avx512".into()));
        assert_eq!(
            e.to_string(),
            "RAILDYN_SIMD must be scalar, avx2 or native, got 'avx512'"
        );
    }

    #[test]
    fn the_selected_level_is_what_the_environment_asks_for() {
        // The test binary runs with whatever RAILDYN_SIMD its runner set (CI runs it at each
        // level): the level selected is the one `check` reads, and never wider than native.
        let expected = check().unwrap_or_else(|_| native());
        assert_eq!(selected(), expected);
        assert!(selected() == Level::Scalar || native() == Level::Avx2);
        #[cfg(target_arch = "x86_64")]
        assert_eq!(v3().is_some(), selected() == Level::Avx2);
    }

    struct Width;
    impl pulp::WithSimd for Width {
        type Output = usize;
        fn with_simd<S: pulp::Simd>(self, _simd: S) -> usize {
            core::mem::size_of::<S::f64s>()
        }
    }

    #[test]
    fn dispatch_runs_the_selected_level() {
        let bytes = dispatch(Width);
        match selected() {
            Level::Avx2 => assert_eq!(bytes, 32),
            Level::Scalar => assert_eq!(bytes, 8),
        }
    }
}
