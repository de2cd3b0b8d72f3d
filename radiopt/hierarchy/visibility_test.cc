#include "radiopt/hierarchy/visibility.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <memory>
#include <random>
#include <thread>
#include <vector>

#include "radiopt/scene/scene.h"

namespace radiopt {
namespace {

// The parallelogram o, o+u, o+u+v, o+v as two triangles facing along u × v.
std::vector<Triangle> Parallelogram(const Vec3& o, const Vec3& u, const Vec3& v) {
  return {Triangle{o, o + u, o + u + v}, Triangle{o, o + u + v, o + v}};
}

// The parallelogram split into nu × nv quads (2 nu nv triangles).
std::vector<Triangle> Grid(const Vec3& o, const Vec3& u, const Vec3& v, int nu, int nv) {
  std::vector<Triangle> out;
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      for (const Triangle& t : Parallelogram(o + u * i / nu + v * j / nv, u / nu, v / nv))
        out.push_back(t);
    }
  }
  return out;
}

void Append(std::vector<Triangle>* all, const std::vector<Triangle>& more) {
  all->insert(all->end(), more.begin(), more.end());
}

std::unique_ptr<RayCaster> MakeCaster(const std::vector<Triangle>& triangles) {
  StatusOr<std::unique_ptr<RayCaster>> caster = MakeEmbreeRayCaster(triangles);
  EXPECT_TRUE(caster.ok()) << caster.status();
  return caster.ok() ? std::move(caster).value() : nullptr;
}

VisibilityOptions Samples(int samples, uint64_t seed = 1) {
  VisibilityOptions options;
  options.samples = samples;
  options.seed = seed;
  return options;
}

bool Contains(const Triangle& t, const Vec3& p) {
  const Vec3 n = t.ScaledNormal();
  for (int k = 0; k < 3; ++k) {
    const Vec3& a = t.vertex(k);
    const Vec3& b = t.vertex((k + 1) % 3);
    if ((b - a).cross(p - a).dot(n) < 0.0) return false;
  }
  return std::abs(n.normalized().dot(p - t.p0)) < 1e-9;
}

// Id of the triangle in [first, last) whose plane region contains p.
int ContainingId(const std::vector<Triangle>& triangles, int first, int last, const Vec3& p) {
  for (int i = first; i < last; ++i) {
    if (Contains(triangles[i], p)) return i;
  }
  ADD_FAILURE() << "no triangle contains (" << p.transpose() << ")";
  return -1;
}

// ---------------------------------------------------------------------------
// Two unit squares facing each other one metre apart.

constexpr int kBottom0 = 0, kTop0 = 2;

std::vector<Triangle> FacingSquares() {
  std::vector<Triangle> t = Parallelogram({0, 0, 0}, {0, 0, 1}, {1, 0, 0});  // Faces +y.
  Append(&t, Parallelogram({0, 1, 0}, {1, 0, 0}, {0, 0, 1}));                // Faces -y.
  return t;
}

TEST(VisibilityFraction, ParallelSquaresWithNothingBetweenAreFullyVisible) {
  const std::vector<Triangle> t = FacingSquares();
  std::unique_ptr<RayCaster> caster = MakeCaster(t);
  ASSERT_NE(caster, nullptr);
  for (int samples : {1, 4, 16, 7}) {
    for (int a = kBottom0; a < kBottom0 + 2; ++a) {
      for (int b = kTop0; b < kTop0 + 2; ++b) {
        EXPECT_EQ(VisibilityFraction(*caster, t[a], a, t[b], b, Samples(samples)), 1.0)
            << "pair " << a << "-" << b << ", " << samples << " samples";
      }
    }
  }
}

TEST(VisibilityFraction, LargePlaneBetweenBlocksEverything) {
  std::vector<Triangle> t = FacingSquares();
  // Faces -y on purpose: the back of a surface occludes as well.
  Append(&t, Parallelogram({-10, 0.5, -10}, {20, 0, 0}, {0, 0, 20}));
  std::unique_ptr<RayCaster> caster = MakeCaster(t);
  ASSERT_NE(caster, nullptr);
  for (int samples : {1, 4, 16}) {
    for (int a = kBottom0; a < kBottom0 + 2; ++a) {
      for (int b = kTop0; b < kTop0 + 2; ++b) {
        EXPECT_EQ(VisibilityFraction(*caster, t[a], a, t[b], b, Samples(samples)), 0.0)
            << "pair " << a << "-" << b << ", " << samples << " samples";
      }
    }
    EXPECT_EQ(PointVisibilityFraction(*caster, Vec3(0.5, 2, 0.5), t[kBottom0], kBottom0,
                                      Samples(samples)),
              0.0)
        << samples << " samples";
  }
}

// A half-plane blocker, parallel to the receiver triangle, whose edge runs
// over the receiver's median from p0: the strata split the triangle along
// that median (visibility.h), so exactly half of the receiver's samples lie
// in its shadow.
struct HalfShadowScene {
  std::vector<Triangle> triangles;
  Triangle receiver;
  static constexpr int kReceiver = 0;
  static constexpr int kSource = 1;  // Triangles 1 and 2: a square above.
};

// `edge_height_m` above the receiver plane (y = 0); the blocker edge lies
// in the plane through `apex` and the median (so its shadow from `apex` is
// exactly the median), or straight above the median when `apex` is null.
HalfShadowScene MakeHalfShadowScene(double edge_height_m, const Vec3* apex) {
  HalfShadowScene s;
  s.receiver = Triangle{{0, 0, 0}, {0, 0, 1}, {1, 0, 0}};  // Faces +y.
  s.triangles.push_back(s.receiver);
  Append(&s.triangles, Parallelogram({0, 1, 0}, {1, 0, 0}, {0, 0, 1}));  // Source, faces -y.
  const Vec3 p0 = s.receiver.p0;
  const Vec3 mid = 0.5 * (s.receiver.p1 + s.receiver.p2);
  auto lift = [&](const Vec3& x) {
    if (apex == nullptr) return Vec3(x + Vec3(0, edge_height_m, 0));
    return Vec3(*apex + (x - *apex) * (1.0 - edge_height_m / apex->y()));
  };
  const Vec3 e0 = lift(p0), e1 = lift(mid);
  const Vec3 along = (e1 - e0).normalized();
  // In the blocker's plane, perpendicular to its edge, toward p1's side.
  Vec3 across = Vec3(0, 1, 0).cross(along);
  if (across.dot(s.receiver.p1 - p0) < 0) across = -across;
  // The blocker's plane contains `along` and is horizontal across it.
  Append(&s.triangles, Parallelogram(e0 - 10 * along, 20 * along, 10 * across));
  return s;
}

TEST(VisibilityFraction, HalfPlaneBlockerAlignedToStrataBlocksHalf) {
  // The blocker sits 1e-4 m above the receiver, so a segment's fate differs
  // from its receiver end's side of the median only if that end lies within
  // 1e-4 × (lateral reach 1.5 m / height 1 m) = 1.5e-4 m of the median: a
  // band of about 3e-4 of the triangle's area. Each jittered sample falls in
  // it with that probability, so at most one sample of N may flip: the
  // tolerance is 1/N (and the mean over seeds must be within 1e-3).
  const HalfShadowScene s = MakeHalfShadowScene(1e-4, nullptr);
  std::unique_ptr<RayCaster> caster = MakeCaster(s.triangles);
  ASSERT_NE(caster, nullptr);
  for (int samples : {4, 16, 64}) {
    double sum = 0.0;
    constexpr int kSeeds = 40;
    for (int seed = 1; seed <= kSeeds; ++seed) {
      for (int src = HalfShadowScene::kSource; src < HalfShadowScene::kSource + 2; ++src) {
        const double v = VisibilityFraction(*caster, s.triangles[src], src, s.receiver,
                                            HalfShadowScene::kReceiver, Samples(samples, seed));
        EXPECT_NEAR(v, 0.5, 1.0 / samples) << samples << " samples, seed " << seed;
        sum += v;
      }
    }
    EXPECT_NEAR(sum / (2 * kSeeds), 0.5, 1e-3) << samples << " samples";
    std::cout << "half-plane blocker, " << samples << " samples: mean visibility "
              << sum / (2 * kSeeds) << " over " << 2 * kSeeds << " pairs\n";
  }
}

TEST(PointVisibilityFraction, HalfPlaneBlockerAlignedToStrataBlocksHalf) {
  // The blocker's edge is in the plane of the light and the median, so the
  // shadow edge is the median itself and the answer is exactly 1/2: a sample
  // would have to land within single-precision rounding (~1e-7 m) of the
  // median to flip, a chance of ~1e-3 over all the sets below. The per-set
  // bound of 1/N (one sample) is checked first for a readable message.
  const Vec3 light(0.3, 1.0, 0.4);
  const HalfShadowScene s = MakeHalfShadowScene(0.5, &light);
  std::unique_ptr<RayCaster> caster = MakeCaster(s.triangles);
  ASSERT_NE(caster, nullptr);
  int exact = 0, total = 0;
  for (int samples : {4, 16, 64}) {
    for (int seed = 1; seed <= 40; ++seed) {
      const double v = PointVisibilityFraction(*caster, light, s.receiver,
                                               HalfShadowScene::kReceiver, Samples(samples, seed));
      EXPECT_NEAR(v, 0.5, 1.0 / samples) << samples << " samples, seed " << seed;
      exact += v == 0.5 ? 1 : 0;
      ++total;
    }
  }
  EXPECT_EQ(exact, total) << "some sample sets were split unevenly by the exact median shadow";
  std::cout << "half-plane blocker from a point: " << exact << " of " << total
            << " sample sets exactly 0.5\n";
}

TEST(PointVisibilityFraction, UnoccludedAndOccludedPoint) {
  std::vector<Triangle> t = FacingSquares();
  std::unique_ptr<RayCaster> open = MakeCaster(t);
  Append(&t, Parallelogram({-10, 0.5, -10}, {0, 0, 20}, {20, 0, 0}));
  std::unique_ptr<RayCaster> closed = MakeCaster(t);
  ASSERT_NE(open, nullptr);
  ASSERT_NE(closed, nullptr);
  // The light sits just under the top square: the top square (not ignored)
  // must not block it, and the plane at y = 0.5 must.
  const Vec3 light(0.5, 0.99, 0.5);
  for (int samples : {1, 4, 16}) {
    EXPECT_EQ(PointVisibilityFraction(*open, light, t[kBottom0], kBottom0, Samples(samples)), 1.0);
    EXPECT_EQ(PointVisibilityFraction(*closed, light, t[kBottom0], kBottom0, Samples(samples)),
              0.0);
  }
}

TEST(VisibilityFraction, SamplesBelowOneAreTreatedAsOne) {
  // A small blocker over the centre of the receiver square's first triangle:
  // the centroid ray is blocked, so 1 sample gives 0 while 16 give more.
  std::vector<Triangle> t = FacingSquares();
  const Vec3 c = t[kBottom0].Centroid();
  Append(&t, Parallelogram(c + Vec3(-0.02, 0.1, -0.02), {0.04, 0, 0}, {0, 0, 0.04}));
  std::unique_ptr<RayCaster> caster = MakeCaster(t);
  ASSERT_NE(caster, nullptr);
  const Vec3 light(c.x(), 0.9, c.z());  // Under the top square.
  ASSERT_EQ(PointVisibilityFraction(*caster, light, t[kBottom0], kBottom0, Samples(1)), 0.0);
  ASSERT_GT(PointVisibilityFraction(*caster, light, t[kBottom0], kBottom0, Samples(16)), 0.5);
  for (int samples : {0, -3}) {
    EXPECT_EQ(PointVisibilityFraction(*caster, light, t[kBottom0], kBottom0, Samples(samples)), 0.0)
        << samples;
    EXPECT_EQ(VisibilityFraction(*caster, t[kTop0], kTop0, t[kBottom0], kBottom0, Samples(samples)),
              VisibilityFraction(*caster, t[kTop0], kTop0, t[kBottom0], kBottom0, Samples(1)))
        << samples;
  }
}

// ---------------------------------------------------------------------------
// No self-occlusion.

// The identity, and a tilted, shifted pose under which every sample point is
// off its plane by single-precision rounding.
std::vector<Eigen::Isometry3d> CornerPoses() {
  Eigen::Isometry3d tilted = Eigen::Isometry3d::Identity();
  tilted.translate(Vec3(3.7, 1.3, -2.1));
  tilted.rotate(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  return {Eigen::Isometry3d::Identity(), tilted};
}

TEST(VisibilityFraction, SubTrianglesOfOneInputTriangleSeeEachOther) {
  // One input triangle of a floor of several, split 4 ways twice; every pair
  // of its sub-triangles is coplanar and must not be blocked by the floor.
  for (const Eigen::Isometry3d& pose : CornerPoses()) {
    std::vector<Triangle> floor;
    for (const Triangle& t : Grid({0, 0, 0}, {0, 0, 2}, {2, 0, 0}, 2, 2)) {
      floor.push_back(Triangle{pose * t.p0, pose * t.p1, pose * t.p2});
    }
    std::unique_ptr<RayCaster> caster = MakeCaster(floor);
    ASSERT_NE(caster, nullptr);
    std::vector<Triangle> elements = {floor[3]};
    for (int level = 0; level < 2; ++level) {
      std::vector<Triangle> next;
      for (const Triangle& e : elements) {
        const Vec3 m01 = 0.5 * (e.p0 + e.p1), m12 = 0.5 * (e.p1 + e.p2), m20 = 0.5 * (e.p2 + e.p0);
        next.insert(next.end(), {Triangle{e.p0, m01, m20}, Triangle{m01, e.p1, m12},
                                 Triangle{m20, m12, e.p2}, Triangle{m01, m12, m20}});
      }
      elements = next;
    }
    ASSERT_EQ(elements.size(), 16u);
    for (size_t i = 0; i < elements.size(); ++i) {
      for (size_t j = 0; j < elements.size(); ++j) {
        if (i == j) continue;
        EXPECT_EQ(VisibilityFraction(*caster, elements[i], 3, elements[j], 3, Samples(16)), 1.0)
            << "sub-triangles " << i << " and " << j;
      }
    }
  }
}

// A floor (local y = 0, faces +y) and a wall (local z = 0, faces +z) of 8
// triangles each, meeting along the local x axis; the floor's triangles also
// meet each other on lines that reach the shared edge. The tilted, shifted
// pose puts every sample point off its plane by single-precision rounding,
// which is what the end-point offset must overcome.
struct Corner {
  Eigen::Isometry3d pose;
  std::vector<Triangle> triangles;
  static constexpr int kFloorBegin = 0, kFloorEnd = 8, kWallBegin = 8, kWallEnd = 16;

  Triangle Place(const Triangle& local) const {
    return Triangle{pose * local.p0, pose * local.p1, pose * local.p2};
  }
};

Corner MakeCorner(const Eigen::Isometry3d& pose) {
  Corner c;
  c.pose = pose;
  std::vector<Triangle> local = Grid({0, 0, 0}, {0, 0, 2}, {2, 0, 0}, 2, 2);
  Append(&local, Grid({0, 0, 0}, {2, 0, 0}, {0, 2, 0}, 2, 2));
  for (const Triangle& t : local) c.triangles.push_back(c.Place(t));
  return c;
}

TEST(VisibilityFraction, FloorAndWallSharingAnEdgeSeeEachOther) {
  for (const Eigen::Isometry3d& pose : CornerPoses()) {
    const Corner c = MakeCorner(pose);
    std::unique_ptr<RayCaster> caster = MakeCaster(c.triangles);
    ASSERT_NE(caster, nullptr);
    for (int samples : {1, 4, 16}) {
      for (int f = Corner::kFloorBegin; f < Corner::kFloorEnd; ++f) {
        for (int w = Corner::kWallBegin; w < Corner::kWallEnd; ++w) {
          EXPECT_EQ(
              VisibilityFraction(*caster, c.triangles[f], f, c.triangles[w], w, Samples(samples)),
              1.0)
              << "floor " << f << ", wall " << w << ", " << samples << " samples";
        }
      }
    }
  }
}

TEST(VisibilityFraction, TinyElementsAtTheSharedEdgeSeeEachOther) {
  // Elements 1e-4 m across whose sample points lie within ~1e-5 m of the
  // shared edge, placed where floor (or wall) triangles meet each other and
  // the edge: x = 0, 1, 2 and in between. Their own input triangles are
  // ignored; the neighbours are not, and must not block either.
  for (const Eigen::Isometry3d& pose : CornerPoses()) {
    const Corner c = MakeCorner(pose);
    std::unique_ptr<RayCaster> caster = MakeCaster(c.triangles);
    ASSERT_NE(caster, nullptr);
    constexpr double kSize = 1e-4;
    struct Element {
      Triangle t;
      int id;
    };
    std::vector<Element> floor, wall;
    for (double x : {0.0, 0.5, 1.0 - kSize, 1.0, 2.0 - kSize}) {
      const Triangle f = c.Place(Triangle{{x, 0, 0}, {x, 0, kSize}, {x + kSize, 0, 0}});
      const Triangle w = c.Place(Triangle{{x, 0, 0}, {x + kSize, 0, 0}, {x, kSize, 0}});
      floor.push_back(
          {f, ContainingId(c.triangles, Corner::kFloorBegin, Corner::kFloorEnd, f.Centroid())});
      wall.push_back(
          {w, ContainingId(c.triangles, Corner::kWallBegin, Corner::kWallEnd, w.Centroid())});
    }
    // Whole input triangles too: near-edge samples against far ones.
    for (int i = Corner::kFloorBegin; i < Corner::kFloorEnd; ++i) {
      floor.push_back({c.triangles[i], i});
    }
    for (int i = Corner::kWallBegin; i < Corner::kWallEnd; ++i) wall.push_back({c.triangles[i], i});
    for (int samples : {1, 16}) {
      for (const Element& f : floor) {
        for (const Element& w : wall) {
          EXPECT_EQ(VisibilityFraction(*caster, f.t, f.id, w.t, w.id, Samples(samples)), 1.0)
              << "floor element at " << f.t.p0.transpose() << " (id " << f.id
              << "), wall element at " << w.t.p0.transpose() << " (id " << w.id << "), " << samples
              << " samples";
        }
      }
    }
  }
}

TEST(PointVisibilityFraction, CoplanarNeighboursDoNotBlockRaysFromNearTheirSharedEdge) {
  // Tiny elements of floor triangle 0 hugging its diagonal (shared with
  // floor triangle 1); lights low over triangle 1 see them at grazing angles
  // down to 4e-4 rad, the rays skimming over triangle 1.
  for (const Eigen::Isometry3d& pose : CornerPoses()) {
    const Corner c = MakeCorner(pose);
    std::unique_ptr<RayCaster> caster = MakeCaster(c.triangles);
    ASSERT_NE(caster, nullptr);
    const Triangle& t0 = c.triangles[0];
    const Triangle& t1 = c.triangles[1];
    const Vec3 up = t0.Normal();
    const Vec3 along = (t0.p2 - t0.p0).normalized();  // Triangle 0's p0-p2 is the diagonal.
    const Vec3 into_t0 = (t0.p1 - t0.p0).normalized();
    for (double s : {0.1, 0.5, 0.9}) {
      const Vec3 on_diagonal = t0.p0 + s * (t0.p2 - t0.p0);
      const Triangle element{on_diagonal, on_diagonal + 1e-4 * into_t0, on_diagonal + 1e-4 * along};
      ASSERT_EQ(ContainingId(c.triangles, 0, 8, element.Centroid()), 0);
      for (double height_m : {1e-4, 1e-3, 0.1}) {
        const Vec3 light = t1.Centroid() + height_m * up;
        for (int samples : {1, 16, 64}) {
          EXPECT_EQ(PointVisibilityFraction(*caster, light, element, 0, Samples(samples)), 1.0)
              << "element at " << s << " of the diagonal, light " << height_m
              << " m over the neighbour, " << samples << " samples";
        }
      }
    }
  }
}

// ---------------------------------------------------------------------------
// Robust (watertight) traversal.

TEST(EmbreeRayCaster, SegmentsThroughASharedEdgeOrVertexAreBlocked) {
  // An occluding quad as two triangles sharing a diagonal, and a disc as a
  // fan of 16 triangles around its centre, both tilted and shifted so that
  // their vertices are not round numbers. Segments aimed exactly at a point
  // of the diagonal, at a fan edge or at the fan's centre, at least 30° off
  // the plane (so that rounding of the end points cannot steer them out of
  // the occluder), must all be blocked. Without the robust flag Embree lets
  // about 1 % of them through (40 of these 3000 when this was written).
  const Eigen::Isometry3d pose = CornerPoses()[1];
  std::vector<Triangle> local = Parallelogram({0, 0, 0}, {1, 0, 0}, {0, 0, 1});
  const Vec3 centre_local(2.5, 0, 0.5);
  constexpr int kFan = 16;
  for (int k = 0; k < kFan; ++k) {
    const double a0 = 2 * kPi * k / kFan, a1 = 2 * kPi * (k + 1) / kFan;
    local.push_back(Triangle{centre_local, centre_local + 0.5 * Vec3(std::cos(a0), 0, std::sin(a0)),
                             centre_local + 0.5 * Vec3(std::cos(a1), 0, std::sin(a1))});
  }
  std::vector<Triangle> t;
  // Vertices as Embree stores them, so that "exactly on the edge" holds for
  // the geometry it traces.
  auto rounded = [](const Vec3& p) { return Vec3(p.cast<float>().cast<double>()); };
  for (const Triangle& l : local) {
    t.push_back(Triangle{rounded(pose * l.p0), rounded(pose * l.p1), rounded(pose * l.p2)});
  }
  std::unique_ptr<RayCaster> caster = MakeCaster(t);
  ASSERT_NE(caster, nullptr);
  const Vec3 normal = t[0].Normal();
  const Vec3 centre = t[2].p0;

  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto direction = [&] {
    while (true) {
      const Vec3 d = Vec3(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5);
      if (d.norm() > 0.1 && std::abs(d.normalized().dot(normal)) > 0.5) return Vec3(d.normalized());
    }
  };
  std::vector<Segment> segments;
  for (int k = 0; k < 1000; ++k) {
    const double s = 0.01 + 0.98 * unit(rng);
    const Vec3 on_diagonal = t[0].p0 + s * (t[0].p2 - t[0].p0);  // Quad's shared edge.
    const Triangle& wedge = t[2 + k % kFan];
    const Vec3 on_spoke = wedge.p0 + s * (wedge.p1 - wedge.p0);  // Fan's shared edge.
    for (const Vec3& hit : {on_diagonal, on_spoke, centre}) {
      const Vec3 d = direction();
      segments.push_back(Segment{hit - 0.4 * d, hit + 0.4 * d});
    }
  }
  std::vector<bool> occluded;
  caster->Occluded(segments, &occluded);
  ASSERT_EQ(occluded.size(), segments.size());
  int leaks = 0;
  for (size_t k = 0; k < segments.size(); ++k) {
    if (occluded[k]) continue;
    if (++leaks <= 5) {
      ADD_FAILURE() << "segment " << k << " (aimed at the "
                    << (k % 3 == 0   ? "diagonal"
                        : k % 3 == 1 ? "fan edge"
                                     : "fan centre")
                    << ") leaked: (" << segments[k].from.transpose() << ") -> ("
                    << segments[k].to.transpose() << ")";
    }
  }
  EXPECT_EQ(leaks, 0) << "of " << segments.size();
  std::cout << "watertight: " << leaks << " of " << segments.size() << " segments leaked\n";
}

TEST(EmbreeRayCaster, IgnoredTrianglesAndEndPointsDoNotOcclude) {
  // Three parallel planes at y = 1, 2, 3 between y = 0 and y = 4.
  std::vector<Triangle> t;
  for (double y : {1.0, 2.0, 3.0}) {
    t.push_back(Triangle{{-5, y, -5}, {-5, y, 5}, {5, y, 0}});
  }
  std::unique_ptr<RayCaster> caster = MakeCaster(t);
  ASSERT_NE(caster, nullptr);
  const Vec3 lo(0, 0, 0), hi(0, 4, 0);
  std::vector<Segment> segments = {
      {lo, hi, -1, -1},                            // 0: blocked.
      {lo, Vec3(0, 1.5, 0), 0, -1},                // 1: only plane 0, ignored.
      {lo, Vec3(0, 1.5, 0), -1, 0},                // 2: likewise via ignore_b.
      {lo, Vec3(0, 2.5, 0), 0, -1},                // 3: plane 1 still blocks.
      {Vec3(0, 1, 0), Vec3(0, 2, 0), -1, -1},      // 4: ends on planes 0 and 1: open.
      {Vec3(0, 1.5, 0), Vec3(0, 1.5, 0), -1, -1},  // 5: empty segment: open.
      {Vec3(0, 2.5, 0), Vec3(0, 1.5, 0), -1, -1},  // 6: downward through plane 1.
      {lo, hi, 0, 2},                              // 7: plane 1 remains.
      {Vec3(0, 1.5, 0), hi, 1, 2},                 // 8: both ignored: open.
  };
  const std::vector<bool> expected = {true, false, false, true, false, false, true, true, false};
  std::vector<bool> occluded;
  caster->Occluded(segments, &occluded);
  ASSERT_EQ(occluded.size(), expected.size());
  for (size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(occluded[k], expected[k]) << "segment " << k;
  }
  EXPECT_EQ(caster->segments_tested(), static_cast<int64_t>(segments.size()));
  caster->Occluded({}, &occluded);
  EXPECT_TRUE(occluded.empty());
  EXPECT_EQ(caster->segments_tested(), static_cast<int64_t>(segments.size()));
}

TEST(EmbreeRayCaster, EmptySceneOccludesNothing) {
  std::unique_ptr<RayCaster> caster = MakeCaster({});
  ASSERT_NE(caster, nullptr);
  std::vector<bool> occluded;
  caster->Occluded({Segment{Vec3(0, 0, 0), Vec3(1, 1, 1)}}, &occluded);
  ASSERT_EQ(occluded.size(), 1u);
  EXPECT_FALSE(occluded[0]);
}

TEST(FlattenTriangles, FollowsSceneOrder) {
  SceneBuilder b;
  const int grey = b.AddMaterial("grey", Rgb(0.5, 0.5, 0.5));
  b.AddQuad("A", grey, {0, 0, 0}, {1, 0, 0}, {0, 0, -1});
  b.AddSurface("B", grey, {Triangle{{0, 1, 0}, {1, 1, 0}, {0, 2, 0}}});
  b.AddQuad("C", grey, {5, 0, 0}, {1, 0, 0}, {0, 1, 0});
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  const std::vector<Triangle> flat = FlattenTriangles(*scene);
  ASSERT_EQ(flat.size(), 5u);
  int k = 0;
  for (const Surface& s : scene->surfaces) {
    for (const Triangle& t : s.triangles) {
      EXPECT_EQ(flat[k].p0, t.p0) << "triangle " << k;
      EXPECT_EQ(flat[k].p1, t.p1) << "triangle " << k;
      EXPECT_EQ(flat[k].p2, t.p2) << "triangle " << k;
      ++k;
    }
  }
}

// ---------------------------------------------------------------------------
// Determinism.

// A closed room (inward) with a few blocks inside: many partial visibilities.
std::vector<Triangle> ClutteredRoom() {
  SceneBuilder b;
  const int grey = b.AddMaterial("grey", Rgb(0.5, 0.5, 0.5));
  b.AddBox("Room", grey, {0, 0, 0}, {4, 3, 5}, /*inward=*/true);
  b.AddBox("Desk", grey, {1, 0.7, 1}, {2.5, 0.75, 2}, /*inward=*/false);
  b.AddBox("Shelf", grey, {3, 0, 3}, {3.5, 2, 4.5}, /*inward=*/false);
  b.AddBox("Pillar", grey, {1.8, 0, 3}, {2.2, 3, 3.4}, /*inward=*/false);
  StatusOr<Scene> scene = std::move(b).Build();
  EXPECT_TRUE(scene.ok()) << scene.status();
  return FlattenTriangles(*scene);
}

std::vector<double> AllPairs(const RayCaster& caster, const std::vector<Triangle>& t,
                             const VisibilityOptions& options, int first_row, int row_step) {
  const int n = static_cast<int>(t.size());
  std::vector<double> out(static_cast<size_t>(n) * n, -1.0);
  for (int i = first_row; i < n; i += row_step) {
    for (int j = 0; j < n; ++j) {
      out[static_cast<size_t>(i) * n + j] = VisibilityFraction(caster, t[i], i, t[j], j, options);
    }
  }
  return out;
}

TEST(VisibilityFraction, IsDeterministicSymmetricAndThreadIndependent) {
  const std::vector<Triangle> t = ClutteredRoom();
  std::unique_ptr<RayCaster> caster = MakeCaster(t);
  ASSERT_NE(caster, nullptr);
  const int n = static_cast<int>(t.size());
  const VisibilityOptions options = Samples(16, 42);
  const std::vector<double> first = AllPairs(*caster, t, options, 0, 1);
  const std::vector<double> second = AllPairs(*caster, t, options, 0, 1);
  // Two threads, interleaved rows, sharing the caster.
  std::vector<double> even, odd;
  std::thread t0([&] { even = AllPairs(*caster, t, options, 0, 2); });
  std::thread t1([&] { odd = AllPairs(*caster, t, options, 1, 2); });
  t0.join();
  t1.join();
  int partial = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const size_t k = static_cast<size_t>(i) * n + j;
      const double threaded = (i % 2 == 0 ? even : odd)[k];
      ASSERT_EQ(first[k], second[k]) << "pair " << i << "-" << j;
      ASSERT_EQ(first[k], threaded) << "pair " << i << "-" << j;
      ASSERT_EQ(first[k], first[static_cast<size_t>(j) * n + i]) << "pair " << i << "-" << j;
      ASSERT_GE(first[k], 0.0);
      ASSERT_LE(first[k], 1.0);
      partial += (first[k] > 0.0 && first[k] < 1.0) ? 1 : 0;
    }
  }
  // The scene is meant to exercise partial visibility.
  EXPECT_GT(partial, n);
  std::cout << "cluttered room: " << n * n << " ordered pairs, " << partial
            << " partly visible, identical on 2 threads and under swapping\n";
  // A different seed moves the samples.
  EXPECT_NE(AllPairs(*caster, t, Samples(16, 43), 0, 1), first);
}

// ---------------------------------------------------------------------------
// A user-supplied RayCaster: brute force Möller–Trumbore in double precision
// on the same single-precision vertices Embree stores.

class BruteForceRayCaster : public RayCaster {
 public:
  explicit BruteForceRayCaster(const std::vector<Triangle>& triangles) {
    for (const Triangle& t : triangles) {
      Triangle f;
      for (int k = 0; k < 3; ++k) {
        const Vec3 p = t.vertex(k).cast<float>().cast<double>();
        (k == 0 ? f.p0 : k == 1 ? f.p1 : f.p2) = p;
      }
      triangles_.push_back(f);
    }
  }

  void Occluded(const std::vector<Segment>& segments, std::vector<bool>* occluded) const override {
    occluded->assign(segments.size(), false);
    tested_ += static_cast<int64_t>(segments.size());
    for (size_t k = 0; k < segments.size(); ++k) {
      const Segment& s = segments[k];
      const double length = (s.to - s.from).norm();
      if (!(length > 0.0)) continue;
      const Vec3 dir = (s.to - s.from) / length;
      for (int i = 0; i < static_cast<int>(triangles_.size()); ++i) {
        if (i == s.ignore_a || i == s.ignore_b) continue;
        const double t = Hit(triangles_[i], s.from, dir);
        if (t > 1e-6 * length && t < length * (1 - 1e-6)) {
          (*occluded)[k] = true;
          break;
        }
      }
    }
  }
  int64_t segments_tested() const override { return tested_; }

  // Ray parameter of the hit, or -1.
  static double Hit(const Triangle& tri, const Vec3& o, const Vec3& d) {
    const Vec3 e1 = tri.p1 - tri.p0, e2 = tri.p2 - tri.p0;
    const Vec3 p = d.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-300) return -1;
    const Vec3 s = o - tri.p0;
    const double u = s.dot(p) / det;
    const Vec3 q = s.cross(e1);
    const double v = d.dot(q) / det;
    if (u < 0 || v < 0 || u + v > 1) return -1;
    return e2.dot(q) / det;
  }

 private:
  std::vector<Triangle> triangles_;
  mutable std::atomic<int64_t> tested_{0};
};

TEST(RayCaster, BruteForceUserImplementationAgreesWithEmbree) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto random_point = [&] { return Vec3(unit(rng), unit(rng), unit(rng)); };
  std::vector<Triangle> soup;
  for (int i = 0; i < 300; ++i) {
    const Vec3 c = random_point();
    soup.push_back(Triangle{c, c + 0.2 * (random_point() - Vec3::Constant(0.5)),
                            c + 0.2 * (random_point() - Vec3::Constant(0.5))});
  }
  std::unique_ptr<RayCaster> embree = MakeCaster(soup);
  ASSERT_NE(embree, nullptr);
  const BruteForceRayCaster brute(soup);

  std::vector<Segment> segments;
  for (int k = 0; k < 1000; ++k) {
    Segment s{random_point(), random_point()};
    // Single-precision end points, as Embree sees them.
    s.from = s.from.cast<float>().cast<double>();
    s.to = s.to.cast<float>().cast<double>();
    if (k % 3 == 0) s.ignore_a = static_cast<int>(rng() % soup.size());
    if (k % 5 == 0) s.ignore_b = static_cast<int>(rng() % soup.size());
    segments.push_back(s);
  }
  std::vector<bool> by_embree, by_brute;
  embree->Occluded(segments, &by_embree);
  brute.Occluded(segments, &by_brute);
  int differ = 0, blocked = 0;
  for (size_t k = 0; k < segments.size(); ++k) {
    blocked += by_brute[k] ? 1 : 0;
    if (by_embree[k] != by_brute[k]) {
      ++differ;
      ADD_FAILURE() << "segment " << k << ": Embree " << by_embree[k] << ", brute force "
                    << by_brute[k];
    }
  }
  EXPECT_EQ(differ, 0);
  std::cout << "brute force vs Embree: " << differ << " of " << segments.size()
            << " segments differ (" << blocked << " occluded)\n";
  // Both answers must occur for the comparison to mean anything.
  EXPECT_GT(blocked, 100);
  EXPECT_LT(blocked, 900);

  // VisibilityFraction works on the user's caster and gives Embree's answer.
  for (int k = 0; k < 100; ++k) {
    const int a = static_cast<int>(rng() % soup.size()), b = static_cast<int>(rng() % soup.size());
    const Vec3 light = random_point();
    EXPECT_EQ(VisibilityFraction(brute, soup[a], a, soup[b], b, Samples(16)),
              VisibilityFraction(*embree, soup[a], a, soup[b], b, Samples(16)))
        << "pair " << a << "-" << b;
    EXPECT_EQ(PointVisibilityFraction(brute, light, soup[b], b, Samples(16)),
              PointVisibilityFraction(*embree, light, soup[b], b, Samples(16)))
        << "triangle " << b;
  }
  EXPECT_GT(brute.segments_tested(), 1000);
}

}  // namespace
}  // namespace radiopt
