// The attention tick is real-time safe: after construction (and the first sight of
// each id), tick() allocates nothing. This program replaces the global operator new
// to count allocations while a flag is set.
// GCC pairs the replaced operator new/delete below with malloc/free and warns on
// every inlined `delete` in this file; the pairing is intended.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "heed/controller/attention_system.hpp"
#include "pick_and_give_script.hpp"
#include "scene.hpp"

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace heed;

namespace {

void expect_no_allocation_in_ticks(bool fixed_rate) {
  auto params = test::project_params();
  params.fixed_rate = fixed_rate;
  controller::AttentionSystem system(params, controller::ExecutiveParams::from_config(test::project_config()));
  std::vector<msg::SpatialFacts> facts;
  for (int t = 0; t < test::kPickAndGiveTicks; ++t) facts.push_back(test::pick_and_give_facts(t, {3, 19}));
  allocations = 0;
  counting = true;
  for (int round = 0; round < 2; ++round)
    for (std::size_t t = 0; t < facts.size(); ++t) system.tick(facts[t], static_cast<std::int64_t>(t));
  counting = false;
  EXPECT_EQ(allocations.load(), 0) << "allocations during " << 2 * facts.size() << " ticks";
  EXPECT_GE(system.log().phases().size(), 4u);
}

}  // namespace

TEST(AttentionRealtime, TickAllocatesNothingAfterConstruction) { expect_no_allocation_in_ticks(false); }

TEST(AttentionRealtime, FixedRateTickAllocatesNothingAfterConstruction) { expect_no_allocation_in_ticks(true); }

TEST(AttentionRealtime, TheCounterSeesAnAllocation) {
  allocations = 0;
  counting = true;
  auto* p = new std::vector<int>(100);
  counting = false;
  delete p;
  EXPECT_GE(allocations.load(), 1);
}
