#include "rt/loop/spsc_ring.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <thread>
#include <vector>

namespace brake_hil::rt {
namespace {

TEST(SpscRingTest, RejectsCapacityThatIsNotAPowerOfTwo) {
  EXPECT_THROW(SpscRing<int>(0), std::invalid_argument);
  EXPECT_THROW(SpscRing<int>(3), std::invalid_argument);
  EXPECT_THROW(SpscRing<int>(100), std::invalid_argument);
  EXPECT_NO_THROW(SpscRing<int>(1));
  EXPECT_NO_THROW(SpscRing<int>(64));
}

TEST(SpscRingTest, FifoOrderAndEmpty) {
  SpscRing<int> ring(4);
  EXPECT_EQ(ring.capacity(), 4u);
  EXPECT_EQ(ring.TryFront(), nullptr);
  for (int i = 0; i < 3; ++i) {
    int* s = ring.TryBeginPush();
    ASSERT_NE(s, nullptr);
    *s = 10 + i;
    ring.CommitPush();
  }
  EXPECT_EQ(ring.SizeApprox(), 3u);
  for (int i = 0; i < 3; ++i) {
    const int* f = ring.TryFront();
    ASSERT_NE(f, nullptr);
    EXPECT_EQ(*f, 10 + i);
    // TryFront without Pop keeps returning the same item.
    EXPECT_EQ(ring.TryFront(), f);
    ring.Pop();
  }
  EXPECT_EQ(ring.TryFront(), nullptr);
  EXPECT_EQ(ring.SizeApprox(), 0u);
  EXPECT_EQ(ring.drops(), 0u);
}

TEST(SpscRingTest, FullRingDropsAndCountsWithoutOverwriting) {
  SpscRing<int> ring(2);
  EXPECT_TRUE(ring.TryPush(1));
  EXPECT_TRUE(ring.TryPush(2));
  EXPECT_FALSE(ring.TryPush(3));
  EXPECT_EQ(ring.TryBeginPush(), nullptr);
  EXPECT_EQ(ring.drops(), 2u);
  // The oldest items are intact: the drops did not overwrite them.
  ASSERT_NE(ring.TryFront(), nullptr);
  EXPECT_EQ(*ring.TryFront(), 1);
  ring.Pop();
  EXPECT_TRUE(ring.TryPush(4));  // a freed slot is reusable
  EXPECT_EQ(*ring.TryFront(), 2);
  ring.Pop();
  EXPECT_EQ(*ring.TryFront(), 4);
  ring.Pop();
  EXPECT_EQ(ring.TryFront(), nullptr);
  EXPECT_EQ(ring.drops(), 2u);
}

TEST(SpscRingTest, WrapsAroundManyTimes) {
  SpscRing<std::uint64_t> ring(8);
  for (std::uint64_t i = 0; i < 1000; ++i) {
    ASSERT_TRUE(ring.TryPush(i));
    ASSERT_NE(ring.TryFront(), nullptr);
    ASSERT_EQ(*ring.TryFront(), i);
    ring.Pop();
  }
}

TEST(SpscRingTest, InitFunctorPreparesEverySlotAndWritesIntoSlotsReuseStorage) {
  SpscRing<std::vector<double>> ring(4, [](std::vector<double>& v) { v.assign(100, -1.0); });
  for (std::size_t i = 0; i < ring.capacity(); ++i) EXPECT_EQ(ring.slot(i).size(), 100u);
  // Writing into a slot keeps its storage: the same buffer comes back round after a wrap.
  const double* first_buffer = nullptr;
  for (int round = 0; round < 3; ++round) {
    for (int i = 0; i < 4; ++i) {
      std::vector<double>* s = ring.TryBeginPush();
      ASSERT_NE(s, nullptr);
      if (round == 0 && i == 0) first_buffer = s->data();
      if (i == 0) {
        EXPECT_EQ(s->data(), first_buffer);
      }
      EXPECT_EQ(s->size(), 100u);
      (*s)[0] = round * 10 + i;
      ring.CommitPush();
    }
    for (int i = 0; i < 4; ++i) {
      ASSERT_NE(ring.TryFront(), nullptr);
      EXPECT_EQ((*ring.TryFront())[0], round * 10 + i);
      ring.Pop();
    }
  }
}

// One producer, one consumer, 1e6 items through a small ring. Even items are pushed once and
// dropped if the ring is full (as the loop does); odd items are retried until they fit, so at
// least half the items must arrive whatever the scheduling. The consumer pauses now and then,
// so both the full and the empty paths are taken many times. Every item carries
// its sequence number in every word, so a torn or stale read is detected.
struct Item {
  std::uint64_t seq{0};
  std::uint64_t check[7]{};
};

TEST(SpscRingTest, TwoThreadStressEveryNonDroppedItemArrivesOnceInOrder) {
  constexpr std::uint64_t kItems = 1'000'000;
  SpscRing<Item> ring(64);
  std::vector<char> dropped(kItems, 0), received(kItems, 0);
  std::atomic<bool> consumer_ready{false}, producer_done{false};
  std::uint64_t torn = 0, out_of_order = 0, received_count = 0, empty_polls = 0;

  std::thread consumer([&] {
    consumer_ready.store(true, std::memory_order_release);
    std::uint64_t last = 0;
    bool any = false;
    for (;;) {
      const Item* it = ring.TryFront();
      if (it == nullptr) {
        ++empty_polls;
        if (producer_done.load(std::memory_order_acquire)) {
          it = ring.TryFront();  // drain what was pushed before `done`
          if (it == nullptr) break;
        } else {
          continue;
        }
      }
      const std::uint64_t s = it->seq;
      for (std::uint64_t c : it->check) torn += (c != s * 2654435761u);
      if (any && s <= last) ++out_of_order;
      if (s < kItems) ++received[s];
      last = s;
      any = true;
      ring.Pop();
      if (++received_count % 1024 == 0) std::this_thread::yield();  // let the ring fill
    }
  });

  while (!consumer_ready.load(std::memory_order_acquire)) std::this_thread::yield();
  std::uint64_t failed_pushes = 0;
  for (std::uint64_t s = 0; s < kItems; ++s) {
    Item* slot = nullptr;
    for (std::uint64_t t = 0;; ++t) {
      slot = ring.TryBeginPush();
      if (slot != nullptr || s % 2 == 0) break;
      ++failed_pushes;
      if (t % 64 == 63) std::this_thread::yield();  // shared CPUs: let the consumer run
    }
    if (slot == nullptr) ++failed_pushes;
    if (slot == nullptr) {
      dropped[s] = 1;
      continue;
    }
    slot->seq = s;
    for (std::uint64_t& c : slot->check) c = s * 2654435761u;
    ring.CommitPush();
  }
  producer_done.store(true, std::memory_order_release);
  consumer.join();

  std::uint64_t n_dropped = 0, bad = 0, odd_missing = 0;
  for (std::uint64_t s = 0; s < kItems; ++s) {
    n_dropped += dropped[s];
    if (s % 2 == 1) odd_missing += received[s] != 1;
    // Exactly one of: dropped, or received once.
    bad += !((dropped[s] == 1 && received[s] == 0) || (dropped[s] == 0 && received[s] == 1));
  }
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(bad, 0u);
  EXPECT_EQ(odd_missing, 0u);
  EXPECT_EQ(received_count + n_dropped, kItems);
  // drops() counts every push that found the ring full.
  EXPECT_EQ(ring.drops(), failed_pushes);
  // The stress really exercised both sides (not a vacuous pass): the ring was found full and
  // found empty, and most items went through.
  EXPECT_GT(failed_pushes, 0u);
  EXPECT_GT(empty_polls, 0u);
  EXPECT_GE(received_count, kItems / 2);
  std::printf(
      "stress: %llu items, %llu received, %llu dropped, %llu full pushes, %llu empty polls\n",
      static_cast<unsigned long long>(kItems), static_cast<unsigned long long>(received_count),
      static_cast<unsigned long long>(n_dropped), static_cast<unsigned long long>(failed_pushes),
      static_cast<unsigned long long>(empty_polls));
}

}  // namespace
}  // namespace brake_hil::rt
