#include "radiopt/hierarchy/visibility.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

namespace radiopt {
namespace {

// End points move off their plane by this fraction of the segment's scale
// (see EndOffsetM). Embree works in single precision, whose rounding is
// about 6e-8 of a coordinate's magnitude, so 1e-6 keeps a start point on
// the correct side of its own plane by some 16 float steps while staying
// far below any geometric feature (10 µm in a 10 m room).
constexpr double kRelativeNormalOffset = 1e-6;

// A sample end counts as behind the other end's plane only beyond this
// share of the segment's length, so rounding never drops coplanar samples.
constexpr double kCoplanarTolerance = 1e-9;

uint64_t Mix64(uint64_t x) {
  // SplitMix64's finaliser: a bijection with full avalanche.
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

uint64_t HashCombine(uint64_t h, uint64_t v) { return Mix64(h ^ Mix64(v)); }

uint64_t HashDouble(uint64_t h, double d) {
  if (d == 0.0) d = 0.0;  // -0 and +0 are the same point.
  uint64_t bits;
  std::memcpy(&bits, &d, sizeof(bits));
  return HashCombine(h, bits);
}

uint64_t HashTriangle(uint64_t h, const Triangle& t) {
  for (int k = 0; k < 3; ++k) {
    for (int c = 0; c < 3; ++c) h = HashDouble(h, t.vertex(k)[c]);
  }
  return h;
}

// Kensler, "Correlated Multi-Jittered Sampling", Pixar Technical Memo 13-01
// (2013): a random permutation of [0, l) chosen by p, computed per element
// without storing it.
uint32_t Permute(uint32_t i, uint32_t l, uint32_t p) {
  uint32_t w = l - 1;
  w |= w >> 1;
  w |= w >> 2;
  w |= w >> 4;
  w |= w >> 8;
  w |= w >> 16;
  do {
    i ^= p;
    i *= 0xe170893du;
    i ^= p >> 16;
    i ^= (i & w) >> 4;
    i ^= p >> 8;
    i *= 0x0929eb3fu;
    i ^= p >> 23;
    i ^= (i & w) >> 1;
    i *= 1u | p >> 27;
    i *= 0x6935fa69u;
    i ^= (i & w) >> 11;
    i *= 0x74dcb303u;
    i ^= (i & w) >> 2;
    i *= 0x9e501cc3u;
    i ^= (i & w) >> 2;
    i *= 0xc860a3dfu;
    i &= w;
    i ^= i >> 5;
  } while (i >= l);
  return (i + p) % l;
}

// Kensler's hash to [0, 1).
double RandUnit(uint32_t i, uint32_t p) {
  i ^= p;
  i ^= i >> 17;
  i ^= i >> 10;
  i *= 0xb36534e5u;
  i ^= i >> 12;
  i ^= i >> 21;
  i *= 0x93fc4795u;
  i ^= 0xdf6e307fu;
  i ^= i >> 17;
  i *= 1u | p >> 18;
  return i * (1.0 / 4294967296.0);
}

// Sample s of n of the correlated multi-jittered pattern p on the unit
// square: with n = m × m' cells (m = floor(√n)), each sample lies in its own
// cell of the m × m' grid and in its own 1/n-wide column and row. The order
// of the samples is itself permuted by p.
Vec2 CmjSample(int s_in, int n_in, uint32_t p) {
  const auto n = static_cast<uint32_t>(n_in);
  const auto m = static_cast<uint32_t>(std::sqrt(static_cast<double>(n)));
  const uint32_t rows = (n + m - 1) / m;
  const uint32_t s = Permute(static_cast<uint32_t>(s_in), n, p * 0x51633e2du);
  const uint32_t sx = Permute(s % m, m, p * 0x68bc21ebu);
  const uint32_t sy = Permute(s / m, rows, p * 0x02e5be93u);
  const double jx = RandUnit(s, p * 0x967a889bu);
  const double jy = RandUnit(s, p * 0x368cc8b7u);
  return Vec2((s % m + (sy + jx) / rows) / m, (s / m + (sx + jy) / m) / rows);
}

// The square-root map (Turk, Graphics Gems 1990) preserves area, so strata
// of the square become strata of equal area on the triangle. y < 1/2 is the
// half on p1's side of the median from p0.
Vec3 SquareToTriangle(const Triangle& t, const Vec2& xy) {
  const double r = std::sqrt(xy.x());
  return (1.0 - r) * t.p0 + r * (1.0 - xy.y()) * t.p1 + r * xy.y() * t.p2;
}

// Distance by which an end point leaves its plane: relative to the largest
// coordinate (float rounding) and to the segment's length.
double EndOffsetM(const Vec3& p, const Vec3& q) {
  const double scale = std::max({p.cwiseAbs().maxCoeff(), q.cwiseAbs().maxCoeff(), (q - p).norm()});
  return kRelativeNormalOffset * scale;
}

// Moves `p` on a plane with unit normal `n` off the plane, toward the side
// where `toward` lies (the front side when `toward` is in the plane).
Vec3 OffsetTowards(const Vec3& p, const Vec3& n, const Vec3& toward, double offset_m) {
  const double side = n.dot(toward - p) < 0.0 ? -1.0 : 1.0;
  return p + side * offset_m * n;
}

// Strict order on (id, vertices), so that each unordered pair is sampled
// one way round whatever order the caller passes it in.
bool Precedes(const Triangle& a, int id_a, const Triangle& b, int id_b) {
  if (id_a != id_b) return id_a < id_b;
  for (int k = 0; k < 3; ++k) {
    for (int c = 0; c < 3; ++c) {
      const double x = a.vertex(k)[c], y = b.vertex(k)[c];
      if (x != y) return x < y;
    }
  }
  return false;
}

double UnoccludedFraction(const RayCaster& caster, const std::vector<Segment>& segments) {
  // One buffer per thread: the hierarchy calls this millions of times.
  thread_local std::vector<bool> occluded;
  caster.Occluded(segments, &occluded);
  size_t blocked = 0;
  for (size_t k = 0; k < segments.size(); ++k) blocked += occluded[k] ? 1 : 0;
  return 1.0 - static_cast<double>(blocked) / static_cast<double>(segments.size());
}

}  // namespace

std::vector<Triangle> FlattenTriangles(const Scene& scene) {
  std::vector<Triangle> triangles;
  triangles.reserve(static_cast<size_t>(scene.TriangleCount()));
  for (const Surface& surface : scene.surfaces) {
    triangles.insert(triangles.end(), surface.triangles.begin(), surface.triangles.end());
  }
  return triangles;
}

double VisibilityFraction(const RayCaster& caster, const Triangle& a_in, int id_a_in,
                          const Triangle& b_in, int id_b_in, const VisibilityOptions& options) {
  const bool swap = Precedes(b_in, id_b_in, a_in, id_a_in);
  const Triangle& a = swap ? b_in : a_in;
  const Triangle& b = swap ? a_in : b_in;
  const int id_a = swap ? id_b_in : id_a_in;
  const int id_b = swap ? id_a_in : id_b_in;
  const int samples = std::max(1, options.samples);

  const Vec3 n_a = a.Normal();
  const Vec3 n_b = b.Normal();
  thread_local std::vector<Segment> segments;
  segments.clear();
  // A sample whose other end lies behind either end's plane would leave
  // through the sheet it starts on: no light goes that way (a surface, one-
  // or double-sided, is opaque), and the form factor counts none of it. Such
  // samples are left out of the estimate, so V is the visible share of the
  // samples that face each other (else a segment from the inside of a closed
  // double-sided box to a wall below the box's floor would pass, and light
  // would leak in). When no sample faces the other end, V = 0.
  // (Within rounding of the plane counts as in front: coplanar elements.)
  auto add = [&](const Vec3& p, const Vec3& q) {
    const double tolerance = kCoplanarTolerance * (q - p).norm();
    if (n_a.dot(q - p) < -tolerance || n_b.dot(p - q) < -tolerance) return;
    const double offset_m = EndOffsetM(p, q);
    segments.push_back(Segment{OffsetTowards(p, n_a, q, offset_m),
                               OffsetTowards(q, n_b, p, offset_m), id_a, id_b});
  };
  if (samples == 1) {
    add(a.Centroid(), b.Centroid());
  } else {
    uint64_t h =
        HashCombine(Mix64(options.seed), static_cast<uint64_t>(static_cast<int64_t>(id_a)));
    h = HashCombine(HashTriangle(h, a), static_cast<uint64_t>(static_cast<int64_t>(id_b)));
    h = HashTriangle(h, b);
    // Two independent patterns: each permutes its own sample order, so
    // pairing sample k with sample k decorrelates the strata of the ends.
    const auto pattern_a = static_cast<uint32_t>(h);
    const auto pattern_b = static_cast<uint32_t>(h >> 32) ^ 0x5bd1e995u;
    for (int k = 0; k < samples; ++k) {
      add(SquareToTriangle(a, CmjSample(k, samples, pattern_a)),
          SquareToTriangle(b, CmjSample(k, samples, pattern_b)));
    }
  }
  if (segments.empty()) return 0.0;
  return UnoccludedFraction(caster, segments);
}

double PointVisibilityFraction(const RayCaster& caster, const Vec3& point, const Triangle& b,
                               int id_b, const VisibilityOptions& options) {
  const int samples = std::max(1, options.samples);
  const Vec3 n_b = b.Normal();
  thread_local std::vector<Segment> segments;
  segments.clear();
  auto add = [&](const Vec3& q) {
    segments.push_back(
        Segment{point, OffsetTowards(q, n_b, point, EndOffsetM(point, q)), id_b, -1});
  };
  if (samples == 1) {
    add(b.Centroid());
  } else {
    uint64_t h = Mix64(options.seed);
    for (int c = 0; c < 3; ++c) h = HashDouble(h, point[c]);
    h = HashTriangle(HashCombine(h, static_cast<uint64_t>(static_cast<int64_t>(id_b))), b);
    const auto pattern = static_cast<uint32_t>(h);
    for (int k = 0; k < samples; ++k) add(SquareToTriangle(b, CmjSample(k, samples, pattern)));
  }
  return UnoccludedFraction(caster, segments);
}

}  // namespace radiopt
