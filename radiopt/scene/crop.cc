#include "radiopt/scene/crop.h"

#include <cmath>
#include <cstdio>
#include <vector>

namespace radiopt {
namespace {

// A point this close outside a face still counts as inside: vertices of a
// room's own walls lie on the box faces up to rounding in the file.
constexpr double kFaceToleranceM = 1e-9;
// Smaller pieces are slivers from a triangle that touches the box.
constexpr double kMinPieceAreaM2 = 1e-12;

// Keeps the part of the convex polygon `in` on the side where
// sign * (p[axis] - bound) <= tolerance (Sutherland-Hodgman, one plane).
std::vector<Vec3> ClipToPlane(const std::vector<Vec3>& in, int axis, double bound, double sign) {
  std::vector<Vec3> out;
  const size_t n = in.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec3& a = in[i];
    const Vec3& b = in[(i + 1) % n];
    const double da = sign * (a[axis] - bound), db = sign * (b[axis] - bound);
    const bool a_in = da <= kFaceToleranceM, b_in = db <= kFaceToleranceM;
    if (a_in) out.push_back(a);
    if (a_in != b_in) {
      const double t = da / (da - db);
      Vec3 cut = a + t * (b - a);
      cut[axis] = bound;  // Exactly on the face, whatever the rounding.
      out.push_back(cut);
    }
  }
  return out;
}

bool Inside(const Vec3& p, const AxisAlignedBox& box) {
  for (int k = 0; k < 3; ++k)
    if (p[k] < box.min_m[k] - kFaceToleranceM || p[k] > box.max_m[k] + kFaceToleranceM)
      return false;
  return true;
}

}  // namespace

std::string ToString(const AxisAlignedBox& box) {
  char text[160];
  std::snprintf(text, sizeof text, "box (%g, %g, %g) .. (%g, %g, %g) m", box.min_m.x(),
                box.min_m.y(), box.min_m.z(), box.max_m.x(), box.max_m.y(), box.max_m.z());
  return text;
}

StatusOr<Scene> CropScene(const Scene& scene, const AxisAlignedBox& box, const std::string& context,
                          CropSummary* summary) {
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(box.min_m[k]) || !std::isfinite(box.max_m[k]) ||
        !(box.min_m[k] < box.max_m[k]))
      return Status(
          StatusCode::kInvalidArgument,
          context + ": " + ToString(box) + " must be finite with min < max on every axis");
  }
  CropSummary counts;
  Scene cropped;
  cropped.materials = scene.materials;
  for (const Surface& surface : scene.surfaces) {
    Surface kept = surface;
    kept.triangles.clear();
    for (const Triangle& t : surface.triangles) {
      if (Inside(t.p0, box) && Inside(t.p1, box) && Inside(t.p2, box)) {
        kept.triangles.push_back(t);
        ++counts.triangles_kept_whole;
        continue;
      }
      std::vector<Vec3> polygon = {t.p0, t.p1, t.p2};
      for (int k = 0; k < 3 && !polygon.empty(); ++k) {
        polygon = ClipToPlane(polygon, k, box.max_m[k], +1.0);
        if (!polygon.empty()) polygon = ClipToPlane(polygon, k, box.min_m[k], -1.0);
      }
      int pieces = 0;
      for (size_t i = 1; i + 1 < polygon.size(); ++i) {
        const Triangle piece{polygon[0], polygon[i], polygon[i + 1]};
        if (piece.AreaM2() <= kMinPieceAreaM2) continue;
        kept.triangles.push_back(piece);
        ++pieces;
      }
      ++(pieces > 0 ? counts.triangles_clipped : counts.triangles_dropped);
    }
    if (kept.triangles.empty()) {
      ++counts.surfaces_dropped;
      continue;
    }
    ++counts.surfaces_kept;
    cropped.surfaces.push_back(std::move(kept));
  }
  for (const Light& light : scene.lights) {
    if (Inside(light.position_m, box)) {
      cropped.lights.push_back(light);
      ++counts.lights_kept;
    } else {
      ++counts.lights_dropped;
    }
  }
  for (const Camera& camera : scene.cameras)
    if (Inside(camera.position_m, box)) cropped.cameras.push_back(camera);
  if (cropped.surfaces.empty())
    return Status(StatusCode::kInvalidArgument,
                  context + ": " + ToString(box) + " holds no part of any surface");
  Status valid = ValidateScene(cropped, context + " cropped to " + ToString(box));
  if (!valid.ok()) return valid;
  if (summary != nullptr) *summary = counts;
  return cropped;
}

}  // namespace radiopt
