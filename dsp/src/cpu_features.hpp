#pragma once
/// \file
/// \brief Private to the dsp library: whether the CPU runs the AVX2 variants of a few hot
/// loops. Those variants are the same loops compiled with `[[gnu::target("avx2")]]` (no FMA,
/// so every rounding is the default build's); they are used only where the result cannot
/// depend on the vector width.

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define USBL_DSP_AVX2_VARIANTS 1
#endif

namespace usbl::dsp::detail {

/// \brief True when the CPU has AVX2 (checked once).
inline bool cpu_has_avx2() {
#ifdef USBL_DSP_AVX2_VARIANTS
  static const bool has = __builtin_cpu_supports("avx2") != 0;
  return has;
#else
  return false;
#endif
}

}  // namespace usbl::dsp::detail
