// Dimming (flux within [0, 1] × rated) and aim (the unit nadir on the
// sphere) of photometric luminaires: influence vectors against central
// differences through re-evaluations, and objective terms through the
// gradient checker, in the shared test room with an asymmetric IES luminaire
// (RAB_3, every C plane different) and the Deko-Light EULUMDAT downlight.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "radiopt/objective/gradient_check.h"
#include "radiopt/objective/internal/test_room.h"
#include "radiopt/objective/objective_terms.h"
#include "radiopt/objective/terms.h"
#include "radiopt/photometry/photometry_reader.h"

namespace radiopt {
namespace {

const std::string kDir = std::string(RADIOPT_TESTDATA_DIR) + "/photometry/";

// The test room plus a luminaire 'Lum' at (1.2, 2.3, 1.1), tilted off the
// nadir (so its frame is not axis-aligned), 0.1 × its rated flux, 60 lm/W.
Scene RoomWith(const std::string& file) {
  StatusOr<PhotometricTable> table = ReadPhotometryFile(kDir + file);
  EXPECT_TRUE(table.ok()) << table.status();
  SceneBuilder b;
  b.scene() = testing_internal::SmallTestRoom(90.0);
  const int l =
      b.AddPhotometricLight("Lum", Vec3(1.2, 2.3, 1.1), Vec3(0.3, -1.0, 0.2).normalized(),
                            Vec3(1, 0, 0.4), std::make_shared<const PhotometricTable>(*table), 0.1);
  b.scene().lights[l].luminous_efficacy_lm_per_w = 60.0;
  StatusOr<Scene> scene = std::move(b).Build();
  EXPECT_TRUE(scene.ok()) << scene.status();
  return *scene;
}

std::vector<VariableSpec> DimmingAndAim(const Scene& scene) {
  const int l = scene.FindLight("Lum");
  return {{VariableKind::kFlux, l, 0.0, scene.lights[l].rated_flux_lm * 10.0},
          {VariableKind::kDirection, l}};
}

class PhotometricGradient : public ::testing::TestWithParam<const char*> {};

TEST_P(PhotometricGradient, InfluenceVectorsMatchCentralDifferences) {
  const Scene scene = RoomWith(GetParam());
  std::unique_ptr<LightingModel> model =
      testing_internal::MakeTightTestModel(scene, DimmingAndAim(scene));
  const DesignSpace& space = model->space();
  const Eigen::VectorXd x = space.InitialPoint();
  StatusOr<const LightingState*> state = model->Evaluate(x.data(), true);
  ASSERT_TRUE(state.ok()) << state.status();
  const Eigen::MatrixXd d_h = (*state)->d_illuminance;
  const Eigen::VectorXd area = model->leaf_area_m2();
  auto norm = [&](const Eigen::VectorXd& v) { return testing_internal::AreaWeightedNorm(area, v); };
  for (int j = 0; j < space.size(); ++j) {
    // Small against the table's 5-15° cells, so few samples cross a kink of
    // the bilinear interpolant.
    const double step = 1e-6;
    Eigen::VectorXd plus = x, minus = x;
    plus[j] += step;
    minus[j] -= step;
    StatusOr<const LightingState*> sp = model->Evaluate(plus.data(), false);
    ASSERT_TRUE(sp.ok());
    const Eigen::VectorXd h_plus = (*sp)->illuminance_lux;
    StatusOr<const LightingState*> sm = model->Evaluate(minus.data(), false);
    ASSERT_TRUE(sm.ok());
    const Eigen::VectorXd fd_h = (h_plus - (*sm)->illuminance_lux) / (2 * step);
    const double err = norm(fd_h - d_h.col(j)) / std::max(norm(fd_h), 1e-9);
    EXPECT_LT(err, 1e-4) << GetParam() << " entry " << j << " ("
                         << space.Describe(space.variable_of_entry(j)) << ")";
    std::printf("[ numbers  ] %s entry %d: relative_error=%.3g\n", GetParam(), j, err);
  }
}

TEST_P(PhotometricGradient, TermsPassTheGradientChecker) {
  const Scene scene = RoomWith(GetParam());
  std::unique_ptr<LightingModel> model =
      testing_internal::MakeTightTestModel(scene, DimmingAndAim(scene));
  ConstraintSpec desk;
  desk.surfaces = {scene.FindSurface("Desk"), scene.FindSurface("Floor")};
  desk.min = 2000.0;
  desk.aggregate = ConstraintAggregate::kEach;
  StatusOr<std::shared_ptr<ConstraintTerm>> goal = ConstraintTerm::Create(scene, desk);
  ASSERT_TRUE(goal.ok()) << goal.status();
  SumFunction f(model.get(), {{std::make_shared<EnergyTerm>(), 1e-3}, {*goal, 1.0}});
  Eigen::VectorXd x = model->space().InitialPoint();
  for (int point = 0; point < 2; ++point) {
    if (point == 1) {
      x[0] = 0.4;  // 4 × rated: any value in the bounds.
      x.segment<3>(1) = Vec3(-0.2, -1.0, -0.3).normalized();
    }
    const GradientCheckResult check = CheckGradient(f, x.data(), model->space(), 1e-6);
    ASSERT_TRUE(check.evaluated) << check.error;
    std::printf("%s, point %d\n%s", GetParam(), point, check.Table().c_str());
    EXPECT_LT(check.max_relative_error, 1e-4) << GetParam() << "\n" << check.Table();
  }
}

INSTANTIATE_TEST_SUITE_P(Photometry, PhotometricGradient,
                         ::testing::Values("RAB_3.ies", "DekoLight_acrux_565315.ldt"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           return std::string(info.param).substr(0, 5) == "RAB_3"
                                      ? std::string("Ies")
                                      : std::string("Eulumdat");
                         });

}  // namespace
}  // namespace radiopt
