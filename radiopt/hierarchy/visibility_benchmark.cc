// Throughput of the Embree ray caster and of the visibility estimates on a
// cluttered room of about 10k triangles. Run:
//   build/<dir>/radiopt/hierarchy/visibility_benchmark
// "segments/s" counts occlusion tests per second of one thread.
#include <benchmark/benchmark.h>

#include <memory>
#include <random>
#include <vector>

#include "radiopt/hierarchy/visibility.h"
#include "radiopt/scene/scene.h"

namespace radiopt {
namespace {

// A 12 m × 3 m × 12 m room holding a 29 × 29 grid of blocks of random
// heights: 12 + 841 × 12 = 10104 triangles.
const std::vector<Triangle>& Room() {
  static const std::vector<Triangle>* const kTriangles = [] {
    SceneBuilder b;
    const int grey = b.AddMaterial("grey", Rgb(0.5, 0.5, 0.5));
    b.AddBox("Room", grey, {0, 0, 0}, {12, 3, 12}, /*inward=*/true);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> height(0.2, 2.5);
    for (int i = 0; i < 29; ++i) {
      for (int j = 0; j < 29; ++j) {
        const Vec3 lo(0.3 + 0.4 * i, 0, 0.3 + 0.4 * j);
        b.AddBox("Block" + std::to_string(i) + "_" + std::to_string(j), grey, lo,
                 lo + Vec3(0.2, height(rng), 0.2), /*inward=*/false);
      }
    }
    StatusOr<Scene> scene = std::move(b).Build();
    return new std::vector<Triangle>(scene.ok() ? FlattenTriangles(*scene)
                                                : std::vector<Triangle>());
  }();
  return *kTriangles;
}

const RayCaster& Caster() {
  static const RayCaster* const kCaster = [] {
    StatusOr<std::unique_ptr<RayCaster>> caster = MakeEmbreeRayCaster(Room());
    return caster.ok() ? std::move(caster).value().release() : nullptr;
  }();
  return *kCaster;
}

std::vector<Segment> RandomSegments(int count) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> x(0.01, 11.99), y(0.01, 2.99);
  std::vector<Segment> segments;
  for (int k = 0; k < count; ++k) {
    segments.push_back(Segment{Vec3(x(rng), y(rng), x(rng)), Vec3(x(rng), y(rng), x(rng))});
  }
  return segments;
}

void BM_BuildEmbreeRayCaster(benchmark::State& state) {
  const std::vector<Triangle>& triangles = Room();
  for (auto _ : state) {
    StatusOr<std::unique_ptr<RayCaster>> caster = MakeEmbreeRayCaster(triangles);
    benchmark::DoNotOptimize(caster);
  }
  state.counters["triangles"] = static_cast<double>(triangles.size());
}
BENCHMARK(BM_BuildEmbreeRayCaster)->Unit(benchmark::kMillisecond);

// One Occluded call per batch of state.range(0) random segments.
void BM_OccludedBatch(benchmark::State& state) {
  const RayCaster& caster = Caster();
  const int batch = static_cast<int>(state.range(0));
  const std::vector<Segment> all = RandomSegments(1 << 16);
  std::vector<std::vector<Segment>> batches;
  for (size_t k = 0; k + batch <= all.size(); k += batch) {
    batches.emplace_back(all.begin() + k, all.begin() + k + batch);
  }
  std::vector<bool> occluded;
  size_t next = 0;
  int64_t blocked = 0, tested = 0;
  for (auto _ : state) {
    caster.Occluded(batches[next], &occluded);
    for (bool o : occluded) blocked += o ? 1 : 0;
    tested += batch;
    next = (next + 1) % batches.size();
  }
  state.counters["segments/s"] =
      benchmark::Counter(static_cast<double>(tested), benchmark::Counter::kIsRate);
  state.counters["occluded_fraction"] = static_cast<double>(blocked) / tested;
}
BENCHMARK(BM_OccludedBatch)->Arg(1)->Arg(16)->Arg(256)->Arg(4096);

// VisibilityFraction between random pairs of triangles, state.range(0)
// samples each.
void BM_VisibilityFraction(benchmark::State& state) {
  const RayCaster& caster = Caster();
  const std::vector<Triangle>& t = Room();
  VisibilityOptions options;
  options.samples = static_cast<int>(state.range(0));
  std::mt19937_64 rng(5);
  std::vector<std::pair<int, int>> pairs;
  for (int k = 0; k < 4096; ++k) {
    pairs.emplace_back(static_cast<int>(rng() % t.size()), static_cast<int>(rng() % t.size()));
  }
  size_t next = 0;
  double sum = 0.0;
  for (auto _ : state) {
    const auto [a, b] = pairs[next];
    sum += VisibilityFraction(caster, t[a], a, t[b], b, options);
    next = (next + 1) % pairs.size();
  }
  state.SetItemsProcessed(state.iterations());  // Pairs.
  state.counters["segments/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * options.samples, benchmark::Counter::kIsRate);
  state.counters["mean_visibility"] = sum / static_cast<double>(state.iterations());
}
BENCHMARK(BM_VisibilityFraction)->Arg(1)->Arg(4)->Arg(16);

void BM_PointVisibilityFraction(benchmark::State& state) {
  const RayCaster& caster = Caster();
  const std::vector<Triangle>& t = Room();
  VisibilityOptions options;
  options.samples = static_cast<int>(state.range(0));
  const Vec3 light(6.1, 2.9, 5.9);
  size_t next = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        PointVisibilityFraction(caster, light, t[next], static_cast<int>(next), options));
    next = (next + 1) % t.size();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["segments/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * options.samples, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PointVisibilityFraction)->Arg(16);

}  // namespace
}  // namespace radiopt
