#include "radiopt/objective/terms.h"

#include <cmath>
#include <utility>

namespace radiopt {
namespace {

// Terms that read only x (energy, barrier) are handed this empty state.
const LightingState& EmptyState() {
  static const LightingState* const kEmpty = new LightingState();
  return *kEmpty;
}

bool AllFinite(const Eigen::VectorXd& v) { return v.allFinite(); }

// Asks the model for the state only when a term needs it, for the
// influence vectors only when a gradient is wanted (a cost-only call must
// not pay for them), and for the leaves' only when a term reads leaves.
bool ObtainState(LightingModel* model, const double* x, bool need_lighting, bool need_leaves,
                 bool with_gradient, const LightingState** state) {
  if (!need_lighting) {
    *state = &EmptyState();
    return true;
  }
  StatusOr<const LightingState*> result = model->Evaluate(x, with_gradient, need_leaves);
  if (!result.ok()) return false;
  *state = *result;
  if (with_gradient && !(*state)->has_gradient) return false;
  if (with_gradient && need_leaves && !(*state)->has_leaf_gradient) return false;
  return true;
}

TermGradient ZeroGradient(const LightingModel& model, bool need_lighting) {
  TermGradient g;
  const int leaves = need_lighting ? model.leaf_count() : 0;
  g.d_radiosity = Eigen::VectorXd::Zero(leaves);
  g.d_illuminance = Eigen::VectorXd::Zero(leaves);
  g.d_x = Eigen::VectorXd::Zero(model.space().size());
  return g;
}

// gradient = d_B^T ∂B/∂x + d_H^T ∂H/∂x + d_x (one product per matrix for
// all terms; skipped when a partial is identically zero, e.g. an
// illuminance goal has no ∂f/∂B).
bool Assemble(const LightingState& state, const TermGradient& partials, bool need_lighting,
              bool need_leaves, double* gradient) {
  Eigen::Map<Eigen::VectorXd> g(gradient, partials.d_x.size());
  g = partials.d_x;
  if (need_lighting && !need_leaves) {
    // The terms promised not to read leaves: partials there would be lost.
    if (!partials.d_radiosity.isZero(0.0) || !partials.d_illuminance.isZero(0.0)) return false;
  } else if (need_lighting) {
    const Eigen::Index leaves = partials.d_radiosity.size();
    if (state.d_radiosity.rows() != leaves || state.d_illuminance.rows() != leaves ||
        state.d_radiosity.cols() != g.size() || state.d_illuminance.cols() != g.size()) {
      return false;
    }
    if (!partials.d_radiosity.isZero(0.0)) {
      g.noalias() += state.d_radiosity.transpose() * partials.d_radiosity;
    }
    if (!partials.d_illuminance.isZero(0.0)) {
      g.noalias() += state.d_illuminance.transpose() * partials.d_illuminance;
    }
  }
  return g.allFinite();
}

}  // namespace

TermFunction::TermFunction(LightingModel* model, std::shared_ptr<const ObjectiveTerm> term,
                           double weight)
    : model_(model), term_(std::move(term)), weight_(weight) {}

int TermFunction::NumParameters() const { return model_->space().size(); }

bool TermFunction::Evaluate(const double* parameters, double* cost, double* gradient) const {
  const int n = NumParameters();
  if (weight_ == 0.0) {  // Not evaluated at all.
    *cost = 0.0;
    if (gradient != nullptr) Eigen::Map<Eigen::VectorXd>(gradient, n).setZero();
    return true;
  }
  const bool need_lighting = term_->NeedsLighting();
  const bool need_leaves = need_lighting && term_->ReadsLeafLighting();
  const LightingState* state = nullptr;
  if (!ObtainState(model_, parameters, need_lighting, need_leaves, gradient != nullptr, &state))
    return false;
  const TermInput input{*model_, *state, parameters};
  double value = 0.0;
  TermGradient partials;
  if (gradient != nullptr) partials = ZeroGradient(*model_, need_lighting);
  if (!term_->Evaluate(input, &value, gradient != nullptr ? &partials : nullptr)) return false;
  if (!std::isfinite(value)) return false;
  if (gradient != nullptr) {
    if (!AllFinite(partials.d_radiosity) || !AllFinite(partials.d_illuminance) ||
        !AllFinite(partials.d_x)) {
      return false;
    }
    if (!Assemble(*state, partials, need_lighting, need_leaves, gradient)) return false;
    Eigen::Map<Eigen::VectorXd>(gradient, n) *= weight_;
  }
  *cost = weight_ * value;
  return std::isfinite(*cost);
}

SumFunction::SumFunction(LightingModel* model, std::vector<WeightedTerm> terms)
    : model_(model), terms_(std::move(terms)), last_values_(terms_.size(), 0.0) {}

int SumFunction::NumParameters() const { return model_->space().size(); }

bool SumFunction::Evaluate(const double* parameters, double* cost, double* gradient) const {
  bool need_lighting = false, need_leaves = false;
  for (const WeightedTerm& t : terms_) {
    if (t.weight == 0.0 || !t.term->NeedsLighting()) continue;
    need_lighting = true;
    if (t.term->ReadsLeafLighting()) need_leaves = true;
  }
  const LightingState* state = nullptr;
  if (!ObtainState(model_, parameters, need_lighting, need_leaves, gradient != nullptr, &state))
    return false;
  const TermInput input{*model_, *state, parameters};

  // Weighted partials of all terms are accumulated first, so the chain
  // rule through the influence matrices runs once, not once per term.
  TermGradient total, partials;
  if (gradient != nullptr) {
    total = ZeroGradient(*model_, need_lighting);
    partials = ZeroGradient(*model_, need_lighting);
  }
  std::vector<double> values(terms_.size(), 0.0);
  double sum = 0.0;
  for (size_t t = 0; t < terms_.size(); ++t) {
    const double weight = terms_[t].weight;
    if (weight == 0.0) continue;
    double value = 0.0;
    if (gradient != nullptr) {
      partials.d_radiosity.setZero();
      partials.d_illuminance.setZero();
      partials.d_x.setZero();
    }
    if (!terms_[t].term->Evaluate(input, &value, gradient != nullptr ? &partials : nullptr)) {
      return false;
    }
    if (!std::isfinite(value)) return false;
    values[t] = weight * value;
    sum += values[t];
    if (gradient != nullptr) {
      total.d_radiosity += weight * partials.d_radiosity;
      total.d_illuminance += weight * partials.d_illuminance;
      total.d_x += weight * partials.d_x;
    }
  }
  if (!std::isfinite(sum)) return false;
  if (gradient != nullptr) {
    if (!AllFinite(total.d_radiosity) || !AllFinite(total.d_illuminance) || !AllFinite(total.d_x)) {
      return false;
    }
    if (!Assemble(*state, total, need_lighting, need_leaves, gradient)) return false;
  }
  *cost = sum;
  last_values_ = std::move(values);
  return true;
}

}  // namespace radiopt
