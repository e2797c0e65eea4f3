// The 10 ms loop: one attention tick (seven behaviours + executive) on a crowded
// scene (4 humans × 2 hands, 20 objects, a basket), adaptive and fixed-rate; and the
// number of activations per tick of the attentional system against the fixed-rate
// baseline on the same scripted pick-and-give sequence (tests/controller/
// pick_and_give_script.hpp), printed side by side after the timings.
//
// The tick benchmarks time every tick with steady_clock (the clock reads, ~20–40 ns,
// are included) and report its median and p99 as counters (median_us, p99_us); the
// goal is median ≤ 5 µs and p99 ≤ 20 µs, i.e. ≥ 500× inside the paper's 10 ms cycle.
//
//   build/bin/bench_attention [--benchmark_min_time=2s]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "../controller/pick_and_give_script.hpp"
#include "heed/controller/attention_system.hpp"
#include "heed/core/config.hpp"

namespace {

using heed::controller::AttentionSystem;
using heed::msg::BehaviourId;

const heed::config::Config& project_config() {
  static const heed::config::Config config = heed::config::Config::load_default();
  return config;
}

AttentionSystem make_system(bool fixed_rate) {
  auto params = heed::controller::AttentionParams::from_config(project_config());
  params.fixed_rate = fixed_rate;
  return AttentionSystem(params, heed::controller::ExecutiveParams::from_config(project_config()));
}

std::vector<heed::msg::SpatialFacts> script(heed::test::PickAndGiveOptions options) {
  std::vector<heed::msg::SpatialFacts> facts;
  facts.reserve(heed::test::kPickAndGiveTicks);
  for (int t = 0; t < heed::test::kPickAndGiveTicks; ++t) facts.push_back(heed::test::pick_and_give_facts(t, options));
  return facts;
}

double percentile(std::vector<double>& samples, double q) {
  if (samples.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(samples.size() - 1));
  std::nth_element(samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(k), samples.end());
  return samples[k];
}

void tick_benchmark(benchmark::State& state, bool fixed_rate) {
  const auto facts = script({3, 19});  // 4 humans (8 hands), 20 objects
  auto system = make_system(fixed_rate);
  std::vector<double> samples;
  samples.reserve(1 << 22);
  std::size_t i = 0;
  std::int64_t stamp = 0;
  for (auto _ : state) {
    if (i == facts.size()) {
      i = 0;
      state.PauseTiming();
      system.reset();
      state.ResumeTiming();
    }
    const auto start = std::chrono::steady_clock::now();
    const auto& out = system.tick(facts[i], stamp);
    const auto stop = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(out.alpha);
    if (samples.size() < samples.capacity())
      samples.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
    ++i;
    stamp += 10'000'000;
  }
  state.counters["median_us"] = percentile(samples, 0.5);
  state.counters["p99_us"] = percentile(samples, 0.99);
  state.counters["max_us"] = percentile(samples, 1.0);
}

// One attention tick, attentional (adaptive periods).
void BM_AttentionTick(benchmark::State& state) { tick_benchmark(state, false); }
BENCHMARK(BM_AttentionTick);

// Baseline: the same tick with every behaviour sensed every tick.
void BM_AttentionTickFixedRate(benchmark::State& state) { tick_benchmark(state, true); }
BENCHMARK(BM_AttentionTickFixedRate);

struct Counts {
  std::int64_t ticks = 0;
  std::array<std::int64_t, heed::msg::kBehaviourCount> per_behaviour{};
  std::int64_t total = 0;
  std::vector<heed::controller::PhaseRecord> phases;
};

Counts count_activations(bool fixed_rate, heed::test::PickAndGiveOptions options) {
  auto system = make_system(fixed_rate);
  const auto facts = script(options);
  for (std::size_t t = 0; t < facts.size(); ++t) system.tick(facts[t], static_cast<std::int64_t>(t) * 10'000'000);
  Counts c;
  c.ticks = system.log().ticks();
  c.per_behaviour = system.log().totals();
  c.total = system.log().total_activations();
  c.phases.assign(system.log().phases().begin(), system.log().phases().end());
  return c;
}

void print_side_by_side(const char* title, heed::test::PickAndGiveOptions options) {
  const auto adaptive = count_activations(false, options);
  const auto fixed = count_activations(true, options);
  std::printf("\nActivations on the scripted pick-and-give sequence (%s), %lld ticks of 10 ms\n", title,
              static_cast<long long>(adaptive.ticks));
  std::printf("  %-9s %12s %10s   %12s %10s\n", "behaviour", "attentional", "per tick", "fixed-rate", "per tick");
  for (int b = 0; b < heed::msg::kBehaviourCount; ++b) {
    const auto id = static_cast<BehaviourId>(b);
    const auto a = adaptive.per_behaviour[static_cast<std::size_t>(b)];
    const auto f = fixed.per_behaviour[static_cast<std::size_t>(b)];
    std::printf("  %-9s %12lld %10.3f   %12lld %10.3f\n", heed::msg::behaviour_name(id).data(),
                static_cast<long long>(a), static_cast<double>(a) / static_cast<double>(adaptive.ticks),
                static_cast<long long>(f), static_cast<double>(f) / static_cast<double>(fixed.ticks));
  }
  std::printf("  %-9s %12lld %10.3f   %12lld %10.3f   (attentional / fixed = %.3f)\n", "all",
              static_cast<long long>(adaptive.total), static_cast<double>(adaptive.total) / static_cast<double>(adaptive.ticks),
              static_cast<long long>(fixed.total), static_cast<double>(fixed.total) / static_cast<double>(fixed.ticks),
              static_cast<double>(adaptive.total) / static_cast<double>(fixed.total));
  std::printf("  per phase (the paper's Table 3): activation rate of the dominant behaviour and of AVOID, mean(1 - alpha)\n");
  std::printf("  %-8s %6s   %-22s   %-22s\n", "phase", "ticks", "attentional dom/avoid/att", "fixed-rate dom/avoid/att");
  const std::size_t n = std::min(adaptive.phases.size(), fixed.phases.size());
  for (std::size_t i = 0; i < n; ++i) {
    const auto& a = adaptive.phases[i];
    const auto& f = fixed.phases[i];
    std::printf("  %-8s %6lld   %6.3f %6.3f %6.3f   %6.3f %6.3f %6.3f%s\n", heed::msg::state_name(a.task).data(),
                static_cast<long long>(a.ticks), a.dominant_activation_rate(), a.activation_rate(BehaviourId::Avoid),
                a.velocity_attenuation(), f.dominant_activation_rate(), f.activation_rate(BehaviourId::Avoid),
                f.velocity_attenuation(), a.task == f.task && a.ticks == f.ticks ? "" : "  (phases differ)");
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  print_side_by_side("1 human, 1 cup, a basket", {});
  print_side_by_side("crowded: 4 humans, 20 objects", {3, 19});
  return 0;
}
