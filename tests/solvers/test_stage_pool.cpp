#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "quadnav/solvers/stage_pool.hpp"

namespace quadnav {
namespace {

// Every index exactly once, for loop lengths below, at and above the thread count, over many
// loops in a row (the workers' hand-over between loops).
TEST(StagePool, EveryIndexRunsExactlyOnce) {
  for (int threads : {1, 2, 3, 4}) {
    StagePool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (int n : {0, 1, 2, 3, 7, 8, 9, 101}) {
      std::vector<int> count(n, 0);
      for (int rep = 0; rep < 50; ++rep) pool.forEach(n, [&](int k) { ++count[k]; });
      for (int k = 0; k < n; ++k) ASSERT_EQ(count[k], 50) << threads << " threads, n " << n;
    }
  }
}

// forEachChunk hands each thread the chunk that forEach gives it: every index once, and each on
// the thread that runs it in forEach (so that a stage's data stay with their thread).
TEST(StagePool, EachChunkIsTheChunkForEachGivesTheSameThread) {
  for (int threads : {1, 2, 3}) {
    StagePool pool(threads);
    for (int n : {0, 1, 5, 6, 101}) {
      std::vector<std::thread::id> owner(n), chunk_owner(n);
      std::vector<int> count(n, 0);
      pool.forEach(n, [&](int k) { owner[k] = std::this_thread::get_id(); });
      pool.forEachChunk(n, [&](int begin, int end) {
        for (int k = begin; k < end; ++k) ++count[k], chunk_owner[k] = std::this_thread::get_id();
      });
      for (int k = 0; k < n; ++k) {
        ASSERT_EQ(count[k], 1) << threads << " threads, n " << n;
        ASSERT_EQ(chunk_owner[k], owner[k]) << threads << " threads, n " << n << ", k " << k;
      }
    }
  }
}

// A loop's writes are visible to the caller when forEach returns, and the next loop sees them.
TEST(StagePool, LoopsSeeTheResultsOfTheLoopsBefore) {
  StagePool pool(2);
  const int n = 64;
  std::vector<double> a(n, 0.0), b(n, 0.0);
  for (int rep = 0; rep < 500; ++rep) {
    pool.forEach(n, [&](int k) { a[k] = rep + k; });
    pool.forEach(n, [&](int k) { b[k] = a[(k + 1) % n] - a[k]; });
    double sum = 0.0;
    for (int k = 0; k < n; ++k) sum += b[k];
    ASSERT_EQ(sum, 0.0);  // (k+1) − k over a cycle: exact in doubles
  }
}

// A relay visits the chunks one after another, in order or in reverse, each index once: a
// running value carried along the stages comes out as a sequential loop's.
TEST(StagePool, ARelayCarriesAValueAlongTheStagesInOrder) {
  for (int threads : {1, 2, 3}) {
    StagePool pool(threads);
    for (int n : {1, 5, 6, 101}) {
      std::vector<int> order;
      order.reserve(n);
      pool.relay(n, true, [&](int begin, int end) {
        for (int k = end - 1; k >= begin; --k) order.push_back(k);
      });
      ASSERT_EQ(static_cast<int>(order.size()), n);
      for (int j = 0; j < n; ++j) ASSERT_EQ(order[j], n - 1 - j) << threads << " threads, n " << n;
      unsigned long carry = 0;
      pool.relay(n, false, [&](int begin, int end) {
        for (int k = begin; k < end; ++k) carry = 3 * carry + k;
      });
      unsigned long expected = 0;
      for (int k = 0; k < n; ++k) expected = 3 * expected + k;
      EXPECT_EQ(carry, expected);  // (modulo 2^64: still a sequential loop's)
    }
  }
}

}  // namespace
}  // namespace quadnav
