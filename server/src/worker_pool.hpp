// A fixed pool of threads that splits a range of agents into one contiguous chunk per thread,
// the caller taking the first, or runs two independent jobs side by side. Agents are independent within a step, so any split gives the
// same result; threads spin briefly between steps, then sleep.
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
  // Runs task over [0, count) and returns when every chunk is done; rethrows the exception of
  // the lowest chunk that threw.
  void run(std::size_t count, const Task& task);
  // Two independent jobs at once: `first` on the calling thread, `second` on another. With one
  // thread, one after the other, and second not at all when first throws. Rethrows first's
  // exception before second's.
  void run_side_by_side(const std::function<void()>& first, const std::function<void()>& second);

private:
  void work(unsigned worker);
  void run_chunk(unsigned worker);

  std::vector<std::thread> threads_;
  std::vector<std::exception_ptr> errors_;
  const Task* task_ = nullptr;
  std::size_t count_ = 0;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<unsigned> pending_{0};
  std::atomic<bool> stopping_{false};
};

}  // namespace ascari
