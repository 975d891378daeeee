#include "worker_pool.hpp"

#include <algorithm>
#include <limits>

namespace ascari {

namespace {
constexpr int spin_rounds = 4000;
// About eight chunks per thread, in whole integration batches (64 agents): enough to even out
// a slow thread, few enough that taking one costs nothing.
constexpr std::size_t chunks_per_thread = 8, batch = 64;

void pause() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

template <class T, class Done>
void spin_then_wait(const std::atomic<T>& value, T seen, Done done) {
  for (int k = 0; k < spin_rounds; ++k) {
    if (done()) return;
    pause();
  }
  while (!done()) value.wait(seen, std::memory_order_acquire);
}
}  // namespace

WorkerPool::WorkerPool(unsigned threads) : failures_(threads == 0 ? 1 : threads) {
  for (unsigned w = 1; w < failures_.size(); ++w) threads_.emplace_back([this, w] { work(w); });
}

WorkerPool::~WorkerPool() {
  stopping_.store(true, std::memory_order_release);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  generation_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void WorkerPool::take_chunks(unsigned worker) {
  if (!chunked_) {
    try {
      (*task_)(worker, worker, worker + 1);
    } catch (...) {
      failures_[worker] = {worker, std::current_exception()};
    }
    return;
  }
  for (;;) {
    const std::size_t begin = next_.fetch_add(chunk_, std::memory_order_relaxed);
    if (begin >= count_) return;
    try {
      (*task_)(worker, begin, std::min(count_, begin + chunk_));
    } catch (...) {
      // Chunks are taken in ascending order: a worker's first failure is its lowest.
      if (!failures_[worker].error) failures_[worker] = {begin, std::current_exception()};
    }
  }
}

void WorkerPool::start(const Task& task, std::size_t count, bool chunked) {
  task_ = &task;
  count_ = count;
  chunked_ = chunked;
  const std::size_t per_chunk = even_chunk(count);
  chunk_ = std::max(batch, (per_chunk + batch - 1) / batch * batch);
  next_.store(0, std::memory_order_relaxed);
  for (Failure& f : failures_) f = {};
  if (!threads_.empty()) {
    pending_.store(static_cast<unsigned>(threads_.size()), std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_acq_rel);
    generation_.notify_all();
  }
  take_chunks(0);
  if (!threads_.empty()) {
    unsigned left = pending_.load(std::memory_order_acquire);
    while (left != 0) {
      spin_then_wait(pending_, left, [&] { return pending_.load(std::memory_order_acquire) != left; });
      left = pending_.load(std::memory_order_acquire);
    }
  }
  rethrow_lowest();
}

std::size_t WorkerPool::even_chunk(std::size_t count) const {
  return (count + chunks_per_thread * size() - 1) / (chunks_per_thread * size());
}

void WorkerPool::rethrow_lowest() {
  const Failure* lowest = nullptr;
  for (const Failure& f : failures_)
    if (f.error && (!lowest || f.begin < lowest->begin)) lowest = &f;
  if (lowest) std::rethrow_exception(lowest->error);
}

void WorkerPool::run(std::size_t count, const Task& task) { start(task, count, true); }

void WorkerPool::run_side_by_side(const std::function<void()>& first, const std::function<void()>& second) {
  if (threads_.empty()) {
    first();
    second();
    return;
  }
  start(
      [&](unsigned worker, std::size_t, std::size_t) {
        if (worker == 0) first();
        if (worker == 1) second();
      },
      size(), false);
}

void WorkerPool::run_side_by_side_then(const std::function<void()>& first, const std::function<void()>& second,
                                       const std::function<std::size_t()>& count, const Task& task) {
  if (threads_.empty()) {
    first();
    second();
    if (const std::size_t n = count()) task(0, 0, n);
    return;
  }
  constexpr std::size_t unknown = std::numeric_limits<std::size_t>::max();
  std::atomic<std::size_t> total{unknown}, next{0};
  std::size_t chunk = 1;  // written before total is published, read after
  const auto publish = [&](std::size_t n) {
    chunk = std::max<std::size_t>(1, even_chunk(n));
    total.store(n, std::memory_order_release);
  };
  start(
      [&](unsigned worker, std::size_t, std::size_t) {
        if (worker == 0) {
          try {
            first();
            publish(count());
          } catch (...) {
            publish(0);  // the others stop waiting
            throw;
          }
        } else if (worker == 1) {
          second();
        }
        // Spinning, not sleeping: first() is work of this step, and waking from a sleep would
        // cost a good part of the task.
        std::size_t n = total.load(std::memory_order_acquire);
        for (; n == unknown; n = total.load(std::memory_order_acquire)) pause();
        for (std::size_t begin = next.fetch_add(chunk, std::memory_order_relaxed); begin < n;
             begin = next.fetch_add(chunk, std::memory_order_relaxed))
          task(worker, begin, std::min(n, begin + chunk));
      },
      size(), false);
}

void WorkerPool::work(unsigned worker) {
  std::uint64_t seen = 0;
  for (;;) {
    spin_then_wait(generation_, seen, [&] { return generation_.load(std::memory_order_acquire) != seen; });
    seen = generation_.load(std::memory_order_acquire);
    if (stopping_.load(std::memory_order_acquire)) return;
    take_chunks(worker);
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) pending_.notify_one();
  }
}

}  // namespace ascari
