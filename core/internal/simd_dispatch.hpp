#pragma once
// Runtime CPU dispatch through GCC's target_clones (one ifunc per function). ThreadSanitizer
// instruments the ifunc resolvers, which the dynamic loader runs before TSan's runtime is up, and
// they crash; the TSan build (scripts/test-tsan.sh) therefore compiles the portable clone only.
//
// A build for a chosen instruction set (-march=native, -march=x86-64-v3 and above: __AVX2__ is
// defined) compiles the portable code for it and makes no clones. Cloning there would add an
// "arch=x86-64-v3" clone below the build's own level, into which GCC cannot inline the helpers
// compiled for the higher one: the hot loops became calls and ran 2-5x slower (issue 16).
#if defined(__SANITIZE_THREAD__) || defined(__AVX2__)
#define PRTLIGHT_TARGET_CLONES(...)
#else
#define PRTLIGHT_TARGET_CLONES(...) __attribute__((target_clones(__VA_ARGS__)))
#endif

namespace prtlight::detail {
// The explicit AVX-512 kernels (pragma target regions, 16-float vectors) are called only when
// this is true. A static initialiser: before it has run (other static constructors) it reads
// false and the portable paths run.
extern const bool kHasAvx512;
} // namespace prtlight::detail

// Brackets the AVX-512 kernels: the features are added to the build's own (not "arch=x86-64-v4",
// which would lower a -march=native build and stop its intrinsics from inlining there). GCC takes
// a target pragma; clang (the fuzz build) the same target as an attribute on every function,
// lambdas included.
// _Pragma takes one string literal, which the formatter would split:
// clang-format off
#if defined(__clang__)
#define PRTLIGHT_AVX512_BEGIN _Pragma("clang attribute push(__attribute__((target(\"avx512f,avx512vl,avx512dq,avx512bw,avx2,fma,bmi,bmi2,f16c\"))), apply_to = function)")
#define PRTLIGHT_AVX512_END _Pragma("clang attribute pop")
#else
#define PRTLIGHT_AVX512_BEGIN _Pragma("GCC push_options") _Pragma("GCC target(\"avx512f,avx512vl,avx512dq,avx512bw,avx2,fma,bmi,bmi2,f16c\")")
#define PRTLIGHT_AVX512_END _Pragma("GCC pop_options")
#endif
// clang-format on
