#include "worker_pool.hpp"

#include <algorithm>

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
  if (worker == 1 && beside_) {
    try {
      (*beside_)();
    } catch (...) {
      failures_[worker] = {count_, std::current_exception()};  // after every chunk's
    }
  }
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
      if (!failures_[worker].error || failures_[worker].begin == count_) failures_[worker] = {begin, std::current_exception()};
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

void WorkerPool::run(std::size_t count, const Task& task, const std::function<void()>* beside) {
  beside_ = beside;
  struct Forget {
    const std::function<void()>*& beside;
    ~Forget() { beside = nullptr; }
  } forget{beside_};
  start(task, count, true);
  if (beside && threads_.empty()) (*beside)();
}

void WorkerPool::Spread::operator()(std::size_t count, const Task& task) const {
  if (count == 0) return;
  if (!pool_ || pool_->threads_.empty()) {
    task(0, 0, count);
    return;
  }
  pool_->spread(count, task);
}

void WorkerPool::Spread::after_beside(const std::function<void()>& job) const {
  if (!pool_) {
    job();
    return;
  }
  pool_->after_beside_.store(&job, std::memory_order_release);
}

void WorkerPool::spread(std::size_t count, const Task& task) {
  if (phases_used_ == phases_.size()) {
    task(0, 0, count);
    return;
  }
  Phase& p = phases_[phases_used_];
  p.task = &task;
  p.count = count;
  p.chunk = std::max<std::size_t>(1, even_chunk(count));
  p.next.store(0, std::memory_order_relaxed);
  p.done.store(0, std::memory_order_relaxed);
  p.failure = {};
  phases_published_.store(++phases_used_, std::memory_order_release);
  take_phase(p, 0);
  // Spinning, not sleeping: the chunks left are this step's work, and short.
  while (p.done.load(std::memory_order_acquire) < count) pause();
  if (p.failure.error) std::rethrow_exception(p.failure.error);
}

void WorkerPool::take_phase(Phase& p, unsigned worker) {
  for (std::size_t begin = p.next.fetch_add(p.chunk, std::memory_order_relaxed); begin < p.count;
       begin = p.next.fetch_add(p.chunk, std::memory_order_relaxed)) {
    const std::size_t end = std::min(p.count, begin + p.chunk);
    try {
      (*p.task)(worker, begin, end);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(p.failing);
      if (!p.failure.error || begin < p.failure.begin) p.failure = {begin, std::current_exception()};
    }
    p.done.fetch_add(end - begin, std::memory_order_acq_rel);
  }
}

void WorkerPool::join_phases(unsigned worker) {
  // The job's thread finishes every spread before it goes on, so once its job is done there is
  // nothing left to join but a job handed over with after_beside(), published before that.
  for (std::size_t seen = 0;;) {
    if (seen < phases_published_.load(std::memory_order_acquire)) {
      take_phase(phases_[seen++], worker);
    } else if (worker == 1 && after_beside_.load(std::memory_order_acquire)) {
      run_after_beside();
    } else if (job_done_.load(std::memory_order_acquire)) {
      // Handed over after the look above, before the job was done: seen now.
      if (worker == 1 && after_beside_.load(std::memory_order_acquire)) run_after_beside();
      return;
    } else {
      pause();
    }
  }
}

void WorkerPool::run_after_beside() {
  const std::function<void()>* job = after_beside_.exchange(nullptr, std::memory_order_acq_rel);
  try {
    (*job)();
  } catch (...) {
    after_beside_failure_ = std::current_exception();
  }
}

void WorkerPool::run_beside(const std::function<void(const Spread&)>& first, const std::function<void()>& second) {
  after_beside_.store(nullptr, std::memory_order_relaxed);
  after_beside_failure_ = nullptr;
  if (threads_.empty()) {
    first(Spread(this));
    second();
    if (after_beside_.load(std::memory_order_relaxed)) run_after_beside();
    if (after_beside_failure_) std::rethrow_exception(after_beside_failure_);
    return;
  }
  phases_used_ = 0;
  phases_published_.store(0, std::memory_order_relaxed);
  job_done_.store(false, std::memory_order_relaxed);
  start(
      [&](unsigned worker, std::size_t, std::size_t) {
        if (worker == 0) {
          struct Done {
            std::atomic<bool>& done;
            ~Done() { done.store(true, std::memory_order_release); }
          } done{job_done_};
          first(Spread(this));
          return;
        }
        if (worker == 1) second();
        join_phases(worker);
      },
      size(), false);
  if (after_beside_failure_) std::rethrow_exception(after_beside_failure_);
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
