#include "quadnav/solvers/stage_pool.hpp"

#include <chrono>

namespace quadnav {

namespace {
using Clock = std::chrono::steady_clock;
// A waiting thread spins this long before it sleeps: the loops of one interior-point iteration
// follow each other within about 0.1 ms, and waking a sleeping thread costs tens of µs here.
constexpr auto kSpin = std::chrono::microseconds(200);

void relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// Waits until a ≠ seen (spinning, then sleeping); returns the new value.
template <class T>
T awaitChange(const std::atomic<T>& a, T seen) {
  const auto start = Clock::now();
  T v;
  while ((v = a.load(std::memory_order_acquire)) == seen) {
    if (Clock::now() - start < kSpin)
      relax();
    else
      a.wait(seen, std::memory_order_acquire);
  }
  return v;
}
}  // namespace

StagePool::StagePool(int threads) {
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this, i] { work(i); });
}

StagePool::~StagePool() {
  stop_.store(true, std::memory_order_release);
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void StagePool::run(int n, ChunkFn fn, void* f, int target) {
  fn_ = fn;
  f_ = f;
  n_ = n;
  target_ = target;
  pending_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  if (target < 0) fn(f, 0, chunkBegin(1, n));
  for (int left = pending_.load(std::memory_order_acquire); left != 0;)
    left = awaitChange(pending_, left);
}

void StagePool::work(int index) {
  unsigned seen = 0;
  for (;;) {
    seen = awaitChange(generation_, seen);
    if (stop_.load(std::memory_order_acquire)) return;
    if (target_ < 0 || target_ == index) fn_(f_, chunkBegin(index, n_), chunkBegin(index + 1, n_));
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) pending_.notify_one();
  }
}

}  // namespace quadnav
