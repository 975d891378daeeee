// A fixed pool of threads that runs a task over a range of agents in chunks, which the threads
// take in turn until none is left (a thread that the machine slows down takes fewer), or runs
// two independent jobs side by side, the first spreading parts of its work over every thread. Agents are independent within a step, so any split gives
// the same result; threads spin briefly between steps, then sleep.
#pragma once

#include <array>
#include <atomic>
#include <exception>
#include <functional>
#include <mutex>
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
  // error reported does not depend on the thread count. With `beside`, a job independent of
  // the task: another thread runs it before it takes chunks (with one thread, it runs after
  // them), and its exception comes after every chunk's.
  void run(std::size_t count, const Task& task, const std::function<void()>* beside = nullptr);
  // What a job run by run_beside() may spread over every thread: task over [0, count) in
  // chunks, returning when all are done (worker 0 is the job's own thread; the others join as
  // they become free). Rethrows the exception of the lowest chunk that threw, so that the error
  // reported does not depend on the thread count. Spread::alone() runs the task on the calling
  // thread, for callers without a pool.
  class Spread {
  public:
    static Spread alone() { return Spread(nullptr); }
    // The task's worker indices are below this.
    unsigned workers() const { return pool_ ? pool_->size() : 1; }
    void operator()(std::size_t count, const Task& task) const;
    // Hands `job` to the thread of run_beside()'s second job, which runs it once that job is
    // done, while the caller goes on: for work that must follow the second job but need not
    // hold up the first. `job` must live until run_beside() returns, which rethrows its
    // exception after the other two's; not run when the second job threw. With one thread, it
    // runs after the second job; for a caller without a pool, now. One job per run_beside().
    void after_beside(const std::function<void()>& job) const;

  private:
    friend class WorkerPool;
    explicit Spread(WorkerPool* pool) : pool_(pool) {}
    WorkerPool* pool_;
  };
  // Two jobs side by side: `first` on the calling thread, `second` on another; `first` may
  // spread work over every thread, and the thread done with `second` joins it rather than
  // sleep. With one thread, first then second, and second not at all when first throws.
  // Rethrows first's exception before second's.
  void run_beside(const std::function<void(const Spread&)>& first, const std::function<void()>& second);

private:
  struct Failure {
    std::size_t begin = 0;  // of the chunk that threw
    std::exception_ptr error;
  };
  // One spread of a run_beside(), never reused within it: a thread late to it finds its
  // chunks taken and goes on to the next.
  struct Phase {
    const Task* task = nullptr;
    std::size_t count = 0, chunk = 1;
    std::atomic<std::size_t> next{0};  // the first index of the next chunk to take
    std::atomic<std::size_t> done{0};  // indices whose chunk returned or threw
    std::mutex failing;                // guards `failure`
    Failure failure;                   // the lowest chunk that threw
  };
  // More spreads than this in one run_beside() run on the job's thread alone.
  static constexpr std::size_t max_phases = 32;
  void start(const Task& task, std::size_t count, bool chunked);
  void work(unsigned worker);
  void take_chunks(unsigned worker);
  void rethrow_lowest();
  void spread(std::size_t count, const Task& task);
  void take_phase(Phase& phase, unsigned worker);
  void join_phases(unsigned worker);
  void run_after_beside();  // the job after_beside() handed over, its exception kept
  // [0, count) in about chunks_per_thread chunks per thread: the size of one.
  std::size_t even_chunk(std::size_t count) const;

  std::vector<std::thread> threads_;
  std::vector<Failure> failures_;  // per worker: its lowest chunk that threw
  const Task* task_ = nullptr;
  const std::function<void()>* beside_ = nullptr;  // run()'s, taken by worker 1
  std::size_t count_ = 0, chunk_ = 0;
  bool chunked_ = true;  // false: each worker runs the task once, on its own index
  std::atomic<std::size_t> next_{0};  // the first agent of the next chunk to take
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<unsigned> pending_{0};
  std::atomic<bool> stopping_{false};
  std::array<Phase, max_phases> phases_;
  std::size_t phases_used_ = 0;               // by the job's thread
  std::atomic<std::size_t> phases_published_{0};
  std::atomic<bool> job_done_{false};         // run_beside()'s first job returned or threw
  std::atomic<const std::function<void()>*> after_beside_{nullptr};  // Spread::after_beside()'s job, until taken
  std::exception_ptr after_beside_failure_;
};

}  // namespace ascari
