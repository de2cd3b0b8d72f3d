// Illuminance at calculation points (solve/): what lighting designers call a
// calculation grid — points with normals, on a surface or in free space.
//
//   H(x) = Σ_lights I_l(θ) cos θ_x / r² V(x, l)
//        + Σ_elements F(x -> e) V(x, e) B_e                       [lux]
// The second sum walks each element tree from the root and opens an element
// while F(x -> e) B_e exceeds the threshold, with the exact point-to-polygon
// form factor (hierarchy/form_factor.h) and ray-sampled visibility. A point
// lying on a surface is lifted by `surface_offset_m` along its normal before
// rays are cast, so the surface it lies on cannot shadow it.
//
// Near field. A leaf's radiosity is its mean, but next to an edge the
// radiosity of the neighbouring surface changes within the leaf (it falls
// into a corner), and a point close to it sees that change at a large solid
// angle. So an element the walk takes whole whose longest edge exceeds
// `near_field_ratio` × its distance from the point is integrated in pieces
// (midpoint splits while a piece is still that close, at most
// `near_field_levels` times), each piece at the radiosity gathered at its
// centre y, B(y) = E + ρ H(y), H(y) the exact direct light plus a walk from
// y over the leaves at 100 × the threshold (a second, one-level final
// gather; pieces are shared by the points that see them). The element then counts with the
// weight Σ F_j V_j Y(B(y_j)) / Y(B_e) on all channels, so the indirect part
// stays a linear map of the leaf radiosities (ComputePointIndirectMap): the
// map holds these factors fixed at the solution's radiosity, as it holds the
// walk's opened elements.
//
// Thread safety: reentrant; the solution is only read.
#ifndef RADIOPT_SOLVE_CALCULATION_POINTS_H_
#define RADIOPT_SOLVE_CALCULATION_POINTS_H_

#include <Eigen/SparseCore>
#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {

struct CalculationPoint {
  std::string name;
  Vec3 position_m = Vec3::Zero();
  Vec3 normal = Vec3(0, 1, 0);  // Unit; the side that receives light.
};

struct CalculationPointOptions {
  // Open an element while F B_e > threshold_relative × (emitted flux / total
  // area), > 0.
  double threshold_relative = 1e-5;
  // Rays per element for visibility, >= 1.
  int visibility_samples = 4;
  // Lift along the normal before casting rays, in metres, >= 0.
  double surface_offset_m = 1e-6;
  // Near field (above): split an element taken whole while its longest edge
  // exceeds this multiple of its distance from the point, >= 0 (0: off,
  // each element at its mean radiosity).
  double near_field_ratio = 1.0;
  // Most splits of a near element (up to 4^levels pieces), 0..8. On the
  // EN 12464-1 office's edge points 3 gave the same errors as 2.
  int near_field_levels = 2;
  int threads = 1;

  Status Validate() const;
};

struct PointIlluminance {
  std::string name;
  Rgb direct_lux = Rgb::Zero();    // From point and spot lights.
  Rgb indirect_lux = Rgb::Zero();  // From surfaces (emitting and reflecting).
  double illuminance_lux() const { return Luminance(direct_lux + indirect_lux); }
};

// InvalidArgument for a non-unit or non-finite normal or position (naming the
// point) or bad options.
StatusOr<std::vector<PointIlluminance>> ComputePointIlluminance(
    const RadiositySolution& solution, const std::vector<CalculationPoint>& points,
    const CalculationPointOptions& options);

// The indirect part of every point as a fixed linear map of the leaf
// radiosities: indirect_Y = M B_Y, M points × leaves (TransportOperator slot
// order). Elements are opened exactly as ComputePointIlluminance opens them
// at `solution`'s radiosity; an element taken whole passes its F V to its
// leaves in proportion to their area (its radiosity is their area-weighted
// mean). objective/ uses M to follow the points as the design changes.
// Errors as ComputePointIlluminance.
StatusOr<Eigen::SparseMatrix<double, Eigen::RowMajor>> ComputePointIndirectMap(
    const RadiositySolution& solution, const std::vector<CalculationPoint>& points,
    const CalculationPointOptions& options);

}  // namespace radiopt

#endif  // RADIOPT_SOLVE_CALCULATION_POINTS_H_
