// The worker pool: every agent in exactly one chunk, the lowest failing agent's exception, and
// two jobs side by side on two threads (one after the other on one).
#include "worker_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

using namespace ascari;

TEST(WorkerPool, EveryIndexIsInExactlyOneChunk) {
  for (unsigned threads : {1u, 2u, 3u}) {
    WorkerPool pool(threads);
    for (std::size_t count : {0u, 1u, 2u, 7u, 1000u}) {
      std::vector<int> seen(count, 0);
      pool.run(count, [&](unsigned, std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) ++seen[i];
      });
      EXPECT_EQ(seen, std::vector<int>(count, 1)) << threads << " threads, " << count << " agents";
    }
  }
}

// Agents 300, 400, ... fail: whatever the chunks and the thread count, the error reported is
// the lowest agent's.
TEST(WorkerPool, TheLowestFailingAgentsExceptionIsRethrown) {
  for (unsigned threads : {1u, 2u, 3u}) {
    WorkerPool pool(threads);
    try {
      pool.run(1000, [](unsigned, std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i)
          if (i >= 300 && i % 100 == 0) throw std::runtime_error("agent " + std::to_string(i));
      });
      FAIL();
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "agent 300") << threads << " threads";
    }
  }
}

TEST(WorkerPool, SideBySideRunsBothJobsOnTwoThreads) {
  WorkerPool pool(2);
  std::thread::id first, second;
  pool.run_side_by_side([&] { first = std::this_thread::get_id(); }, [&] { second = std::this_thread::get_id(); });
  EXPECT_EQ(first, std::this_thread::get_id()) << "the first job on the calling thread";
  EXPECT_NE(second, std::thread::id());
  EXPECT_NE(second, first);

  WorkerPool alone(1);
  std::vector<int> order;
  alone.run_side_by_side([&] { order.push_back(1); }, [&] { order.push_back(2); });
  EXPECT_EQ(order, (std::vector<int>{1, 2}));
}

TEST(WorkerPool, SideBySideRethrowsTheFirstJobsExceptionFirst) {
  for (unsigned threads : {1u, 2u, 3u}) {
    WorkerPool pool(threads);
    bool second_ran = false;
    try {
      pool.run_side_by_side([] { throw std::runtime_error("first"); }, [&] {
        second_ran = true;
        throw std::runtime_error("second");
      });
      FAIL();
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "first") << threads << " threads";
    }
    EXPECT_EQ(second_ran, threads > 1) << "on one thread the second job waits for the first";
  }
}

// The task after the two jobs: every index once, on every thread once the jobs are done, its
// count asked after the first job; with one thread, all in order.
TEST(WorkerPool, AfterTheJobsEveryThreadSharesTheTask) {
  for (unsigned threads : {1u, 2u, 3u}) {
    WorkerPool pool(threads);
    std::size_t count = 0;
    std::atomic<bool> second_done{false};
    std::vector<std::atomic<int>> seen(500);
    std::atomic<int> before_jobs_done{0};
    std::vector<std::atomic<int>> by_worker(threads);
    pool.run_side_by_side_then(
        [&] { count = seen.size(); }, [&] { second_done = true; }, [&] { return count; },
        [&](unsigned worker, std::size_t begin, std::size_t end) {
          if (worker == 1 && !second_done) ++before_jobs_done;
          ++by_worker[worker];
          for (std::size_t i = begin; i < end; ++i) ++seen[i];
        });
    for (const auto& s : seen) EXPECT_EQ(s, 1);
    EXPECT_EQ(before_jobs_done, 0) << "the second job's thread takes chunks only after it";
    EXPECT_TRUE(second_done);
    std::size_t chunks = 0;
    for (const auto& b : by_worker) chunks += static_cast<std::size_t>(b.load());
    EXPECT_GE(chunks, threads) << "in chunks, so that every thread can take some";

    bool ran = false;
    pool.run_side_by_side_then([] {}, [] {}, [] { return std::size_t{0}; }, [&](unsigned, std::size_t, std::size_t) { ran = true; });
    EXPECT_FALSE(ran) << "a count of 0 runs nothing";

    // The first job's exception, after which the task does not run (and no thread waits for it).
    bool task_ran = false;
    try {
      pool.run_side_by_side_then([] { throw std::runtime_error("first"); }, [] {}, [] { return std::size_t{10}; },
                                 [&](unsigned, std::size_t, std::size_t) { task_ran = true; });
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "first");
    }
    EXPECT_FALSE(task_ran);
  }
}
