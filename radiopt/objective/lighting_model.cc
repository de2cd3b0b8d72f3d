#include "radiopt/objective/lighting_model.h"

#include <cmath>
#include <sstream>

#include "radiopt/base/option_check.h"
#include "radiopt/base/parallel.h"
#include "radiopt/hierarchy/form_factor.h"
#include "radiopt/solve/block_solver.h"
#include "radiopt/solve/calculation_points.h"

namespace radiopt {

namespace {

// One quadrature point of a leaf that a light reaches unshadowed: its
// weight × cos θ_r / r² and the unit direction from the light to it.
struct LightSample {
  int leaf;
  double geometry;
  Vec3 direction;
};

// A light's illuminance per lumen on `receivers` receivers (leaves or
// calculation points) from its unshadowed samples at axis V = axis ×
// axis_length and exponent n, and when asked its derivatives by V and n.
struct LightPattern {
  Eigen::VectorXd pattern, d_exponent;
  Eigen::MatrixXd d_direction;

  void Compute(const Light& light, const std::vector<LightSample>& samples, int receivers,
               const Vec3& axis, double axis_length, double exponent, bool want_direction,
               bool want_exponent) {
    pattern = Eigen::VectorXd::Zero(receivers);
    if (want_direction) d_direction = Eigen::MatrixXd::Zero(receivers, 3);
    if (want_exponent) d_exponent = Eigen::VectorXd::Zero(receivers);
    if (light.type == LightType::kPhotometric) {
      // The measured table per lumen, aimed along the axis at x; the aim's
      // gradient through the luminaire frame (scene.h).
      Light per_lumen = light;
      per_lumen.flux_lm = 1.0;
      per_lumen.direction = axis;
      const Vec3 raw_axis = axis * axis_length;
      for (const LightSample& sample : samples) {
        if (!want_direction) {
          pattern[sample.leaf] += sample.geometry * per_lumen.IntensityTowardCd(sample.direction);
          continue;
        }
        Vec3 d_axis;
        pattern[sample.leaf] +=
            sample.geometry *
            PhotometricIntensityAndAxisGradient(per_lumen, raw_axis, sample.direction, &d_axis);
        d_direction.row(sample.leaf) += sample.geometry * d_axis.transpose();
      }
      return;
    }
    for (const LightSample& sample : samples) {
      if (light.type == LightType::kPoint) {
        pattern[sample.leaf] += sample.geometry / (4.0 * kPi);
        continue;
      }
      const double c = axis.dot(sample.direction);
      if (!(c > 0.0)) continue;
      const double c_n = std::pow(c, exponent);
      pattern[sample.leaf] += sample.geometry * (exponent + 1.0) / (2.0 * kPi) * c_n;
      if (want_exponent)
        d_exponent[sample.leaf] +=
            sample.geometry / (2.0 * kPi) * c_n * (1.0 + (exponent + 1.0) * std::log(c));
      if (want_direction && exponent > 0.0) {
        // ∂c/∂V for c = V·d/|V|: tangent to the sphere.
        const Vec3 dc = (sample.direction - c * axis) / axis_length;
        const double df_dc = (exponent + 1.0) / (2.0 * kPi) * exponent * std::pow(c, exponent - 1.0);
        d_direction.row(sample.leaf) += sample.geometry * df_dc * dc.transpose();
      }
    }
  }
};

}  // namespace

Status LightingModelOptions::Validate() const {
  OptionCheck check("LightingModelOptions");
  check.InOpenRange("tolerance_relative", tolerance_relative, 0, 1);
  check.InOpenRange("influence_tolerance_relative", influence_tolerance_relative, 0, 1);
  check.AtLeast("max_solver_iterations", max_solver_iterations, 1);
  check.InRange("threads", threads, 1, 1024);
  check.InRange("light_quadrature_points", light_quadrature_points, 1, 12);
  return check.ToStatus();
}

struct LightingModel::Impl {
  int channels = 1;
  // Which design entry frees what (-1: fixed).
  std::vector<int> surface_emission_entry, surface_reflectance_entry;
  std::vector<int> light_flux_entry, light_direction_entry, light_exponent_entry;
  std::vector<std::vector<LightSample>> light_samples;
  // Receivers: unshadowed samples per light (`leaf` indexes the receiver)
  // and the indirect map of solve/calculation_points.h.
  std::vector<std::vector<LightSample>> receiver_samples;
  Eigen::SparseMatrix<double, Eigen::RowMajor> receiver_indirect;
  Eigen::MatrixXd d_receiver_direct;
  std::vector<std::vector<int>> surface_leaves;
  // Warm starts: previous radiosity (leaves × channels) and influence
  // vectors (one leaves × entries block per channel).
  Eigen::MatrixXd previous_radiosity;
  std::vector<Eigen::MatrixXd> previous_influence;
  // Scratch blocks reused across evaluations (same shapes every time).
  Eigen::MatrixXd shots, d_direct, d_h;
  // Affine problems: the state at x0 and its constant derivatives.
  bool linear = false;
  bool linear_ready = false;
  Eigen::VectorXd x0;
  LightingState at_x0;
  // True while Create computes the first state: only then is progress
  // reported (later evaluations are an optimiser's inner loop).
  bool in_setup = false;
};

LightingModel::LightingModel(RadiositySolution solution, DesignSpace space,
                             const LightingModelOptions& options)
    : solution_(std::move(solution)), space_(std::move(space)), options_(options),
      impl_(std::make_unique<Impl>()) {}

LightingModel::~LightingModel() = default;

StatusOr<std::unique_ptr<LightingModel>> LightingModel::Create(
    RadiositySolution solution, DesignSpace space, const LightingModelOptions& options,
    const std::vector<CalculationPoint>& receivers) {
  RADIOPT_RETURN_IF_ERROR(options.Validate());
  if (space.scene().surfaces.size() != solution.scene().surfaces.size() ||
      space.scene().lights.size() != solution.scene().lights.size())
    return InvalidArgumentError("LightingModel: design space and solution describe different scenes");
  std::unique_ptr<LightingModel> model(
      new LightingModel(std::move(solution), std::move(space), options));
  LightingModel& m = *model;
  Impl& impl = *m.impl_;
  const Scene& scene = m.space_.scene();
  const TransportOperator& transport = m.solution_.transport();
  const ElementForest& forest = m.solution_.forest();
  const int n = transport.leaf_count();
  impl.channels = m.solution_.channels();
  // A colour-carrying design keeps three channels even on a grey start.
  for (size_t s = 0; s < scene.surfaces.size(); ++s) {
    const Rgb& e = m.space_.EmissionChroma(static_cast<int>(s));
    const Rgb& r = m.space_.ReflectanceChroma(static_cast<int>(s));
    if (e[0] != e[1] || e[1] != e[2] || r[0] != r[1] || r[1] != r[2]) impl.channels = 3;
  }

  m.leaf_area_m2_.resize(n);
  m.leaf_surface_.resize(n);
  m.leaf_normal_.resize(n);
  impl.surface_leaves.assign(scene.surfaces.size(), {});
  for (int k = 0; k < n; ++k) {
    const Element& e = forest[transport.leaves()[k]];
    m.leaf_area_m2_[k] = e.area_m2;
    m.leaf_surface_[k] = e.surface;
    m.leaf_normal_[k] = e.unit_normal;
    impl.surface_leaves[e.surface].push_back(k);
  }
  const std::vector<std::vector<int>> neighbours = forest.LeafNeighbours();
  m.leaf_neighbours_.resize(n);
  for (int k = 0; k < n; ++k)
    for (int e : neighbours[transport.leaves()[k]]) m.leaf_neighbours_[k].push_back(transport.leaf_slot(e));

  impl.surface_emission_entry.assign(scene.surfaces.size(), -1);
  impl.surface_reflectance_entry.assign(scene.surfaces.size(), -1);
  impl.light_flux_entry.assign(scene.lights.size(), -1);
  impl.light_direction_entry.assign(scene.lights.size(), -1);
  impl.light_exponent_entry.assign(scene.lights.size(), -1);
  for (size_t v = 0; v < m.space_.variables().size(); ++v) {
    const VariableSpec& spec = m.space_.variables()[v];
    const int entry = m.space_.offset(static_cast<int>(v));
    switch (spec.kind) {
      case VariableKind::kEmission: impl.surface_emission_entry[spec.target] = entry; break;
      case VariableKind::kReflectance: impl.surface_reflectance_entry[spec.target] = entry; break;
      case VariableKind::kFlux: impl.light_flux_entry[spec.target] = entry; break;
      case VariableKind::kDirection: impl.light_direction_entry[spec.target] = entry; break;
      case VariableKind::kExponent: impl.light_exponent_entry[spec.target] = entry; break;
    }
  }

  // Shadow rays to every leaf's quadrature points, once: lights never move.
  const std::vector<TriangleQuadraturePoint>& rule = TriangleQuadrature(options.light_quadrature_points);
  const RayCaster& caster = m.solution_.ray_caster();
  impl.light_samples.resize(scene.lights.size());
  for (size_t l = 0; l < scene.lights.size(); ++l) {
    const Vec3 p = scene.lights[l].position_m;
    std::vector<std::vector<LightSample>> per_leaf(n);
    ParallelFor(n, options.threads, [&](int begin, int end) {
      std::vector<Segment> segments;
      std::vector<LightSample> candidates;
      std::vector<bool> occluded;
      for (int k = begin; k < end; ++k) {
        const Element& e = forest[transport.leaves()[k]];
        segments.clear();
        candidates.clear();
        for (const TriangleQuadraturePoint& q : rule) {
          const Vec3 x = PointOnTriangle(e.triangle, q.barycentric);
          const Vec3 d = x - p;
          const double r2 = d.squaredNorm();
          const double r = std::sqrt(r2);
          const double cos_receiver = -e.unit_normal.dot(d) / r;
          if (!(cos_receiver > 0.0)) continue;
          candidates.push_back({k, q.weight * cos_receiver / r2, d / r});
          segments.push_back(Segment{p, x, -1, e.input_triangle});
        }
        caster.Occluded(segments, &occluded);
        for (size_t i = 0; i < candidates.size(); ++i)
          if (!occluded[i]) per_leaf[k].push_back(candidates[i]);
      }
    }, /*min_chunk=*/32);
    for (const std::vector<LightSample>& samples : per_leaf)
      impl.light_samples[l].insert(impl.light_samples[l].end(), samples.begin(), samples.end());
    if (options.progress)
      options.progress({"shadow rays", static_cast<int>(l) + 1, static_cast<int>(scene.lights.size()),
                        scene.lights[l].name + ": " + std::to_string(impl.light_samples[l].size()) +
                            " unshadowed samples",
                        l + 1 == scene.lights.size()});
  }

  if (!receivers.empty()) {
    // The same points, offsets and rays as ComputePointIlluminance.
    CalculationPointOptions point_options;
    point_options.threads = options.threads;
    RADIOPT_ASSIGN_OR_RETURN(impl.receiver_indirect,
                             ComputePointIndirectMap(m.solution_, receivers, point_options));
    m.receiver_count_ = static_cast<int>(receivers.size());
    impl.receiver_samples.resize(scene.lights.size());
    std::vector<Segment> segment(1);
    std::vector<bool> occluded;
    for (size_t l = 0; l < scene.lights.size(); ++l) {
      const Vec3 light_position = scene.lights[l].position_m;
      for (size_t i = 0; i < receivers.size(); ++i) {
        const CalculationPoint& p = receivers[i];
        const Vec3 d = p.position_m - light_position;
        const double r2 = d.squaredNorm();
        const double r = std::sqrt(r2);
        const double cos_receiver = -p.normal.dot(d) / r;
        if (!(cos_receiver > 0.0)) continue;
        segment[0] = Segment{p.position_m + point_options.surface_offset_m * p.normal,
                             light_position, -1, -1};
        caster.Occluded(segment, &occluded);
        if (!occluded[0])
          impl.receiver_samples[l].push_back({static_cast<int>(i), cos_receiver / r2, d / r});
      }
    }
  }

  impl.linear = m.space_.IsLinear();
  const Eigen::VectorXd x0 = m.space_.InitialPoint();
  const LightingCounters before = m.counters_;
  impl.in_setup = true;
  const Status computed = m.Compute(x0.data(), /*with_gradient=*/true);
  impl.in_setup = false;
  RADIOPT_RETURN_IF_ERROR(computed);
  m.counters_.setup_radiosity_solves = m.counters_.radiosity_solves - before.radiosity_solves;
  m.counters_.setup_influence_solves = m.counters_.influence_solves - before.influence_solves;
  m.counters_.evaluations = 0;
  m.counters_.cost_only_evaluations = 0;
  if (impl.linear) {
    impl.x0 = x0;
    impl.at_x0 = m.state_;
    impl.linear_ready = true;
  }
  m.state_x_ = x0;
  m.state_valid_ = true;
  return model;
}

StatusOr<const LightingState*> LightingModel::Evaluate(const double* x, bool with_gradient) {
  const int dim = space_.size();
  if (!space_.IsFeasible(x)) return InvalidArgumentError("LightingModel: design point outside its bounds");
  const Eigen::Map<const Eigen::VectorXd> xv(x, dim);
  if (state_valid_ && state_x_ == xv && (!with_gradient || state_.has_gradient)) return &state_;
  ++counters_.evaluations;
  if (!with_gradient) ++counters_.cost_only_evaluations;
  if (impl_->linear_ready) {
    // Affine in x: a weighted sum of the set-up's influence vectors.
    const Eigen::VectorXd dx = xv - impl_->x0;
    const LightingState& s0 = impl_->at_x0;
    state_.radiosity_lm_per_m2 = s0.radiosity_lm_per_m2 + s0.d_radiosity * dx;
    state_.illuminance_lux = s0.illuminance_lux + s0.d_illuminance * dx;
    state_.d_radiosity = s0.d_radiosity;
    state_.d_illuminance = s0.d_illuminance;
    state_.receiver_illuminance_lux = s0.receiver_illuminance_lux + s0.d_receiver_illuminance * dx;
    state_.d_receiver_illuminance = s0.d_receiver_illuminance;
    // Per channel from the set-up's influence vectors, which Compute never
    // overwrites once the model is affine.
    state_.radiosity_rgb_lm_per_m2 = s0.radiosity_rgb_lm_per_m2;
    for (int c = 0; c < impl_->channels; ++c)
      if (impl_->previous_influence[c].cols() == dim)
        state_.radiosity_rgb_lm_per_m2.col(c) += impl_->previous_influence[c] * dx;
    for (int c = impl_->channels; c < 3; ++c)
      state_.radiosity_rgb_lm_per_m2.col(c) = state_.radiosity_rgb_lm_per_m2.col(0);
    state_.has_gradient = true;
  } else {
    state_valid_ = false;
    RADIOPT_RETURN_IF_ERROR(Compute(x, with_gradient));
  }
  state_x_ = xv;
  state_valid_ = true;
  return &state_;
}

Status LightingModel::Compute(const double* x, bool with_gradient) {
  Impl& impl = *impl_;
  const Scene& scene = space_.scene();
  const TransportOperator& transport = solution_.transport();
  const int n = transport.leaf_count();
  const int dim = space_.size();
  const int channels = impl.channels;
  const Rgb& weights = LuminanceWeights();

  // Surface parameters at x.
  const size_t surfaces = scene.surfaces.size();
  std::vector<Rgb> rho(surfaces), exitance(surfaces);
  for (size_t s = 0; s < surfaces; ++s) {
    const Material& m = scene.materials[scene.surfaces[s].material];
    rho[s] = m.reflectance;
    exitance[s] = m.EmittedExitanceLmPerM2();
    const int e = impl.surface_emission_entry[s];
    if (e >= 0) exitance[s] = space_.Physical(x, space_.variable_of_entry(e)) * space_.EmissionChroma(s);
    const int r = impl.surface_reflectance_entry[s];
    if (r >= 0) rho[s] = space_.Physical(x, space_.variable_of_entry(r)) * space_.ReflectanceChroma(s);
  }
  // Lights at x: per-lumen illuminance patterns and their derivatives.
  const size_t lights = scene.lights.size();
  std::vector<double> flux(lights);
  const int receivers = receiver_count_;
  std::vector<LightPattern> at_leaves(lights), at_receivers(receivers > 0 ? lights : 0);
  for (size_t l = 0; l < lights; ++l) {
    const Light& light = scene.lights[l];
    flux[l] = light.flux_lm;
    if (impl.light_flux_entry[l] >= 0)
      flux[l] = space_.Physical(x, space_.variable_of_entry(impl.light_flux_entry[l]));
    double exponent = light.exponent;
    if (impl.light_exponent_entry[l] >= 0)
      exponent = space_.Physical(x, space_.variable_of_entry(impl.light_exponent_entry[l]));
    Vec3 axis = light.direction;
    double axis_length = 1.0;
    const int dir_entry = impl.light_direction_entry[l];
    if (dir_entry >= 0) {
      const Vec3 raw(x[dir_entry], x[dir_entry + 1], x[dir_entry + 2]);
      axis_length = raw.norm();
      axis = raw / axis_length;
    }
    const bool want_direction = with_gradient && dir_entry >= 0;
    const bool want_exponent = with_gradient && impl.light_exponent_entry[l] >= 0;
    at_leaves[l].Compute(light, impl.light_samples[l], n, axis, axis_length, exponent,
                         want_direction, want_exponent);
    if (receivers > 0)
      at_receivers[l].Compute(light, impl.receiver_samples[l], receivers, axis, axis_length,
                              exponent, want_direction, want_exponent);
  }
  // ∂(direct illuminance)/∂x of channel c, one column per design entry.
  auto direct_derivative = [&](const std::vector<LightPattern>& patterns, int c,
                               Eigen::MatrixXd* d_direct) {
    for (size_t l = 0; l < lights; ++l) {
      const double colour = scene.lights[l].color[c];
      if (const int f = impl.light_flux_entry[l]; f >= 0)
        d_direct->col(f) = colour * space_.entry_scale(f) * patterns[l].pattern;
      if (const int d = impl.light_direction_entry[l]; d >= 0)
        d_direct->middleCols(d, 3) = colour * flux[l] * patterns[l].d_direction;
      if (const int x_entry = impl.light_exponent_entry[l]; x_entry >= 0)
        d_direct->col(x_entry) =
            colour * flux[l] * space_.entry_scale(x_entry) * patterns[l].d_exponent;
    }
  };

  Eigen::VectorXd& radiosity_y = state_.radiosity_lm_per_m2;
  Eigen::VectorXd& illuminance_y = state_.illuminance_lux;
  Eigen::MatrixXd& d_radiosity_y = state_.d_radiosity;
  Eigen::MatrixXd& d_illuminance_y = state_.d_illuminance;
  state_.has_gradient = false;
  radiosity_y.setZero(n);
  illuminance_y.setZero(n);
  state_.radiosity_rgb_lm_per_m2.setZero(n, 3);
  state_.receiver_illuminance_lux.setZero(receivers);
  if (with_gradient) {
    d_radiosity_y.setZero(n, dim);
    d_illuminance_y.setZero(n, dim);
    state_.d_receiver_illuminance.setZero(receivers, dim);
  } else {
    d_radiosity_y.resize(0, 0);
    d_illuminance_y.resize(0, 0);
    state_.d_receiver_illuminance.resize(0, 0);
  }
  if (impl.previous_radiosity.rows() != n) impl.previous_radiosity = Eigen::MatrixXd::Zero(n, 3);
  impl.previous_influence.resize(3);

  for (int c = 0; c < channels; ++c) {
    // A grey solve stands for all three channels: Y of a grey value is itself.
    const double y_weight = channels == 1 ? 1.0 : weights[c];
    Eigen::VectorXd leaf_rho(n), leaf_emission(n), direct = Eigen::VectorXd::Zero(n);
    for (int k = 0; k < n; ++k) {
      leaf_rho[k] = rho[leaf_surface_[k]][c];
      leaf_emission[k] = exitance[leaf_surface_[k]][c];
    }
    for (size_t l = 0; l < lights; ++l)
      direct += flux[l] * scene.lights[l].color[c] * at_leaves[l].pattern;
    const Eigen::VectorXd rhs = leaf_emission + leaf_rho.cwiseProduct(direct);
    Eigen::VectorXd b = impl.previous_radiosity.col(c);
    double residual = 0.0;
    (void)SolveTransportSystem(transport, leaf_rho, rhs, options_.tolerance_relative,
                               options_.max_solver_iterations, &b, &residual);
    ++counters_.radiosity_solves;
    if (!(residual <= options_.tolerance_relative)) ++counters_.unconverged_radiosity_solves;
    if (!b.allFinite()) return InternalError("LightingModel: radiosity solve produced non-finite values");
    impl.previous_radiosity.col(c) = b;
    state_.radiosity_rgb_lm_per_m2.col(c) = b;
    Eigen::VectorXd h;
    transport.Apply(b, &h);
    h += direct;
    radiosity_y += y_weight * b;
    illuminance_y += y_weight * h;
    if (receivers > 0) {
      Eigen::VectorXd e = impl.receiver_indirect * b;
      for (size_t l = 0; l < lights; ++l)
        e += flux[l] * scene.lights[l].color[c] * at_receivers[l].pattern;
      state_.receiver_illuminance_lux += y_weight * e;
    }
    if (!with_gradient || dim == 0) continue;

    // Delta shots, one column per design entry.
    Eigen::MatrixXd& shots = impl.shots;
    Eigen::MatrixXd& d_direct = impl.d_direct;
    shots.setZero(n, dim);
    d_direct.setZero(n, dim);
    for (size_t s = 0; s < surfaces; ++s) {
      const int e = impl.surface_emission_entry[s];
      const int r = impl.surface_reflectance_entry[s];
      for (int k : impl.surface_leaves[s]) {
        if (e >= 0) shots(k, e) = space_.EmissionChroma(s)[c] * space_.entry_scale(e);
        if (r >= 0) shots(k, r) = space_.ReflectanceChroma(s)[c] * h[k] * space_.entry_scale(r);
      }
    }
    direct_derivative(at_leaves, c, &d_direct);
    shots += leaf_rho.asDiagonal() * d_direct;
    Eigen::MatrixXd& influence = impl.previous_influence[c];
    const BlockSolveResult influence_result =
        SolveTransportSystems(transport, leaf_rho, shots, options_.influence_tolerance_relative,
                              options_.max_solver_iterations, &influence);
    counters_.influence_solves += dim;
    if (!influence_result.converged) counters_.unconverged_influence_solves += dim;
    if (!influence.allFinite()) return InternalError("LightingModel: influence solve produced non-finite values");
    if (impl.in_setup && options_.progress)
      options_.progress({"influence factors", c + 1, channels,
                         std::to_string(dim) + " right-hand sides, " + std::to_string(n) + " leaves",
                         c + 1 == channels});
    Eigen::MatrixXd& d_h = impl.d_h;
    transport.ApplyMulti(influence, &d_h);
    d_h += d_direct;
    d_radiosity_y += y_weight * influence;
    d_illuminance_y += y_weight * d_h;
    if (receivers > 0) {
      impl.d_receiver_direct.setZero(receivers, dim);
      direct_derivative(at_receivers, c, &impl.d_receiver_direct);
      state_.d_receiver_illuminance +=
          y_weight * (impl.receiver_indirect * influence + impl.d_receiver_direct);
    }
  }
  for (int c = channels; c < 3; ++c)
    state_.radiosity_rgb_lm_per_m2.col(c) = state_.radiosity_rgb_lm_per_m2.col(0);
  state_.has_gradient = with_gradient;
  return OkStatus();
}

}  // namespace radiopt
