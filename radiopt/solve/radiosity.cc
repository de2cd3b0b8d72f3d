#include "radiopt/solve/radiosity.h"

#include <Eigen/IterativeLinearSolvers>
#include <chrono>
#include <cmath>
#include <sstream>

#include "radiopt/base/option_check.h"
#include "radiopt/base/timing.h"

namespace radiopt {
namespace {

// The matrix-free operator A = I - diag(ρ) K, in the form Eigen's iterative
// solvers accept (Eigen's documented "matrix-free solver" pattern).
class TransportSystem;

}  // namespace
}  // namespace radiopt

namespace Eigen {
namespace internal {
template <>
struct traits<radiopt::TransportSystem> : public traits<Eigen::SparseMatrix<double>> {};
}  // namespace internal
}  // namespace Eigen

namespace radiopt {
namespace {

class TransportSystem : public Eigen::EigenBase<TransportSystem> {
 public:
  using Scalar = double;
  using RealScalar = double;
  using StorageIndex = int;
  enum {
    ColsAtCompileTime = Eigen::Dynamic,
    MaxColsAtCompileTime = Eigen::Dynamic,
    IsRowMajor = false
  };

  TransportSystem(const TransportOperator& transport, const Eigen::VectorXd& rho)
      : transport_(transport), rho_(rho) {}

  Eigen::Index rows() const { return transport_.leaf_count(); }
  Eigen::Index cols() const { return transport_.leaf_count(); }

  template <typename Rhs>
  Eigen::Product<TransportSystem, Rhs, Eigen::AliasFreeProduct> operator*(
      const Eigen::MatrixBase<Rhs>& x) const {
    return Eigen::Product<TransportSystem, Rhs, Eigen::AliasFreeProduct>(*this, x.derived());
  }

  // y = A x.
  void Multiply(const Eigen::VectorXd& x, Eigen::VectorXd* y) const {
    Eigen::VectorXd h;
    transport_.Apply(x, &h);
    *y = x - rho_.cwiseProduct(h);
    ++applications_;
  }
  int applications() const { return applications_; }

 private:
  const TransportOperator& transport_;
  const Eigen::VectorXd& rho_;
  mutable int applications_ = 0;
};

}  // namespace
}  // namespace radiopt

namespace Eigen {
namespace internal {
template <typename Rhs>
struct generic_product_impl<radiopt::TransportSystem, Rhs, SparseShape, DenseShape, GemvProduct>
    : generic_product_impl_base<radiopt::TransportSystem, Rhs,
                                generic_product_impl<radiopt::TransportSystem, Rhs>> {
  using Scalar = typename Product<radiopt::TransportSystem, Rhs>::Scalar;
  template <typename Dest>
  static void scaleAndAddTo(Dest& dst, const radiopt::TransportSystem& lhs, const Rhs& rhs,
                            const Scalar& alpha) {
    Eigen::VectorXd y;
    lhs.Multiply(Eigen::VectorXd(rhs), &y);
    dst += alpha * y;
  }
};
}  // namespace internal
}  // namespace Eigen

namespace radiopt {

Status RadiosityOptions::Validate() const {
  RADIOPT_RETURN_IF_ERROR(refinement.Validate());
  OptionCheck check("RadiosityOptions");
  check.InOpenRange("tolerance_relative", tolerance_relative, 0, 1);
  check.AtLeast("max_solver_iterations", max_solver_iterations, 1);
  check.InRange("max_refinement_passes", max_refinement_passes, 0, 100);
  check.InRange("threads", threads, 1, 1024);
  check.InRange("leaf_visibility_samples", leaf_visibility_samples, 0, 1024);
  for (double n : spot_exponents) check.FiniteAtLeast("spot_exponents[]", n, 0);
  return check.ToStatus();
}

const char* ToString(SolveOutcome outcome) {
  return outcome == SolveOutcome::kConverged ? "converged" : "not converged";
}

std::string RadiositySummary::BriefReport() const {
  std::ostringstream os;
  os << ToString(outcome) << ": " << leaves << " leaves, " << links << " links";
  if (clusters > 0) os << " (" << cluster_links << " to " << clusters << " clusters)";
  if (link_budget_reached) os << " [link budget reached]";
  os << ", " << sweeps << " sweeps, residual " << relative_residual << ", " << total_time_s << " s";
  return os.str();
}

std::string RadiositySummary::FullReport() const {
  std::ostringstream os;
  os << "outcome             " << ToString(outcome) << "\n"
     << "channels            " << channels << "\n"
     << "refinement passes   " << refinement_passes << "\n"
     << "elements            " << elements << "\n"
     << "leaves              " << leaves << "\n"
     << "links               " << links << "\n"
     << "light links         " << light_links << "\n"
     << "clusters            " << clusters << "\n"
     << "cluster links       " << cluster_links << "\n"
     << "link budget reached " << (link_budget_reached ? "yes" : "no") << "\n"
     << "visibility tests    " << visibility_tests << "\n"
     << "direct light pieces " << direct_light_pieces << " (" << unresolved_direct_light_pieces
     << " unresolved)\n"
     << "solver iterations   " << solver_iterations << "\n"
     << "sweeps              " << sweeps << "\n"
     << "relative residual   " << relative_residual << "\n"
     << "rows normalized     " << (rows_normalized ? "yes" : "no") << "\n"
     << "columns balanced    " << (columns_balanced ? "yes" : "no") << " (" << balance_iterations
     << " iterations, error " << balance_error << ")\n"
     << "leaf visibility     " << leaf_visibility_pairs << " pairs\n"
     << "setup time s        " << setup_time_s << "\n"
     << "light time s        " << light_time_s << "\n"
     << "refine time s       " << refine_time_s << "\n"
     << "solve time s        " << solve_time_s << "\n"
     << "total time s        " << total_time_s << "\n";
  return os.str();
}

LightingParameters LightingParameters::FromScene(const Scene& scene) {
  LightingParameters p;
  for (const Surface& s : scene.surfaces) {
    p.surface_reflectance.push_back(scene.materials[s.material].reflectance);
    p.surface_exitance_lm_per_m2.push_back(scene.materials[s.material].EmittedExitanceLmPerM2());
  }
  for (const Light& l : scene.lights) p.light_flux_lm.push_back(l.flux_lm);
  return p;
}

int SolveTransportSystem(const TransportOperator& transport, const Eigen::VectorXd& rho,
                         const Eigen::VectorXd& rhs, double tolerance_relative, int max_iterations,
                         Eigen::VectorXd* x, double* relative_residual) {
  const double rhs_norm = rhs.norm();
  if (!(rhs_norm > 0.0)) {
    x->setZero(rhs.size());
    *relative_residual = 0.0;
    return 0;
  }
  TransportSystem system(transport, rho);
  // Already converged (e.g. a warm start from the same parameters)?
  Eigen::VectorXd ax;
  system.Multiply(*x, &ax);
  const double start_residual = (rhs - ax).norm() / rhs_norm;
  if (start_residual <= tolerance_relative) {
    *relative_residual = start_residual;
    return 0;
  }
  Eigen::BiCGSTAB<TransportSystem, Eigen::IdentityPreconditioner> solver;
  solver.setTolerance(tolerance_relative);
  solver.compute(system);
  // Eigen stops on its recursive residual, which drifts from the true one:
  // restart from the true residual until that meets the tolerance too.
  int iterations = 0;
  *relative_residual = start_residual;
  while (iterations<max_iterations&& * relative_residual> tolerance_relative) {
    solver.setMaxIterations(max_iterations - iterations);
    *x = solver.solveWithGuess(rhs, *x);
    iterations += static_cast<int>(solver.iterations());
    system.Multiply(*x, &ax);
    *relative_residual = (rhs - ax).norm() / rhs_norm;
    if (solver.iterations() == 0) break;  // No progress possible.
  }
  return iterations;
}

Eigen::VectorXd RadiositySolution::ElementRadiosityY() const {
  Eigen::VectorXd leaf_y = leaf_radiosity_ * LuminanceWeights().matrix();
  return transport_->PullToElements(leaf_y);
}

double RadiositySolution::AbsorbedFluxLm() const {
  double absorbed = 0.0;
  const std::vector<int>& leaves = transport_->leaves();
  for (size_t k = 0; k < leaves.size(); ++k) {
    const Element& e = (*forest_)[leaves[k]];
    const Rgb rho = parameters_.surface_reflectance[e.surface];
    const Rgb h = leaf_irradiance_.row(k).transpose().array();
    absorbed += e.area_m2 * Luminance((1.0 - rho) * h);
  }
  return absorbed;
}

StatusOr<ChannelSolveResult> SolveChannel(const TransportOperator& transport,
                                          const Eigen::VectorXd& rho,
                                          const Eigen::VectorXd& emission_lm_per_m2,
                                          const Eigen::VectorXd& direct_lux,
                                          double tolerance_relative, int max_iterations,
                                          Eigen::VectorXd* radiosity, Eigen::VectorXd* irradiance) {
  const int n = transport.leaf_count();
  if (radiosity->size() != n) radiosity->setZero(n);
  const Eigen::VectorXd rhs = emission_lm_per_m2 + rho.cwiseProduct(direct_lux);
  ChannelSolveResult result;
  result.iterations = SolveTransportSystem(transport, rho, rhs, tolerance_relative, max_iterations,
                                           radiosity, &result.relative_residual);
  result.converged = result.relative_residual <= tolerance_relative;
  if (!radiosity->allFinite()) return InternalError("radiosity solve produced non-finite values");
  transport.Apply(*radiosity, irradiance);
  *irradiance += direct_lux;
  return result;
}

Status RadiositySolution::SolveChannels(const RadiosityOptions& options,
                                        RadiositySummary* summary) {
  const int n = transport_->leaf_count();
  const std::vector<int>& leaves = transport_->leaves();
  if (direct_light_) {
    leaf_direct_irradiance_ = direct_light_->Illuminance(scene_, parameters_.light_flux_lm);
  } else {
    // Intermediate passes: light links on any level, pushed to the leaves.
    Eigen::MatrixX3d direct_elements = Eigen::MatrixX3d::Zero(forest_->size(), 3);
    for (const LightLink& link : light_links_) {
      const Light& light = scene_.lights[link.light];
      const Rgb lux =
          parameters_.light_flux_lm[link.light] * link.illuminance_lux_per_lm * light.color;
      direct_elements.row(link.receiver) += lux.matrix().transpose();
    }
    leaf_direct_irradiance_.resize(n, 3);
    for (int c = 0; c < 3; ++c)
      leaf_direct_irradiance_.col(c) = transport_->PushToLeaves(direct_elements.col(c));
  }
  if (leaf_radiosity_.rows() != n) leaf_radiosity_ = Eigen::MatrixX3d::Zero(n, 3);
  leaf_irradiance_.resize(n, 3);

  double worst_residual = 0.0;
  bool converged = true;
  for (int c = 0; c < channels_; ++c) {
    Eigen::VectorXd rho(n), emission(n);
    for (int k = 0; k < n; ++k) {
      const int surface = (*forest_)[leaves[k]].surface;
      rho[k] = parameters_.surface_reflectance[surface][c];
      emission[k] = parameters_.surface_exitance_lm_per_m2[surface][c];
    }
    Eigen::VectorXd x = leaf_radiosity_.col(c), h;
    RADIOPT_ASSIGN_OR_RETURN(
        const ChannelSolveResult result,
        SolveChannel(*transport_, rho, emission, leaf_direct_irradiance_.col(c),
                     options.tolerance_relative, options.max_solver_iterations, &x, &h));
    leaf_radiosity_.col(c) = x;
    leaf_irradiance_.col(c) = h;
    if (summary) {
      summary->solver_iterations += result.iterations;
      summary->sweeps += 2 * result.iterations + 2;
    }
    worst_residual = std::max(worst_residual, result.relative_residual);
    converged = converged && result.converged;
  }
  for (int c = channels_; c < 3; ++c) {
    leaf_radiosity_.col(c) = leaf_radiosity_.col(0);
    leaf_irradiance_.col(c) = leaf_irradiance_.col(0);
  }
  if (summary) {
    summary->relative_residual = worst_residual;
    summary->outcome = converged ? SolveOutcome::kConverged : SolveOutcome::kNotConverged;
  }
  return OkStatus();
}

Status RadiositySolution::Resolve(const LightingParameters& parameters,
                                  const RadiosityOptions& options, RadiositySummary* summary) {
  if (parameters.surface_reflectance.size() != scene_.surfaces.size() ||
      parameters.surface_exitance_lm_per_m2.size() != scene_.surfaces.size() ||
      parameters.light_flux_lm.size() != scene_.lights.size())
    return InvalidArgumentError("LightingParameters do not match the scene's surfaces and lights");
  parameters_ = parameters;
  const auto start = std::chrono::steady_clock::now();
  RadiositySummary local;
  RADIOPT_RETURN_IF_ERROR(SolveChannels(options, summary ? summary : &local));
  if (summary) summary->solve_time_s = SecondsSince(start);
  return OkStatus();
}

StatusOr<RadiositySolution> SolveRadiosity(const Scene& scene, const RadiosityOptions& options,
                                           RadiositySummary* summary) {
  RADIOPT_RETURN_IF_ERROR(options.Validate());
  RADIOPT_RETURN_IF_ERROR(ValidateScene(scene, "scene"));
  RadiositySummary local;
  RadiositySummary& s = summary ? *summary : local;
  s = RadiositySummary();
  s.solver_iterations = 0;
  s.sweeps = 0;
  const auto total_start = std::chrono::steady_clock::now();

  RadiositySolution solution;
  solution.scene_ = scene;
  solution.parameters_ = LightingParameters::FromScene(scene);
  solution.channels_ = IsGreyScene(scene) ? 1 : 3;
  s.channels = solution.channels_;

  auto setup_start = std::chrono::steady_clock::now();
  RADIOPT_ASSIGN_OR_RETURN(std::unique_ptr<RayCaster> caster,
                           MakeEmbreeRayCaster(FlattenTriangles(scene), TwinTriangles(scene)));
  solution.caster_ = std::move(caster);
  solution.forest_ = std::make_shared<ElementForest>(scene);
  s.setup_time_s = SecondsSince(setup_start);

  RefinementOptions refinement = options.refinement;
  refinement.threads = options.threads;
  Refiner refiner(solution.scene_, solution.forest_.get(), solution.caster_.get(), refinement);
  refiner.LinkLights();
  solution.light_links_ = refiner.light_links();
  int progress_step = 1;
  if (options.progress) {
    // Cheap: the refiner calls this per batch; one line a second at most.
    auto last = std::chrono::steady_clock::now();
    refiner.SetBatchCallback([&options, &refiner, &solution, &progress_step, last]() mutable {
      if (SecondsSince(last) < 1.0) return;
      last = std::chrono::steady_clock::now();
      ProgressUpdate update;
      update.phase = "refinement";
      update.step = progress_step;
      update.steps = 1 + options.max_refinement_passes;
      update.detail = "linking: " + std::to_string(solution.forest_->LeafCount()) + " leaves, " +
                      std::to_string(refiner.links().size() + refiner.cluster_links().size()) +
                      " links";
      update.done = false;
      options.progress(update);
    });
  }

  // First linking against an ambient estimate (Cohen et al. 1988): every
  // surface receives the emitted flux spread over the whole area and
  // inter-reflected at the mean reflectance, so the first pass already
  // refines reflectors roughly as much as they will need; later passes see
  // the solve.
  auto refine_start = std::chrono::steady_clock::now();
  double area = 0.0, reflected = 0.0;
  for (const Surface& surface : scene.surfaces) {
    area += surface.AreaM2();
    reflected += surface.AreaM2() * Luminance(scene.materials[surface.material].reflectance);
  }
  const double mean_rho = area > 0.0 ? std::min(reflected / area, 0.99) : 0.0;
  const double ambient_lux = area > 0.0 ? scene.EmittedFluxLm() / area / (1.0 - mean_rho) : 0.0;
  Eigen::VectorXd estimate(solution.forest_->size());
  for (int e = 0; e < solution.forest_->size(); ++e) {
    const int surface = (*solution.forest_)[e].surface;
    estimate[e] = Luminance(solution.parameters_.surface_exitance_lm_per_m2[surface]) +
                  Luminance(solution.parameters_.surface_reflectance[surface]) * ambient_lux;
  }
  refiner.LinkElements(std::vector<double>(estimate.data(), estimate.data() + estimate.size()));
  double refine_time = SecondsSince(refine_start);
  double solve_time = 0.0;
  // Counts come from the link table and the forest as they stand; the
  // leaves of a pass are only known once its operator is built.
  auto report = [&](int step, int64_t refined, bool done) {
    if (!options.progress) return;
    ProgressUpdate update;
    update.phase = "refinement";
    update.step = step;
    update.steps = 1 + options.max_refinement_passes;
    update.detail = std::to_string(solution.forest_->size()) + " elements, " +
                    std::to_string(refiner.links().size() + refiner.cluster_links().size()) +
                    " links";
    if (step > 1) update.detail += ", " + std::to_string(refined) + " refined";
    update.done = done;
    options.progress(update);
  };
  report(1, 0, options.max_refinement_passes == 0);

  // Intermediate solves only steer the oracle: a loose tolerance serves.
  RadiosityOptions pass_options = options;
  pass_options.tolerance_relative = std::max(options.tolerance_relative, 1e-4);
  for (int pass = 0; pass < options.max_refinement_passes; ++pass) {
    refine_start = std::chrono::steady_clock::now();
    solution.transport_ = std::make_shared<TransportOperator>(
        *solution.forest_, refiner.links(), /*normalize_rows=*/false,
        refinement.form_factor_quadrature_points, options.threads, /*balance_columns=*/false,
        LeafVisibilityOptions(), refiner.cluster_tree(), &refiner.cluster_links());
    refine_time += SecondsSince(refine_start);
    auto solve_start = std::chrono::steady_clock::now();
    RADIOPT_RETURN_IF_ERROR(solution.SolveChannels(pass_options, &s));
    solve_time += SecondsSince(solve_start);
    refine_start = std::chrono::steady_clock::now();
    const Eigen::VectorXd b = solution.ElementRadiosityY();
    const int64_t refined =
        refiner.LinkElements(std::vector<double>(b.data(), b.data() + b.size()));
    refine_time += SecondsSince(refine_start);
    report(pass + 2, refined, refined == 0 || pass + 1 == options.max_refinement_passes);
    progress_step = pass + 3;
    if (refined == 0) break;
  }

  const bool normalize = options.normalize_rows;
  auto final_start = std::chrono::steady_clock::now();
  LeafVisibilityOptions leaf_visibility;
  if (options.leaf_visibility_samples > 0) {
    leaf_visibility.caster = solution.caster_.get();
    leaf_visibility.visibility.samples = options.leaf_visibility_samples;
    leaf_visibility.visibility.seed = refinement.visibility.seed;
  }
  solution.transport_ = std::make_shared<TransportOperator>(
      *solution.forest_, refiner.links(), normalize, refinement.form_factor_quadrature_points,
      options.threads, options.balance_columns, leaf_visibility, refiner.cluster_tree(),
      &refiner.cluster_links());
  refine_time += SecondsSince(final_start);
  // The direct light of the final leaves: the kernel's quadrature, cast once.
  const auto direct_start = std::chrono::steady_clock::now();
  solution.direct_light_ =
      std::make_shared<const DirectLightQuadrature>(DirectLightQuadrature::ForLeaves(
          solution.scene_, *solution.forest_, *solution.transport_, *solution.caster_,
          refinement.light_quadrature_points, options.threads, options.spot_exponents));
  const double direct_time = SecondsSince(direct_start);
  s.direct_light_pieces = solution.direct_light_->pieces();
  s.unresolved_direct_light_pieces = solution.direct_light_->unresolved_pieces();
  auto solve_start = std::chrono::steady_clock::now();
  if (options.progress)
    options.progress({"solve", 0, 1,
                      std::to_string(solution.transport_->leaf_count()) + " leaves, " +
                          std::to_string(solution.channels_) + " channel(s)",
                      false});
  RADIOPT_RETURN_IF_ERROR(solution.SolveChannels(options, &s));
  solve_time += SecondsSince(solve_start);
  if (options.progress) {
    std::ostringstream detail;
    detail << solution.transport_->leaf_count() << " leaves, residual " << s.relative_residual
           << ", " << SecondsSince(solve_start) << " s";
    options.progress({"solve", 1, 1, detail.str(), true});
  }

  const RefinementSummary& r = refiner.summary();
  s.refinement_passes = r.passes;
  s.elements = solution.forest_->size();
  s.leaves = solution.transport_->leaf_count();
  s.links = solution.transport_->link_count();
  s.light_links = static_cast<int64_t>(solution.light_links_.size());
  s.clusters = refiner.cluster_tree() ? refiner.cluster_tree()->size() : 0;
  s.cluster_links = solution.transport_->cluster_link_count();
  s.link_budget_reached = r.link_budget_reached;
  s.visibility_tests = r.visibility_tests + solution.direct_light_->shadow_rays() +
                       solution.transport_->leaf_visibility_rays();
  s.leaf_visibility_pairs = solution.transport_->leaf_visibility_pairs();
  s.rows_normalized = normalize;
  s.columns_balanced = solution.transport_->balanced();
  s.balance_iterations = solution.transport_->balance_iterations();
  s.balance_error = solution.transport_->balance_error();
  s.light_time_s = r.light_time_s + direct_time;
  s.refine_time_s = refine_time;
  s.solve_time_s = solve_time;
  s.total_time_s = SecondsSince(total_start);
  return solution;
}

}  // namespace radiopt
