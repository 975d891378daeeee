// A fixed pool of threads that runs a task over a range of agents in chunks, which the threads
// take in turn until none is left (a thread that the machine slows down takes fewer), or runs
// two independent jobs side by side. Agents are independent within a step, so any split gives
// the same result; threads spin briefly between steps, then sleep.
#pragma once

#include <atomic>
#include <exception>
#include <functional>
#include <thread>
#include <vector>

namespace ascari {

class WorkerPool {
public:
  using Task = std::function<void(unsigned worker, std::size_t begin, std::size_t end)>;

  explicit WorkerPool(unsigned threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  unsigned size() const { return static_cast<unsigned>(threads_.size()) + 1; }
  // Runs task over [0, count) in chunks and returns when every chunk is done; the calling
  // thread is worker 0. Rethrows the exception of the lowest chunk that threw, so that the
  // error reported does not depend on the thread count.
  void run(std::size_t count, const Task& task);
  // Two independent jobs at once: `first` on the calling thread, `second` on another. With one
  // thread, one after the other, and second not at all when first throws. Rethrows first's
  // exception before second's.
  void run_side_by_side(const std::function<void()>& first, const std::function<void()>& second);
  // run_side_by_side(first, second), then task over [0, count()) in chunks on every thread,
  // each joining as soon as it is free: a thread done with `second` does not sleep while
  // `first` finishes. count() is asked once, after first; 0 skips the task. With one thread,
  // all in that order; when first throws, nothing runs after it and its exception is rethrown.
  void run_side_by_side_then(const std::function<void()>& first, const std::function<void()>& second,
                             const std::function<std::size_t()>& count, const Task& task);

private:
  struct Failure {
    std::size_t begin = 0;  // of the chunk that threw
    std::exception_ptr error;
  };
  void start(const Task& task, std::size_t count, bool chunked);
  void work(unsigned worker);
  void take_chunks(unsigned worker);
  void rethrow_lowest();
  // [0, count) in about chunks_per_thread chunks per thread: the size of one.
  std::size_t even_chunk(std::size_t count) const;

  std::vector<std::thread> threads_;
  std::vector<Failure> failures_;  // per worker: its lowest chunk that threw
  const Task* task_ = nullptr;
  std::size_t count_ = 0, chunk_ = 0;
  bool chunked_ = true;  // false: each worker runs the task once, on its own index
  std::atomic<std::size_t> next_{0};  // the first agent of the next chunk to take
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<unsigned> pending_{0};
  std::atomic<bool> stopping_{false};
};

}  // namespace ascari
