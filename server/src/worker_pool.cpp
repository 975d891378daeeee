#include "worker_pool.hpp"

namespace ascari {

namespace {
constexpr int spin_rounds = 4000;

template <class T, class Done>
void spin_then_wait(const std::atomic<T>& value, T seen, Done done) {
  for (int k = 0; k < spin_rounds; ++k) {
    if (done()) return;
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
  while (!done()) value.wait(seen, std::memory_order_acquire);
}
}  // namespace

WorkerPool::WorkerPool(unsigned threads) : errors_(threads == 0 ? 1 : threads) {
  for (unsigned w = 1; w < errors_.size(); ++w) threads_.emplace_back([this, w] { work(w); });
}

WorkerPool::~WorkerPool() {
  stopping_.store(true, std::memory_order_release);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  generation_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void WorkerPool::run_chunk(unsigned worker) {
  const std::size_t n = size();
  const std::size_t begin = count_ * worker / n, end = count_ * (worker + 1) / n;
  try {
    if (begin < end) (*task_)(worker, begin, end);
  } catch (...) {
    errors_[worker] = std::current_exception();
  }
}

void WorkerPool::run(std::size_t count, const Task& task) {
  task_ = &task;
  count_ = count;
  for (std::exception_ptr& e : errors_) e = nullptr;
  if (!threads_.empty()) {
    pending_.store(static_cast<unsigned>(threads_.size()), std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_acq_rel);
    generation_.notify_all();
  }
  run_chunk(0);
  if (!threads_.empty()) {
    unsigned left = pending_.load(std::memory_order_acquire);
    while (left != 0) {
      spin_then_wait(pending_, left, [&] { return pending_.load(std::memory_order_acquire) != left; });
      left = pending_.load(std::memory_order_acquire);
    }
  }
  for (const std::exception_ptr& e : errors_)
    if (e) std::rethrow_exception(e);
}

void WorkerPool::run_side_by_side(const std::function<void()>& first, const std::function<void()>& second) {
  if (threads_.empty()) {
    first();
    second();
    return;
  }
  // One index per thread: the caller's chunk is index 0, the first worker's index 1.
  run(size(), [&](unsigned worker, std::size_t, std::size_t) {
    if (worker == 0) first();
    if (worker == 1) second();
  });
}

void WorkerPool::work(unsigned worker) {
  std::uint64_t seen = 0;
  for (;;) {
    spin_then_wait(generation_, seen, [&] { return generation_.load(std::memory_order_acquire) != seen; });
    seen = generation_.load(std::memory_order_acquire);
    if (stopping_.load(std::memory_order_acquire)) return;
    run_chunk(worker);
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) pending_.notify_one();
  }
}

}  // namespace ascari
