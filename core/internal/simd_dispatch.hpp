#pragma once
// Runtime CPU dispatch through GCC's target_clones (one ifunc per function). ThreadSanitizer
// instruments the ifunc resolvers, which the dynamic loader runs before TSan's runtime is up, and
// they crash; the TSan build (scripts/test-tsan.sh) therefore compiles the portable clone only.
#if defined(__SANITIZE_THREAD__)
#define PRTLIGHT_TARGET_CLONES(...)
#else
#define PRTLIGHT_TARGET_CLONES(...) __attribute__((target_clones(__VA_ARGS__)))
#endif
