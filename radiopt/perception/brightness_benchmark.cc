// Brightness and its vector-Jacobian product for rooms of 1e3..1e5
// elements (radiosities log-uniform over 1e-3..1e5 lm/m²). Run:
//   build/<dir>/radiopt/perception/brightness_benchmark
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "radiopt/perception/brightness.h"

namespace radiopt {
namespace {

struct Room {
  Eigen::VectorXd radiosity_lm_per_m2, area_m2, df_dbrightness;
};

Room MakeRoom(int n) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> log10_b(-3.0, 5.0), area(0.01, 1.0), g(-1.0, 1.0);
  Room room;
  room.radiosity_lm_per_m2.resize(n);
  room.area_m2.resize(n);
  room.df_dbrightness.resize(n);
  for (int i = 0; i < n; ++i) {
    room.radiosity_lm_per_m2[i] = std::pow(10.0, log10_b(rng));
    room.area_m2[i] = area(rng);
    room.df_dbrightness[i] = g(rng);
  }
  return room;
}

void BM_Brightness(benchmark::State& state) {
  const Room room = MakeRoom(static_cast<int>(state.range(0)));
  BrightnessResult result;
  for (auto _ : state) {
    Status s = ComputeBrightness(room.radiosity_lm_per_m2, room.area_m2, {}, &result);
    if (!s.ok()) state.SkipWithError(s.ToString().c_str());
    benchmark::DoNotOptimize(result.brightness_brils.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

// Brightness, then dF/dB from dF/dP: what one objective evaluation costs.
void BrightnessAndGradient(benchmark::State& state, bool adaptation_varies) {
  const Room room = MakeRoom(static_cast<int>(state.range(0)));
  BrightnessOptions options;
  options.adaptation_varies = adaptation_varies;
  BrightnessResult result;
  Eigen::VectorXd df_dradiosity;
  for (auto _ : state) {
    Status s = ComputeBrightness(room.radiosity_lm_per_m2, room.area_m2, options, &result);
    if (s.ok()) {
      s = BrightnessGradientToRadiosity(room.radiosity_lm_per_m2, room.area_m2, result,
                                        room.df_dbrightness, &df_dradiosity);
    }
    if (!s.ok()) state.SkipWithError(s.ToString().c_str());
    benchmark::DoNotOptimize(df_dradiosity.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_BrightnessAndGradientFixedAdaptation(benchmark::State& state) {
  BrightnessAndGradient(state, false);
}
void BM_BrightnessAndGradientVaryingAdaptation(benchmark::State& state) {
  BrightnessAndGradient(state, true);
}

BENCHMARK(BM_Brightness)->RangeMultiplier(10)->Range(1000, 100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BrightnessAndGradientFixedAdaptation)
    ->RangeMultiplier(10)
    ->Range(1000, 100000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BrightnessAndGradientVaryingAdaptation)
    ->RangeMultiplier(10)
    ->Range(1000, 100000)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace radiopt
