// The compact key set behind ContactNetwork::has (core/storage.hpp), against std::set under a long
// random sequence of inserts, erases and look-ups, and the network's has() through add/truncate/remove.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "assembly/contact_network.hpp"
#include "core/storage.hpp"

using namespace sinter;

TEST(FlatKeySet, AgreesWithStdSetUnderRandomOperations) {
  std::mt19937_64 rng(7);
  FlatKeySet fs;
  std::set<std::uint64_t> ref;
  // Few distinct keys with clustered hashes (consecutive values) so that runs form, wrap around the
  // table's end and get erased from their middle.
  for (int round = 0; round < 200000; ++round) {
    const std::uint64_t k = (std::uint64_t(rng() % 64) << 32) | std::uint64_t(rng() % 48);
    const int op = int(rng() % 3);
    if (op == 0) {
      fs.insert(k);
      ref.insert(k);
    } else if (op == 1) {
      fs.erase(k);
      ref.erase(k);
    } else {
      ASSERT_EQ(fs.contains(k), ref.count(k) != 0) << "round " << round;
    }
    ASSERT_EQ(fs.size(), ref.size());
  }
  for (std::uint64_t a = 0; a < 64; ++a)
    for (std::uint64_t b = 0; b < 48; ++b) EXPECT_EQ(fs.contains((a << 32) | b), ref.count((a << 32) | b) != 0);
  fs.clear();
  EXPECT_EQ(fs.size(), 0u);
  for (std::uint64_t k : ref) EXPECT_FALSE(fs.contains(k));
  EXPECT_THROW(fs.insert(FlatKeySet::kEmpty), std::invalid_argument);
}

TEST(FlatKeySet, TakesAboutSixteenBytesPerKey) {
  FlatKeySet fs;
  const std::size_t n = 1000000;
  for (std::size_t k = 0; k < n; ++k) fs.insert((std::uint64_t(k) << 32) | (k * 7 % 1000));
  EXPECT_EQ(fs.size(), n);
  // The table doubles at 70 % full: between 1/0.7 and 2/0.7 slots of 8 bytes per key.
  EXPECT_LE(fs.bytes(), std::size_t(8 * 2 / 0.7 * n) + 64);
  for (std::size_t k = 0; k < n; k += 997) EXPECT_TRUE(fs.contains((std::uint64_t(k) << 32) | (k * 7 % 1000)));
  EXPECT_FALSE(fs.contains(std::uint64_t(n) << 32));
}

TEST(ContactNetworkKeys, HasFollowsAddTruncateAndRemove) {
  ContactNetwork net;
  net.add(ContactKind::Pair, 5, 2, 0.0, 0.0);  // stored as (2, 5)
  net.add(ContactKind::Bottom, 3, -1, 0.0, 0.0);
  net.add(ContactKind::Top, 3, -1, 0.0, 0.0);
  net.add(ContactKind::Pair, 1, 4, 0.0, 0.0);
  EXPECT_TRUE(net.has(ContactKind::Pair, 2, 5));
  EXPECT_FALSE(net.has(ContactKind::Pair, 5, 2));  // callers pass the ordered pair
  EXPECT_TRUE(net.has(ContactKind::Bottom, 3, -1));
  EXPECT_TRUE(net.has(ContactKind::Top, 3, -1));
  EXPECT_FALSE(net.has(ContactKind::Bottom, 1, -1));
  net.truncate(2);
  EXPECT_FALSE(net.has(ContactKind::Top, 3, -1));
  EXPECT_FALSE(net.has(ContactKind::Pair, 1, 4));
  EXPECT_TRUE(net.has(ContactKind::Bottom, 3, -1));
  net.remove({true, false});
  EXPECT_FALSE(net.has(ContactKind::Pair, 2, 5));
  EXPECT_TRUE(net.has(ContactKind::Bottom, 3, -1));
  EXPECT_EQ(net.size(), 1u);
}
