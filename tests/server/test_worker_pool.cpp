// The worker pool: every agent in exactly one chunk, the lowest failing agent's exception, a
// job beside the chunks, and two jobs side by side on two threads (one after the other on
// one), the first spreading work and handing a job over to the second's thread.
#include "worker_pool.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <stdexcept>
#include <string>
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

// The job beside a run's chunks: once, on a thread of its own when there are two or more (the
// engine counts the deliveries there while the control laws run), after the chunks on one.
TEST(WorkerPool, ABesideJobRunsOnceBesideTheChunks) {
  for (unsigned threads : {1u, 2u, 3u}) {
    WorkerPool pool(threads);
    std::vector<int> seen(1000, 0);
    int beside_runs = 0;
    std::thread::id beside_thread;
    std::size_t done_before_beside = 0;
    const std::function<void()> beside = [&] {
      ++beside_runs;
      beside_thread = std::this_thread::get_id();
      if (threads == 1) done_before_beside = static_cast<std::size_t>(std::count(seen.begin(), seen.end(), 1));
    };
    pool.run(
        seen.size(),
        [&](unsigned, std::size_t begin, std::size_t end) {
          for (std::size_t i = begin; i < end; ++i) ++seen[i];
        },
        &beside);
    EXPECT_EQ(seen, std::vector<int>(seen.size(), 1)) << threads << " threads";
    EXPECT_EQ(beside_runs, 1) << threads << " threads";
    if (threads == 1) {
      EXPECT_EQ(beside_thread, std::this_thread::get_id());
      EXPECT_EQ(done_before_beside, seen.size()) << "on one thread, after the chunks";
    } else {
      EXPECT_NE(beside_thread, std::this_thread::get_id()) << threads << " threads";
    }
    // Not kept for the next run.
    pool.run(seen.size(), [](unsigned, std::size_t, std::size_t) {});
    EXPECT_EQ(beside_runs, 1) << threads << " threads";
  }
}

// A chunk's exception comes first, whatever the threads; the beside job's when no chunk threw.
TEST(WorkerPool, AChunksExceptionComesBeforeTheBesideJobs) {
  const std::function<void()> beside = [] { throw std::runtime_error("beside"); };
  for (unsigned threads : {1u, 2u, 3u}) {
    WorkerPool pool(threads);
    for (const bool chunks_fail : {true, false}) {
      try {
        pool.run(
            1000,
            [&](unsigned, std::size_t begin, std::size_t end) {
              for (std::size_t i = begin; i < end; ++i)
                if (chunks_fail && i >= 300 && i % 100 == 0) throw std::runtime_error("agent " + std::to_string(i));
            },
            &beside);
        FAIL();
      } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), chunks_fail ? "agent 300" : "beside") << threads << " threads";
      }
    }
  }
}

using Spread = WorkerPool::Spread;

TEST(WorkerPool, BesideRunsBothJobsOnTwoThreads) {
  WorkerPool pool(2);
  std::thread::id first, second;
  pool.run_beside([&](const Spread&) { first = std::this_thread::get_id(); }, [&] { second = std::this_thread::get_id(); });
  EXPECT_EQ(first, std::this_thread::get_id()) << "the first job on the calling thread";
  EXPECT_NE(second, std::thread::id());
  EXPECT_NE(second, first);

  WorkerPool alone(1);
  std::vector<int> order;
  alone.run_beside([&](const Spread&) { order.push_back(1); }, [&] { order.push_back(2); });
  EXPECT_EQ(order, (std::vector<int>{1, 2}));
}

TEST(WorkerPool, BesideRethrowsTheFirstJobsExceptionFirst) {
  for (unsigned threads : {1u, 2u, 3u}) {
    WorkerPool pool(threads);
    bool second_ran = false;
    try {
      pool.run_beside([](const Spread&) { throw std::runtime_error("first"); }, [&] {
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

// A job handed over with after_beside(): on the second job's thread, after it, while the first
// job goes on (which waits here for it, for at most 10 s); on one thread after both; for a
// caller without a pool, at once.
TEST(WorkerPool, AJobHandedOverRunsAfterTheSecondWhileTheFirstGoesOn) {
  for (unsigned threads : {2u, 3u}) {
    WorkerPool pool(threads);
    std::thread::id second, handed;
    std::atomic<bool> second_done{false}, handed_done{false}, handed_after_second{false};
    bool seen_by_first = false;
    const std::function<void()> job = [&] {
      handed = std::this_thread::get_id();
      handed_after_second = second_done.load();
      handed_done = true;
    };
    pool.run_beside(
        [&](const Spread& spread) {
          spread.after_beside(job);
          const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
          while (!handed_done && std::chrono::steady_clock::now() < give_up) std::this_thread::yield();
          seen_by_first = handed_done;
        },
        [&] {
          second = std::this_thread::get_id();
          second_done = true;
        });
    EXPECT_TRUE(seen_by_first) << threads << " threads: the first job went on while the handed one ran";
    EXPECT_EQ(handed, second) << threads << " threads";
    EXPECT_TRUE(handed_after_second) << threads << " threads";
  }

  WorkerPool alone(1);
  std::vector<int> order;
  const std::function<void()> third = [&] { order.push_back(3); };
  alone.run_beside(
      [&](const Spread& spread) {
        spread.after_beside(third);
        order.push_back(1);
      },
      [&] { order.push_back(2); });
  EXPECT_EQ(order, (std::vector<int>{1, 2, 3}));

  order.clear();
  Spread::alone().after_beside(third);
  EXPECT_EQ(order, (std::vector<int>{3}));
}

// Its exception comes after the first job's, and is rethrown when the others threw none.
TEST(WorkerPool, AHandedOverJobsExceptionComesAfterTheFirstJobs) {
  for (unsigned threads : {1u, 2u, 3u}) {
    WorkerPool pool(threads);
    const std::function<void()> job = [] { throw std::runtime_error("handed over"); };
    for (bool first_throws : {false, true}) {
      try {
        pool.run_beside(
            [&](const Spread& spread) {
              spread.after_beside(job);
              if (first_throws) throw std::runtime_error("first");
            },
            [] {});
        FAIL() << threads << " threads";
      } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), first_throws ? "first" : "handed over") << threads << " threads";
      }
    }
    // Nothing left over for the next run.
    EXPECT_NO_THROW(pool.run_beside([](const Spread&) {}, [] {})) << threads << " threads";
  }
}

// The first job's spreads, one after the other: every index once each time, on every thread
// once the second job is done, whatever was spread before (more spreads than the pool keeps
// apart run on the first job's thread); with one thread, all in order on it.
TEST(WorkerPool, TheFirstJobsSpreadsShareEveryThread) {
  for (unsigned threads : {1u, 2u, 3u}) {
    WorkerPool pool(threads);
    std::atomic<bool> second_done{false};
    std::atomic<int> before_second_done{0};
    std::vector<std::atomic<int>> by_worker(threads);
    std::vector<int> seen(500, 0);
    std::vector<std::atomic<int>> seen_at_once(500);
    unsigned workers = 0;
    pool.run_beside(
        [&](const Spread& spread) {
          workers = spread.workers();
          for (int round = 0; round < 40; ++round) {
            spread(seen_at_once.size(), [&](unsigned worker, std::size_t begin, std::size_t end) {
              if (worker == 1 && !second_done) ++before_second_done;
              ++by_worker[worker];
              for (std::size_t i = begin; i < end; ++i) ++seen_at_once[i];
            });
            // Each spread is done when it returns: the next one sees all of it.
            for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen_at_once[i], ++seen[i]) << "index " << i;
          }
          spread(0, [&](unsigned, std::size_t, std::size_t) { ADD_FAILURE() << "a count of 0 runs nothing"; });
        },
        [&] { second_done = true; });
    EXPECT_EQ(workers, threads);
    EXPECT_EQ(seen, std::vector<int>(500, 40));
    EXPECT_EQ(before_second_done, 0) << "the second job's thread takes chunks only after it";
    EXPECT_TRUE(second_done);
    std::size_t chunks = 0;
    for (const auto& b : by_worker) chunks += static_cast<std::size_t>(b.load());
    EXPECT_GE(chunks, 40 * threads) << "in chunks, so that every thread can take some";
  }
}

// Agents 300, 400, ... fail in a spread: the lowest's error, whatever the thread count, and the
// first job may go on after catching it.
TEST(WorkerPool, ASpreadRethrowsTheLowestFailingIndexsException) {
  for (unsigned threads : {1u, 2u, 3u}) {
    WorkerPool pool(threads);
    std::string error;
    std::size_t after = 0;
    pool.run_beside(
        [&](const Spread& spread) {
          try {
            spread(1000, [](unsigned, std::size_t begin, std::size_t end) {
              for (std::size_t i = begin; i < end; ++i)
                if (i >= 300 && i % 100 == 0) throw std::runtime_error("agent " + std::to_string(i));
            });
          } catch (const std::runtime_error& e) {
            error = e.what();
          }
          std::atomic<std::size_t> count{0};
          spread(100, [&](unsigned, std::size_t begin, std::size_t end) { count += end - begin; });
          after = count;
        },
        [] {});
    EXPECT_EQ(error, "agent 300") << threads << " threads";
    EXPECT_EQ(after, 100u);
  }
  EXPECT_EQ(Spread::alone().workers(), 1u);
  std::vector<std::size_t> alone;
  Spread::alone()(3, [&](unsigned worker, std::size_t begin, std::size_t end) { alone = {worker, begin, end}; });
  EXPECT_EQ(alone, (std::vector<std::size_t>{0, 0, 3}));
}
