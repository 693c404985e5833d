#pragma once
// Fork-join loops over an index range: oneTBB's parallel_for, except in the ThreadSanitizer build.
// Debian's libtbb is not instrumented, so TSan cannot see its task hand-offs and reports every
// task as a race; there the same loops run on plain std::threads (indices interleaved over the
// threads), whose start and join TSan understands. Exceptions reach the caller in both builds, and
// a failure to start threads is either run on the calling thread (std::threads) or one exception
// (oneTBB's), never a terminate.
#include <algorithm>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

#if !defined(__SANITIZE_THREAD__)
#include <tbb/parallel_for.h>
#endif

namespace prtlight::detail {

template <class Index, class Body> void parallelFor(Index begin, Index end, const Body& body) {
#if defined(__SANITIZE_THREAD__)
  if (end <= begin) return;
  const Index n = end - begin;
  const unsigned threads =
      unsigned(std::min<Index>(n, Index(std::max(2u, std::thread::hardware_concurrency()))));
  std::exception_ptr failure;
  std::mutex failureMutex;
  auto run = [&](unsigned t) {
    try {
      for (Index i = begin + Index(t); i < end; i += Index(threads)) body(i);
    } catch (...) {
      std::lock_guard<std::mutex> lock(failureMutex);
      if (!failure) failure = std::current_exception();
    }
  };
  // A thread that cannot be started (low memory, a thread limit) leaves its share to this one.
  std::vector<std::thread> pool;
  std::vector<unsigned> inline_shares{0};
  for (unsigned t = 1; t < threads; ++t) {
    try {
      pool.emplace_back(run, t);
    } catch (const std::system_error&) {
      inline_shares.push_back(t);
    }
  }
  for (unsigned t : inline_shares) run(t);
  for (auto& thread : pool) thread.join();
  if (failure) std::rethrow_exception(failure);
#else
  tbb::parallel_for(begin, end, body);
#endif
}

} // namespace prtlight::detail
