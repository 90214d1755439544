//! Runtime dispatch of the per-pixel loops to AVX2 when the CPU has it. The workspace builds
//! for baseline x86-64 (SSE2); the loops are `#[inline(always)]` so that a wrapper compiled
//! with `#[target_feature(enable = "avx2")]` gets 8-lane versions of them. No fused
//! multiply-add is enabled, so both paths give bit-identical images.

/// Calls `$generic(args)` through `$avx2(args)` when AVX2 is available. `$avx2` must be an
/// `unsafe fn` with `#[target_feature(enable = "avx2")]` that only calls `$generic`.
macro_rules! dispatch {
    ($avx2:path, $generic:path, $($arg:expr),* $(,)?) => {{
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports AVX2, checked just above.
                unsafe { $avx2($($arg),*) }
            } else {
                $generic($($arg),*)
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            $generic($($arg),*)
        }
    }};
}

pub(crate) use dispatch;
