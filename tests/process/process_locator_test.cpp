// The runtime's locator: live (block number, path length in block) → state, over monotone
// progress, jumps, repeated block numbers, blocks without states and input outside the
// program; lookahead ranges by nominal time; no allocation after construction.
#include "drivecal/process/process_locator.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

#include "test_support.hpp"

// Counts every allocation of the test binary (a malloc guard for the real-time calls).
namespace {
std::atomic<std::size_t> allocations{0};
}
void* operator new(std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace drivecal::process {
namespace {

// The state nearest to live (block, s) by brute force: of the block's states the one with the
// nearest s_in_block_m (the later on a tie).
std::size_t brute_force(const ProcessData& data, std::size_t block, double s) {
  const ProcessBlock& b = data.blocks[block];
  std::size_t best = b.first_state;
  for (std::size_t i = b.first_state; i < b.first_state + b.state_count; ++i) {
    if (std::abs(data.states.s_in_block_m[i] - s) <= std::abs(data.states.s_in_block_m[best] - s)) {
      best = i;
    }
  }
  return best;
}

class LocatorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    data_ = testing::synthetic_process();
    // The ranges the writer would compute.
    std::size_t next = 0;
    for (ProcessBlock& b : data_.blocks) {
      b.first_state = next;
      b.state_count = 0;
      while (next < data_.states.size() && data_.states.block_index[next] == b.block_index) {
        ++b.state_count;
        ++next;
      }
    }
    ASSERT_NO_THROW(data_.validate("synthetic"));
  }
  ProcessData data_;
};

TEST_F(LocatorTest, FindsEveryStateFromItsOwnBlockAndPathLength) {
  ProcessLocator locator(data_);
  for (std::size_t i = 0; i < data_.states.size(); ++i) {
    if (data_.blocks[data_.states.block_index[i]].motion == MotionKind::kDwell) continue;
    const Location l = locator.locate(data_.states.block_number[i], data_.states.s_in_block_m[i]);
    ASSERT_EQ(l.status, LocateStatus::kFound) << "state " << i;
    ASSERT_EQ(l.state_index, i) << "state " << i;
    ASSERT_EQ(l.block_index, data_.states.block_index[i]);
  }
}

TEST_F(LocatorTest, MonotoneProgressBetweenStatesGivesTheNearestState) {
  // A live machine at 37 % override: many live samples per state, block by block.
  ProcessLocator locator(data_);
  for (const ProcessBlock& b : data_.blocks) {
    if (b.state_count == 0 || b.motion == MotionKind::kDwell) continue;
    for (double s = 0.0; s <= b.length_m; s += 0.37 * 0.005 * b.feed_m_per_s) {
      const Location l = locator.locate(b.block_number, s);
      ASSERT_EQ(l.status, LocateStatus::kFound);
      ASSERT_EQ(l.block_index, b.block_index) << "s " << s;
      ASSERT_EQ(l.state_index, brute_force(data_, b.block_index, s)) << "s " << s;
    }
  }
}

TEST_F(LocatorTest, RandomJumpsFallBackToBinarySearch) {
  ProcessLocator locator(data_);
  std::mt19937 random(42);
  std::uniform_int_distribution<std::size_t> pick(0, data_.states.size() - 1);
  for (int n = 0; n < 2000; ++n) {
    const std::size_t i = pick(random);
    const std::size_t block = data_.states.block_index[i];
    if (data_.blocks[block].motion == MotionKind::kDwell) continue;
    const double s = data_.states.s_in_block_m[i] + 1e-7;
    const Location l = locator.locate(data_.states.block_number[i], s);
    ASSERT_TRUE(l.found());
    // Block number 30 occurs twice: the occurrence chosen depends on the cursor, so compare
    // against the block the locator resolved.
    ASSERT_EQ(l.state_index, brute_force(data_, l.block_index, s)) << "state " << i;
  }
}

TEST_F(LocatorTest, RepeatedBlockNumberResolvesToTheNextOccurrenceAfterTheCursor) {
  ProcessLocator locator(data_);
  // N30 is block 2 and block 4. From the start: block 2.
  Location l = locator.locate(30, 0.001);
  EXPECT_EQ(l.block_index, 2u);
  // While in block 2, N30 stays block 2.
  l = locator.locate(30, 0.03);
  EXPECT_EQ(l.block_index, 2u);
  // N40 (block 3, no states), then N30 again: now block 4.
  l = locator.locate(40, 0.0);
  EXPECT_EQ(l.block_index, 3u);
  l = locator.locate(30, 0.001);
  EXPECT_EQ(l.block_index, 4u);
  EXPECT_EQ(l.state_index, brute_force(data_, 4, 0.001));
  // In block 4, N30 stays block 4 even for a path length block 2 also has.
  l = locator.locate(30, 0.002);
  EXPECT_EQ(l.block_index, 4u);
  // After the end of the program (N60), N30 means the program restarted: block 2.
  l = locator.locate(60, 0.004);
  EXPECT_EQ(l.block_index, 6u);
  l = locator.locate(30, 0.001);
  EXPECT_EQ(l.block_index, 2u);
  // reset() forgets the cursor.
  locator.locate(30, 0.01);
  locator.locate(40, 0.0);
  locator.locate(30, 0.001);
  locator.reset();
  EXPECT_EQ(locator.locate(30, 0.001).block_index, 2u);
}

TEST_F(LocatorTest, BlockWithoutStatesGivesTheNearestNeighbourState) {
  ProcessLocator locator(data_);
  const ProcessBlock& shortb = data_.blocks[3];
  ASSERT_EQ(shortb.state_count, 0u);
  const std::size_t before = shortb.first_state - 1;  // last state of block 2
  const std::size_t after = shortb.first_state;       // first state of block 4
  const double s_before = data_.states.s_total_m[before];
  const double s_after = data_.states.s_total_m[after];
  // Live positions along the short block: nearer to one or the other neighbour.
  for (double s = 0.0; s <= shortb.length_m; s += shortb.length_m / 10.0) {
    const double total = shortb.s_total_start_m + s;
    const Location l = locator.locate(40, s);
    ASSERT_EQ(l.status, LocateStatus::kBlockWithoutStates);
    EXPECT_EQ(l.block_index, 3u);
    EXPECT_EQ(l.state_index, total - s_before < s_after - total ? before : after) << "s " << s;
  }
  // The first block (no motion, before any state) gives state 0; the last (M30, after every
  // state) the last state.
  EXPECT_EQ(locator.locate(10, 0.0).state_index, 0u);
  const Location end = locator.locate(70, 0.0);
  EXPECT_EQ(end.status, LocateStatus::kBlockWithoutStates);
  EXPECT_EQ(end.state_index, data_.states.size() - 1);
}

TEST_F(LocatorTest, InputOutsideTheProgramIsNotFound) {
  ProcessLocator locator(data_);
  const Location cut = locator.locate(30, 0.02);
  ASSERT_TRUE(cut.found());
  EXPECT_EQ(locator.locate(999, 0.0).status, LocateStatus::kUnknownBlock);
  EXPECT_FALSE(locator.locate(-5, 0.0).found());
  // N30 is 50 mm (block 2) and 20 mm (block 4) long: 51 mm fits neither.
  EXPECT_EQ(locator.locate(30, 0.05 + 1e-3).status, LocateStatus::kOutsideBlock);
  EXPECT_EQ(locator.locate(60, -1e-3).status, LocateStatus::kOutsideBlock);
  EXPECT_EQ(locator.locate(30, std::nan("")).status, LocateStatus::kOutsideBlock);
  EXPECT_EQ(locator.locate(30, INFINITY).status, LocateStatus::kOutsideBlock);
  // The cursor survived the misses: still block 2.
  EXPECT_EQ(locator.locate(30, 0.021).block_index, 2u);
}

TEST_F(LocatorTest, BlockEndsWithinTheToleranceBelongToTheBlock) {
  ProcessLocator locator(data_);
  const double tol = 0.5 * ProcessLocator::kPathTolerance_m;
  Location l = locator.locate(60, -tol);
  EXPECT_EQ(l.status, LocateStatus::kFound);
  EXPECT_EQ(l.state_index, data_.blocks[6].first_state);
  l = locator.locate(60, 0.005 + tol);
  EXPECT_EQ(l.status, LocateStatus::kFound);
  EXPECT_EQ(l.state_index, data_.blocks[6].first_state + data_.blocks[6].state_count - 1);
}

TEST_F(LocatorTest, PathLengthTooLongForTheCursorsBlockFindsTheOtherOccurrence) {
  ProcessLocator locator(data_);
  // In block 4 (N30, 20 mm); N30 at 30 mm can only be block 2 (a restart).
  ASSERT_EQ(locator.locate(40, 0.0).block_index, 3u);
  ASSERT_EQ(locator.locate(30, 0.01).block_index, 4u);
  const Location l = locator.locate(30, 0.03);
  EXPECT_EQ(l.status, LocateStatus::kFound);
  EXPECT_EQ(l.block_index, 2u);
}

TEST(ProcessLocator, EmptyProcessHasNoStates) {
  ProcessData data = testing::synthetic_process();
  data.states.clear();
  for (ProcessBlock& b : data.blocks) {
    b.first_state = 0;
    b.state_count = 0;
  }
  ProcessLocator locator(data);
  EXPECT_EQ(locator.locate(30, 0.0).status, LocateStatus::kNoStates);
  EXPECT_TRUE(locator.lookahead(0, 1.0).empty());
  EXPECT_EQ(locator.index_at_time(1.0), 0u);
}

TEST_F(LocatorTest, LookaheadCoversTheHorizonInclusive) {
  ProcessLocator locator(data_);
  const auto& t = data_.states.t_nominal_s;
  for (const double horizon : {0.0, 0.004, 0.005, 0.1, 0.3, 0.25 + 1e-9, 100.0}) {
    for (const std::size_t i :
         {std::size_t{0}, std::size_t{1}, std::size_t{777}, t.size() - 30, t.size() - 1}) {
      std::size_t end = i + 1;
      while (end < t.size() && t[end] <= t[i] + horizon) ++end;
      const IndexRange r = locator.lookahead(i, horizon);
      EXPECT_EQ(r.begin, i) << "horizon " << horizon << " index " << i;
      EXPECT_EQ(r.end, end) << "horizon " << horizon << " index " << i;
    }
  }
  EXPECT_EQ(locator.lookahead(3, 0.1).size(), 21u);  // 100 ms at 5 ms: 20 steps ahead
  EXPECT_TRUE(locator.lookahead(t.size(), 0.1).empty());
  EXPECT_EQ(locator.lookahead(5, std::nan("")).size(), 1u);
}

TEST_F(LocatorTest, IndexAtTimeIsTheNearestState) {
  ProcessLocator locator(data_);
  EXPECT_EQ(locator.index_at_time(-1.0), 0u);
  EXPECT_EQ(locator.index_at_time(0.0121), 2u);
  EXPECT_EQ(locator.index_at_time(0.0131), 3u);
  EXPECT_EQ(locator.index_at_time(1e6), data_.states.size() - 1);
}

TEST_F(LocatorTest, LocateAndLookaheadDoNotAllocate) {
  ProcessLocator locator(data_);
  std::size_t checksum = 0;
  const std::size_t before = allocations.load();
  for (std::size_t i = 0; i < data_.states.size(); i += 3) {
    const Location l = locator.locate(data_.states.block_number[i], data_.states.s_in_block_m[i]);
    checksum += l.state_index + locator.lookahead(l.state_index, 0.2).size();
  }
  checksum += locator.locate(999, 0.0).state_index + locator.index_at_time(3.0);
  locator.reset();
  checksum += locator.locate(30, 0.01).state_index;
  EXPECT_EQ(allocations.load(), before);
  EXPECT_GT(checksum, 0u);
}

}  // namespace
}  // namespace drivecal::process
