#pragma once
// Tolerance checks that remember what they measured, for the tolerance audit
// (scripts/tolerance-audit.sh, docs/tolerances.md). Each macro is the GoogleTest check of the same
// name, message streaming included; when PRTLIGHT_TOLERANCE_LOG names a file, every site also
// records its tightest call (the smallest limit / measured) and appends one line per site when the
// test binary exits:
//   file:line <tab> measured <tab> limit <tab> calls <tab> a-priori reason (or empty)
// where measured and limit are those of the tightest call (measured 0 on every call: exact).
// The audit's rule: a limit is within 3x of the worst measured value, or it is an a-priori bound
// and says so through the _BOUND variants, whose reason names the derivation.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <string>
#include <utility>

#include <gtest/gtest.h>

namespace prtlight::test {

class ToleranceLog {
public:
  static ToleranceLog& instance() {
    static ToleranceLog log;
    return log;
  }
  void record(const char* file, int line, double measured, double limit, const char* reason) {
    if (!enabled_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    Site& s = sites_[{file, line}];
    const double headroom = measured > 0 ? limit / measured : HUGE_VAL;
    if (s.calls == 0 || !(headroom >= s.headroom)) // NaN is kept: the audit shows it
      s.headroom = headroom, s.measured = measured, s.limit = limit;
    s.reason = reason ? reason : "";
    ++s.calls;
  }
  ~ToleranceLog() {
    if (!enabled_ || sites_.empty()) return;
    std::FILE* f = std::fopen(path_.c_str(), "a");
    if (!f) return;
    for (const auto& [key, s] : sites_)
      std::fprintf(f, "%s:%d\t%.6g\t%.6g\t%ld\t%s\n", key.first.c_str(), key.second, s.measured,
                   s.limit, s.calls, s.reason.c_str());
    std::fclose(f);
  }

private:
  ToleranceLog() {
    if (const char* p = std::getenv("PRTLIGHT_TOLERANCE_LOG"); p && *p) path_ = p, enabled_ = true;
  }
  struct Site {
    double headroom = 0, measured = 0, limit = 0;
    long calls = 0;
    std::string reason;
  };
  bool enabled_ = false;
  std::string path_;
  std::mutex mutex_;
  std::map<std::pair<std::string, int>, Site> sites_;
};

// Holds the evaluated operands, so that each is evaluated once, and lets the macros below open a
// one-pass for loop whose body is the GoogleTest check (so `<< message` still attaches to it).
struct ToleranceSite {
  double lhsValue, rhsValue, limitValue;
  mutable bool pending = true;
  ToleranceSite(const char* file, int line, double lhs, double rhs, double limit, bool near,
                const char* reason = nullptr)
      : lhsValue(lhs), rhsValue(rhs), limitValue(limit) {
    ToleranceLog::instance().record(file, line, near ? std::abs(lhs - rhs) : lhs, limit, reason);
  }
  bool once() const { return std::exchange(pending, false); }
};

// The derivations behind the a-priori tolerances that more than one site uses.
namespace bounds {
// Sums of n terms in double are off by at most n u sum|terms| (Higham 2002, eq. 4.4; u = 1.1e-16):
// about 1e-12 for the thousands of operations of a basis, rotation or quadrature on values up to
// 10. Limits of 1e-15 to 1e-9 sit between that and a thousand times it, room for the FMA and
// AVX-512 paths other machines take; any real error (a constant, a sign, a term) is far above.
inline constexpr const char* kDoubleRounding = "double rounding: n u sum abs(terms), n <= 1e4";
// The same in float (u = 6e-8): up to ~1e3 operations on values up to ~1 are off by <= 6e-5.
inline constexpr const char* kFloatRounding = "float rounding: n u sum abs(terms), n <= 1e3";
} // namespace bounds

} // namespace prtlight::test

#define PRTLIGHT_TOLERANCE_SITE_(a, b, limit, near, reason)                                       \
  for (const ::prtlight::test::ToleranceSite prtlight_site_{__FILE__, __LINE__, double(a),        \
                                                            double(b), double(limit), near,       \
                                                            reason};                              \
       prtlight_site_.once();)

// |a - b| <= tolerance, recorded as |a - b| against the tolerance.
#define PRTLIGHT_EXPECT_NEAR(a, b, tolerance)                                                     \
  PRTLIGHT_TOLERANCE_SITE_(a, b, tolerance, true, nullptr)                                         \
  GTEST_ASSERT_(::testing::internal::DoubleNearPredFormat(#a, #b, #tolerance, prtlight_site_.lhsValue,   \
                                                          prtlight_site_.rhsValue, prtlight_site_.limitValue), \
                GTEST_NONFATAL_FAILURE_)
#define PRTLIGHT_ASSERT_NEAR(a, b, tolerance)                                                     \
  PRTLIGHT_TOLERANCE_SITE_(a, b, tolerance, true, nullptr)                                         \
  GTEST_ASSERT_(::testing::internal::DoubleNearPredFormat(#a, #b, #tolerance, prtlight_site_.lhsValue,   \
                                                          prtlight_site_.rhsValue, prtlight_site_.limitValue), \
                GTEST_FATAL_FAILURE_)
// The same with an a-priori tolerance: `reason` names its derivation (for example "float
// rounding: 4 ulp of the largest term"), and the audit does not hold it to 3x of the measurement.
#define PRTLIGHT_EXPECT_NEAR_BOUND(a, b, tolerance, reason)                                       \
  PRTLIGHT_TOLERANCE_SITE_(a, b, tolerance, true, reason)                                          \
  GTEST_ASSERT_(::testing::internal::DoubleNearPredFormat(#a, #b, #tolerance, prtlight_site_.lhsValue,   \
                                                          prtlight_site_.rhsValue, prtlight_site_.limitValue), \
                GTEST_NONFATAL_FAILURE_)

#define PRTLIGHT_ASSERT_NEAR_BOUND(a, b, tolerance, reason)                                       \
  PRTLIGHT_TOLERANCE_SITE_(a, b, tolerance, true, reason)                                          \
  GTEST_ASSERT_(::testing::internal::DoubleNearPredFormat(#a, #b, #tolerance,                     \
                                                          prtlight_site_.lhsValue,                \
                                                          prtlight_site_.rhsValue,                \
                                                          prtlight_site_.limitValue),             \
                GTEST_FATAL_FAILURE_)

// measured < limit (LT) or <= limit (LE), recorded as measured against the limit.
#define PRTLIGHT_EXPECT_LT(measured, limit)                                                       \
  PRTLIGHT_TOLERANCE_SITE_(measured, 0, limit, false, nullptr)                                     \
  GTEST_ASSERT_(::testing::internal::CmpHelperLT(#measured, #limit, prtlight_site_.lhsValue,             \
                                                 prtlight_site_.limitValue),                            \
                GTEST_NONFATAL_FAILURE_)
#define PRTLIGHT_EXPECT_LE(measured, limit)                                                       \
  PRTLIGHT_TOLERANCE_SITE_(measured, 0, limit, false, nullptr)                                     \
  GTEST_ASSERT_(::testing::internal::CmpHelperLE(#measured, #limit, prtlight_site_.lhsValue,             \
                                                 prtlight_site_.limitValue),                            \
                GTEST_NONFATAL_FAILURE_)
#define PRTLIGHT_EXPECT_LT_BOUND(measured, limit, reason)                                         \
  PRTLIGHT_TOLERANCE_SITE_(measured, 0, limit, false, reason)                                      \
  GTEST_ASSERT_(::testing::internal::CmpHelperLT(#measured, #limit, prtlight_site_.lhsValue,             \
                                                 prtlight_site_.limitValue),                            \
                GTEST_NONFATAL_FAILURE_)
#define PRTLIGHT_EXPECT_LE_BOUND(measured, limit, reason)                                         \
  PRTLIGHT_TOLERANCE_SITE_(measured, 0, limit, false, reason)                                      \
  GTEST_ASSERT_(::testing::internal::CmpHelperLE(#measured, #limit, prtlight_site_.lhsValue,      \
                                                 prtlight_site_.limitValue),                       \
                GTEST_NONFATAL_FAILURE_)
