// Objective, penalty and barrier terms of the lighting design problem
// (objective/). Every term is a function of the lighting state (per-leaf
// photometric radiosity B and illuminance H) and of the design vector x; a
// TermFunction turns it into a ceres::FirstOrderFunction over x by the chain
// rule through the influence vectors:
//   df/dx_j = Σ_i (∂f/∂B_i ∂B_i/∂x_j + ∂f/∂H_i ∂H_i/∂x_j) + ∂f/∂x_j.
// The formulas are in docs/design.md ("Objective library"); each class documents
// its own.
//
// Thread safety: terms are immutable; TermFunction/SumFunction share a
// LightingModel and so are not thread-safe.
#ifndef RADIOPT_OBJECTIVE_TERMS_H_
#define RADIOPT_OBJECTIVE_TERMS_H_

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "radiopt/objective/lighting_model.h"

namespace radiopt {

// What a term reads.
struct TermInput {
  const LightingModel& model;  // Leaf areas, surfaces, normals, neighbours; design space.
  const LightingState& state;  // B and H per leaf at x.
  const double* x;             // The design vector.
};

// Partial derivatives of a term (sized by the caller: leaves, leaves, entries).
struct TermGradient {
  Eigen::VectorXd d_radiosity;    // ∂f/∂B_i
  Eigen::VectorXd d_illuminance;  // ∂f/∂H_i
  Eigen::VectorXd d_x;            // ∂f/∂x_j, direct
};

class ObjectiveTerm {
 public:
  virtual ~ObjectiveTerm() = default;
  // "energy", "brightness", "constraint DeskTop illuminance mean >= 500", ...
  virtual std::string name() const = 0;
  // Writes f and, when `gradient` is non-null, ADDS the partials into it
  // (zero-initialised by the caller). Returns false for a point where the
  // term is undefined (Ceres then shortens the step).
  virtual bool Evaluate(const TermInput& input, double* value, TermGradient* gradient) const = 0;
  // False for a term that reads only the design vector (energy, barrier):
  // when no evaluated term needs lighting, TermFunction/SumFunction do not
  // ask the model for a state at all (input.state is then empty).
  virtual bool NeedsLighting() const { return true; }
  // False for a term that reads only the receivers' (calculation points')
  // illuminance: when no evaluated term reads the leaves, the model skips
  // the leaves' ∂B/∂x and ∂H/∂x (their influence solves are still needed,
  // for the receivers).
  virtual bool ReadsLeafLighting() const { return NeedsLighting(); }
  // True for the bound barrier, whose weight the optimiser lowers stage by
  // stage (optimize/optimizer.h, barrier continuation).
  virtual bool IsBoundBarrier() const { return false; }
};

// f(x) = weight × term(x) over the design vector, for Ceres.
class TermFunction : public ceres::FirstOrderFunction {
 public:
  TermFunction(LightingModel* model, std::shared_ptr<const ObjectiveTerm> term, double weight);
  bool Evaluate(const double* parameters, double* cost, double* gradient) const override;
  int NumParameters() const override;

 private:
  LightingModel* model_;
  std::shared_ptr<const ObjectiveTerm> term_;
  double weight_;
};

// Σ weight_t term_t(x): what the optimiser minimises. Terms with weight 0
// are not evaluated. Remembers each term's last weighted value.
class SumFunction : public ceres::FirstOrderFunction {
 public:
  struct WeightedTerm {
    std::shared_ptr<const ObjectiveTerm> term;
    double weight = 1.0;
  };
  SumFunction(LightingModel* model, std::vector<WeightedTerm> terms);
  bool Evaluate(const double* parameters, double* cost, double* gradient) const override;
  int NumParameters() const override;

  const std::vector<WeightedTerm>& terms() const { return terms_; }
  // Changes the weight of term t (> 0: a zero-weight term is never added).
  void set_weight(size_t t, double weight) { terms_[t].weight = weight; }
  // Weighted value of each term at the last successful evaluation.
  const std::vector<double>& last_values() const { return last_values_; }

 private:
  LightingModel* model_;
  std::vector<WeightedTerm> terms_;
  mutable std::vector<double> last_values_;
};

}  // namespace radiopt

#endif  // RADIOPT_OBJECTIVE_TERMS_H_
