#pragma once
/// \file
/// Function multi-versioning for the hot loops of the forced scan (synthesis, tree solves).
///
/// A function marked TORSIM_CLONES is compiled twice, for x86-64-v3 (AVX2, FMA) and for the
/// baseline x86-64, and the dynamic loader picks one per machine (GCC/Clang target_clones,
/// an ifunc). The loops inside are written so that the compiler vectorizes them without
/// reassociation (element-wise over independent lanes, sums in a fixed order), and the engine
/// is compiled with -ffp-contract=off (engine/CMakeLists.txt): no fused multiply-adds, so both
/// versions, and a vectorized loop body and its scalar remainder, round identically — every
/// x86-64 machine gives the same bits, whatever the alignment of the buffers. Off x86-64 it
/// is empty.

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define TORSIM_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define TORSIM_CLONES
#endif

namespace torsim::engine {

/// Four doubles in one SIMD value (GCC/Clang vector extension: one AVX register in the
/// x86-64-v3 clone, two SSE2 registers in the baseline one); unaligned, may alias double.
/// Vector × scalar broadcasts the scalar. Loads and stores are spelt out with the macros
/// below rather than helper functions: a function returning such a value, compiled for the
/// baseline, would have a different ABI from the AVX clone (-Wpsabi).
/// (typedef, not `using`: Clang applies the reduced alignment only to the typedef form and
/// would otherwise require 32-byte aligned addresses, which UBSan reports.)
// NOLINTNEXTLINE(modernize-use-using)
typedef double Lanes4 __attribute__((vector_size(32), aligned(8), may_alias));

}  // namespace torsim::engine

#define TORSIM_LANES(p) (*reinterpret_cast<const ::torsim::engine::Lanes4*>(p))
#define TORSIM_LANES_OUT(p) (*reinterpret_cast<::torsim::engine::Lanes4*>(p))
