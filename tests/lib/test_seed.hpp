// The one seed convention of heed's randomised tests and benchmarks:
//   HEED_TEST_SEED=N   replay a run with seed N (every randomised test prints its seed)
//   HEED_TEST_COUNT=N  draw N random cases instead of the test's default
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace heed::test {

// HEED_TEST_SEED, else `fallback`; printed as "HEED_TEST_SEED=N (who)" so that a failed
// run says how to replay it.
inline std::uint64_t seed(std::uint64_t fallback, const char* who) {
  std::uint64_t s = fallback;
  if (const char* env = std::getenv("HEED_TEST_SEED"); env && *env) s = std::strtoull(env, nullptr, 10);
  std::printf("HEED_TEST_SEED=%llu (%s)\n", static_cast<unsigned long long>(s), who);
  std::fflush(stdout);
  return s;
}

// HEED_TEST_COUNT if set and positive, else `fallback`.
inline int count(int fallback) {
  if (const char* env = std::getenv("HEED_TEST_COUNT"); env && *env) {
    const int n = std::atoi(env);
    if (n > 0) return n;
  }
  return fallback;
}

}  // namespace heed::test
