// Direct light of photometric luminaires (IES / EULUMDAT tables) at
// calculation points and on a floor, against the closed form
//   E = I(C, γ) cos θ / d²
// with I read straight from the file's table at the (C, γ) the geometry gives
// by hand: every symmetry type, the nadir and off-axis points in several C
// planes, and a tilted, spun luminaire.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "radiopt/photometry/photometry_reader.h"
#include "radiopt/solve/calculation_points.h"
#include "radiopt/solve/radiosity.h"
#include "radiopt/solve/surface_statistics.h"

namespace radiopt {
namespace {

const std::string kPhotometryDir = std::string(RADIOPT_TESTDATA_DIR) + "/photometry/";
constexpr double kDeg = kPi / 180.0;

std::shared_ptr<const PhotometricTable> Table(const std::string& file) {
  StatusOr<PhotometricTable> t = ReadPhotometryFile(kPhotometryDir + file);
  EXPECT_TRUE(t.ok()) << t.status();
  return std::make_shared<const PhotometricTable>(*std::move(t));
}

// A C90-C270 table (no real file has this symmetry): IES text.
std::shared_ptr<const PhotometricTable> C90C270Table() {
  StatusOr<PhotometricTable> t = ParseIes(
      "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 4 3 1 2 0 0 0\n1 1 20\n0 30 60 90\n90 180 270\n"
      "500 400 200 0\n300 350 100 0\n100 50 40 0\n",
      "c90c270.ies");
  EXPECT_TRUE(t.ok()) << t.status();
  return std::make_shared<const PhotometricTable>(*std::move(t));
}

// A black 40 m floor (y = 0, facing up) and one luminaire 2.5 m above it.
Scene FloorWith(std::shared_ptr<const PhotometricTable> table, const Vec3& nadir, const Vec3& c0,
                double multiplier) {
  SceneBuilder b;
  const int black = b.AddMaterial("black", Rgb::Zero());
  b.AddQuad("Floor", black, Vec3(-20, 0, -20), Vec3(0, 0, 40), Vec3(40, 0, 0));
  b.AddPhotometricLight("Luminaire", Vec3(0.3, 2.5, 0.2), nadir, c0, std::move(table), multiplier);
  StatusOr<Scene> scene = std::move(b).Build();
  EXPECT_TRUE(scene.ok()) << scene.status();
  return *scene;
}

struct SymmetryCase {
  const char* file;  // "" = the C90-C270 IES text.
  PhotometricSymmetry symmetry;
};

class PhotometricPoints : public ::testing::TestWithParam<SymmetryCase> {};

// Downward luminaire (nadir −Y, C0 +X, so C90 is −Z): points on the floor at
// the nadir and at 1.2 m and 3 m in C planes 0, 30, 90, 135, 200 and 290.
TEST_P(PhotometricPoints, DirectIlluminanceIsICosOverDSquared) {
  const SymmetryCase& c = GetParam();
  std::shared_ptr<const PhotometricTable> table =
      std::string(c.file).empty() ? C90C270Table() : Table(c.file);
  ASSERT_TRUE(table);
  EXPECT_EQ(table->symmetry, c.symmetry);
  const double multiplier = 0.8;
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(
      FloorWith(table, Vec3(0, -1, 0), Vec3(1, 0, 0), multiplier), RadiosityOptions(), &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const Vec3 luminaire(0.3, 2.5, 0.2);
  std::vector<CalculationPoint> points = {{"nadir", Vec3(0.3, 0, 0.2), Vec3(0, 1, 0)}};
  std::vector<double> expected = {multiplier * table->IntensityCd(0.0, 0.0) / (2.5 * 2.5)};
  for (const double radius_m : {1.2, 3.0}) {
    for (const double c_deg : {0.0, 30.0, 90.0, 135.0, 200.0, 290.0}) {
      // C0 is +X and C90 is −Z here: the point at azimuth C.
      const Vec3 p = luminaire + Vec3(radius_m * std::cos(c_deg * kDeg), -2.5,
                                      -radius_m * std::sin(c_deg * kDeg));
      points.push_back({"C" + std::to_string(static_cast<int>(c_deg)), p, Vec3(0, 1, 0)});
      const double d2 = radius_m * radius_m + 2.5 * 2.5;
      const double gamma_deg = std::atan2(radius_m, 2.5) / kDeg;
      const double cos_theta = 2.5 / std::sqrt(d2);
      expected.push_back(multiplier * table->IntensityCd(c_deg, gamma_deg) * cos_theta / d2);
    }
  }
  StatusOr<std::vector<PointIlluminance>> lux =
      ComputePointIlluminance(*solution, points, CalculationPointOptions());
  ASSERT_TRUE(lux.ok()) << lux.status();
  for (size_t i = 0; i < points.size(); ++i) {
    const double got = (*lux)[i].illuminance_lux();
    EXPECT_NEAR(got, expected[i], 1e-9 * std::max(expected[i], 1e-9))
        << c.file << " point " << points[i].name << " at " << points[i].position_m.transpose();
  }
  // Off-axis values must differ between C planes for the non-axial tables,
  // or the test could not see a wrong C.
  if (c.symmetry != PhotometricSymmetry::kAxial) {
    double lo = 1e300, hi = 0;
    for (size_t i = 1; i <= 6; ++i) lo = std::min(lo, expected[i]), hi = std::max(hi, expected[i]);
    EXPECT_GT(hi - lo, 1e-3 * hi) << c.file << ": C planes indistinguishable";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Photometry, PhotometricPoints,
    ::testing::Values(SymmetryCase{"RAB_7.ies", PhotometricSymmetry::kAxial},
                      SymmetryCase{"RAB_5.ies", PhotometricSymmetry::kQuadrants},
                      SymmetryCase{"RAB_2.ies", PhotometricSymmetry::kAboutC0C180},
                      SymmetryCase{"RAB_3.ies", PhotometricSymmetry::kNone},
                      SymmetryCase{"", PhotometricSymmetry::kAboutC90C270},
                      SymmetryCase{"LEDVANCE_BIOLUX_HCL_PL600_4058075724549.ldt",
                                   PhotometricSymmetry::kQuadrants},
                      SymmetryCase{"DekoLight_acrux_565315.ldt", PhotometricSymmetry::kNone}),
    [](const ::testing::TestParamInfo<SymmetryCase>& info) {
      std::string name = std::string(info.param.file).empty() ? "C90C270" : info.param.file;
      for (char& ch : name)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return name;
    });

// The solution's direct illuminance at `points` equals `expected` to 1e-9.
void ExpectPointIlluminance(const RadiositySolution& solution,
                            const std::vector<CalculationPoint>& points,
                            const std::vector<double>& expected) {
  StatusOr<std::vector<PointIlluminance>> lux =
      ComputePointIlluminance(solution, points, CalculationPointOptions());
  ASSERT_TRUE(lux.ok()) << lux.status();
  for (size_t i = 0; i < points.size(); ++i)
    EXPECT_NEAR((*lux)[i].illuminance_lux(), expected[i], 1e-9 * std::max(expected[i], 1e-9))
        << "point " << points[i].position_m.transpose();
}

// A luminaire tilted 35° from the nadir and spun 50° about its own axis: the
// expected (C, γ) come from the explicit rotation M = Rz(35°) Ry(50°) Rx(−90°)
// (local → world; local nadir −Z, C0 +X), not from the library's frame.
TEST(PhotometricPoints, RotatedLuminaireFollowsItsFrame) {
  std::shared_ptr<const PhotometricTable> table = Table("RAB_3.ies");  // Asymmetric.
  const Mat3 m =
      (Eigen::AngleAxisd(35 * kDeg, Vec3::UnitZ()) * Eigen::AngleAxisd(50 * kDeg, Vec3::UnitY()) *
       Eigen::AngleAxisd(-90 * kDeg, Vec3::UnitX()))
          .toRotationMatrix();
  const Vec3 nadir = m * Vec3(0, 0, -1), c0 = m * Vec3(1, 0, 0);
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution =
      SolveRadiosity(FloorWith(table, nadir, c0, 1.0), RadiosityOptions(), &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const Vec3 luminaire(0.3, 2.5, 0.2);
  std::vector<CalculationPoint> points;
  std::vector<double> expected;
  for (const Vec3 offset : {Vec3(0, 0, 0), Vec3(1.5, 0, 0), Vec3(-1, 0, 0.8), Vec3(0.4, 0, -2.2),
                            Vec3(2.5, 0, 1.5), Vec3(-0.5, 0, -0.5)}) {
    const Vec3 p = Vec3(luminaire.x(), 0, luminaire.z()) + offset;
    points.push_back({"p", p, Vec3(0, 1, 0)});
    const Vec3 toward = (p - luminaire).normalized();
    double c_deg = 0, gamma_deg = 0;
    LocalDirectionToCGammaDeg(m.transpose() * toward, &c_deg, &gamma_deg);
    const double d2 = (p - luminaire).squaredNorm();
    expected.push_back(table->IntensityCd(c_deg, gamma_deg) * (-toward.y()) / d2);
  }
  ExpectPointIlluminance(*solution, points, expected);
}

// The hierarchical solve's direct light on the floor (light links) adds up to
// the flux the table sends into the floor's solid angle: a fine midpoint sum
// of I cos θ / d² over the floor, independent of the solver's quadrature.
TEST(PhotometricFloor, FloorFluxMatchesIntegratedTable) {
  for (const char* file : {"RAB_7.ies", "LEDVANCE_BIOLUX_HCL_PL600_4058075724549.ldt"}) {
    std::shared_ptr<const PhotometricTable> table = Table(file);
    RadiositySummary summary;
    StatusOr<RadiositySolution> solution = SolveRadiosity(
        FloorWith(table, Vec3(0, -1, 0), Vec3(1, 0, 0), 1.0), RadiosityOptions(), &summary);
    ASSERT_TRUE(solution.ok()) << solution.status();
    const SurfaceStatistics s = ComputeSurfaceStatistics(*solution)[0];
    const double solver_lm = s.mean_illuminance_lux * s.area_m2;
    double reference_lm = 0.0;
    const int n = 800;
    const double step = 40.0 / n;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const Vec3 p(-20 + (i + 0.5) * step, 0, -20 + (j + 0.5) * step);
        const Vec3 d = p - Vec3(0.3, 2.5, 0.2);
        double c_deg = 0, gamma_deg = 0;
        LocalDirectionToCGammaDeg(Vec3(d.x(), -d.z(), d.y()), &c_deg, &gamma_deg);
        reference_lm +=
            table->IntensityCd(c_deg, gamma_deg) * (2.5 / d.norm()) / d.squaredNorm() * step * step;
      }
    }
    EXPECT_NEAR(solver_lm, reference_lm, 0.005 * reference_lm)
        << file << ": solver " << solver_lm << " lm, reference " << reference_lm << " lm\n"
        << summary.FullReport();
    std::cout << "[ numbers  ] " << file << ": floor_flux_lm=" << solver_lm
              << " reference_lm=" << reference_lm << "\n";
  }
}

// An IES tilt table (RAB_7 with make_tilt_files.py's table: 0/30/60/90° ->
// 1/0.9/0.75/0.6) at calculation points: a luminaire aimed 40° from straight
// down gives the closed form times the factor at 40°, 0.85.
TEST(PhotometricPoints, TiltTableScalesTheDirectLight) {
  std::shared_ptr<const PhotometricTable> table = Table("RAB_7_tilt_include.ies");
  ASSERT_FALSE(table->tilt.empty());
  const Vec3 nadir = Vec3(std::sin(40 * kDeg), -std::cos(40 * kDeg), 0);
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution =
      SolveRadiosity(FloorWith(table, nadir, Vec3(0, 0, 1), 1.0), RadiosityOptions(), &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const Vec3 luminaire(0.3, 2.5, 0.2);
  std::vector<CalculationPoint> points;
  std::vector<double> expected;
  for (const Vec3 offset : {Vec3(0, 0, 0), Vec3(2.1, 0, 0), Vec3(1, 0, -1.5)}) {
    const Vec3 p = Vec3(luminaire.x(), 0, luminaire.z()) + offset;
    points.push_back({"p", p, Vec3(0, 1, 0)});
    const Vec3 toward = (p - luminaire).normalized();
    const double gamma_deg = std::acos(std::clamp(toward.dot(nadir), -1.0, 1.0)) / kDeg;
    expected.push_back(0.85 * table->IntensityCd(0.0, gamma_deg) * (-toward.y()) /
                       (p - luminaire).squaredNorm());
  }
  ExpectPointIlluminance(*solution, points, expected);
}

}  // namespace
}  // namespace radiopt
