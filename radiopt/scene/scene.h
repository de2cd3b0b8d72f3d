// The Scene: what radiopt lights. First stage of the pipeline
// (glTF / builder -> Scene -> hierarchy/ -> solve/ -> ...).
//
// A Scene holds named surface groups made of flat triangles, their diffuse
// materials (linear-RGB reflectance and emission), point and spot lights, and
// cameras. Units (docs/design.md): metres, +Y up; emission is stored as the
// luminance of the surface in cd/m² (glTF emissiveFactor × emissiveStrength)
// and its exitance is E = π × luminance in lm/m²; a light's output is its
// photometric flux in lumens with a colour of unit luminance.
//
// Spot light intensity (Kawai, Painter & Cohen 1993, normalised so that the
// total flux does not depend on the exponent n):
//   I(θ) = Φ (n + 1) / (2π) cos^n θ   for θ < 90°, else 0     [cd]
// Point light: I = Φ / (4π).
// Photometric light (an IES LM-63 or EULUMDAT file, photometry/): the file's
// table T(C, γ) scaled to the light's flux,
//   I(w) = Φ / Φ_T × T(C(w), γ(w))   [cd],  Φ_T = the table's integrated flux,
// with γ measured from `direction` (the luminaire's nadir, the node's −Z) and
// C counter-clockwise seen from above from the C0 axis (the node's +X).
//
// Example (a renderer handing radiopt its own geometry):
//   SceneBuilder b;
//   int grey = b.AddMaterial("grey", Rgb(0.5, 0.5, 0.5));
//   b.AddQuad("Floor", grey, {0,0,0}, {1,0,0}, {0,0,-1});
//   b.AddSpotLight("Spot", {0.5, 2, -0.5}, {0, -1, 0}, /*exponent=*/10,
//                  /*flux_lm=*/1000);
//   StatusOr<Scene> scene = std::move(b).Build();
//
// Thread safety: a Scene is a value; const access from many threads is safe.
#ifndef RADIOPT_SCENE_SCENE_H_
#define RADIOPT_SCENE_SCENE_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/base/types.h"
#include "radiopt/photometry/photometric_table.h"

namespace radiopt {

// A flat triangle. Its front side is the one from which p0, p1, p2 run
// counter-clockwise (glTF's convention); a Surface is one-sided (see Surface
// for double-sided ones).
struct Triangle {
  Vec3 p0 = Vec3::Zero(), p1 = Vec3::Zero(), p2 = Vec3::Zero();

  Vec3 Centroid() const { return (p0 + p1 + p2) / 3.0; }
  // Unnormalised normal: its length is twice the area.
  Vec3 ScaledNormal() const { return (p1 - p0).cross(p2 - p0); }
  Vec3 Normal() const { return ScaledNormal().normalized(); }
  double AreaM2() const { return 0.5 * ScaledNormal().norm(); }
  const Vec3& vertex(int k) const { return k == 0 ? p0 : (k == 1 ? p1 : p2); }
};

// A diffuse material.
struct Material {
  std::string name;
  // Per-channel diffuse reflectance, each in [0, 1].
  Rgb reflectance = Rgb::Constant(0.5);
  // Luminance of the emitting surface, cd/m² per channel (0 = not emitting).
  Rgb emission_luminance_cd_per_m2 = Rgb::Zero();
  // Where it came from, for messages: "material 2 'Oak'".
  std::string source;
  // Index in the glTF file it was read from (-1 if none): lets a writer put
  // optimised parameters back.
  int gltf_material = -1;

  Rgb EmittedExitanceLmPerM2() const { return kPi * emission_luminance_cd_per_m2; }
  bool IsEmitter() const { return (emission_luminance_cd_per_m2 > 0.0).any(); }
};

// Suffix of the name of a double-sided surface's back side: "Wall (back)".
inline constexpr char kBackSideSuffix[] = " (back)";

// A named group of one-sided triangles sharing one material: one (glTF mesh
// node, material) pair.
//
// A double-sided surface (glTF material doubleSided) is two Surfaces: the
// front, triangles as in the file, and its back, named name + " (back)", with
// the same triangles in reversed winding. Each is lit, reflects and emits on
// its own side and has its own radiosity; `twin` links them. Visibility
// treats the pair as one opaque sheet (hierarchy/visibility.h).
struct Surface {
  std::string name;
  int material = -1;  // Index into Scene::materials.
  std::vector<Triangle> triangles;
  std::string source;  // "node 4 'Desk' (mesh 2 'desk_mesh')".
  int gltf_node = -1;  // glTF node index, -1 if not from a file.
  // The other side of a double-sided surface (index into Scene::surfaces),
  // -1 for a one-sided surface.
  int twin = -1;
  // True for the back side of a double-sided surface (the reversed copy).
  bool back_side = false;

  double AreaM2() const;
};

enum class LightType { kPoint, kSpot, kPhotometric };
const char* ToString(LightType type);

struct Light {
  std::string name;
  LightType type = LightType::kPoint;
  Vec3 position_m = Vec3::Zero();
  // Unit axis of a spot light (ignored for point lights).
  Vec3 direction = Vec3(0, -1, 0);
  // Exponent n >= 0 of the cos^n distribution (spot lights only).
  double exponent = 1.0;
  // Total photometric flux Φ in lumens.
  double flux_lm = 0.0;
  // Linear-RGB colour scaled to unit luminance, so flux_lm stays photometric.
  Rgb color = Rgb::Ones();
  // Luminous efficacy in lm/W; when set the energy objective counts watts.
  std::optional<double> luminous_efficacy_lm_per_w;
  std::string source;   // "node 7 'Spot1' (light 1)".
  int gltf_node = -1;   // glTF node and KHR_lights_punctual light index,
  int gltf_light = -1;  // -1 if not from a file.

  // Photometric lights only: the measured distribution (shared, immutable),
  // the file as the glTF names it, the world direction the C = 0 half-plane
  // points to when the luminaire is aimed along its file `direction` (the
  // node's +X; for another aim the frame follows, see PhotometricFrame), and
  // the rated flux Φ_rated = glTF `intensity` multiplier × tilt factor × Φ_T
  // (lm) and rated input power (W; 0 when the file gives none). Dimming
  // scales flux_lm within [0, rated_flux_lm]; power follows linearly
  // (efficacy is fixed: P = flux_lm / efficacy). The tilt factor is the IES
  // tilt multiplier at the aim the light was given (PhotometricTiltFactor);
  // it is held there when the aim is a design variable.
  std::shared_ptr<const PhotometricTable> photometry;
  std::string photometry_file;
  Vec3 photometry_c0 = Vec3(1, 0, 0);
  double rated_flux_lm = 0.0;
  double rated_power_w = 0.0;
  double photometry_tilt_factor = 1.0;

  // Luminous intensity in candela in a direction at angle θ from the axis,
  // given cos θ (spot), or in any direction (point); for photometric lights
  // the C0 half-plane's intensity at θ from the nadir (their intensity
  // depends on the whole direction: use IntensityTowardCd).
  double IntensityCd(double cos_theta) const;
  // Intensity in cd towards the unit world direction `toward` (from the light
  // outwards), for every light type.
  double IntensityTowardCd(const Vec3& toward) const;
  // Spot: Φ (n+1)/(2π); point: Φ/(4π); photometric: the nadir intensity.
  double OnAxisIntensityCd() const;
};

// The luminaire frame of a photometric light aimed along unit `nadir` with C0
// reference `c0_reference`: *c0 = the reference made orthogonal to the nadir
// (normalised), *c90 = c0 × nadir, so that a world direction w has luminaire
// coordinates (w·c0, w·c90, −w·nadir) (photometric_table.h). If the reference
// is parallel to the nadir, world +X (or +Z) stands in for it.
void PhotometricFrame(const Vec3& nadir, const Vec3& c0_reference, Vec3* c0, Vec3* c90);

// The IES tilt multiplier (LM-63 TILT=INCLUDE or a tilt file) of `table` for
// a luminaire aimed along unit `nadir`: its tilt angle is the angle between
// the nadir and straight down (world −Y), 0–180°, interpolated in the tilt
// table and clamped to its ends; 1 for a table without tilt data. The three
// lamp-to-luminaire geometries are not told apart (the plane of the tilt is
// not used).
double PhotometricTiltFactor(const PhotometricTable& table, const Vec3& nadir);

// Makes `light` (its position and unit `direction` already set) a
// photometric luminaire with `table`, read from `file` (as the scene names
// it): rated flux = multiplier × tilt factor at `direction` × Φ_T, rated power
// = multiplier × the file's input power, flux = dimming × rated flux, and,
// when the file gives the power, efficacy = rated flux / rated power. The C0
// reference is kept (light->photometry_c0).
void SetLightPhotometry(Light* light, std::shared_ptr<const PhotometricTable> table,
                        const std::string& file, double multiplier, double dimming);

// The glTF `intensity` of a photometric light: rated flux / (tilt × Φ_T).
double PhotometricMultiplier(const Light& light);

// Intensity of photometric light `light` (cd) towards unit world direction
// `toward` when aimed along raw = the (not necessarily unit) axis vector V,
// and its gradient with respect to V (cd per unit of V; tangent to the sphere
// |V| = const). Bilinear interpolation makes the gradient piecewise smooth:
// one-sided at table angles.
double PhotometricIntensityAndAxisGradient(const Light& light, const Vec3& raw_axis,
                                           const Vec3& toward, Vec3* d_intensity_d_axis);

// A pinhole camera.
struct Camera {
  std::string name;
  Vec3 position_m = Vec3::Zero();
  Vec3 forward = Vec3(0, 0, -1);  // Unit viewing direction.
  Vec3 up = Vec3(0, 1, 0);        // Unit, orthogonal to forward.
  double yfov_rad = 0.8;          // Vertical field of view, (0, π).
  double aspect_ratio = 0.0;      // Width / height; 0 = unspecified.
  std::string source;
};

struct Scene {
  std::vector<Material> materials;
  std::vector<Surface> surfaces;
  std::vector<Light> lights;
  std::vector<Camera> cameras;
  // What a reader changed or ignored, one line each, for tools to print
  // (renamed nodes, ignored optional extensions, ...). Never errors.
  std::vector<std::string> warnings;

  // Index of the surface / light with that name, or -1.
  int FindSurface(const std::string& name) const;
  int FindLight(const std::string& name) const;
  int TriangleCount() const;
  double TotalAreaM2() const;
  // Σ over emitting surfaces of E·A plus Σ over lights of Φ (lumens, Y).
  double EmittedFluxLm() const;
};

// True when every material and light colour has equal channels: such a scene
// needs one colour channel only.
bool IsGreyScene(const Scene& scene);

// The same triangles seen from the other side (p1 and p2 swapped).
std::vector<Triangle> ReversedWinding(const std::vector<Triangle>& triangles);

// Index of the input triangle (FlattenTriangles order: surfaces in Scene
// order, their triangles in order) on the other side of each input triangle,
// -1 for triangles of one-sided surfaces.
std::vector<int> TwinTriangles(const Scene& scene);

// Checks everything the later stages rely on and returns one
// InvalidArgument error that lists every problem (each naming the entity's
// source), or OK: names non-empty and unique per kind, materials in range,
// reflectance in [0, 1], emission in [0, 1e12] cd/m² (the sun's disc is
// 1.6e9), finite vertices, triangles of
// positive area (> 1e-12 m²), unit spot directions, exponent >= 0, flux >= 0,
// cameras with a valid frame, twins that name each other and hold the same
// triangles reversed (one front, one back). `context` (usually the file name) prefixes
// every message.
Status ValidateScene(const Scene& scene, const std::string& context);

// Builds a Scene programmatically; Build() validates it.
class SceneBuilder {
 public:
  // Returns the new material's index.
  int AddMaterial(const std::string& name, const Rgb& reflectance,
                  const Rgb& emission_luminance_cd_per_m2 = Rgb::Zero());
  // Returns the new surface's index.
  int AddSurface(const std::string& name, int material, std::vector<Triangle> triangles);
  // A double-sided surface: `name` with the triangles as given and
  // name + kBackSideSuffix reversed, twinned. Returns the front's index (the
  // back follows it).
  int AddDoubleSidedSurface(const std::string& name, int material, std::vector<Triangle> triangles);
  // A parallelogram origin, origin+u, origin+u+v, origin+v as two triangles;
  // its front faces along u × v.
  int AddQuad(const std::string& name, int material, const Vec3& origin, const Vec3& u,
              const Vec3& v);
  // An axis-aligned box [lo, hi] whose six faces are surfaces named
  // name + "_floor", "_ceiling", "_wall_x0", "_wall_x1", "_wall_z0", "_wall_z1";
  // `inward` makes them face into the box (a room) rather than out (a block).
  void AddBox(const std::string& name, int material, const Vec3& lo, const Vec3& hi, bool inward);
  int AddPointLight(const std::string& name, const Vec3& position_m, double flux_lm);
  int AddSpotLight(const std::string& name, const Vec3& position_m, const Vec3& direction,
                   double exponent, double flux_lm);
  // A photometric luminaire aimed along `nadir` with its C0 half-plane
  // towards `c0` (made orthogonal to the nadir), flux and power = multiplier
  // × the table's (photometric_table.h).
  int AddPhotometricLight(const std::string& name, const Vec3& position_m, const Vec3& nadir,
                          const Vec3& c0, std::shared_ptr<const PhotometricTable> table,
                          double multiplier = 1.0);
  int AddCamera(const Camera& camera);

  // Direct access for anything the helpers above do not cover.
  Scene& scene() { return scene_; }

  StatusOr<Scene> Build(const std::string& context = "scene builder") &&;

 private:
  Scene scene_;
};

}  // namespace radiopt

#endif  // RADIOPT_SCENE_SCENE_H_
