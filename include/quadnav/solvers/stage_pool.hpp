#pragma once
// Stage-parallel loops of the Riccati interior point (as acados evaluates its stages in
// parallel): k = 0..n−1 split into one contiguous chunk per thread, the caller's thread taking
// the first. When each k writes only its own data, results do not depend on the thread count.
#include <atomic>
#include <thread>
#include <type_traits>
#include <vector>

namespace quadnav {

class StagePool {
 public:
  /// `threads` ≥ 1 in all (the caller's included); 1 runs every loop on the caller's thread.
  explicit StagePool(int threads = 1);
  ~StagePool();
  StagePool(const StagePool&) = delete;
  StagePool& operator=(const StagePool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  /// f(k) for every k in [0, n), returning when all are done. f must not throw. Allocates
  /// nothing (f is called through a pointer to it, not copied into a std::function). Stage k
  /// runs on the same thread in every loop of the same n, so its data stay in that core's cache.
  template <class F>
  void forEach(int n, F&& f) {
    if (!parallel(n)) {
      for (int k = 0; k < n; ++k) f(k);
      return;
    }
    using Fn = std::remove_reference_t<F>;
    run(n, &StagePool::chunk<Fn>, const_cast<void*>(static_cast<const void*>(&f)), -1);
  }

  /// f(begin, end) for the chunks of forEach(n, …) at once, each on the thread that owns it
  /// there: a loop that takes its chunk's indices in blocks of its own. f must not throw.
  template <class F>
  void forEachChunk(int n, F&& f) {
    if (!parallel(n)) {
      f(0, n);
      return;
    }
    using Fn = std::remove_reference_t<F>;
    run(n, &StagePool::range<Fn>, const_cast<void*>(static_cast<const void*>(&f)), -1);
  }

  /// f(begin, end) for the chunks of forEach(n, …) one after another, each on the thread that
  /// owns it there (from the last chunk when `backward`): a recursion along the stages whose
  /// data stay with their thread. f must not throw.
  template <class F>
  void relay(int n, bool backward, F&& f) {
    if (!parallel(n)) {
      f(0, n);
      return;
    }
    using Fn = std::remove_reference_t<F>;
    void* fp = const_cast<void*>(static_cast<const void*>(&f));
    for (int j = 0; j < threads(); ++j) {
      const int c = backward ? threads() - 1 - j : j;
      if (c == 0)
        f(0, chunkBegin(1, n));
      else
        run(n, &StagePool::range<Fn>, fp, c);
    }
  }

 private:
  using ChunkFn = void (*)(void* f, int begin, int end);
  template <class Fn>
  static void chunk(void* f, int begin, int end) {
    for (int k = begin; k < end; ++k) (*static_cast<Fn*>(f))(k);
  }
  template <class Fn>
  static void range(void* f, int begin, int end) {
    (*static_cast<Fn*>(f))(begin, end);
  }
  // Loops this short run on the caller's thread alone.
  bool parallel(int n) const { return !workers_.empty() && n >= 2 * threads(); }
  // Runs fn on every thread's chunk (target −1; the caller takes chunk 0) or on worker
  // `target`'s alone, and waits for it.
  void run(int n, ChunkFn fn, void* f, int target);
  void work(int index);
  // Chunk i of n indices over T threads: [i·n/T, (i+1)·n/T).
  int chunkBegin(int i, int n) const { return static_cast<int>(1LL * i * n / threads()); }

  std::vector<std::thread> workers_;
  // The current loop, published by a new `generation_`; `pending_` counts workers not done.
  ChunkFn fn_ = nullptr;
  void* f_ = nullptr;
  int n_ = 0, target_ = -1;
  std::atomic<unsigned> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<bool> stop_{false};
};

}  // namespace quadnav
