// FlatHashMap (estimator/core/flat_hash_map.h) against std::unordered_map as the model: random
// sequences of emplace / erase / find over a small key range (so that keys collide, runs of
// probed slots form and wrap around the table's end, and erase's backward shift is exercised).
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cstdint>
#include <map>
#include <memory>
#include <unordered_map>
#include <vector>

#include "estimator/core/flat_hash_map.h"

namespace omnilivo {
namespace {

/// A deliberately poor hash: few distinct values, so that many keys share a home slot.
struct ClusteringHash {
  size_t operator()(int k) const { return static_cast<size_t>(k % 5); }
};

struct Op {
  int kind = 0;  // 0 emplace, 1 erase, 2 find
  int key = 0;
  int value = 0;
};

template <typename Map>
void checkAgainstModel(Map& map, const std::vector<Op>& ops) {
  std::unordered_map<int, int> model;
  for (const Op& op : ops) {
    if (op.kind == 0) {
      const auto [value, inserted] = map.emplace(op.key, op.value);
      const auto [it, model_inserted] = model.emplace(op.key, op.value);
      RC_ASSERT(inserted == model_inserted);
      RC_ASSERT(*value == it->second);  // an existing key keeps its value
    } else if (op.kind == 1) {
      RC_ASSERT(map.erase(op.key) == (model.erase(op.key) == 1));
    } else {
      const int* value = map.find(op.key);
      const auto it = model.find(op.key);
      RC_ASSERT((value != nullptr) == (it != model.end()));
      if (value != nullptr) RC_ASSERT(*value == it->second);
    }
    RC_ASSERT(map.size() == model.size());
    RC_ASSERT(2 * map.size() <= map.capacity() || map.capacity() == 0);
  }
  // Every entry is found and iteration visits each exactly once.
  std::map<int, int> seen;
  map.forEach([&seen](const int& key, int& value) { RC_ASSERT(seen.emplace(key, value).second); });
  RC_ASSERT(seen.size() == model.size());
  for (const auto& [key, value] : model) {
    RC_ASSERT(seen.count(key) == 1u);
    RC_ASSERT(seen[key] == value);
    const int* found = map.find(key);
    const bool present = found != nullptr;  // (RapidCheck would print a null pointer's target)
    RC_ASSERT(present);
    RC_ASSERT(*found == value);
  }
}

std::vector<Op> genOps() {
  const int n = *rc::gen::inRange(0, 400);
  std::vector<Op> ops(static_cast<size_t>(n));
  for (Op& op : ops) {
    op.kind = *rc::gen::inRange(0, 3);
    op.key = *rc::gen::inRange(-40, 40);
    op.value = *rc::gen::arbitrary<int>();
  }
  return ops;
}

RC_GTEST_PROP(FlatHashMap, BehavesLikeUnorderedMapUnderEmplaceEraseFind, ()) {
  FlatHashMap<int, int> map;
  checkAgainstModel(map, genOps());
}

RC_GTEST_PROP(FlatHashMap, BehavesLikeUnorderedMapWithACollidingHash, ()) {
  FlatHashMap<int, int, ClusteringHash> map;
  if (*rc::gen::arbitrary<bool>()) map.reserve(static_cast<size_t>(*rc::gen::inRange(0, 100)));
  checkAgainstModel(map, genOps());
}

TEST(FlatHashMap, ClearKeepsTheSlotsAndEmptiesTheMap) {
  FlatHashMap<int, int> map;
  for (int i = 0; i < 100; ++i) map.emplace(i, i);
  const size_t capacity = map.capacity();
  map.clear();
  EXPECT_EQ(map.size(), 0u);
  EXPECT_EQ(map.capacity(), capacity);
  EXPECT_EQ(map.find(7), nullptr);
  EXPECT_TRUE(map.emplace(7, 1).second);
}

TEST(FlatHashMap, MoveOnlyValuesSurviveGrowthAndErase) {
  FlatHashMap<int64_t, std::unique_ptr<int>> map;
  std::vector<int*> addresses;
  for (int i = 0; i < 1000; ++i) {
    addresses.push_back(map.emplace(i, std::make_unique<int>(i)).first->get());
  }
  for (int i = 0; i < 1000; i += 2) EXPECT_TRUE(map.erase(i));
  for (int i = 1; i < 1000; i += 2) {
    const std::unique_ptr<int>* v = map.find(i);
    ASSERT_NE(v, nullptr);
    EXPECT_EQ(v->get(), addresses[static_cast<size_t>(i)]);  // the pointee never moved
    EXPECT_EQ(**v, i);
  }
  EXPECT_EQ(map.size(), 500u);
}

}  // namespace
}  // namespace omnilivo
