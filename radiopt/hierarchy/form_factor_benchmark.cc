// Micro-benchmarks of the form-factor kernels that hierarchical refinement
// calls millions of times. Each benchmark cycles through a fixed set of
// random pairs that face each other (some with the source crossing the
// receiver's plane, so the clipping path is exercised), so the timings are
// per call, averaged over realistic branch patterns.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "radiopt/hierarchy/form_factor.h"

namespace radiopt {
namespace {

struct Pair {
  Triangle receiver, source;
  Vec3 receiver_normal, source_normal;
};

// 256 random pairs of triangles in two unit boxes 1.2 m apart, oriented
// towards each other (a pair whose triangles cross each other's planes is
// kept: the kernel must clip it).
const std::vector<Pair>& Pairs() {
  static const std::vector<Pair> pairs = [] {
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> d(-0.5, 0.5);
    auto p = [&](const Vec3& c) { return Vec3(c + Vec3(d(rng), d(rng), d(rng))); };
    std::vector<Pair> out;
    while (out.size() < 256) {
      const Vec3 c(0.0, 0.0, 1.2);
      Triangle r{p(Vec3::Zero()), p(Vec3::Zero()), p(Vec3::Zero())};
      Triangle s{p(c), p(c), p(c)};
      if (r.AreaM2() < 0.02 || s.AreaM2() < 0.02) continue;
      if ((s.Centroid() - r.p0).dot(r.Normal()) < 0) std::swap(r.p1, r.p2);
      if ((r.Centroid() - s.p0).dot(s.Normal()) < 0) std::swap(s.p1, s.p2);
      out.push_back({r, s, r.Normal(), s.Normal()});
    }
    return out;
  }();
  return pairs;
}

void BM_PointToTriangleFormFactor(benchmark::State& state) {
  const std::vector<Pair>& pairs = Pairs();
  size_t i = 0;
  for (auto _ : state) {
    const Pair& p = pairs[i++ & 255];
    benchmark::DoNotOptimize(
        PointToTriangleFormFactor(p.receiver.Centroid(), p.receiver_normal, p.source));
  }
}
BENCHMARK(BM_PointToTriangleFormFactor);

void BM_PointToTriangleFormFactorUnitNormal(benchmark::State& state) {
  const std::vector<Pair>& pairs = Pairs();
  size_t i = 0;
  for (auto _ : state) {
    const Pair& p = pairs[i++ & 255];
    benchmark::DoNotOptimize(PointToTriangleFormFactor(p.receiver.Centroid(), p.receiver_normal,
                                                       p.source, p.source_normal));
  }
}
BENCHMARK(BM_PointToTriangleFormFactorUnitNormal);

void BM_TriangleToTriangleFormFactor(benchmark::State& state) {
  const std::vector<Pair>& pairs = Pairs();
  const int points = static_cast<int>(state.range(0));
  size_t i = 0;
  for (auto _ : state) {
    const Pair& p = pairs[i++ & 255];
    benchmark::DoNotOptimize(TriangleToTriangleFormFactor(p.receiver, p.source, points));
  }
}
BENCHMARK(BM_TriangleToTriangleFormFactor)->Arg(1)->Arg(3)->Arg(7)->Arg(12);

void BM_TriangleToTriangleFormFactorUnitNormals(benchmark::State& state) {
  const std::vector<Pair>& pairs = Pairs();
  const int points = static_cast<int>(state.range(0));
  size_t i = 0;
  for (auto _ : state) {
    const Pair& p = pairs[i++ & 255];
    benchmark::DoNotOptimize(TriangleToTriangleFormFactor(p.receiver, p.receiver_normal, p.source,
                                                          p.source_normal, points));
  }
}
BENCHMARK(BM_TriangleToTriangleFormFactorUnitNormals)->Arg(1)->Arg(3)->Arg(7)->Arg(12);

void BM_TrianglesFaceEachOther(benchmark::State& state) {
  const std::vector<Pair>& pairs = Pairs();
  size_t i = 0;
  for (auto _ : state) {
    const Pair& p = pairs[i++ & 255];
    benchmark::DoNotOptimize(TrianglesFaceEachOther(p.receiver, p.source));
  }
}
BENCHMARK(BM_TrianglesFaceEachOther);

}  // namespace
}  // namespace radiopt
