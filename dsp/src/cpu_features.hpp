#pragma once
/// \file
/// \brief Private to the dsp library: whether the CPU runs the AVX2 variants of a few hot
/// loops. Those variants are the same loops compiled with `[[gnu::target("avx2")]]` (no FMA,
/// so every rounding is the default build's); they are used only where the result cannot
/// depend on the vector width. `USBL_DSP_NO_AVX2=1` in the environment selects the plain
/// loops (read once per process), so that tests can run both variants on an AVX2 machine.

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define USBL_DSP_AVX2_VARIANTS 1
#endif

#include <cstdlib>
#include <cstring>

namespace usbl::dsp::detail {

/// \brief True when the CPU has AVX2 and `USBL_DSP_NO_AVX2` does not ask for the plain loops
/// (checked once).
inline bool cpu_has_avx2() {
#ifdef USBL_DSP_AVX2_VARIANTS
  static const bool has = [] {
    const char* off = std::getenv("USBL_DSP_NO_AVX2");  // NOLINT(concurrency-mt-unsafe): read once
    if (off != nullptr && std::strcmp(off, "0") != 0 && off[0] != '\0') return false;
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return has;
#else
  return false;
#endif
}

}  // namespace usbl::dsp::detail
