// Micro-benchmarks of the radiosity engine on the default scene
// (testdata/default/conference_room.gltf, default RadiosityOptions):
//   BM_SolveRadiosity/threads:N   the whole SolveRadiosity (N = 1, 2);
//   BM_TransportApply             one H = K B sweep on the refined hierarchy;
//   BM_TransportApplyMulti/threads:N  one sweep of 51 columns (the default
//                                 goals' influence block) on N threads;
//   BM_BlockSolve/threads:N       SolveTransportSystems of those 51 columns
//                                 from zero to the influence tolerance, 1e-7
//                                 (the optimiser's warm starts take fewer
//                                 iterations; the cost per iteration is the
//                                 same: counter ms_per_iteration);
//   BM_RefineFirstPass            light links plus the first element linking
//                                 against the ambient estimate (ray caster and
//                                 forest built outside the timed loop);
//   BM_SpotPattern/runs:R/threads:N  the three spots' direct light on the
//                                 leaves with both derivatives, as the
//                                 optimiser needs them at every evaluation
//                                 (pieces resolving n = 200, the default
//                                 goals' bound), sample by sample (R = 0) or
//                                 by receiver runs (R = 1).
// Run:
//   build/<dir>/radiopt/solve/radiosity_benchmark --benchmark_min_time=2
// The scene-level harness with error measurements is tools/radiopt_bench.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "radiopt/hierarchy/element_tree.h"
#include "radiopt/hierarchy/links.h"
#include "radiopt/hierarchy/visibility.h"
#include "radiopt/scene/gltf_reader.h"
#include "radiopt/solve/block_solver.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {
namespace {

// Benchmark binaries get no RADIOPT_TESTDATA_DIR from RadioptStage.cmake
// (only test binaries do), so the default scene is found from this file's
// own path: radiopt/solve/ -> ../../testdata.
std::string DefaultScenePath() {
#ifdef RADIOPT_TESTDATA_DIR
  return RADIOPT_TESTDATA_DIR "/default/conference_room.gltf";
#else
  std::string here = __FILE__;
  for (int up = 0; up < 3; ++up) here = here.substr(0, here.find_last_of('/'));
  return here + "/testdata/default/conference_room.gltf";
#endif
}

// Null when the scene cannot be read; the benchmarks then report the error.
const StatusOr<Scene>& DefaultScene() {
  static const StatusOr<Scene>* const kScene =
      new StatusOr<Scene>(ReadGltfScene(DefaultScenePath()));
  return *kScene;
}

void BM_SolveRadiosity(benchmark::State& state) {
  const StatusOr<Scene>& scene = DefaultScene();
  if (!scene.ok()) {
    state.SkipWithError(scene.status().message().c_str());
    return;
  }
  RadiosityOptions options;
  options.threads = static_cast<int>(state.range(0));
  RadiositySummary summary;
  for (auto _ : state) {
    StatusOr<RadiositySolution> solution = SolveRadiosity(*scene, options, &summary);
    if (!solution.ok()) {
      state.SkipWithError(solution.status().message().c_str());
      return;
    }
    benchmark::DoNotOptimize(solution->leaf_radiosity().data());
  }
  state.counters["leaves"] = summary.leaves;
  state.counters["links"] = static_cast<double>(summary.links);
  state.counters["sweeps"] = summary.sweeps;
  state.counters["refine_s"] = summary.refine_time_s;
  state.counters["solve_s"] = summary.solve_time_s;
}
BENCHMARK(BM_SolveRadiosity)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// The refined default scene, solved once with default options.
const StatusOr<RadiositySolution>& DefaultSolution() {
  static const StatusOr<RadiositySolution>* const kSolution = [] {
    const StatusOr<Scene>& scene = DefaultScene();
    if (!scene.ok()) return new StatusOr<RadiositySolution>(scene.status());
    return new StatusOr<RadiositySolution>(SolveRadiosity(*scene, RadiosityOptions(), nullptr));
  }();
  return *kSolution;
}

void BM_TransportApply(benchmark::State& state) {
  const StatusOr<RadiositySolution>& solution = DefaultSolution();
  if (!solution.ok()) {
    state.SkipWithError(solution.status().message().c_str());
    return;
  }
  const TransportOperator& transport = solution->transport();
  const Eigen::VectorXd radiosity = solution->leaf_radiosity().col(1);
  Eigen::VectorXd irradiance(transport.leaf_count());
  for (auto _ : state) {
    transport.Apply(radiosity, &irradiance);
    benchmark::DoNotOptimize(irradiance.data());
  }
  state.counters["leaves"] = transport.leaf_count();
  state.counters["links"] = static_cast<double>(transport.link_count());
  // Links gathered per second: the operator's throughput.
  state.SetItemsProcessed(state.iterations() * transport.link_count());
}
BENCHMARK(BM_TransportApply)->Unit(benchmark::kMicrosecond);

// The refined default scene solved on state.range(0) threads (its
// transport operator traverses on as many), once per thread count; null
// after SkipWithError when it cannot be solved.
const RadiositySolution* DefaultSolutionOnThreads(benchmark::State& state) {
  static std::map<int, StatusOr<RadiositySolution>>* const kSolutions =
      new std::map<int, StatusOr<RadiositySolution>>();
  const int threads = static_cast<int>(state.range(0));
  auto found = kSolutions->find(threads);
  if (found == kSolutions->end()) {
    const StatusOr<Scene>& scene = DefaultScene();
    RadiosityOptions options;
    options.threads = threads;
    found = kSolutions
                ->emplace(threads, scene.ok() ? SolveRadiosity(*scene, options, nullptr)
                                              : StatusOr<RadiositySolution>(scene.status()))
                .first;
  }
  if (!found->second.ok()) {
    state.SkipWithError(found->second.status().message().c_str());
    return nullptr;
  }
  return &*found->second;
}

// 51 right-hand sides like an influence block's: the solution's green
// radiosity modulated differently per column, and ρ = 0.5 on every leaf.
constexpr int kBlockColumns = 51;
Eigen::MatrixXd BlockRightHandSides(const RadiositySolution& solution) {
  const Eigen::VectorXd base = solution.leaf_radiosity().col(1);
  Eigen::MatrixXd rhs(base.size(), kBlockColumns);
  for (int j = 0; j < kBlockColumns; ++j)
    for (Eigen::Index k = 0; k < base.size(); ++k)
      rhs(k, j) = base[k] * (1.0 + 0.5 * std::sin(0.37 * (j + 1) * static_cast<double>(k)));
  return rhs;
}

void BM_TransportApplyMulti(benchmark::State& state) {
  const RadiositySolution* solution = DefaultSolutionOnThreads(state);
  if (solution == nullptr) return;
  const TransportOperator& transport = solution->transport();
  const Eigen::MatrixXd radiosity = BlockRightHandSides(*solution);
  Eigen::MatrixXd irradiance(radiosity.rows(), radiosity.cols());
  for (auto _ : state) {
    transport.ApplyMulti(radiosity, &irradiance);
    benchmark::DoNotOptimize(irradiance.data());
  }
  state.SetItemsProcessed(state.iterations() * transport.link_count() * kBlockColumns);
}
BENCHMARK(BM_TransportApplyMulti)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_BlockSolve(benchmark::State& state) {
  const RadiositySolution* solution = DefaultSolutionOnThreads(state);
  if (solution == nullptr) return;
  const int threads = static_cast<int>(state.range(0));
  const TransportOperator& transport = solution->transport();
  const Eigen::MatrixXd rhs = BlockRightHandSides(*solution);
  const Eigen::MatrixXd rho = Eigen::MatrixXd::Constant(rhs.rows(), 1, 0.5);
  const std::vector<int> rho_column(kBlockColumns, 0);
  int64_t iterations = 0;
  for (auto _ : state) {
    Eigen::MatrixXd x, kx;
    const BlockSolveResult result =
        SolveTransportSystems(transport, rho, rho_column, rhs, 1e-7, 1000, &x, threads, &kx);
    if (!result.converged) {
      state.SkipWithError("the block solve did not converge");
      return;
    }
    iterations += result.iterations;
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["iterations"] =
      benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_BlockSolve)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_RefineFirstPass(benchmark::State& state) {
  const StatusOr<Scene>& scene = DefaultScene();
  if (!scene.ok()) {
    state.SkipWithError(scene.status().message().c_str());
    return;
  }
  StatusOr<std::unique_ptr<RayCaster>> caster = MakeEmbreeRayCaster(FlattenTriangles(*scene));
  if (!caster.ok()) {
    state.SkipWithError(caster.status().message().c_str());
    return;
  }
  // The per-root estimate SolveRadiosity links against first: emission plus
  // reflectance × the ambient illuminance of the emitted flux inter-reflected
  // at the mean reflectance (kept in step with radiosity.cc by hand).
  const LightingParameters parameters = LightingParameters::FromScene(*scene);
  double area = 0.0, reflected = 0.0;
  for (size_t s = 0; s < scene->surfaces.size(); ++s) {
    area += scene->surfaces[s].AreaM2();
    reflected += scene->surfaces[s].AreaM2() * Luminance(parameters.surface_reflectance[s]);
  }
  const double mean_rho = std::min(reflected / area, 0.99);
  const double ambient_lux = scene->EmittedFluxLm() / area / (1.0 - mean_rho);
  const ElementForest roots(*scene);
  std::vector<double> estimate(roots.root_count());
  for (int r = 0; r < roots.root_count(); ++r) {
    const int s = roots[r].surface;
    estimate[r] = Luminance(parameters.surface_exitance_lm_per_m2[s]) +
                  Luminance(parameters.surface_reflectance[s]) * ambient_lux;
  }
  RefinementOptions options;
  int64_t links = 0;
  int leaves = 0;
  for (auto _ : state) {
    state.PauseTiming();
    ElementForest forest(*scene);
    state.ResumeTiming();
    Refiner refiner(*scene, &forest, caster->get(), options);
    refiner.LinkLights();
    refiner.LinkElements(estimate);
    links = static_cast<int64_t>(refiner.links().size());
    leaves = forest.LeafCount();
  }
  state.counters["leaves"] = leaves;
  state.counters["links"] = static_cast<double>(links);
}
BENCHMARK(BM_RefineFirstPass)->Unit(benchmark::kMillisecond);

void BM_SpotPattern(benchmark::State& state) {
  static const StatusOr<RadiositySolution>* const kSolution = [] {
    const StatusOr<Scene>& scene = DefaultScene();
    if (!scene.ok()) return new StatusOr<RadiositySolution>(scene.status());
    RadiosityOptions options;
    options.spot_exponents.assign(scene->lights.size(), 200.0);
    return new StatusOr<RadiositySolution>(SolveRadiosity(*scene, options, nullptr));
  }();
  if (!kSolution->ok()) {
    state.SkipWithError(kSolution->status().message().c_str());
    return;
  }
  const RadiositySolution& solution = **kSolution;
  const DirectLightQuadrature& q = solution.direct_light();
  const bool runs = state.range(0) != 0;
  const int threads = static_cast<int>(state.range(1));
  DirectLightPattern pattern;
  int64_t samples = 0;
  for (int l = 0; l < q.lights(); ++l) samples += static_cast<int64_t>(q.samples(l).size());
  for (auto _ : state) {
    for (int l = 0; l < q.lights(); ++l) {
      const Light& light = solution.scene().lights[l];
      const LightBeam beam = LightBeam::FromLight(light);
      if (runs)
        q.Pattern(l, light, beam, true, true, threads, &pattern);
      else
        pattern.Compute(light, q.samples(l), q.receivers(), beam, true, true);
      benchmark::DoNotOptimize(pattern.lux_per_lm.data());
    }
  }
  state.counters["samples"] = static_cast<double>(samples);
  state.SetItemsProcessed(state.iterations() * samples);
}
BENCHMARK(BM_SpotPattern)
    ->ArgNames({"runs", "threads"})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace radiopt
