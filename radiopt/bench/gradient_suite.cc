// The gradient suite: the gradient of one goals file at the initial point
// and a second point for a range of influence tolerances, against the
// tightest tolerance and against central finite differences
// (objective/gradient_check.h), with the time of a gradient evaluation.
#include <ceres/first_order_function.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "radiopt/base/file_util.h"
#include "radiopt/base/format.h"
#include "radiopt/base/types.h"
#include "radiopt/bench/internal/bench_util.h"
#include "radiopt/bench/metrics.h"
#include "radiopt/objective/gradient_check.h"
#include "radiopt/optimize/design_problem.h"
#include "radiopt/optimize/goals.h"

namespace radiopt {
namespace bench_internal {
namespace {

using nlohmann::json;

// The gradient of `f` at x with the spot-direction blocks projected onto
// their tangent planes (a radial component does nothing on the sphere).
bool TangentGradient(const ceres::FirstOrderFunction& f, const radiopt::DesignSpace& space,
                     const Eigen::VectorXd& x, Eigen::VectorXd* gradient) {
  double cost = 0.0;
  gradient->resize(space.size());
  if (!f.Evaluate(x.data(), &cost, gradient->data())) return false;
  for (size_t v = 0; v < space.variables().size(); ++v) {
    if (space.variables()[v].kind != radiopt::VariableKind::kDirection) continue;
    const int o = space.offset(static_cast<int>(v));
    const Eigen::Vector3d d = x.segment<3>(o).normalized();
    gradient->segment<3>(o) -= d * d.dot(gradient->segment<3>(o));
  }
  return true;
}

// The objective of a tight model for costs, and a fixed gradient at one
// point: lets CheckGradient compare any gradient with the finite differences
// of one well-converged function. Costs are cached by x, so the differences
// are computed once per point however many gradients are checked.
class InjectedGradient : public ceres::FirstOrderFunction {
 public:
  InjectedGradient(const ceres::FirstOrderFunction* cost_function,
                   std::map<std::vector<double>, double>* cache)
      : cost_function_(cost_function), cache_(cache) {}
  void Set(const Eigen::VectorXd& x, const Eigen::VectorXd& gradient) {
    x_.assign(x.data(), x.data() + x.size());
    gradient_ = gradient;
  }
  bool Evaluate(const double* parameters, double* cost, double* gradient) const override {
    std::vector<double> key(parameters, parameters + NumParameters());
    if (gradient) {
      if (key != x_) return false;  // CheckGradient asks for one only at its base point.
      std::copy(gradient_.data(), gradient_.data() + gradient_.size(), gradient);
    }
    const auto it = cache_->find(key);
    if (it != cache_->end()) {
      *cost = it->second;
      return true;
    }
    if (!cost_function_->Evaluate(parameters, cost, nullptr)) return false;
    (*cache_)[key] = *cost;
    return true;
  }
  int NumParameters() const override { return cost_function_->NumParameters(); }

 private:
  const ceres::FirstOrderFunction* cost_function_;
  std::map<std::vector<double>, double>* cache_;
  std::vector<double> x_;
  Eigen::VectorXd gradient_;
};

// The second point of the study: a dimmed design, so that a lower-bound
// goal that holds at x0 (the default goals' table grid mean >= 500 lx
// holds with 673 lx) is violated and its penalty's gradient reads the influence
// vectors: emissions and fluxes at 30 % of x0's, reflectances and
// exponents halfway from x0 to the middle of their range, every spot
// direction turned 10 degrees (about the axis least aligned with it).
// Deterministic, feasible, and away from the bounds.
const char kSecondPointDescription[] =
    "x1 (emission and flux at 30 % of x0, reflectance and exponent halfway to mid-range, "
    "spots turned 10 deg)";
Eigen::VectorXd SecondPoint(const radiopt::DesignSpace& space, const Eigen::VectorXd& x0) {
  Eigen::VectorXd x1 = x0;
  for (size_t v = 0; v < space.variables().size(); ++v) {
    const int o = space.offset(static_cast<int>(v));
    const radiopt::VariableKind kind = space.variables()[v].kind;
    if (kind == radiopt::VariableKind::kEmission || kind == radiopt::VariableKind::kFlux) {
      x1[o] = 0.3 * x0[o];
      continue;
    }
    if (kind != radiopt::VariableKind::kDirection) {
      x1[o] = 0.5 * x0[o] + 0.25;
      continue;
    }
    const Eigen::Vector3d d = x0.segment<3>(o).normalized();
    Eigen::Index axis = 0;
    d.cwiseAbs().minCoeff(&axis);
    const Eigen::Vector3d a = Eigen::Vector3d::Unit(axis);
    const Eigen::Vector3d t = (a - d * d.dot(a)).normalized();
    const double angle = 10.0 * radiopt::kPi / 180.0;
    x1.segment<3>(o) = d * std::cos(angle) + t * std::sin(angle);
  }
  space.Project(x1.data());
  return x1;
}

// The study, in the child. For each influence tolerance (and the
// reference) a fresh problem is built (its set-up computes the influence
// vectors at x0 from zero); then, `--gradient_repeat` times, a cost-only and
// a gradient evaluation at x1 and at x0, each gradient warm-started from
// the other point's vectors as in an optimisation. Errors come from the
// first pass; times are the minimum over passes. The finite differences use
// a separate model whose radiosity and influence solves run at the
// reference tolerance (CheckGradient needs solve residuals far below
// step², see gradient_check.h).
json GradientStudy(const Scene& scene, const Goals& goals, const BenchPlan& plan) {
  const std::vector<double>& tolerances = plan.gradient_tolerances;
  const double reference_tolerance = plan.options.gradient_reference_tolerance;
  const double step = plan.options.gradient_step;
  const int threads = plan.optimizer_threads;
  std::vector<double> all = tolerances;
  all.push_back(reference_tolerance);
  struct Sample {
    double tolerance;
    double setup_s;
    Eigen::VectorXd gradient[2];
    double gradient_s[2], cost_only_s[2];
    int64_t influence_solves[2];
  };
  std::vector<Sample> samples;
  Eigen::VectorXd points[2];
  for (double tolerance : all) {
    radiopt::DesignProblemOptions options;
    options.radiosity.threads = threads;
    options.model.influence_tolerance_relative = tolerance;
    const auto setup_start = std::chrono::steady_clock::now();
    radiopt::StatusOr<std::unique_ptr<radiopt::DesignProblem>> built =
        radiopt::BuildDesignProblem(scene, goals, options);
    if (!built.ok()) {
      return {{"ok", false},
              {"message", "influence tolerance " + FormatNumber(tolerance, 3) + ": " +
                              built.status().message()}};
    }
    radiopt::DesignProblem& problem = **built;
    const radiopt::DesignSpace& space = problem.model->space();
    Sample sample{tolerance, SecondsSince(setup_start), {}, {}, {}, {}};
    points[0] = space.InitialPoint();
    points[1] = SecondPoint(space, points[0]);
    for (int p = 0; p < 2; ++p) {
      sample.gradient_s[p] = sample.cost_only_s[p] = std::numeric_limits<double>::infinity();
    }
    for (int pass = 0; pass < plan.options.gradient_repeat; ++pass) {
      for (int p : {1, 0}) {
        double cost = 0.0;
        auto t0 = std::chrono::steady_clock::now();
        if (!problem.objective->Evaluate(points[p].data(), &cost, nullptr))
          return {{"ok", false}, {"message", "cost evaluation failed at x" + std::to_string(p)}};
        sample.cost_only_s[p] = std::min(sample.cost_only_s[p], SecondsSince(t0));
        const int64_t before = problem.model->counters().influence_solves;
        Eigen::VectorXd gradient;
        t0 = std::chrono::steady_clock::now();
        if (!TangentGradient(*problem.objective, space, points[p], &gradient))
          return {{"ok", false},
                  {"message", "gradient evaluation failed at x" + std::to_string(p)}};
        sample.gradient_s[p] = std::min(sample.gradient_s[p], SecondsSince(t0));
        if (pass == 0) {
          sample.gradient[p] = gradient;
          sample.influence_solves[p] = problem.model->counters().influence_solves - before;
        }
      }
    }
    samples.push_back(std::move(sample));
  }

  // Finite differences: one tight problem, costs cached per point.
  radiopt::DesignProblemOptions tight_options;
  tight_options.radiosity.threads = threads;
  tight_options.model.tolerance_relative = reference_tolerance;
  tight_options.model.influence_tolerance_relative = reference_tolerance;
  radiopt::StatusOr<std::unique_ptr<radiopt::DesignProblem>> tight =
      radiopt::BuildDesignProblem(scene, goals, tight_options);
  if (!tight.ok()) return {{"ok", false}, {"message", "tight model: " + tight.status().message()}};
  const radiopt::DesignSpace& space = (*tight)->model->space();

  json rows = json::array();
  json point_info = json::array();
  for (int p = 0; p < 2; ++p) {
    std::map<std::vector<double>, double> cache;
    InjectedGradient injected((*tight)->objective.get(), &cache);
    const Eigen::VectorXd& reference = samples.back().gradient[p];
    const auto fd_start = std::chrono::steady_clock::now();
    // The tight model's own gradient first: the floor of the comparison.
    Eigen::VectorXd tight_gradient;
    if (!TangentGradient(*(*tight)->objective, space, points[p], &tight_gradient))
      return {{"ok", false}, {"message", "tight gradient failed at x" + std::to_string(p)}};
    injected.Set(points[p], tight_gradient);
    const radiopt::GradientCheckResult tight_check =
        radiopt::CheckGradient(injected, points[p].data(), space, step);
    const double fd_s = SecondsSince(fd_start);
    if (!tight_check.evaluated)
      return {
          {"ok", false},
          {"message", "finite differences at x" + std::to_string(p) + ": " + tight_check.error}};
    point_info.push_back(
        {{"point", p == 0 ? "x0 (initial design)" : kSecondPointDescription},
         {"worst_violation", ValueOrNan((*tight)->WorstViolation(points[p].data()))},
         {"x", std::vector<double>(points[p].data(), points[p].data() + points[p].size())},
         {"finite_difference_evaluations", cache.size()},
         {"finite_difference_s", fd_s},
         {"tight_model_vs_fd", tight_check.max_relative_error},
         {"tight_model_vs_fd_worst_entry",
          tight_check.worst_entry >= 0 ? tight_check.entries[tight_check.worst_entry].description
                                       : ""},
         {"gradient_max_abs", reference.cwiseAbs().maxCoeff()}});
    for (const Sample& sample : samples) {
      injected.Set(points[p], sample.gradient[p]);
      const radiopt::GradientCheckResult check =
          radiopt::CheckGradient(injected, points[p].data(), space, step);
      const Eigen::VectorXd& g = sample.gradient[p];
      rows.push_back(
          {{"point", p == 0 ? "x0" : "x1"},
           {"influence_tolerance", sample.tolerance},
           {"role", &sample == &samples.back() ? "reference" : "sweep"},
           {"max_relative_error_vs_tightest", MaxRelativeError(g, reference)},
           {"norm_relative_error_vs_tightest", (g - reference).norm() / reference.norm()},
           {"max_relative_error_vs_fd", check.evaluated ? json(check.max_relative_error) : json()},
           {"worst_entry_vs_fd", check.evaluated && check.worst_entry >= 0
                                     ? check.entries[check.worst_entry].description
                                     : ""},
           {"gradient_s", sample.gradient_s[p]},
           {"cost_only_s", sample.cost_only_s[p]},
           {"influence_s", sample.gradient_s[p] - sample.cost_only_s[p]},
           {"influence_solves", sample.influence_solves[p]},
           {"setup_s", sample.setup_s},
           {"gradient", std::vector<double>(g.data(), g.data() + g.size())}});
    }
  }
  return {{"ok", true},
          {"design_entries", space.size()},
          {"variables", space.variables().size()},
          {"threads", threads},
          {"reference_tolerance", reference_tolerance},
          {"finite_difference_step", step},
          {"points", point_info},
          {"rows", rows}};
}

// OUT/gradient.csv, OUT/gradient_x{0,1}.dat and gradient_error.png.
Status WriteGradientOutputs(const BenchContext& context, const json& study) {
  const std::string& out = context.plan->options.out;
  std::ostringstream csv;
  const char* columns[] = {"point",
                           "influence_tolerance",
                           "role",
                           "max_relative_error_vs_tightest",
                           "norm_relative_error_vs_tightest",
                           "max_relative_error_vs_fd",
                           "worst_entry_vs_fd",
                           "gradient_s",
                           "cost_only_s",
                           "influence_s",
                           "influence_solves",
                           "setup_s"};
  for (size_t c = 0; c < std::size(columns); ++c) csv << (c ? "," : "") << columns[c];
  csv << "\n";
  std::ostringstream data[2];
  for (const json& r : study["rows"]) {
    for (size_t c = 0; c < std::size(columns); ++c) csv << (c ? "," : "") << CsvCell(r, columns[c]);
    csv << "\n";
    const int p = r["point"] == "x0" ? 0 : 1;
    const double vs_fd = Number(r, "max_relative_error_vs_fd");
    // Log axes: an exact agreement (the reference itself, or a gradient
    // that reads no influence vector) is left off.
    const double vs_tightest = r["max_relative_error_vs_tightest"].get<double>();
    data[p] << r["gradient_s"].get<double>() << " "
            << (vs_tightest > 0 ? FormatNumber(vs_tightest, 6) : "NaN") << " "
            << (std::isfinite(vs_fd) ? FormatNumber(std::max(vs_fd, 1e-16), 6) : "NaN") << " "
            << r["influence_tolerance"].get<double>() << "\n";
  }
  RADIOPT_RETURN_IF_ERROR(WriteFileAtomically(out + "/gradient.csv", csv.str()));
  const std::string dat[2] = {out + "/gradient_x0.dat", out + "/gradient_x1.dat"};
  for (int p = 0; p < 2; ++p) RADIOPT_RETURN_IF_ERROR(WriteFileAtomically(dat[p], data[p].str()));
  std::ostringstream variables;
  variables << "dat0 = " << GnuplotString(dat[0]) << "\n"
            << "dat1 = " << GnuplotString(dat[1]) << "\n"
            << "png = " << GnuplotString(out + "/gradient_error.png") << "\n"
            << "reference = "
            << GnuplotString(FormatNumber(context.plan->options.gradient_reference_tolerance, 3))
            << "\n";
  Plot(context, "gradient_error", "gradient_error.gp", variables.str());
  return OkStatus();
}

class GradientSuite : public Suite {
 public:
  std::string name() const override { return "gradient"; }
  Status Load(const BenchContext& context) override {
    RADIOPT_ASSIGN_OR_RETURN(Scene scene, ReadSceneFlag(context.plan->options.optimizer_scene));
    scene_ = std::move(scene);
    StatusOr<Goals> goals = ReadGoalsFile(context.plan->gradient_goals, *scene_);
    if (!goals.ok()) return goals.status();
    goals_ = std::move(goals).value();
    return OkStatus();
  }

  Status Run(const BenchContext& context, json* doc) override {
    const BenchPlan& plan = *context.plan;
    std::ostream& log = *context.log;
    log << "\ngradient suite: " << plan.gradient_goals << " on " << plan.options.optimizer_scene
        << ", " << plan.optimizer_threads << " thread(s)\n";
    const ChildResult child = RunInChild(
        [&] { return GradientStudy(*scene_, *goals_, plan).dump(); }, plan.options.max_run_seconds);
    json study = ChildOutputJson(child);
    study["goals_file"] = plan.gradient_goals;
    (*doc)["gradient"] = study;
    if (!study["ok"].get<bool>()) {
      log << "FAILED: " << study.value("message", std::string()) << "\n";
      return OkStatus();
    }
    log << "point  influence tol  vs tightest   vs central FD   gradient s  cost-only s"
        << "  influence solves\n";
    for (const json& r : study["rows"]) {
      log << std::left << std::setw(7) << r["point"].get<std::string>() << std::right
          << std::setw(13) << FormatNumber(r["influence_tolerance"].get<double>(), 2)
          << std::setw(13) << FormatNumber(r["max_relative_error_vs_tightest"].get<double>(), 3)
          << std::setw(16) << FormatNumber(Number(r, "max_relative_error_vs_fd"), 3)
          << std::setw(13) << FormatFixed(r["gradient_s"].get<double>(), 3) << std::setw(13)
          << FormatFixed(r["cost_only_s"].get<double>(), 3) << std::setw(18)
          << r["influence_solves"].get<int64_t>() << "\n";
    }
    for (const json& p : study["points"]) {
      log << p["point"].get<std::string>() << ": tight model vs central differences "
          << FormatNumber(Number(p, "tight_model_vs_fd"), 3)
          << " (worst: " << p["tight_model_vs_fd_worst_entry"].get<std::string>() << "), "
          << p["finite_difference_evaluations"].get<int64_t>() << " evaluations in "
          << FormatFixed(p["finite_difference_s"].get<double>(), 3) << " s\n";
    }
    return WriteGradientOutputs(context, study);
  }

 private:
  std::optional<Scene> scene_;
  std::optional<Goals> goals_;
};

}  // namespace

std::unique_ptr<Suite> MakeGradientSuite() { return std::make_unique<GradientSuite>(); }

}  // namespace bench_internal
}  // namespace radiopt
