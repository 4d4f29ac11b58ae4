//! The batch loops compiled for the vector instructions the CPU has.
//!
//! A loop over lanes written once (branches as selects, as in [`crate::lanes`])
//! vectorises to the width of the instructions it is compiled for: two f64
//! with the SSE2 of the default x86-64 target, four with AVX2, eight with
//! AVX-512. [`widths!`] compiles one loop for each and [`Width`] picks, at run
//! time, the widest the CPU has (std's detection, which caches its answer:
//! a call costs a load and a branch). Without the `std` feature, and off
//! x86-64, the loop runs as the target compiles it.
//!
//! Every version performs the same IEEE operations on the same operands in
//! the same order — Rust never contracts a multiply and an add into a fused
//! one, and neither feature changes how a select or a square root rounds —
//! so all of them give the same bits. The batch tests check each width the
//! CPU has against the scalar path, which the default build compiles for
//! SSE2.

/// The instructions a batch loop runs compiled for.
// Only the baseline is made without std or off x86-64.
#[cfg_attr(not(all(feature = "std", target_arch = "x86_64")), allow(dead_code))]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Width {
    /// The target's own (SSE2 for the default x86-64).
    Baseline,
    /// AVX2: four f64 a register.
    Avx2,
    /// AVX-512F: eight f64 a register.
    Avx512,
}

/// Lanes from which a loop is worth its wide version: one AVX-512 register
/// of f64. Below it the wide version measured slower (`cargo bench -p
/// evade-core --bench core -- 'batch_.*/1$'`: ξ of one intruder 13.5–16 ns
/// on the baseline, 21–26 ns compiled for AVX-512), and a vector is not
/// filled anyway.
pub(crate) const WIDE_FROM: usize = 8;

impl Width {
    /// The width for a loop over `lanes` lanes: the widest this CPU has from
    /// [`WIDE_FROM`] lanes, the baseline below.
    #[inline]
    pub(crate) fn for_lanes(lanes: usize) -> Width {
        if lanes >= WIDE_FROM {
            Self::widest()
        } else {
            Width::Baseline
        }
    }

    /// The widest this CPU has.
    #[inline]
    pub(crate) fn widest() -> Width {
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return Width::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                return Width::Avx2;
            }
        }
        Width::Baseline
    }

    /// Every width this CPU can run, narrowest first.
    #[cfg(test)]
    pub(crate) fn available() -> std::vec::Vec<Width> {
        [Width::Baseline, Width::Avx2, Width::Avx512]
            .into_iter()
            .filter(|&w| w == Width::Baseline || w.is_supported())
            .collect()
    }

    /// True when the CPU has this width's instructions.
    #[cfg_attr(not(all(feature = "std", target_arch = "x86_64")), allow(dead_code))]
    #[inline]
    pub(crate) fn is_supported(self) -> bool {
        match self {
            Width::Baseline => true,
            #[cfg(all(feature = "std", target_arch = "x86_64"))]
            Width::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(all(feature = "std", target_arch = "x86_64"))]
            Width::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(all(feature = "std", target_arch = "x86_64")))]
            _ => false,
        }
    }
}

/// Defines `fn name(width: Width, args..) body`: the body (a loop over lanes,
/// made `#[inline(always)]`) compiled for each [`Width`], run in the one
/// asked for where the CPU has it (checked again here, so that no value of
/// `width` can run an instruction the CPU lacks) and on the baseline
/// otherwise.
macro_rules! widths {
    (
        $(#[$meta:meta])*
        fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $body:block
    ) => {
        $(#[$meta])*
        fn $name(width: $crate::wide::Width, $($arg: $ty),*) {
            #[inline(always)]
            fn baseline($($arg: $ty),*) $body
            #[cfg(all(feature = "std", target_arch = "x86_64"))]
            {
                #[target_feature(enable = "avx512f")]
                fn avx512($($arg: $ty),*) {
                    baseline($($arg),*)
                }
                #[target_feature(enable = "avx2")]
                fn avx2($($arg: $ty),*) {
                    baseline($($arg),*)
                }
                match width {
                    $crate::wide::Width::Avx512 if width.is_supported() => {
                        // SAFETY: the CPU has AVX-512F (checked by the guard),
                        // the one target feature `avx512` is compiled for.
                        #[allow(unsafe_code)]
                        return unsafe { avx512($($arg),*) };
                    }
                    $crate::wide::Width::Avx2 if width.is_supported() => {
                        // SAFETY: the CPU has AVX2 (checked by the guard).
                        #[allow(unsafe_code)]
                        return unsafe { avx2($($arg),*) };
                    }
                    _ => {}
                }
            }
            let _ = width;
            baseline($($arg),*)
        }
    };
}
pub(crate) use widths;
