#include "radiopt/objective/lighting_model.h"

#include <cmath>
#include <sstream>

#include "radiopt/base/option_check.h"
#include "radiopt/base/parallel.h"
#include "radiopt/solve/block_solver.h"
#include "radiopt/solve/calculation_points.h"

namespace radiopt {
namespace {

// out = in × T or in × Tᵀ for the tangent map T (entries × solve columns),
// which has one nonzero per scalar entry (a 1) and a 3 × 2 block per
// direction: a few column copies and axpys instead of dense products (on
// the default goals these were 13 000 × 20 × 17 multiply-adds each).
enum class TangentSide { kToSolveColumns, kToEntries };
void ApplyTangentMap(const Eigen::MatrixXd& tangent, TangentSide side,
                     const Eigen::Ref<const Eigen::MatrixXd>& in, Eigen::Ref<Eigen::MatrixXd> out) {
  const bool to_solve = side == TangentSide::kToSolveColumns;
  const Eigen::Index outputs = to_solve ? tangent.cols() : tangent.rows();
  const Eigen::Index inputs = to_solve ? tangent.rows() : tangent.cols();
  for (Eigen::Index o = 0; o < outputs; ++o) {
    bool first = true;
    for (Eigen::Index i = 0; i < inputs; ++i) {
      const double w = to_solve ? tangent(i, o) : tangent(o, i);
      if (w == 0.0) continue;
      if (first && w == 1.0) {
        out.col(o) = in.col(i);
      } else if (first) {
        out.col(o) = w * in.col(i);
      } else {
        out.col(o) += w * in.col(i);
      }
      first = false;
    }
    if (first) out.col(o).setZero();
  }
}

}  // namespace

Status LightingModelOptions::Validate() const {
  OptionCheck check("LightingModelOptions");
  check.InOpenRange("tolerance_relative", tolerance_relative, 0, 1);
  check.InOpenRange("influence_tolerance_relative", influence_tolerance_relative, 0, 1);
  check.AtLeast("max_solver_iterations", max_solver_iterations, 1);
  check.InRange("threads", threads, 1, 1024);
  return check.ToStatus();
}

struct LightingModel::Impl {
  int channels = 1;
  // Which design entry frees what (-1: fixed).
  std::vector<int> surface_emission_entry, surface_reflectance_entry;
  std::vector<int> light_flux_entry, light_direction_entry, light_exponent_entry;
  // Receivers: their direct-light samples (the kernel's, one per point and
  // light) and the indirect map of solve/calculation_points.h. The leaves'
  // samples are the solution's (RadiositySolution::direct_light()).
  DirectLightQuadrature receiver_light;
  Eigen::SparseMatrix<double, Eigen::RowMajor> receiver_indirect;
  Eigen::MatrixXd d_receiver_direct;
  // Warm starts: previous radiosity (leaves × channels) and K times it
  // (the channels' block solve returns it: H = K B + H^lights without a
  // traversal, and the next solve starts without one), and the influence
  // vectors (one leaves × entries block per channel).
  Eigen::MatrixXd previous_radiosity, previous_k_radiosity;
  // Leaves × (channels · solve columns): the solved block, before Tᵀ, and
  // K times it (the block solver's last traversal: it warm-starts the next
  // solve without a traversal and gives ∂H = K ∂B without one).
  Eigen::MatrixXd previous_influence, previous_k_influence;
  // The last solves' blocks, whose least-residual combination starts the
  // next solve (solve/block_solver.h).
  WarmStartHistory radiosity_history, influence_history;
  // Per entry its solve column; a direction's first entry holds -(q + 1)
  // for its two tangent columns q, q + 1 and its other entries -1.
  std::vector<int> solve_column;
  int solve_columns = 0;
  std::vector<Vec3> tangent_reference;  // Per light, for its aim's tangent basis.
  Eigen::MatrixXd tangent_map, reduced_shots;
  // Scratch blocks reused across evaluations (same shapes every time).
  Eigen::MatrixXd shots, d_direct, d_h, rho_block, h_block, influence_y, k_influence_y;
  Eigen::MatrixXd channel_rhs, channel_direct;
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
    : solution_(std::move(solution)),
      space_(std::move(space)),
      options_(options),
      impl_(std::make_unique<Impl>()) {}

LightingModel::~LightingModel() = default;

StatusOr<std::unique_ptr<LightingModel>> LightingModel::Create(
    RadiositySolution solution, DesignSpace space, const LightingModelOptions& options,
    const std::vector<CalculationPoint>& receivers) {
  RADIOPT_RETURN_IF_ERROR(options.Validate());
  if (space.scene().surfaces.size() != solution.scene().surfaces.size() ||
      space.scene().lights.size() != solution.scene().lights.size())
    return InvalidArgumentError(
        "LightingModel: design space and solution describe different scenes");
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
  for (int k = 0; k < n; ++k) {
    const Element& e = forest[transport.leaves()[k]];
    m.leaf_area_m2_[k] = e.area_m2;
    m.leaf_surface_[k] = e.surface;
    m.leaf_normal_[k] = e.unit_normal;
  }
  const std::vector<std::vector<int>> neighbours = forest.LeafNeighbours();
  m.leaf_neighbours_.resize(n);
  for (int k = 0; k < n; ++k)
    for (int e : neighbours[transport.leaves()[k]])
      m.leaf_neighbours_[k].push_back(transport.leaf_slot(e));

  impl.surface_emission_entry.assign(scene.surfaces.size(), -1);
  impl.surface_reflectance_entry.assign(scene.surfaces.size(), -1);
  impl.light_flux_entry.assign(scene.lights.size(), -1);
  impl.light_direction_entry.assign(scene.lights.size(), -1);
  impl.light_exponent_entry.assign(scene.lights.size(), -1);
  for (size_t v = 0; v < m.space_.variables().size(); ++v) {
    const VariableSpec& spec = m.space_.variables()[v];
    const int entry = m.space_.offset(static_cast<int>(v));
    switch (spec.kind) {
      case VariableKind::kEmission:
        impl.surface_emission_entry[spec.target] = entry;
        break;
      case VariableKind::kReflectance:
        impl.surface_reflectance_entry[spec.target] = entry;
        break;
      case VariableKind::kFlux:
        impl.light_flux_entry[spec.target] = entry;
        break;
      case VariableKind::kDirection:
        impl.light_direction_entry[spec.target] = entry;
        break;
      case VariableKind::kExponent:
        impl.light_exponent_entry[spec.target] = entry;
        break;
    }
  }

  impl.solve_column.assign(m.space_.size(), -1);
  impl.tangent_reference.assign(scene.lights.size(), Vec3::Zero());
  for (int j = 0; j < m.space_.size(); ++j) {
    const VariableSpec& spec = m.space_.variables()[m.space_.variable_of_entry(j)];
    if (spec.kind != VariableKind::kDirection) {
      impl.solve_column[j] = impl.solve_columns++;
    } else if (j == m.space_.offset(m.space_.variable_of_entry(j))) {
      impl.solve_column[j] = -impl.solve_columns - 1;
      impl.solve_columns += 2;
      impl.tangent_reference[spec.target] = scene.lights[spec.target].direction.unitOrthogonal();
    }
  }

  if (!receivers.empty()) {
    // The same points, offsets and rays as ComputePointIlluminance.
    CalculationPointOptions point_options;
    point_options.threads = options.threads;
    RADIOPT_ASSIGN_OR_RETURN(impl.receiver_indirect,
                             ComputePointIndirectMap(m.solution_, receivers, point_options));
    m.receiver_count_ = static_cast<int>(receivers.size());
    std::vector<Vec3> positions, normals;
    for (const CalculationPoint& p : receivers) {
      positions.push_back(p.position_m);
      normals.push_back(p.normal);
    }
    impl.receiver_light =
        DirectLightQuadrature::ForPoints(scene, m.solution_.ray_caster(), positions, normals,
                                         point_options.surface_offset_m, options.threads);
  }
  // Warm start from the solution: at the initial design the first solve
  // then only confirms it.
  impl.previous_radiosity = m.solution_.leaf_radiosity().leftCols(impl.channels);

  impl.linear = m.space_.IsLinear();
  const Eigen::VectorXd x0 = m.space_.InitialPoint();
  const LightingCounters before = m.counters_;
  impl.in_setup = true;
  const Status computed = m.Compute(x0.data(), /*with_gradient=*/true, /*leaf_gradient=*/true);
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

StatusOr<const LightingState*> LightingModel::Evaluate(const double* x, bool with_gradient,
                                                       bool leaf_gradient) {
  const int dim = space_.size();
  if (!space_.IsFeasible(x))
    return InvalidArgumentError("LightingModel: design point outside its bounds");
  const Eigen::Map<const Eigen::VectorXd> xv(x, dim);
  // Whether a stored state answers this call: its gradient, and the
  // leaves' if asked for.
  auto serves = [&](const LightingState& s) {
    return !with_gradient || (s.has_gradient && (!leaf_gradient || s.has_leaf_gradient));
  };
  if (state_valid_ && state_x_ == xv && serves(state_)) return &state_;
  if (earlier_valid_ && earlier_x_ == xv && serves(earlier_)) {
    // Back to the point before (a line search's best trial, a run's start
    // after its end): the two states trade places, no solve.
    std::swap(state_, earlier_);
    std::swap(state_x_, earlier_x_);
    std::swap(state_valid_, earlier_valid_);
    return &state_;
  }
  // The current state becomes the earlier one; the new one is computed in
  // the earlier one's storage (the same shapes, so no allocation).
  if (state_valid_) {
    std::swap(state_, earlier_);
    std::swap(state_x_, earlier_x_);
    earlier_valid_ = true;
    state_valid_ = false;
  }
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
      // (Affine designs have no directions: solve columns are entries.)
      if (impl_->previous_influence.cols() == impl_->channels * dim)
        state_.radiosity_rgb_lm_per_m2.col(c) +=
            impl_->previous_influence.middleCols(c * dim, dim) * dx;
    for (int c = impl_->channels; c < 3; ++c)
      state_.radiosity_rgb_lm_per_m2.col(c) = state_.radiosity_rgb_lm_per_m2.col(0);
    state_.has_gradient = state_.has_leaf_gradient = true;
  } else {
    state_valid_ = false;
    RADIOPT_RETURN_IF_ERROR(Compute(x, with_gradient, leaf_gradient));
  }
  state_x_ = xv;
  state_valid_ = true;
  return &state_;
}

Status LightingModel::Compute(const double* x, bool with_gradient, bool leaf_gradient) {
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
    if (e >= 0)
      exitance[s] = space_.Physical(x, space_.variable_of_entry(e)) * space_.EmissionChroma(s);
    const int r = impl.surface_reflectance_entry[s];
    if (r >= 0)
      rho[s] = space_.Physical(x, space_.variable_of_entry(r)) * space_.ReflectanceChroma(s);
  }
  // Lights at x: per-lumen illuminance patterns and their derivatives.
  const size_t lights = scene.lights.size();
  std::vector<double> flux(lights);
  const int receivers = receiver_count_;
  std::vector<DirectLightPattern> at_leaves(lights), at_receivers(receivers > 0 ? lights : 0);
  const DirectLightQuadrature& leaf_light = solution_.direct_light();
  for (size_t l = 0; l < lights; ++l) {
    const Light& light = scene.lights[l];
    flux[l] = light.flux_lm;
    if (impl.light_flux_entry[l] >= 0)
      flux[l] = space_.Physical(x, space_.variable_of_entry(impl.light_flux_entry[l]));
    double exponent = light.exponent;
    if (impl.light_exponent_entry[l] >= 0)
      exponent = space_.Physical(x, space_.variable_of_entry(impl.light_exponent_entry[l]));
    LightBeam beam = LightBeam::FromLight(light);
    beam.exponent = exponent;
    const int dir_entry = impl.light_direction_entry[l];
    if (dir_entry >= 0) {
      const Vec3 raw(x[dir_entry], x[dir_entry + 1], x[dir_entry + 2]);
      beam.axis_length = raw.norm();
      beam.axis = raw / beam.axis_length;
    }
    const bool want_direction = with_gradient && dir_entry >= 0;
    const bool want_exponent = with_gradient && impl.light_exponent_entry[l] >= 0;
    leaf_light.Pattern(static_cast<int>(l), light, beam, want_direction, want_exponent,
                       options_.threads, &at_leaves[l]);
    if (receivers > 0)
      impl.receiver_light.Pattern(static_cast<int>(l), light, beam, want_direction, want_exponent,
                                  options_.threads, &at_receivers[l]);
  }
  // ∂(direct illuminance)/∂x of channel c on `rows` receivers from `begin`,
  // one column per design entry (the light entries' columns; the others
  // are left as they are).
  auto direct_derivative = [&](const std::vector<DirectLightPattern>& patterns, int c, int begin,
                               int rows, Eigen::Ref<Eigen::MatrixXd> d_direct) {
    for (size_t l = 0; l < lights; ++l) {
      const double colour = scene.lights[l].color[c];
      if (const int f = impl.light_flux_entry[l]; f >= 0)
        d_direct.col(f) =
            colour * space_.entry_scale(f) * patterns[l].lux_per_lm.segment(begin, rows);
      if (const int d = impl.light_direction_entry[l]; d >= 0)
        d_direct.middleCols(d, 3) = colour * flux[l] * patterns[l].d_axis.middleRows(begin, rows);
      if (const int x_entry = impl.light_exponent_entry[l]; x_entry >= 0)
        d_direct.col(x_entry) = colour * flux[l] * space_.entry_scale(x_entry) *
                                patterns[l].d_exponent.segment(begin, rows);
    }
  };

  Eigen::VectorXd& radiosity_y = state_.radiosity_lm_per_m2;
  Eigen::VectorXd& illuminance_y = state_.illuminance_lux;
  Eigen::MatrixXd& d_radiosity_y = state_.d_radiosity;
  Eigen::MatrixXd& d_illuminance_y = state_.d_illuminance;
  state_.has_gradient = state_.has_leaf_gradient = false;
  const bool leaf_derivatives = with_gradient && leaf_gradient;
  radiosity_y.setZero(n);
  illuminance_y.setZero(n);
  state_.radiosity_rgb_lm_per_m2.setZero(n, 3);
  state_.receiver_illuminance_lux.setZero(receivers);
  // Every leaf column is written below (ApplyTangentMap).
  d_radiosity_y.resize(leaf_derivatives ? n : 0, leaf_derivatives ? dim : 0);
  d_illuminance_y.resize(leaf_derivatives ? n : 0, leaf_derivatives ? dim : 0);
  if (with_gradient)
    state_.d_receiver_illuminance.setZero(receivers, dim);
  else
    state_.d_receiver_illuminance.resize(0, 0);
  if (impl.previous_radiosity.rows() != n || impl.previous_radiosity.cols() != channels)
    impl.previous_radiosity = Eigen::MatrixXd::Zero(n, channels);
  // Per channel: reflectance, and the irradiance the reflectance shots need.
  Eigen::MatrixXd& rho_block = impl.rho_block;
  Eigen::MatrixXd& h_block = impl.h_block;
  rho_block.resize(n, channels);
  h_block.resize(n, channels);

  // The channels' systems (I − diag ρ_c K) B_c = E_c + ρ_c H^lights_c
  // (SolveChannel's) as one block: one traversal of the links per sweep for
  // all channels, and H = K B + H^lights from the solver's last traversal.
  Eigen::MatrixXd& channel_rhs = impl.channel_rhs;
  Eigen::MatrixXd& channel_direct = impl.channel_direct;
  channel_rhs.resize(n, channels);
  channel_direct.setZero(n, channels);
  for (int c = 0; c < channels; ++c) {
    for (int k = 0; k < n; ++k) {
      rho_block(k, c) = rho[leaf_surface_[k]][c];
      channel_rhs(k, c) = exitance[leaf_surface_[k]][c];
    }
    for (size_t l = 0; l < lights; ++l)
      channel_direct.col(c) += flux[l] * scene.lights[l].color[c] * at_leaves[l].lux_per_lm;
    channel_rhs.col(c) += rho_block.col(c).cwiseProduct(channel_direct.col(c));
  }
  std::vector<int> channel_of(channels);
  for (int c = 0; c < channels; ++c) channel_of[c] = c;
  // Not for a cost-only evaluation (finite differences, a cost-only line
  // search): started from the last solution alone, as before, the solve
  // errors of nearby points are alike and cancel in their differences; from
  // the history's prediction they do not (a central difference of step 1e-6
  // then saw the 1e-12 solve tolerance as 2e-4 relative gradient error).
  if (with_gradient && impl.previous_k_radiosity.rows() == n)
    impl.radiosity_history.Improve(rho_block, channel_of, channel_rhs, options_.threads,
                                   &impl.previous_radiosity, &impl.previous_k_radiosity);
  const BlockSolveResult solved =
      SolveTransportSystems(transport, rho_block, channel_of, channel_rhs,
                            options_.tolerance_relative, options_.max_solver_iterations,
                            &impl.previous_radiosity, options_.threads, &impl.previous_k_radiosity);
  impl.radiosity_history.Record(impl.previous_radiosity, impl.previous_k_radiosity,
                                options_.threads);
  counters_.radiosity_solves += channels;
  counters_.radiosity_iterations += solved.iterations;
  for (int c = 0; c < channels; ++c)
    if (!(solved.relative_residuals[c] <= options_.tolerance_relative))
      ++counters_.unconverged_radiosity_solves;
  if (!impl.previous_radiosity.allFinite())
    return InternalError("LightingModel: radiosity solve produced non-finite values");
  for (int c = 0; c < channels; ++c) {
    // A grey solve stands for all three channels: Y of a grey value is itself.
    const double y_weight = channels == 1 ? 1.0 : weights[c];
    const auto b = impl.previous_radiosity.col(c);
    h_block.col(c) = impl.previous_k_radiosity.col(c) + channel_direct.col(c);
    state_.radiosity_rgb_lm_per_m2.col(c) = b;
    radiosity_y += y_weight * b;
    illuminance_y += y_weight * h_block.col(c);
    if (receivers > 0)
      for (size_t l = 0; l < lights; ++l)
        state_.receiver_illuminance_lux +=
            (y_weight * flux[l] * scene.lights[l].color[c]) * at_receivers[l].lux_per_lm;
  }
  // M is the same for every channel: applied once, to B in Y.
  if (receivers > 0) state_.receiver_illuminance_lux += impl.receiver_indirect * radiosity_y;

  if (with_gradient && dim > 0) {
    const int columns = channels * dim;
    // A spot's or luminaire's aim is a unit vector: ∂H/∂V is tangent to the
    // sphere (its component along V vanishes), so the three columns of a
    // direction span two dimensions. The block solves shots × T instead,
    // where T maps entries to solve columns (the identity for scalar
    // entries, a tangent basis B of V for a direction); as S = S T Tᵀ, the
    // influence vectors are X Tᵀ exactly.
    Eigen::MatrixXd& tangent = impl.tangent_map;
    tangent.setZero(dim, impl.solve_columns);
    for (int j = 0; j < dim; ++j)
      if (impl.solve_column[j] >= 0) tangent(j, impl.solve_column[j]) = 1.0;
    for (size_t l = 0; l < lights; ++l) {
      const int d = impl.light_direction_entry[l];
      if (d < 0) continue;
      const Vec3 raw(x[d], x[d + 1], x[d + 2]);
      const Vec3 axis = raw.normalized();
      Vec3& reference = impl.tangent_reference[l];
      // The basis follows the aim continuously (warm starts stay valid);
      // a new reference only if the aim has turned nearly onto it.
      if ((reference - reference.dot(axis) * axis).norm() < 0.3) {
        reference = axis.unitOrthogonal();
        // Earlier blocks hold this aim's columns in the old basis.
        impl.influence_history.Clear();
      }
      const Vec3 b1 = (reference - reference.dot(axis) * axis).normalized();
      const Vec3 b2 = axis.cross(b1);
      const int q = impl.solve_column[d] < 0 ? -impl.solve_column[d] - 1 : impl.solve_column[d];
      tangent.block(d, q, 3, 1) = b1;
      tangent.block(d, q + 1, 3, 1) = b2;
    }
    const int solve_columns = channels * impl.solve_columns;
    // Delta shots, one column per design entry and channel (channel c's
    // entries in columns c·dim ...), all channels solved as one block, and
    // shots × T: row by row, so in parallel chunks of leaves.
    Eigen::MatrixXd& shots = impl.shots;
    // ∂H^lights/∂x in Y: the same for every channel's K (see below).
    Eigen::MatrixXd& d_direct_y = impl.d_h;
    Eigen::MatrixXd& d_direct_c = impl.d_direct;  // One channel's, rewritten per channel.
    Eigen::MatrixXd& reduced = impl.reduced_shots;
    shots.resize(n, columns);
    d_direct_y.resize(leaf_derivatives ? n : 0, dim);
    d_direct_c.resize(n, dim);
    reduced.resize(n, solve_columns);
    ParallelFor(n, options_.threads, [&](int begin, int end) {
      const int rows = end - begin;
      shots.middleRows(begin, rows).setZero();
      if (leaf_derivatives) d_direct_y.middleRows(begin, rows).setZero();
      d_direct_c.middleRows(begin, rows).setZero();
      for (int c = 0; c < channels; ++c) {
        auto shots_c = shots.block(begin, c * dim, rows, dim);
        for (int k = begin; k < end; ++k) {
          const int s = leaf_surface_[k];
          const int e = impl.surface_emission_entry[s];
          const int r = impl.surface_reflectance_entry[s];
          if (e >= 0) shots_c(k - begin, e) = space_.EmissionChroma(s)[c] * space_.entry_scale(e);
          if (r >= 0)
            shots_c(k - begin, r) =
                space_.ReflectanceChroma(s)[c] * h_block(k, c) * space_.entry_scale(r);
        }
        // The light entries' columns are rewritten for each channel, the
        // others stay zero.
        auto d_direct_rows = d_direct_c.middleRows(begin, rows);
        direct_derivative(at_leaves, c, begin, rows, d_direct_rows);
        shots_c += rho_block.col(c).segment(begin, rows).asDiagonal() * d_direct_rows;
        if (leaf_derivatives)
          d_direct_y.middleRows(begin, rows) += (channels == 1 ? 1.0 : weights[c]) * d_direct_rows;
        ApplyTangentMap(tangent, TangentSide::kToSolveColumns, shots_c,
                        reduced.block(begin, c * impl.solve_columns, rows, impl.solve_columns));
      }
    });
    std::vector<int> rho_column(solve_columns);
    for (int q = 0; q < solve_columns; ++q) rho_column[q] = q / impl.solve_columns;
    Eigen::MatrixXd& influence = impl.previous_influence;
    impl.influence_history.Improve(rho_block, rho_column, reduced, options_.threads, &influence,
                                   &impl.previous_k_influence);
    const BlockSolveResult influence_result = SolveTransportSystems(
        transport, rho_block, rho_column, reduced, options_.influence_tolerance_relative,
        options_.max_solver_iterations, &influence, options_.threads, &impl.previous_k_influence);
    impl.influence_history.Record(influence, impl.previous_k_influence, options_.threads);
    counters_.influence_solves += solve_columns;
    counters_.influence_iterations += influence_result.iterations;
    if (!influence_result.converged) counters_.unconverged_influence_solves += solve_columns;
    if (!influence.allFinite())
      return InternalError("LightingModel: influence solve produced non-finite values");
    if (impl.in_setup && options_.progress)
      options_.progress(
          {"influence factors", 1, 1,
           std::to_string(solve_columns) + " right-hand sides, " + std::to_string(n) + " leaves",
           true});
    // K and M are the same for every channel: combine the channels into Y
    // first (∂H from the solver's K X, K being linear), then map the solve
    // columns to entries.
    const Eigen::MatrixXd& k_influence = impl.previous_k_influence;
    Eigen::MatrixXd& influence_y = impl.influence_y;
    Eigen::MatrixXd& k_influence_y = impl.k_influence_y;
    influence_y.resize(n, impl.solve_columns);
    k_influence_y.resize(leaf_derivatives ? n : 0, impl.solve_columns);
    ParallelFor(n, options_.threads, [&](int begin, int end) {
      const int rows = end - begin;
      auto y = influence_y.middleRows(begin, rows);
      y.setZero();
      for (int c = 0; c < channels; ++c) {
        const double y_weight = channels == 1 ? 1.0 : weights[c];
        y += y_weight * influence.block(begin, c * impl.solve_columns, rows, impl.solve_columns);
      }
      // The receivers need only the Y influence vectors (M ∂B below).
      if (!leaf_derivatives) return;
      auto k_y = k_influence_y.middleRows(begin, rows);
      k_y.setZero();
      for (int c = 0; c < channels; ++c) {
        const double y_weight = channels == 1 ? 1.0 : weights[c];
        k_y +=
            y_weight * k_influence.block(begin, c * impl.solve_columns, rows, impl.solve_columns);
      }
      ApplyTangentMap(tangent, TangentSide::kToEntries, y, d_radiosity_y.middleRows(begin, rows));
      ApplyTangentMap(tangent, TangentSide::kToEntries, k_y,
                      d_illuminance_y.middleRows(begin, rows));
      d_illuminance_y.middleRows(begin, rows) += d_direct_y.middleRows(begin, rows);
    });
    if (receivers > 0) {
      // M on the solve columns (fewer than the entries), then Tᵀ. Row-major,
      // so each stored entry of M reads one contiguous row.
      const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> y_rows =
          influence_y;
      // Row-major too, so each entry's row update is contiguous; receivers
      // in parallel chunks, each row summed in the same order on any thread
      // count (M is about half dense on the default goals' table grid).
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> indirect_rows(
          receivers, impl.solve_columns);
      ParallelFor(
          receivers, options_.threads,
          [&](int begin, int end) {
            indirect_rows.middleRows(begin, end - begin).noalias() =
                impl.receiver_indirect.middleRows(begin, end - begin) * y_rows;
          },
          /*min_chunk=*/4);
      const Eigen::MatrixXd indirect = indirect_rows;
      ApplyTangentMap(tangent, TangentSide::kToEntries, indirect, state_.d_receiver_illuminance);
      for (int c = 0; c < channels; ++c) {
        const double y_weight = channels == 1 ? 1.0 : weights[c];
        impl.d_receiver_direct.setZero(receivers, dim);
        direct_derivative(at_receivers, c, 0, receivers, impl.d_receiver_direct);
        state_.d_receiver_illuminance += y_weight * impl.d_receiver_direct;
      }
    }
  }
  for (int c = channels; c < 3; ++c)
    state_.radiosity_rgb_lm_per_m2.col(c) = state_.radiosity_rgb_lm_per_m2.col(0);
  state_.has_gradient = with_gradient;
  state_.has_leaf_gradient = leaf_derivatives;
  return OkStatus();
}

}  // namespace radiopt
