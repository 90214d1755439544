//! Runtime dispatch of the per-pixel loops to AVX-512 or AVX2 when the CPU has them. The
//! workspace builds for baseline x86-64 (SSE2); the loops are `#[inline(always)]` so that a
//! wrapper compiled with `#[target_feature(enable = ...)]` gets 16- or 8-lane versions of
//! them. Rust never contracts a multiply and an add into a fused multiply-add (even where the
//! features imply FMA), and every vector lane rounds as the scalar operation does, so all
//! paths give bit-identical images.

/// Calls `$generic(args)` through `$avx512(args)` when the CPU has AVX-512 (F, BW, DQ, VL),
/// else through `$avx2(args)` when it has AVX2. `$avx512` and `$avx2` must be `unsafe fn`s
/// with `#[target_feature(enable = "avx512f,avx512bw,avx512dq,avx512vl")]` and
/// `#[target_feature(enable = "avx2")]` that only call `$generic`.
macro_rules! dispatch {
    ($avx512:path, $avx2:path, $generic:path, $($arg:expr),* $(,)?) => {{
        #[cfg(target_arch = "x86_64")]
        {
            if $crate::dispatch::has_avx512() {
                // SAFETY: the CPU supports these AVX-512 subsets, checked just above.
                unsafe { $avx512($($arg),*) }
            } else if std::is_x86_feature_detected!("avx2") {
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

/// Whether the CPU has the AVX-512 subsets of the widest path.
#[cfg(target_arch = "x86_64")]
pub(crate) fn has_avx512() -> bool {
    std::is_x86_feature_detected!("avx512f")
        && std::is_x86_feature_detected!("avx512bw")
        && std::is_x86_feature_detected!("avx512dq")
        && std::is_x86_feature_detected!("avx512vl")
}
