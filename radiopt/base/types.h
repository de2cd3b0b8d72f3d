// Small Eigen aliases and photometric helpers shared by every stage.
//
// Colour is linear RGB; photometric quantities (lux, lumens, cd/m²) are the
// luminance Y of a colour, Y = 0.2126 R + 0.7152 G + 0.0722 B (Rec. 709 /
// sRGB primaries), as docs/design.md fixes. Lengths are metres, +Y is up.
#ifndef RADIOPT_BASE_TYPES_H_
#define RADIOPT_BASE_TYPES_H_

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace radiopt {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
// Linear RGB, component-wise arithmetic.
using Rgb = Eigen::Array3d;

inline constexpr double kPi = 3.14159265358979323846;

// Rec. 709 luminance weights.
inline const Rgb& LuminanceWeights() {
  static const Rgb kWeights(0.2126, 0.7152, 0.0722);
  return kWeights;
}

// Photometric value (Y) of a linear-RGB quantity.
inline double Luminance(const Rgb& rgb) { return (rgb * LuminanceWeights()).sum(); }

}  // namespace radiopt

#endif  // RADIOPT_BASE_TYPES_H_
