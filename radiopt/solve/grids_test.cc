#include "radiopt/solve/grids.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "radiopt/solve/grids_file.h"

namespace radiopt {
namespace {

// A black room 6 x 3 x 4 m (floor at y = 0, x in [0, 6], z in [0, 4]) and one
// light: nothing is reflected, so every grid value is direct light.
Scene BlackRoomWithLight(bool spot, double exponent) {
  SceneBuilder b;
  const int black = b.AddMaterial("black", Rgb::Zero());
  b.AddBox("Room", black, Vec3(0, 0, 0), Vec3(6, 3, 4), /*inward=*/true);
  if (spot) {
    b.AddSpotLight("Spot", Vec3(2.5, 2.8, 1.5), Vec3(0, -1, 0), exponent, 3000.0);
  } else {
    b.AddPointLight("Bulb", Vec3(2.5, 2.8, 1.5), 3000.0);
  }
  return *std::move(b).Build();
}

GridDefinition Rectangle(const std::string& name, double x0, double z0, double x1, double z1) {
  GridDefinition d;
  d.name = name;
  d.height_m = 0.75;
  d.rectangle_min_xz = {x0, z0};
  d.rectangle_max_xz = {x1, z1};
  return d;
}

TEST(Grids, En12464SpacingAndCountsFollowTheFormula) {
  // p = 0.2 × 5^log10(d) for square areas from 1 m to 50 m (p <= 10 m).
  for (double d : {1.0, 2.0, 4.8, 10.0, 20.0, 50.0}) {
    const double p = 0.2 * std::pow(5.0, std::log10(d));
    EXPECT_NEAR(En12464MaxCellM(d, d), p, 1e-12) << "d " << d;
    const Scene scene = BlackRoomWithLight(false, 0);
    StatusOr<Grid> grid = LayOutGrid(scene, Rectangle("G", 0, 0, d, d));
    ASSERT_TRUE(grid.ok()) << grid.status();
    const int n = static_cast<int>(std::ceil(d / p - 1e-9));
    EXPECT_EQ(grid->nx, n) << "d " << d;
    EXPECT_EQ(grid->nz, n) << "d " << d;
    EXPECT_EQ(grid->points.size(), static_cast<size_t>(n * n)) << "d " << d;
    EXPECT_NEAR(grid->spacing_u_m, d / n, 1e-12);
    EXPECT_LE(grid->spacing_m(), p + 1e-12);
    // Cell centres: the first at half a cell, the last half a cell from the edge.
    EXPECT_NEAR(grid->points.front().position_m.x(), 0.5 * d / n, 1e-12);
    EXPECT_NEAR(grid->points.back().position_m.z(), d - 0.5 * d / n, 1e-12);
    EXPECT_DOUBLE_EQ(grid->points.front().position_m.y(), 0.75);
    EXPECT_NEAR(grid->area_m2, d * d, 1e-9 * d * d);
  }
  // Known values: 1 m -> 0.2 m; 10 m -> 1 m; 100 m -> 5 m; the 10 m cap.
  EXPECT_NEAR(En12464MaxCellM(1, 1), 0.2, 1e-12);
  EXPECT_NEAR(En12464MaxCellM(10, 10), 1.0, 1e-12);
  EXPECT_NEAR(En12464MaxCellM(100, 100), 5.0, 1e-12);
  EXPECT_DOUBLE_EQ(En12464MaxCellM(1000, 1000), 10.0);
  // A 4.8 x 3.6 m office: d = 4.8 m, p = 0.599 m, 9 x 7 cells (4.8/p = 8.02).
  EXPECT_NEAR(En12464MaxCellM(4.8, 3.6), 0.2 * std::pow(5.0, std::log10(4.8)), 1e-12);
  EXPECT_EQ(GridCellCount(4.8, En12464MaxCellM(4.8, 3.6)), 9);
  EXPECT_EQ(GridCellCount(3.6, En12464MaxCellM(4.8, 3.6)), 7);
  // Long areas (ratio >= 2) take the shorter side: 50 x 5 m -> d = 5 m.
  EXPECT_NEAR(En12464MaxCellM(50, 5), 0.2 * std::pow(5.0, std::log10(5.0)), 1e-12);
  // An exact multiple keeps its count.
  EXPECT_EQ(GridCellCount(1.0, 0.2), 5);
  EXPECT_EQ(GridCellCount(1.0000001, 0.2), 6);
}

TEST(Grids, RectangularAreasCountEachSide) {
  const Scene scene = BlackRoomWithLight(false, 0);
  // 1.6 x 0.8 m table: d = 1.6 (ratio exactly 2 -> the shorter side 0.8 m).
  StatusOr<Grid> table = LayOutGrid(scene, Rectangle("Table", 1, 1, 2.6, 1.8));
  ASSERT_TRUE(table.ok()) << table.status();
  const double p = 0.2 * std::pow(5.0, std::log10(0.8));
  EXPECT_EQ(table->nx, static_cast<int>(std::ceil(1.6 / p)));
  EXPECT_EQ(table->nz, static_cast<int>(std::ceil(0.8 / p)));
  // A fixed spacing and a border.
  GridDefinition fixed = Rectangle("Fixed", 0, 0, 6, 4);
  fixed.spacing_m = 0.5;
  fixed.border_m = 0.5;
  StatusOr<Grid> g = LayOutGrid(scene, fixed);
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_EQ(g->nx, 10);
  EXPECT_EQ(g->nz, 6);
  EXPECT_NEAR(g->points.front().position_m.x(), 0.75, 1e-12);
  EXPECT_NEAR(g->area_m2, 5.0 * 3.0, 1e-9);
  // A surround band: the task rectangle's cells are left out.
  GridDefinition surround = Rectangle("Surround", 0.5, 0.5, 3.1, 2.3);
  surround.exclude_xz = std::make_pair(Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(2.6, 1.8));
  StatusOr<Grid> band = LayOutGrid(scene, surround);
  ASSERT_TRUE(band.ok()) << band.status();
  int inside = 0;
  for (int iz = 0; iz < band->nz; ++iz) {
    for (int ix = 0; ix < band->nx; ++ix) {
      const double x = 0.5 + (ix + 0.5) * band->spacing_u_m,
                   z = 0.5 + (iz + 0.5) * band->spacing_v_m;
      inside += x > 1.0 && x < 2.6 && z > 1.0 && z < 1.8;
    }
  }
  EXPECT_GT(inside, 0);
  EXPECT_EQ(band->points.size(), static_cast<size_t>(band->nx * band->nz - inside));
  for (const CalculationPoint& p : band->points)
    EXPECT_FALSE(p.position_m.x() > 1.0 && p.position_m.x() < 2.6 && p.position_m.z() > 1.0 &&
                 p.position_m.z() < 1.8)
        << p.name;
}

TEST(Grids, FloorOutlineAndWallGrids) {
  const Scene scene = BlackRoomWithLight(false, 0);
  GridDefinition room;
  room.name = "Room";
  room.area_surface = "Room_floor";
  room.border_m = 0.5;
  StatusOr<Grid> g = LayOutGrid(scene, room);
  ASSERT_TRUE(g.ok()) << g.status();
  // The floor is 6 x 4 m; inside the border 5 x 3 m: d = 5 m.
  const double p = 0.2 * std::pow(5.0, std::log10(5.0));
  EXPECT_EQ(g->nx, static_cast<int>(std::ceil(5.0 / p)));
  EXPECT_EQ(g->nz, static_cast<int>(std::ceil(3.0 / p)));
  EXPECT_EQ(g->points.size(), static_cast<size_t>(g->nx * g->nz));
  for (const CalculationPoint& point : g->points) {
    EXPECT_GE(point.position_m.x(), 0.5);
    EXPECT_LE(point.position_m.x(), 5.5);
    EXPECT_GE(point.position_m.z(), 0.5);
    EXPECT_LE(point.position_m.z(), 3.5);
  }
  GridDefinition wall;
  wall.name = "Wall";
  wall.type = GridType::kVertical;
  wall.surface = "Room_wall_x0";
  StatusOr<Grid> w = LayOutGrid(scene, wall);
  ASSERT_TRUE(w.ok()) << w.status();
  // The x = 0 wall, 4 x 3 m, facing +x into the room.
  EXPECT_NEAR(w->normal.x(), 1.0, 1e-12);
  const double pw = 0.2 * std::pow(5.0, std::log10(4.0));
  EXPECT_EQ(w->points.size(), static_cast<size_t>(std::ceil(4.0 / pw) * std::ceil(3.0 / pw)));
  for (const CalculationPoint& point : w->points) {
    EXPECT_NEAR(point.position_m.x(), 0.0, 1e-12);
    EXPECT_GT(point.position_m.y(), 0.0);
    EXPECT_LT(point.position_m.y(), 3.0);
  }
  // The ceiling is no wall.
  wall.surface = "Room_ceiling";
  StatusOr<Grid> ceiling_as_wall = LayOutGrid(scene, wall);
  ASSERT_FALSE(ceiling_as_wall.ok());
  EXPECT_NE(ceiling_as_wall.status().message().find("not a wall"), std::string::npos);
  wall.type = GridType::kSurface;
  StatusOr<Grid> ceiling = LayOutGrid(scene, wall);
  ASSERT_TRUE(ceiling.ok()) << ceiling.status();
  EXPECT_NEAR(ceiling->normal.y(), -1.0, 1e-12);
  EXPECT_EQ(ceiling->points.size(), static_cast<size_t>(ceiling->nx * ceiling->nz));
}

TEST(Grids, StatisticsEqualBruteForce) {
  const std::vector<double> values = {310.0, 512.5, 498.0, 720.25, 255.0, 611.0, 402.0};
  double sum = 0.0;
  for (double v : values) sum += v;
  const double mean = sum / 7.0;
  const GridStatistics s = ComputeGridStatistics(values);
  EXPECT_EQ(s.points, 7);
  EXPECT_NEAR(s.mean_lux, mean, 1e-12);
  EXPECT_EQ(s.min_lux, 255.0);
  EXPECT_EQ(s.max_lux, 720.25);
  EXPECT_NEAR(s.u0, 255.0 / mean, 1e-15);
  EXPECT_NEAR(s.ud, 255.0 / 720.25, 1e-15);
  EXPECT_EQ(ComputeGridStatistics({0.0, 0.0}).u0, 0.0);
}

// I cos θ / d² at every point of a horizontal grid, a wall grid and a
// ceiling grid (which the downward light cannot reach).
class ClosedFormTest : public ::testing::TestWithParam<double> {};

TEST_P(ClosedFormTest, EveryGridValueIsIntensityCosOverDistanceSquared) {
  const double exponent = GetParam();
  const bool spot = exponent > 0.0;
  const Scene scene = BlackRoomWithLight(spot, exponent);
  StatusOr<RadiositySolution> solution = SolveRadiosity(scene, RadiosityOptions(), nullptr);
  ASSERT_TRUE(solution.ok()) << solution.status();
  GridDefinition work = Rectangle("Work", 0.2, 0.2, 5.8, 3.8);
  GridDefinition wall;
  wall.name = "Wall";
  wall.type = GridType::kVertical;
  wall.surface = "Room_wall_x0";
  wall.spacing_m = 0.4;
  StatusOr<std::vector<Grid>> grids = LayOutGrids(scene, {work, wall});
  ASSERT_TRUE(grids.ok()) << grids.status();
  StatusOr<std::vector<GridResult>> results =
      EvaluateGrids(*solution, *grids, CalculationPointOptions());
  ASSERT_TRUE(results.ok()) << results.status();
  const Light& light = scene.lights[0];
  int checked = 0;
  for (const GridResult& r : *results) {
    std::vector<double> expected;
    for (size_t i = 0; i < r.grid.points.size(); ++i) {
      const CalculationPoint& p = r.grid.points[i];
      const Vec3 d = light.position_m - p.position_m;
      const double r2 = d.squaredNorm();
      const double cos_receiver = std::max(0.0, p.normal.dot(d) / std::sqrt(r2));
      const double cos_axis = -light.direction.dot(d) / std::sqrt(r2);
      const double intensity_cd =
          spot ? (cos_axis > 0 ? 3000.0 * (exponent + 1) / (2 * kPi) * std::pow(cos_axis, exponent)
                               : 0.0)
               : 3000.0 / (4 * kPi);
      const double e = intensity_cd * cos_receiver / r2;
      expected.push_back(e);
      EXPECT_NEAR(r.illuminance_lux[i], e, 1e-9 * e + 1e-12) << r.grid.name << " " << p.name;
      EXPECT_NEAR(r.direct_illuminance_lux[i], r.illuminance_lux[i], 1e-12 * e + 1e-15);
      ++checked;
    }
    const GridStatistics brute = ComputeGridStatistics(expected);
    EXPECT_NEAR(r.statistics.mean_lux, brute.mean_lux, 1e-9 * brute.mean_lux);
    EXPECT_NEAR(r.statistics.u0, brute.u0, 1e-9);
  }
  EXPECT_GT(checked, 100);
}

INSTANTIATE_TEST_SUITE_P(PointAndSpots, ClosedFormTest, ::testing::Values(0.0, 1.0, 8.0));

// The indirect map reproduces ComputePointIlluminance's indirect part from
// the leaf radiosities (what objective/ follows as the design changes).
TEST(Grids, IndirectMapReproducesThePointsIndirectLight) {
  SceneBuilder b;
  const int grey = b.AddMaterial("grey", Rgb(0.7, 0.6, 0.5));
  b.AddBox("Room", grey, Vec3(0, 0, 0), Vec3(6, 3, 4), /*inward=*/true);
  b.AddSpotLight("Spot", Vec3(2.5, 2.8, 1.5), Vec3(0.3, -1, 0).normalized(), 4.0, 3000.0);
  const Scene scene = *std::move(b).Build();
  StatusOr<RadiositySolution> solution = SolveRadiosity(scene, RadiosityOptions(), nullptr);
  ASSERT_TRUE(solution.ok()) << solution.status();
  GridDefinition wall;
  wall.name = "Wall";
  wall.type = GridType::kVertical;
  wall.surface = "Room_wall_x1";
  StatusOr<std::vector<Grid>> grids =
      LayOutGrids(scene, {Rectangle("Work", 0.2, 0.2, 5.8, 3.8), wall});
  ASSERT_TRUE(grids.ok()) << grids.status();
  std::vector<CalculationPoint> points = (*grids)[0].points;
  points.insert(points.end(), (*grids)[1].points.begin(), (*grids)[1].points.end());
  StatusOr<std::vector<PointIlluminance>> direct_and_indirect =
      ComputePointIlluminance(*solution, points, CalculationPointOptions());
  ASSERT_TRUE(direct_and_indirect.ok());
  StatusOr<Eigen::SparseMatrix<double, Eigen::RowMajor>> map =
      ComputePointIndirectMap(*solution, points, CalculationPointOptions());
  ASSERT_TRUE(map.ok()) << map.status();
  const Eigen::MatrixX3d& b_rgb = solution->leaf_radiosity();
  for (int c = 0; c < 3; ++c) {
    const Eigen::VectorXd indirect = *map * b_rgb.col(c);
    for (size_t i = 0; i < points.size(); ++i) {
      const double expected = (*direct_and_indirect)[i].indirect_lux[c];
      EXPECT_GT(expected, 0.0);
      EXPECT_NEAR(indirect[i], expected, 1e-12 * expected) << points[i].name << " channel " << c;
    }
  }
}

TEST(Grids, BadDefinitionsAreNamed) {
  const Scene scene = BlackRoomWithLight(false, 0);
  GridDefinition d = Rectangle("Tiny", 0, 0, 1, 1);
  d.source = "grids.json: grids[3]";
  d.border_m = 0.6;
  StatusOr<Grid> g = LayOutGrid(scene, d);
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.status().message().find("grids.json: grids[3] 'Tiny'"), std::string::npos)
      << g.status();
  GridDefinition wall;
  wall.name = "W";
  wall.type = GridType::kVertical;
  wall.surface = "Nowhere";
  StatusOr<std::vector<Grid>> both = LayOutGrids(scene, {d, wall});
  ASSERT_FALSE(both.ok());
  EXPECT_NE(both.status().message().find("no surface named 'Nowhere'"), std::string::npos);
  EXPECT_NE(both.status().message().find("leaves nothing"), std::string::npos);
}

TEST(GridsFile, ParsesTheSchema) {
  StatusOr<std::vector<GridDefinition>> grids = ParseGrids(R"({"grids": [
      {"name": "Task", "type": "horizontal", "height_m": 0.8,
       "rectangle": {"min": [1, 2], "max": [3, 4]}, "spacing_m": "en12464", "border_m": 0.1,
       "exclude": {"min": [1.5, 2.5], "max": [2, 3]}},
      {"name": "Room", "area": {"surface": "Room_floor"}, "spacing_m": 0.5},
      {"name": "Wall", "type": "vertical", "surface": "Room_wall_x0"}]})",
                                                           "g.json");
  ASSERT_TRUE(grids.ok()) << grids.status();
  ASSERT_EQ(grids->size(), 3u);
  EXPECT_EQ((*grids)[0].height_m, 0.8);
  EXPECT_EQ((*grids)[0].rectangle_max_xz, Eigen::Vector2d(3, 4));
  EXPECT_FALSE((*grids)[0].spacing_m.has_value());
  EXPECT_EQ((*grids)[0].border_m, 0.1);
  ASSERT_TRUE((*grids)[0].exclude_xz.has_value());
  EXPECT_EQ((*grids)[0].exclude_xz->second, Eigen::Vector2d(2, 3));
  EXPECT_EQ((*grids)[1].area_surface, "Room_floor");
  EXPECT_EQ(*(*grids)[1].spacing_m, 0.5);
  EXPECT_EQ((*grids)[2].type, GridType::kVertical);
  EXPECT_EQ((*grids)[2].source, "g.json: grids[2]");
}

TEST(GridsFile, EveryProblemNamesFileGridAndKey) {
  StatusOr<std::vector<GridDefinition>> grids = ParseGrids(R"({"grids": [
      {"name": "A", "rectangle": {"min": [1, 2], "max": [0, 4]}, "colour": 1},
      {"name": "A", "type": "wall", "surface": "X"},
      {"name": "B", "type": "vertical", "height_m": 1},
      {"name": "C", "rectangle": {"min": [0, 0], "max": [1, 1]}, "spacing_m": -1, "border_m": "x"}]})",
                                                           "g.json");
  ASSERT_FALSE(grids.ok());
  const std::string m(grids.status().message());
  for (const char* expected :
       {"g.json: grids[0]: unknown key 'colour'",
        "g.json: grids[0].rectangle: min must be below max",
        "g.json: grids[1].name: grid 'A' is defined twice", "g.json: grids[1].type: must be",
        "g.json: grids[2].height_m: belongs to horizontal grids",
        "g.json: grids[2].surface: must name", "g.json: grids[3].spacing_m: must be a number > 0",
        "g.json: grids[3].border_m: must be a finite number"}) {
    EXPECT_NE(m.find(expected), std::string::npos) << "missing '" << expected << "' in\n" << m;
  }
  EXPECT_FALSE(ParseGrids("[1]", "g.json").ok());
  EXPECT_FALSE(ParseGrids("{\"grids\": [], \"x\": 1}", "g.json").ok());
  EXPECT_FALSE(ParseGrids("{\"grids\": [{\"name\": \"A\", \"height_m\": 1e400}]}", "g.json").ok());
  EXPECT_EQ(ReadGridsFile("/nonexistent/grids.json").status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace radiopt
