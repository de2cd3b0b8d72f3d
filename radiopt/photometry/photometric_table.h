// PhotometricTable: a luminaire's luminous intensity distribution I(C, γ) in
// candela, as measured by a goniophotometer and published in IES LM-63 or
// EULUMDAT files (photometry/ uses base/ only; scene/ lights refer to a table,
// solve/ and objective/ evaluate it).
//
// Coordinates are the CIE type C system both formats use (CIE 121-1996,
// LM-63-2002 §4): γ is the angle from the nadir (0° straight down from the
// luminaire, 180° straight up), C the azimuth of the half-plane through the
// luminaire's axis, counter-clockwise seen from above. In the luminaire's own
// frame (LocalDirection below) the nadir is −Z, C = 0° is +X and C = 90° is +Y:
//
//   d = (sin γ cos C, sin γ sin C, −cos γ).
//
// A file stores only the planes its symmetry needs; FromStoredPlanes unfolds
// them to the whole circle 0° ≤ C ≤ 360° once, so that every lookup is the
// same bilinear interpolation in (C, γ) whatever the symmetry (mirroring is an
// isometry of the C axis, so interpolating the unfolded table equals
// interpolating the stored planes and mirroring). Outside the measured γ range
// the intensity is 0 (a file measured to 90° emits nothing upwards).
//
// Total flux is the integral over the sphere of the interpolated table,
//   Φ = ∫₀^{2π} ∫₀^π I(C, γ) sin γ dγ dC     [lm],
// done exactly for the interpolant (piecewise linear in γ times sin γ has a
// closed form per interval; linear in C integrates by the trapezoid rule), so
// the flux is that of the very distribution the solver uses.
//
// Example:
//   StatusOr<PhotometricTable> t = ReadPhotometryFile("downlight.ldt");
//   double nadir_cd = t->IntensityCd(0.0, 0.0);
//   double flux_lm = t->flux_lm;
//
// Thread safety: a value; const access from many threads is safe.
#ifndef RADIOPT_PHOTOMETRY_PHOTOMETRIC_TABLE_H_
#define RADIOPT_PHOTOMETRY_PHOTOMETRIC_TABLE_H_

#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/base/types.h"

namespace radiopt {

// Which part of the C circle a file stores (the rest follows by mirroring).
enum class PhotometricSymmetry {
  kNone,          // All planes 0 ≤ C < 360 (IES horizontal angles 0–360; EULUMDAT Isym 0).
  kAxial,         // One plane, I independent of C (IES 0 only; Isym 1).
  kAboutC0C180,   // C in [0, 180]; I(C) = I(360 − C) (IES 0–180; Isym 2).
  kAboutC90C270,  // C in [90, 270]; I(C) = I(180 − C) (IES 90–270; Isym 3).
  kQuadrants,     // C in [0, 90]; both mirrors (IES 0–90; Isym 4).
};
const char* ToString(PhotometricSymmetry symmetry);

// The C range a symmetry stores: [first, last] in degrees.
void StoredCRangeDeg(PhotometricSymmetry symmetry, double* first_deg, double* last_deg);

// Tilt multipliers of an IES file (TILT=INCLUDE or a tilt file): the factor by
// which candela values change when the lamp is tilted by angle_deg from its
// measured position (LM-63-2002 §3.3). Empty when the file has TILT=NONE.
struct TiltTable {
  int lamp_to_luminaire_geometry = 0;  // 1, 2 or 3 (LM-63 §3.3.1); 0 = no tilt data.
  std::vector<double> angle_deg;       // Ascending.
  std::vector<double> factor;          // One per angle, >= 0.

  bool empty() const { return angle_deg.empty(); }
  // Linear interpolation, clamped to the end values; 1 when empty.
  double Factor(double tilt_deg) const;
};

struct PhotometricTable {
  std::string source;     // The file, for messages: "lights/RAB_7.ies".
  std::string format;     // "IES LM-63-2002", "IES LM-63-2019", "EULUMDAT", ...
  std::string luminaire;  // Catalogue name or description from the file, UTF-8.
  PhotometricSymmetry symmetry = PhotometricSymmetry::kAxial;

  // The unfolded table: c_deg ascending from 0 to 360 (plane 360 = plane 0
  // unless the file measured both), or {0} for kAxial; gamma_deg ascending
  // within [0, 180]; intensity_cd[ic * gamma_deg.size() + ig] >= 0.
  std::vector<double> c_deg;
  std::vector<double> gamma_deg;
  std::vector<double> intensity_cd;

  // Integrated flux Φ of the table (see above), lm.
  double flux_lm = 0.0;
  // The lamp flux the file declares, lm: IES lamps × lumens per lamp (0 for
  // absolute photometry, -1 lumens per lamp); EULUMDAT the chosen lamp set's
  // total flux. Relative photometry scales its candela to this flux.
  double lamp_flux_lm = 0.0;
  // EULUMDAT light output ratio LOR (0–1): flux_lm should be lamp_flux_lm ×
  // LOR. 0 where the file gives none (IES).
  double light_output_ratio = 0.0;
  // Electrical input power of the luminaire (ballast / driver included), W; 0
  // when the file gives none.
  double input_power_w = 0.0;
  // Luminous opening, m (IES width/length/height; EULUMDAT luminous area);
  // 0 where the file gives none. Far-field photometry holds from about five
  // times the largest of these (the "five-times rule", IES LM-63 / CIE 121).
  double luminous_width_m = 0.0, luminous_length_m = 0.0, luminous_height_m = 0.0;
  TiltTable tilt;

  // Builds the unfolded table from the planes a file stores. `stored_c_deg`
  // must be ascending and cover exactly the symmetry's stored range
  // (StoredCRangeDeg), except kNone, which may stop short of 360 (the last
  // interval then joins plane 0); `values_cd` is plane-major. Fills c_deg,
  // gamma_deg, intensity_cd and flux_lm; InvalidArgument (naming `source`) if
  // the angles do not fit the symmetry.
  Status SetFromStoredPlanes(PhotometricSymmetry stored_symmetry,
                             const std::vector<double>& stored_c_deg,
                             const std::vector<double>& stored_gamma_deg,
                             const std::vector<double>& values_cd);

  // I(C, γ) in cd by bilinear interpolation; C in degrees (any value, taken
  // modulo 360), γ in degrees ([0, 180]; outside the measured range 0).
  double IntensityCd(double c_deg, double gamma_deg) const;
  // The same with its partial derivatives in cd per degree (piecewise
  // constant: one-sided from the cell the point falls in).
  double IntensityCd(double c_deg, double gamma_deg, double* d_dc_cd_per_deg,
                     double* d_dgamma_cd_per_deg) const;
  // I in the luminaire-frame direction `local` (any length > 0; frame above).
  double IntensityCd(const Vec3& local) const;
  // Largest tabulated intensity, cd.
  double MaxIntensityCd() const;
  // Σ I sin γ integral of the interpolant (what flux_lm holds), lm.
  double IntegrateFluxLm() const;
};

// (C, γ) in degrees of a luminaire-frame direction (C in [0, 360)).
void LocalDirectionToCGammaDeg(const Vec3& local, double* c_deg, double* gamma_deg);
// The unit luminaire-frame direction of (C, γ) in degrees.
Vec3 LocalDirection(double c_deg, double gamma_deg);

}  // namespace radiopt

#endif  // RADIOPT_PHOTOMETRY_PHOTOMETRIC_TABLE_H_
