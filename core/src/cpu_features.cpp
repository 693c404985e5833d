#include "core/internal/simd_dispatch.hpp"

namespace prtlight::detail {

namespace {

bool detectAvx512() {
  __builtin_cpu_init(); // may run before the constructors that would otherwise do it
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
         __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw");
}

} // namespace

const bool kHasAvx512 = detectAvx512();

} // namespace prtlight::detail
