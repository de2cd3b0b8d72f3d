#include "radiopt/hierarchy/links.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "radiopt/base/option_check.h"
#include "radiopt/base/parallel.h"
#include "radiopt/base/timing.h"
#include "radiopt/hierarchy/form_factor.h"

namespace radiopt {

namespace {

// Smallest and largest angle (as cosines) between `axis` and the directions
// from `origin` to points of triangle `t`. The largest angle is attained at
// a vertex (cones around an axis are convex); the smallest is 0 when the
// axis ray pierces the triangle, else it is on an edge, which is sampled.
void AxisAngleRange(const Vec3& origin, const Vec3& axis, const Triangle& t, double* cos_min_angle,
                    double* cos_max_angle) {
  double cmax = -1.0, cmin = 1.0;
  auto visit = [&](const Vec3& p) {
    const Vec3 d = p - origin;
    const double len = d.norm();
    const double c = len > 0.0 ? axis.dot(d) / len : 1.0;
    cmax = std::max(cmax, c);
    cmin = std::min(cmin, c);
  };
  constexpr int kEdgeSamples = 8;
  for (int e = 0; e < 3; ++e) {
    const Vec3& a = t.vertex(e);
    const Vec3& b = t.vertex((e + 1) % 3);
    for (int k = 0; k < kEdgeSamples; ++k)
      visit(a + (b - a) * (static_cast<double>(k) / kEdgeSamples));
  }
  // Axis ray against the triangle's plane, then an inside test.
  const Vec3 n = t.ScaledNormal();
  const double denom = n.dot(axis);
  if (std::abs(denom) > 0.0) {
    const double s = n.dot(t.p0 - origin) / denom;
    if (s > 0.0) {
      const Vec3 x = origin + s * axis;
      const bool inside = n.dot((t.p1 - t.p0).cross(x - t.p0)) >= 0.0 &&
                          n.dot((t.p2 - t.p1).cross(x - t.p1)) >= 0.0 &&
                          n.dot((t.p0 - t.p2).cross(x - t.p2)) >= 0.0;
      if (inside) cmax = 1.0;
    }
  }
  *cos_min_angle = cmax;
  *cos_max_angle = cmin;
}

// Rays that first probe a link's visibility.
constexpr int kProbeRays = 4;
// Rays along an element's normal that look for a near occluder.
constexpr int kCoverProbes = 15;

}  // namespace

Status RefinementOptions::Validate() const {
  OptionCheck check("RefinementOptions");
  check.FiniteGreater("bf_threshold_relative", bf_threshold_relative, 0);
  check.FiniteGreater("min_element_area_m2", min_element_area_m2, 0);
  check.InRange("form_factor_quadrature_points", form_factor_quadrature_points, 1, 12);
  check.Require(partial_visibility_bf_factor > 0.0 && partial_visibility_bf_factor <= 1.0,
                "partial_visibility_bf_factor", partial_visibility_bf_factor, "must be in (0, 1]");
  check.Require(near_occluder_bf_factor >= 0.0 && near_occluder_bf_factor <= 1.0,
                "near_occluder_bf_factor", near_occluder_bf_factor, "must be in [0, 1]");
  check.FiniteGreater("near_occluder_distance_m", near_occluder_distance_m, 0);
  check.InRange("visibility.samples", visibility.samples, 1, 1024);
  check.FiniteGreater("light_threshold_relative", light_threshold_relative, 0);
  check.FiniteGreater("min_light_element_area_m2", min_light_element_area_m2, 0);
  check.InRange("light_quadrature_points", light_quadrature_points, 1, 12);
  check.InRange("threads", threads, 1, 1024);
  check.Require(max_links >= 0, "max_links", static_cast<double>(max_links), "must be >= 0");
  check.Require(cluster_source_error_factor >= 0.0 && cluster_source_error_factor <= 1.0,
                "cluster_source_error_factor", cluster_source_error_factor, "must be in [0, 1]");
  return check.ToStatus();
}

Refiner::Refiner(const Scene& scene, ElementForest* forest, const RayCaster* caster,
                 const RefinementOptions& options)
    : scene_(scene), forest_(forest), caster_(caster), options_(options) {
  if (options_.clustering) clusters_ = std::make_unique<ClusterTree>(*forest_);
}

void Refiner::LinkLights() {
  const auto start = std::chrono::steady_clock::now();
  for (size_t l = 0; l < scene_.lights.size(); ++l) {
    const Light& light = scene_.lights[l];
    if (!(light.flux_lm > 0.0)) continue;
    std::vector<int> receivers;
    for (int r = 0; r < forest_->root_count(); ++r) {
      const Element& e = (*forest_)[r];
      // The light must be in front of the (one-sided) receiver.
      if ((light.position_m - e.triangle.Centroid()).dot(e.unit_normal) <= 0.0) continue;
      receivers.push_back(r);
    }
    RefineLight(static_cast<int>(l), std::move(receivers));
  }
  summary_.light_time_s += SecondsSince(start);
}

void Refiner::RefineLight(int light_index, std::vector<int> receivers) {
  const Light& light = scene_.lights[light_index];
  const double flux = light.flux_lm;
  const double light_threshold_lm =
      options_.light_threshold_relative * std::max(scene_.EmittedFluxLm(), 1e-12);
  const std::vector<TriangleQuadraturePoint>& rule =
      TriangleQuadrature(options_.light_quadrature_points);
  struct Evaluation {
    double illuminance_lux_per_lm = 0.0;
    bool split = false;
  };
  while (!receivers.empty()) {
    std::vector<Evaluation> eval(receivers.size());
    ParallelFor(static_cast<int>(receivers.size()), options_.threads, [&](int begin, int end) {
      std::vector<Segment> segments;
      std::vector<bool> occluded;
      for (int k = begin; k < end; ++k) {
        const Element& e = (*forest_)[receivers[k]];
        segments.clear();
        std::vector<double> unshadowed(rule.size(), 0.0);
        for (size_t q = 0; q < rule.size(); ++q) {
          const Vec3 x = PointOnTriangle(e.triangle, rule[q].barycentric);
          const Vec3 d = light.position_m - x;
          const double r2 = d.squaredNorm();
          const double r = std::sqrt(r2);
          const double cos_receiver = e.unit_normal.dot(d) / r;
          if (cos_receiver <= 0.0) continue;
          const double intensity_per_lm = light.IntensityTowardCd(-d / r) / flux;
          unshadowed[q] = intensity_per_lm * cos_receiver / r2;
          if (unshadowed[q] > 0.0) {
            Segment s;
            s.from = light.position_m;
            s.to = x;
            s.ignore_b = e.input_triangle;
            segments.push_back(s);
          }
        }
        caster_->Occluded(segments, &occluded);
        double value = 0.0, unshadowed_value = 0.0;
        int visible = 0, blocked = 0;
        size_t seg = 0;
        for (size_t q = 0; q < rule.size(); ++q) {
          if (unshadowed[q] <= 0.0) continue;
          unshadowed_value += rule[q].weight * unshadowed[q];
          if (occluded[seg++]) {
            ++blocked;
          } else {
            ++visible;
            value += rule[q].weight * unshadowed[q];
          }
        }
        // An isotropic light sends exactly I·Ω lumens onto the element; the
        // quadrature only estimates the visible fraction. So the direct light
        // of a closed room adds up to the light's flux exactly, whatever the
        // element sizes, instead of to the quadrature's estimate of it.
        const double solid_angle = TriangleSolidAngle(light.position_m, e.triangle);
        if (light.type == LightType::kPoint && unshadowed_value > 0.0) {
          value = (value / unshadowed_value) * (light.IntensityCd(1.0) / flux) * solid_angle /
                  e.area_m2;
        }
        eval[k].illuminance_lux_per_lm = value;
        if (e.area_m2 <= options_.min_light_element_area_m2) continue;
        // How much the received flux could be wrong if this element stays
        // whole: the spread of the beam's intensity over the element times
        // its solid angle (catches beams between quadrature points), the
        // quadrature's own disagreement with the centroid value, and
        // shadow boundaries inside the element.
        const Vec3 c = e.triangle.Centroid();
        const Vec3 dc = light.position_m - c;
        double d_min2 = dc.squaredNorm();
        for (int v = 0; v < 3; ++v)
          d_min2 = std::min(d_min2, (light.position_m - e.triangle.vertex(v)).squaredNorm());
        const double solid_angle_bound = std::min(2.0 * kPi, e.area_m2 / std::max(d_min2, 1e-300));
        double variation_lm = 0.0;
        if (light.type == LightType::kSpot) {
          double cos_min_angle, cos_max_angle;
          AxisAngleRange(light.position_m, light.direction, e.triangle, &cos_min_angle,
                         &cos_max_angle);
          variation_lm = (light.IntensityCd(cos_min_angle) - light.IntensityCd(cos_max_angle)) *
                         solid_angle_bound;
        } else if (light.type == LightType::kPhotometric) {
          // A measured distribution has no monotone law to bound: its spread
          // over the corners and centroid stands in for it.
          double lowest = std::numeric_limits<double>::infinity(), highest = 0.0;
          for (int v = 0; v < 4; ++v) {
            const Vec3 p = v < 3 ? e.triangle.vertex(v) : e.triangle.Centroid();
            const double i = light.IntensityTowardCd((p - light.position_m).normalized());
            lowest = std::min(lowest, i);
            highest = std::max(highest, i);
          }
          variation_lm = (highest - lowest) * solid_angle_bound;
        }
        const double rc = dc.norm();
        const double cos_rc = std::max(0.0, e.unit_normal.dot(dc) / rc);
        const double centroid_value = light.IntensityTowardCd(-dc / rc) / flux * cos_rc / (rc * rc);
        variation_lm =
            std::max(variation_lm, std::abs(centroid_value - unshadowed_value) * e.area_m2 * flux);
        // A spot's quadrature against the exact solid angle at the
        // centroid's intensity: catches the 1/r² and cos falloff the rule
        // misses on large, near elements.
        if (light.type != LightType::kPoint) {
          const double centroid_intensity = light.IntensityTowardCd(-dc / rc);
          variation_lm = std::max(variation_lm, std::abs(unshadowed_value * e.area_m2 * flux -
                                                         centroid_intensity * solid_angle));
        }
        if (visible > 0 && blocked > 0)
          variation_lm = std::max(variation_lm, unshadowed_value * e.area_m2 * flux);
        eval[k].split = variation_lm > light_threshold_lm;
      }
    });
    summary_.visibility_tests += static_cast<int64_t>(receivers.size() * rule.size());
    std::vector<int> next;
    for (size_t k = 0; k < receivers.size(); ++k) {
      const int r = receivers[k];
      if (eval[k].split) {
        const int first = forest_->Subdivide(r);
        for (int c = 0; c < 4; ++c) next.push_back(first + c);
      } else if (eval[k].illuminance_lux_per_lm > 0.0) {
        light_links_.push_back({light_index, r, eval[k].illuminance_lux_per_lm});
      }
    }
    receivers = std::move(next);
  }
}

int64_t Refiner::LinkElements(const std::vector<double>& radiosity_y) {
  double radiated_lm = 0.0;
  for (int r = 0; r < forest_->root_count() && r < static_cast<int>(radiosity_y.size()); ++r)
    radiated_lm += radiosity_y[r] * (*forest_)[r].area_m2;
  threshold_lm_ =
      options_.bf_threshold_relative * std::max({radiated_lm, scene_.EmittedFluxLm(), 1e-12});
  // The brightest estimate below each element (children follow their
  // parents in the forest, so one backward sweep).
  const int listed = std::min(forest_->size(), static_cast<int>(radiosity_y.size()));
  brightest_below_.assign(listed, 0.0);
  for (int e = listed - 1; e >= 0; --e) {
    brightest_below_[e] = std::max(brightest_below_[e], radiosity_y[e]);
    const int parent = (*forest_)[e].parent;
    if (parent >= 0)
      brightest_below_[parent] = std::max(brightest_below_[parent], brightest_below_[e]);
  }
  if (clusters_) {
    // Cluster estimates, children before parents.
    cluster_estimate_.assign(clusters_->size(), 0.0);
    const std::vector<int>& roots = clusters_->roots();
    for (int c = clusters_->size() - 1; c >= 0; --c) {
      const Cluster& cluster = (*clusters_)[c];
      double flux = 0.0;
      if (cluster.is_leaf()) {
        for (int k = cluster.root_begin; k < cluster.root_end; ++k) {
          const int r = roots[k];
          flux += (r < static_cast<int>(radiosity_y.size()) ? radiosity_y[r] : 0.0) *
                  (*forest_)[r].area_m2;
        }
      } else {
        for (int child = cluster.first_child; child < cluster.first_child + 2; ++child)
          flux += cluster_estimate_[child] * (*clusters_)[child].area_m2;
      }
      cluster_estimate_[c] = cluster.area_m2 > 0.0 ? flux / cluster.area_m2 : 0.0;
    }
    // The spread of the roots' estimates about each cluster's mean (each
    // root is in about log n clusters).
    cluster_spread_.assign(clusters_->size(), 0.0);
    for (int c = 0; c < clusters_->size(); ++c) {
      const Cluster& cluster = (*clusters_)[c];
      double spread = 0.0;
      for (int k = cluster.root_begin; k < cluster.root_end; ++k) {
        const int r = roots[k];
        const double b = r < static_cast<int>(radiosity_y.size()) ? radiosity_y[r] : 0.0;
        spread += (*forest_)[r].area_m2 * std::abs(b - cluster_estimate_[c]);
      }
      cluster_spread_[c] = spread;
    }
    // The brightest estimate below each root and in each cluster (TransferBound).
    const int listed = static_cast<int>(brightest_below_.size());
    const std::vector<double>& below = brightest_below_;
    root_brightest_.assign(forest_->root_count(), 0.0);
    for (int r = 0; r < std::min(listed, forest_->root_count()); ++r) root_brightest_[r] = below[r];
    cluster_brightest_.assign(clusters_->size(), 0.0);
    for (int c = clusters_->size() - 1; c >= 0; --c) {
      const Cluster& cluster = (*clusters_)[c];
      double& brightest = cluster_brightest_[c];
      if (cluster.is_leaf()) {
        for (int k = cluster.root_begin; k < cluster.root_end; ++k)
          brightest = std::max(brightest, root_brightest_[roots[k]]);
      } else {
        brightest = std::max(cluster_brightest_[cluster.first_child],
                             cluster_brightest_[cluster.first_child + 1]);
      }
    }
  }
  if (!linked_ && clusters_) {
    linked_ = true;
    // One self-link of the root cluster; refinement splits it.
    if (clusters_->size() > 0) RefineClusterPairs({{ClusterNode(0), ClusterNode(0)}}, radiosity_y);
    summary_.passes = 1;
    return 0;
  }
  if (!linked_) {
    linked_ = true;
    // Receivers in batches, with only facing pairs enumerated, so memory
    // follows the links rather than the square of the input triangles.
    constexpr int kReceiverBatch = 64;
    const int roots = forest_->root_count();
    for (int first = 0; first < roots; first += kReceiverBatch) {
      const int last = std::min(roots, first + kReceiverBatch);
      std::vector<std::vector<Candidate>> per_receiver(last - first);
      ParallelFor(
          last - first, options_.threads,
          [&](int begin, int end) {
            for (int k = begin; k < end; ++k) {
              const int r = first + k;
              for (int s = 0; s < roots; ++s)
                if (r != s &&
                    TrianglesFaceEachOther((*forest_)[r].triangle, (*forest_)[s].triangle))
                  per_receiver[k].push_back({r, s});
            }
          },
          /*min_chunk=*/4);
      std::vector<Candidate> pending;
      for (const std::vector<Candidate>& c : per_receiver)
        pending.insert(pending.end(), c.begin(), c.end());
      RefinePairs(std::move(pending), radiosity_y);
    }
    summary_.passes = 1;
    return 0;
  }
  // Re-examine existing links against the new estimate.
  std::vector<Candidate> refine;
  std::vector<Link> kept;
  kept.reserve(links_.size());
  auto estimate = [&](int e) {
    while (e >= static_cast<int>(radiosity_y.size())) e = (*forest_)[e].parent;
    return radiosity_y[e];
  };
  for (const Link& link : links_) {
    const Element& r = (*forest_)[link.receiver];
    const Element& s = (*forest_)[link.source];
    const bool splittable = std::max(r.area_m2, s.area_m2) > options_.min_element_area_m2;
    const double bf = estimate(link.source) * link.oracle_form_factor * r.area_m2;
    if (splittable && bf > threshold_lm_) {
      refine.push_back({link.receiver, link.source});
    } else {
      kept.push_back(link);
    }
  }
  links_ = std::move(kept);
  // Cluster links against the new estimate: the same bound that accepted them.
  std::vector<Candidate> refine_clusters;
  std::vector<Link> kept_clusters;
  for (const Link& link : cluster_links_) {
    const double bound = TransferBound(link.receiver, link.source);
    if (bound > threshold_lm_ || !SourceMayTakePart(link.receiver, link.source) ||
        !ReceiverMayTakePart(link.receiver, bound)) {
      refine_clusters.push_back({link.receiver, link.source});
    } else {
      kept_clusters.push_back(link);
    }
  }
  cluster_links_ = std::move(kept_clusters);
  const int64_t refined = static_cast<int64_t>(refine.size() + refine_clusters.size());
  summary_.links_refined += refined;
  // Each re-examined cluster link stays at least one link: the budget keeps
  // room for them while the element links are refined.
  queued_links_ = static_cast<int64_t>(refine_clusters.size());
  RefinePairs(std::move(refine), radiosity_y);
  queued_links_ = 0;
  if (!refine_clusters.empty()) RefineClusterPairs(std::move(refine_clusters), radiosity_y);
  ++summary_.passes;
  return refined;
}

void Refiner::RefinePairs(std::vector<Candidate> pending, const std::vector<double>& radiosity_y) {
  auto estimate = [&](int e) {
    while (e >= static_cast<int>(radiosity_y.size())) e = (*forest_)[e].parent;
    return e >= 0 ? radiosity_y[e] : 0.0;
  };
  const int quadrature = options_.form_factor_quadrature_points;
  while (!pending.empty()) {
    // Form factors for the whole batch, in parallel (the tree is read-only
    // here); pairs that cannot see each other's front get exactly 0.
    auto ff_start = std::chrono::steady_clock::now();
    std::vector<double> ff(pending.size(), 0.0), oracle_ff(pending.size(), 0.0);
    ParallelFor(static_cast<int>(pending.size()), options_.threads, [&](int begin, int end) {
      for (int k = begin; k < end; ++k) {
        const Element& r = (*forest_)[pending[k].receiver];
        const Element& s = (*forest_)[pending[k].source];
        if (!TrianglesFaceEachOther(r.triangle, s.triangle)) continue;
        ff[k] = TriangleToTriangleFormFactor(r.triangle, r.unit_normal, s.triangle, s.unit_normal,
                                             quadrature);
        // The source's points, by reciprocity A_r F_rs = A_s F_sr: they see
        // what the receiver's points miss (links.h, "Near field").
        const double back = TriangleToTriangleFormFactor(s.triangle, s.unit_normal, r.triangle,
                                                         r.unit_normal, quadrature) *
                            s.area_m2 / r.area_m2;
        // Where the receiver straddles the source's plane (a wall that a
        // shelf top's plane cuts), its quadrature points may all lie behind
        // the source while its front part sees it: F = 0 would drop the
        // pair for good. The source's points then give F.
        if (!(ff[k] > 0.0) && back > 0.0) ff[k] = back;
        oracle_ff[k] = std::max(ff[k], back);
      }
    });
    summary_.form_factors_computed += static_cast<int64_t>(pending.size());
    summary_.form_factor_time_s += SecondsSince(ff_start);

    std::vector<Candidate> next;
    std::vector<Link> accepted;
    int64_t committed = static_cast<int64_t>(links_.size() + cluster_links_.size()) +
                        queued_links_ + static_cast<int64_t>(pending.size());
    for (size_t k = 0; k < pending.size(); ++k) {
      if (!(ff[k] > 0.0)) continue;
      const int ri = pending[k].receiver, si = pending[k].source;
      const double bf = estimate(si) * oracle_ff[k] * (*forest_)[ri].area_m2;
      const double ra = (*forest_)[ri].area_m2, sa = (*forest_)[si].area_m2;
      const bool split_receiver = ra >= sa && ra > options_.min_element_area_m2;
      const bool split_source = !split_receiver && sa > options_.min_element_area_m2;
      if (bf > threshold_lm_ && (split_receiver || split_source) && !OverBudget(committed, 4)) {
        committed += 3;
        if (split_receiver) {
          const int first = forest_->Subdivide(ri);
          for (int c = 0; c < 4; ++c) next.push_back({first + c, si});
        } else {
          const int first = forest_->Subdivide(si);
          for (int c = 0; c < 4; ++c) next.push_back({ri, first + c});
        }
      } else {
        Link link;
        link.receiver = ri;
        link.source = si;
        link.form_factor = ff[k];
        link.oracle_form_factor = static_cast<float>(oracle_ff[k]);
        accepted.push_back(link);
      }
    }
    // Visibility only for the links that stay.
    auto vis_start = std::chrono::steady_clock::now();
    VisibilityOptions probe = options_.visibility;
    probe.samples = std::min(options_.visibility.samples, kProbeRays);
    std::vector<int> rays_cast(accepted.size(), 0);
    ParallelFor(
        static_cast<int>(accepted.size()), options_.threads,
        [&](int begin, int end) {
          for (int k = begin; k < end; ++k) {
            const Element& r = (*forest_)[accepted[k].receiver];
            const Element& s = (*forest_)[accepted[k].source];
            // Most pairs in a room are wholly visible or wholly hidden: a few
            // probe rays settle those, and only pairs the probes find partly
            // occluded get the full sample count.
            double v = VisibilityFraction(*caster_, r.triangle, r.input_triangle, s.triangle,
                                          s.input_triangle, probe);
            int rays = probe.samples;
            if (v > 0.0 && v < 1.0 && options_.visibility.samples > probe.samples) {
              v = VisibilityFraction(*caster_, r.triangle, r.input_triangle, s.triangle,
                                     s.input_triangle, options_.visibility);
              rays += options_.visibility.samples;
            }
            accepted[k].visibility = static_cast<float>(v);
            rays_cast[k] = rays;
          }
        },
        /*min_chunk=*/16);
    for (int rays : rays_cast) summary_.visibility_tests += rays;
    // Near occluders (links.h): the ends of accepted links that may be split
    // for them, probed once per element.
    const bool near_split = options_.near_occluder_bf_factor > 0.0;
    // The source's brightest estimate, not its mean: the part an occluder
    // leaves uncovered may be all of its light (a spot's beam beside a lamp).
    auto brightest = [&](int e) {
      while (e >= static_cast<int>(brightest_below_.size())) e = (*forest_)[e].parent;
      return e >= 0 ? brightest_below_[e] : 0.0;
    };
    auto near_candidate = [&](const Link& link) {
      if (!near_split) return false;
      const double bf =
          brightest(link.source) * link.oracle_form_factor * (*forest_)[link.receiver].area_m2;
      return bf > options_.near_occluder_bf_factor * threshold_lm_;
    };
    if (near_split) {
      covered_probes_.resize(forest_->size(), -1);
      std::vector<int> probe;
      for (const Link& link : accepted) {
        if (!near_candidate(link)) continue;
        for (int end : {link.receiver, link.source})
          if (covered_probes_[end] < 0 && (*forest_)[end].area_m2 > options_.min_element_area_m2)
            probe.push_back(end);
      }
      std::sort(probe.begin(), probe.end());
      probe.erase(std::unique(probe.begin(), probe.end()), probe.end());
      std::vector<int8_t> covered(probe.size(), 0);
      ParallelFor(
          static_cast<int>(probe.size()), options_.threads,
          [&](int begin, int end) {
            for (int k = begin; k < end; ++k) covered[k] = CoveredProbes(probe[k]);
          },
          /*min_chunk=*/16);
      for (size_t k = 0; k < probe.size(); ++k) covered_probes_[probe[k]] = covered[k];
      summary_.visibility_tests += static_cast<int64_t>(probe.size()) * kCoverProbes;
    }
    summary_.visibility_time_s += SecondsSince(vis_start);
    // Fully occluded links carry nothing; solve/'s row normalisation sums
    // over the same (visible) sources on both sides, so it needs them not.
    // A partly occluded link whose transfer is within a factor of the
    // threshold is split further, so that the shadow edge is resolved by
    // the elements rather than averaged into one visibility fraction that a
    // receiver's children would inherit (light leaking behind a set 3 cm
    // from a wall; energy lost where visibility is not reciprocal).
    // Replaces `link` by the links of one end's four children.
    auto split_end = [&](const Link& link, bool receiver_end) {
      committed += 3;
      const int first = forest_->Subdivide(receiver_end ? link.receiver : link.source);
      for (int c = 0; c < 4; ++c)
        next.push_back(receiver_end ? Candidate{first + c, link.source}
                                    : Candidate{link.receiver, first + c});
    };
    // Whether the end `e` of `link` is split for what covers it: its
    // inherited visibility misplaces about 2 f (1 - f) of the link's BF (the
    // covered fraction f receives and sends with the uncovered part's
    // visibility, and the rest with the covered part's), so the test weighs
    // the BF by 4 f (1 - f), 1 at f = 1/2: a sliver covered (a chair's
    // leg on a floor element) or left bare costs little and is not split
    // down to its edge.
    auto near_split_end = [&](const Link& link, int e) {
      const int hits = covered_probes_[e];
      if (hits <= 0 || hits >= kCoverProbes ||
          !((*forest_)[e].area_m2 > options_.min_element_area_m2))
        return false;
      const double f = static_cast<double>(hits) / kCoverProbes;
      const double bf =
          brightest(link.source) * link.oracle_form_factor * (*forest_)[link.receiver].area_m2;
      return 4.0 * f * (1.0 - f) * bf > options_.near_occluder_bf_factor * threshold_lm_;
    };
    for (const Link& link : accepted) {
      const double ra = (*forest_)[link.receiver].area_m2, sa = (*forest_)[link.source].area_m2;
      if (near_candidate(link)) {
        const bool receiver_covered = near_split_end(link, link.receiver);
        const bool source_covered = near_split_end(link, link.source);
        if ((receiver_covered || source_covered) && !OverBudget(committed, 4)) {
          split_end(link, receiver_covered && (!source_covered || ra >= sa));
          continue;
        }
      }
      if (!(link.visibility > 0.0f)) continue;
      const double bf = estimate(link.source) * link.oracle_form_factor * ra;
      const bool split_receiver = ra >= sa && ra > options_.min_element_area_m2;
      const bool split_source = !split_receiver && sa > options_.min_element_area_m2;
      if (link.visibility < 1.0f && bf > options_.partial_visibility_bf_factor * threshold_lm_ &&
          (split_receiver || split_source) && !OverBudget(committed, 4)) {
        split_end(link, split_receiver);
        continue;
      }
      links_.push_back(link);
    }
    pending = std::move(next);
    if (batch_callback_) batch_callback_();
  }
}

int Refiner::CoveredProbes(int element) const {
  const Element& e = (*forest_)[element];
  const double reach = std::min(std::sqrt(e.area_m2), options_.near_occluder_distance_m);
  // A barycentric grid over the triangle, its vertices and edges included
  // (inset by 2 %): an occluder that covers all but a sliver along an edge
  // (where a spot's light falls beside a lamp) must not pass for covering
  // the whole element.
  std::vector<Segment> segments;
  segments.reserve(kCoverProbes);
  const Triangle& t = e.triangle;
  constexpr int kSteps = 4;  // (kSteps + 1)(kSteps + 2) / 2 == kCoverProbes points.
  for (int i = 0; i <= kSteps; ++i) {
    for (int j = 0; i + j <= kSteps; ++j) {
      const double u = 0.02 + 0.96 * i / kSteps, v = 0.02 + 0.96 * j / kSteps;
      const double scale = u + v > 0.98 ? 0.98 / (u + v) : 1.0;
      const Vec3 x = t.p0 + scale * u * (t.p1 - t.p0) + scale * v * (t.p2 - t.p0);
      Segment segment;
      segment.from = x + 1e-4 * reach * e.unit_normal;
      segment.to = x + reach * e.unit_normal;
      segment.ignore_a = e.input_triangle;
      segments.push_back(segment);
    }
  }
  std::vector<bool> occluded;
  caster_->Occluded(segments, &occluded);
  return static_cast<int>(std::count(occluded.begin(), occluded.end(), true));
}

bool Refiner::OverBudget(int64_t committed, int children) {
  if (options_.max_links <= 0 || committed + children - 1 <= options_.max_links) return false;
  summary_.link_budget_reached = true;
  return true;
}

namespace {

// Whether the whole box lies on or behind the plane of element `e` (its
// front sees none of it).
bool BoxBehind(const Element& e, const Vec3& lower, const Vec3& upper) {
  const Vec3& n = e.unit_normal;
  // The box corner farthest along n.
  const Vec3 corner(n.x() > 0 ? upper.x() : lower.x(), n.y() > 0 ? upper.y() : lower.y(),
                    n.z() > 0 ? upper.z() : lower.z());
  return n.dot(corner - e.triangle.p0) <= 0.0;
}

// splitmix64: a small, well-mixed generator, seeded per link so estimates
// do not depend on threads or order.
struct SplitMix {
  uint64_t state;
  uint64_t Next() {
    uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double Uniform() { return static_cast<double>(Next() >> 11) * (1.0 / 9007199254740992.0); }
};

// Sample points per cluster link: the estimate's relative error matters
// little, as an accepted link carries at most the oracle's threshold.
constexpr int kClusterSamples = 16;

// A cluster takes part in a link only when every triangle's normal is
// within ~2.6° of their mean (above). Measured on the default room against
// the unclustered answer (worst surface mean / area-weighted), with the
// mean-radiosity bound: any orientation at both ends -1.5 % / 0.26 % (the
// ceiling 0.8 % low); flat receivers only, 2.3 % / 0.37 %; sources within
// 45° (cos 0.7) 0.53 % / 0.074 %; flat at both ends 0.54 % / 0.061 %. With
// the brightest-estimate, oriented bound on the scaling suite's 3k room
// (4 006 triangles): flat 758 k links, 2.3 % / 0.084 %; sources of any
// orientation 124 k links (3.6× faster) but 9.1 % / 0.26 % (a chair seat:
// the oracle bounds each link's flux, not the error of sending its source's
// mean, and a small seat gathers many such links); sources within 25°
// 748 k links. Non-flat sources need an error bound of their own first.
constexpr double kFlatClusterCos = 0.999;

}  // namespace

BoundedNode NodeBounds(const ElementForest& forest, const ClusterTree& clusters, int node) {
  if (IsClusterNode(node)) {
    const Cluster& c = clusters[ClusterOfNode(node)];
    return {c.lower, c.upper, c.area_m2, c.normal, c.normal_cos};
  }
  const Element& e = forest[node];
  const Triangle& t = e.triangle;
  return {t.p0.cwiseMin(t.p1).cwiseMin(t.p2), t.p0.cwiseMax(t.p1).cwiseMax(t.p2), e.area_m2,
          e.unit_normal, 1.0};
}

double Refiner::TransferBound(int receiver, int source, bool unit_radiosity) const {
  const BoundedNode r = NodeBounds(*forest_, *clusters_, receiver);
  const BoundedNode s = NodeBounds(*forest_, *clusters_, source);
  // A one-sided element sends (or receives) nothing from a box behind it.
  if (!IsClusterNode(receiver) && BoxBehind((*forest_)[receiver], s.lower, s.upper)) return 0.0;
  if (!IsClusterNode(source) && BoxBehind((*forest_)[source], r.lower, r.upper)) return 0.0;
  // The brightest estimate in the source, not its mean: the link carries
  // the mean, but the true transfer may come from its brightest part
  // (a chair's lit seat, not its dark underside), so the bound holds for
  // both and for their difference.
  const double b = unit_radiosity          ? 1.0
                   : IsClusterNode(source) ? cluster_brightest_[ClusterOfNode(source)]
                                           : root_brightest_[(*forest_).RootOf(source)];
  return OrientedClusterTransferBound(r, s, b);
}

bool Refiner::SourceMayTakePart(int receiver, int source) const {
  if (!IsClusterNode(source)) return true;
  const int c = ClusterOfNode(source);
  const Cluster& cluster = (*clusters_)[c];
  if (cluster.normal_cos >= kFlatClusterCos) return true;
  const double factor = options_.cluster_source_error_factor;
  if (!(factor > 0.0) || !(cluster.area_m2 > 0.0)) return false;
  const double allowed = factor * threshold_lm_;
  // F̂ A_S: the oriented transfer bound at unit radiosity (links.h,
  // "Non-flat sources"), then F̂ D_S / 2.
  const BoundedNode r = NodeBounds(*forest_, *clusters_, receiver);
  const BoundedNode s = NodeBounds(*forest_, *clusters_, source);
  const double unit_transfer = OrientedClusterTransferBound(r, s, 1.0);
  if (unit_transfer / cluster.area_m2 * 0.5 * cluster_spread_[c] <= allowed) return true;
  if (cluster.is_leaf()) return false;
  // The same over the two child clusters, whose narrower cones may face
  // away from the receiver: F̂_1 D_1 / 2 + F̂_2 D_2 / 2 + |δ| max(F̂_1, F̂_2),
  // δ = A_1 (B̄_1 − B̄) (links.h).
  double bound = 0.0, f_max = 0.0;
  for (int child = cluster.first_child; child < cluster.first_child + 2; ++child) {
    const Cluster& k = (*clusters_)[child];
    if (!(k.area_m2 > 0.0)) continue;
    const BoundedNode kn = NodeBounds(*forest_, *clusters_, ClusterNode(child));
    const double f = OrientedClusterTransferBound(r, kn, 1.0) / k.area_m2;
    bound += 0.5 * f * cluster_spread_[child];
    f_max = std::max(f_max, f);
  }
  const Cluster& first = (*clusters_)[cluster.first_child];
  const double delta =
      first.area_m2 * std::abs(cluster_estimate_[cluster.first_child] - cluster_estimate_[c]);
  return bound + delta * f_max <= allowed;
}

bool Refiner::ReceiverMayTakePart(int receiver, double bound) const {
  if (!IsClusterNode(receiver)) return true;
  if ((*clusters_)[ClusterOfNode(receiver)].normal_cos >= kFlatClusterCos) return true;
  // The push's error is at most half the flux bound (links.h, "Non-flat
  // receivers").
  const double factor = options_.cluster_source_error_factor;
  return factor > 0.0 && 0.5 * bound <= factor * threshold_lm_;
}

void Refiner::EstimateClusterLinks(const std::vector<Candidate>& accepted) {
  const auto start = std::chrono::steady_clock::now();
  const ClusterTree& tree = *clusters_;
  std::vector<Link> estimated(accepted.size());
  std::vector<int> rays_cast(accepted.size(), 0);
  struct Sample {
    Vec3 point, normal;
    int input_triangle;
  };
  // A point uniform by area on a node; `u` picks the triangle of a cluster.
  auto sample = [&](int node, double u, SplitMix* rng) {
    auto point = [rng](const Triangle& t) {
      double a = rng->Uniform(), b = rng->Uniform();
      if (a + b > 1.0) {
        a = 1.0 - a;
        b = 1.0 - b;
      }
      return Vec3(t.p0 + a * (t.p1 - t.p0) + b * (t.p2 - t.p0));
    };
    if (IsClusterNode(node)) {
      const Cluster& c = tree[ClusterOfNode(node)];
      const std::vector<double>& cum = tree.cumulative_area();
      const double target = cum[c.root_begin] + u * (cum[c.root_end] - cum[c.root_begin]);
      int k = static_cast<int>(std::upper_bound(cum.begin() + c.root_begin + 1,
                                                cum.begin() + c.root_end + 1, target) -
                               cum.begin()) -
              1;
      k = std::clamp(k, c.root_begin, c.root_end - 1);
      const ClusterRoot& root = tree.root_geometry()[k];
      return Sample{point(root.triangle), root.unit_normal, root.input_triangle};
    }
    const Element& e = (*forest_)[node];
    return Sample{point(e.triangle), e.unit_normal, e.input_triangle};
  };
  ParallelFor(
      static_cast<int>(accepted.size()), options_.threads,
      [&](int begin, int end) {
        std::vector<Segment> segments;
        std::vector<bool> occluded;
        std::vector<double> kernel;
        for (int k = begin; k < end; ++k) {
          const int ri = accepted[k].receiver, si = accepted[k].source;
          // The pair's point samples depend on the unordered pair only, and
          // every ray runs from its lower node to its higher one, so the
          // links R <- S and S <- R see the same samples and rays: then
          // A_R F_RS = A_S F_SR and V_RS = V_SR exactly (reciprocity, which
          // column balancing in solve/ needs to converge).
          const int lo = std::min(ri, si), hi = std::max(ri, si);
          SplitMix rng{options_.visibility.seed * 0x9e3779b97f4a7c15ull ^
                       (static_cast<uint64_t>(static_cast<uint32_t>(lo)) << 32) ^
                       static_cast<uint32_t>(hi)};
          segments.clear();
          kernel.clear();
          double unoccluded = 0.0;
          for (int q = 0; q < kClusterSamples; ++q) {
            // Triangles stratified by area on both ends, strata paired by a
            // permutation (7 is coprime with 16).
            const double ulo = (q + rng.Uniform()) / kClusterSamples;
            const double uhi = ((q * 7 + 3) % kClusterSamples + rng.Uniform()) / kClusterSamples;
            const Sample x = sample(lo, ulo, &rng);
            const Sample y = sample(hi, uhi, &rng);
            const Vec3 d = y.point - x.point;
            const double r2 = d.squaredNorm();
            if (!(r2 > 0.0)) continue;
            const double r = std::sqrt(r2);
            const double cos_x = x.normal.dot(d) / r, cos_y = -y.normal.dot(d) / r;
            if (cos_x <= 0.0 || cos_y <= 0.0) continue;
            const double f = cos_x * cos_y / (kPi * r2);
            unoccluded += f;
            // Ends moved off their planes toward each other (as
            // VisibilityFraction does), so coplanar neighbours do not block.
            const double eps =
                1e-6 * std::max({r, x.point.cwiseAbs().maxCoeff(), y.point.cwiseAbs().maxCoeff()});
            Segment seg;
            seg.from = x.point + eps * x.normal;
            seg.to = y.point + eps * y.normal;
            seg.ignore_a = x.input_triangle;
            seg.ignore_b = y.input_triangle;
            segments.push_back(seg);
            kernel.push_back(f);
          }
          double visible = 0.0;
          if (!segments.empty()) {
            caster_->Occluded(segments, &occluded);
            for (size_t q = 0; q < segments.size(); ++q)
              if (!occluded[q]) visible += kernel[q];
          }
          rays_cast[k] = static_cast<int>(segments.size());
          const double source_area = NodeBounds(*forest_, tree, si).area_m2;
          const double receiver_area = NodeBounds(*forest_, tree, ri).area_m2;
          // The mean over the receiver of the point form factor to the
          // source. Every kernel value is at most 1 / (π d²) (d between the
          // boxes), so A_R F <= A_R A_S / (π d²), within the bound that
          // accepted the link; sampling can still overshoot the other half
          // of the bound, A_R F <= A_S (and F <= 1), so it is clamped there.
          const double form_factor = std::min({1.0, source_area / std::max(receiver_area, 1e-300),
                                               source_area * unoccluded / kClusterSamples});
          Link link;
          link.receiver = ri;
          link.source = si;
          link.form_factor = form_factor;
          link.visibility = unoccluded > 0.0 ? static_cast<float>(visible / unoccluded) : 0.0f;
          estimated[k] = link;
        }
      },
      /*min_chunk=*/16);
  for (int k = 0; k < static_cast<int>(accepted.size()); ++k) {
    summary_.visibility_tests += rays_cast[k];
    // Fully occluded pairs, and pairs none of whose samples face each other,
    // carry nothing. (The second may drop a view some of their triangles
    // have: rows of 0.99998 in a closed corridor at factor 1, none at the
    // default 0.01. Splitting such pairs instead took the 100k building
    // from 117 to 201 user s and 340 to 697 MB, so they are dropped.)
    if (estimated[k].form_factor > 0.0 && estimated[k].visibility > 0.0f)
      cluster_links_.push_back(estimated[k]);
  }
  summary_.visibility_time_s += SecondsSince(start);
}

void Refiner::RefineClusterPairs(std::vector<Candidate> pending,
                                 const std::vector<double>& radiosity_y) {
  const ClusterTree& tree = *clusters_;
  // The nodes a node splits into: a cluster's child clusters or its roots.
  auto children = [&](int node, std::vector<int>* out) {
    out->clear();
    const Cluster& c = tree[ClusterOfNode(node)];
    if (c.is_leaf()) {
      for (int k = c.root_begin; k < c.root_end; ++k) out->push_back(tree.roots()[k]);
    } else {
      out->push_back(ClusterNode(c.first_child));
      out->push_back(ClusterNode(c.first_child + 1));
    }
  };
  // Element pairs are refined in batches, so memory follows the links.
  constexpr size_t kElementBatch = 1 << 15;
  std::vector<Candidate> element_pairs;
  auto flush = [&](size_t at_least, int64_t still_queued) {
    if (element_pairs.size() < at_least) return;
    queued_links_ = still_queued;
    RefinePairs(std::move(element_pairs), radiosity_y);
    queued_links_ = 0;
    element_pairs.clear();
  };
  std::vector<int> split;
  while (!pending.empty()) {
    std::vector<Candidate> next, accepted;
    int64_t committed = static_cast<int64_t>(links_.size() + cluster_links_.size() +
                                             pending.size() + element_pairs.size());
    auto add = [&](int receiver, int source) {
      if (receiver == source && !IsClusterNode(receiver)) return;  // A plane sees not itself.
      if (IsClusterNode(receiver) || IsClusterNode(source)) {
        next.push_back({receiver, source});
      } else {
        element_pairs.push_back({receiver, source});
      }
    };
    // The judgements are pure and the costly part (bounds and their cones'
    // trigonometry), so they run on the threads; the decisions below depend
    // on the order (the link budget) and stay serial, so the links are the
    // same on any number of threads.
    struct Judgement {
      bool drop = false, flat_receiver = true, flat_source = true, accept = false;
    };
    std::vector<Judgement> judged(pending.size());
    ParallelFor(
        static_cast<int>(pending.size()), options_.threads,
        [&](int begin, int end) {
          for (int k = begin; k < end; ++k) {
            const Candidate& c = pending[k];
            if (c.receiver == c.source) continue;
            Judgement& j = judged[k];
            const double bound = TransferBound(c.receiver, c.source);
            // A zero bound from a dark source (its estimate 0) is not a
            // zero view: the pair is linked, since the operator later
            // carries other radiosities and each leaf's row normalisation
            // needs every source it sees (dropped, a closed corridor at
            // ρ = 0.999 reached 0.75 of E / (1 − ρ)). Only pairs that
            // cannot face each other are dropped.
            if (bound == 0.0 &&
                TransferBound(c.receiver, c.source, /*unit_radiosity=*/true) == 0.0) {
              j.drop = true;
              continue;
            }
            // A cluster receives only when its triangles face (nearly) one
            // way: its irradiance is pushed to all of them alike. It sends
            // only then too: its radiosity is their mean, so a cluster of
            // a chair's bright seat and dark underside would send the mean
            // toward the ceiling, which sees only the seat (the ceiling
            // came out 0.8 % low).
            const bool r_cluster = IsClusterNode(c.receiver), s_cluster = IsClusterNode(c.source);
            // A non-flat receiver may take part where the error of pushing
            // its mean irradiance is bounded (links.h, "Non-flat
            // receivers").
            j.flat_receiver = !r_cluster ||
                              tree[ClusterOfNode(c.receiver)].normal_cos >= kFlatClusterCos ||
                              (bound <= threshold_lm_ && ReceiverMayTakePart(c.receiver, bound));
            // A non-flat source may take part where the error of sending
            // its mean is bounded (links.h, "Non-flat sources").
            j.flat_source = !s_cluster ||
                            tree[ClusterOfNode(c.source)].normal_cos >= kFlatClusterCos ||
                            (bound <= threshold_lm_ && SourceMayTakePart(c.receiver, c.source));
            j.accept = bound <= threshold_lm_ && j.flat_receiver && j.flat_source;
          }
        },
        /*min_chunk=*/64);
    for (size_t k = 0; k < pending.size(); ++k) {
      const Candidate& c = pending[k];
      if (c.receiver == c.source) {
        // A cluster's light to itself is its children's to each other: always split.
        children(c.receiver, &split);
        for (int a : split)
          for (int b : split) add(a, b);
        committed += static_cast<int64_t>(split.size() * split.size()) - 1;
        continue;
      }
      ++summary_.cluster_bounds;
      const Judgement& j = judged[k];
      if (j.drop) continue;
      if (j.accept) {
        accepted.push_back(c);
        continue;
      }
      const bool r_cluster = IsClusterNode(c.receiver), s_cluster = IsClusterNode(c.source);
      // Split the cluster end; of two clusters, one that may not take part
      // as it is, else the larger.
      bool split_receiver = r_cluster;
      if (r_cluster && s_cluster) {
        if (j.flat_receiver != j.flat_source) {
          split_receiver = !j.flat_receiver;
        } else {
          split_receiver =
              tree[ClusterOfNode(c.receiver)].area_m2 >= tree[ClusterOfNode(c.source)].area_m2;
        }
      }
      children(split_receiver ? c.receiver : c.source, &split);
      if (OverBudget(committed, static_cast<int>(split.size()))) {
        accepted.push_back(c);
        continue;
      }
      committed += static_cast<int64_t>(split.size()) - 1;
      for (int child : split) {
        if (split_receiver) {
          add(child, c.source);
        } else {
          add(c.receiver, child);
        }
      }
    }
    EstimateClusterLinks(accepted);
    flush(kElementBatch, static_cast<int64_t>(next.size()));
    pending = std::move(next);
    if (batch_callback_) batch_callback_();
  }
  flush(0, 0);
}

}  // namespace radiopt
