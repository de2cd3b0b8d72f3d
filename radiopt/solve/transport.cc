#include "radiopt/solve/transport.h"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <tuple>
#include <type_traits>

#include "radiopt/base/parallel.h"
#include "radiopt/hierarchy/form_factor.h"
#include "radiopt/hierarchy/visibility.h"

namespace radiopt {
namespace {

// A tile buffer of `doubles` whose start is on a cache line, so that every
// element's run of 8 (4) doubles is one line (half a line): large vectors
// start 16 bytes into their pages, and then each run of 8 straddled two
// lines, twice the cache traffic per link.
double* CacheLineAlignedRuns(std::vector<double>* buffer, size_t doubles) {
  constexpr size_t kLine = 64;
  buffer->resize(doubles + kLine / sizeof(double));
  const auto address = reinterpret_cast<std::uintptr_t>(buffer->data());
  return buffer->data() + (kLine - address % kLine) % kLine / sizeof(double);
}

}  // namespace

TransportOperator::TransportOperator(const ElementForest& forest, const std::vector<Link>& links,
                                     bool normalize_rows, int quadrature_points, int threads,
                                     bool balance_columns,
                                     const LeafVisibilityOptions& leaf_visibility,
                                     const ClusterTree* clusters,
                                     const std::vector<Link>* cluster_links)
    : forest_(forest), threads_(std::max(1, threads)) {
  const int n = forest.size();
  leaf_slot_.assign(n, -1);
  parent_.resize(n);
  first_child_.resize(n);
  for (int e = 0; e < n; ++e) {
    parent_[e] = forest[e].parent;
    first_child_[e] = forest[e].first_child;
    if (forest[e].is_leaf()) {
      leaf_slot_[e] = static_cast<int>(leaves_.size());
      leaves_.push_back(e);
    }
  }
  std::vector<TableEntry> entries;
  entries.reserve(links.size());
  for (const Link& link : links)
    entries.push_back(
        {link.receiver, link.source, link.form_factor, link.form_factor * link.visibility});
  Eigen::VectorXd unoccluded_sum = BuildTable(entries);
  link_count_ = static_cast<int64_t>(sources_.size());
  if (leaf_visibility.caster != nullptr) {
    std::vector<TableEntry> corrections = LeafVisibilityCorrections(leaf_visibility);
    if (!corrections.empty()) {
      entries.insert(entries.end(), corrections.begin(), corrections.end());
      unoccluded_sum = BuildTable(std::move(entries));
    }
  }

  SetUpClusters(clusters, cluster_links);
  normalization_ = Eigen::VectorXd::Ones(leaf_count());
  source_scale_ = Eigen::VectorXd::Ones(leaf_count());
  if (normalize_rows) NormalizeRows(unoccluded_sum, quadrature_points, clusters);
  if (balance_columns) BalanceColumns();
}

Eigen::VectorXd TransportOperator::BuildTable(std::vector<TableEntry> entries) {
  const int n = forest_.size();
  // Rows sorted by receiver, then source, so gathering sums in a fixed order.
  std::stable_sort(entries.begin(), entries.end(), [](const TableEntry& a, const TableEntry& b) {
    return a.receiver != b.receiver ? a.receiver < b.receiver : a.source < b.source;
  });
  receivers_.clear();
  row_begin_.clear();
  sources_.clear();
  form_factors_.clear();
  coefficients_.clear();
  Eigen::VectorXd unoccluded_sum = Eigen::VectorXd::Zero(n);
  for (const TableEntry& entry : entries) {
    unoccluded_sum[entry.receiver] += entry.form_factor;
    if (receivers_.empty() || receivers_.back() != entry.receiver) {
      receivers_.push_back(entry.receiver);
      row_begin_.push_back(static_cast<int>(sources_.size()));
    }
    sources_.push_back(entry.source);
    form_factors_.push_back(entry.form_factor);
    coefficients_.push_back(entry.coefficient);
  }
  row_begin_.push_back(static_cast<int>(sources_.size()));
  row_of_element_.assign(n, -1);
  for (size_t r = 0; r < receivers_.size(); ++r)
    row_of_element_[receivers_[r]] = static_cast<int>(r);
  without_row_.clear();
  for (int e = 0; e < n; ++e)
    if (row_of_element_[e] < 0) without_row_.push_back(e);
  return unoccluded_sum;
}

std::vector<TransportOperator::TableEntry> TransportOperator::LeafVisibilityCorrections(
    const LeafVisibilityOptions& options) {
  const ElementForest& forest = forest_;
  const int n = forest.size();
  // Every partly occluded link a <- s whose receiver a has children: its
  // visibility is re-estimated on a's children, and on theirs where a child
  // is still partly occluded, down to the leaves; a child found wholly
  // visible or hidden passes that to its subtree. The entry at element c is
  // F_as (V_c − V_parent(c)), so the push down the tree sums to F_as V_c at
  // every leaf below the deepest c (the corrections telescope), and the
  // rays follow the shadow edges rather than every leaf.
  std::vector<int> partial;
  for (size_t r = 0; r < receivers_.size(); ++r) {
    const int receiver = receivers_[r];
    if (receiver >= n || forest[receiver].is_leaf()) continue;
    for (int j = row_begin_[r]; j < row_begin_[r + 1]; ++j) {
      const double ff = form_factors_[j];
      if (!(ff > 0.0) || sources_[j] >= n) continue;
      const double v = coefficients_[j] / ff;
      if (v > 0.0 && v < 1.0) partial.push_back(j);
    }
  }
  std::vector<int> receiver_of(sources_.size());
  for (size_t r = 0; r < receivers_.size(); ++r)
    for (int j = row_begin_[r]; j < row_begin_[r + 1]; ++j) receiver_of[j] = receivers_[r];
  std::vector<std::vector<TableEntry>> per_link(partial.size());
  std::vector<int64_t> evaluations(partial.size(), 0);
  ParallelFor(
      static_cast<int>(partial.size()), threads_,
      [&](int begin, int end) {
        // (element, parent's visibility, levels below the link's receiver)
        std::vector<std::tuple<int, double, int>> stack;
        for (int k = begin; k < end; ++k) {
          const int j = partial[k];
          const double ff = form_factors_[j];
          const Element& source = forest[sources_[j]];
          const Element& receiver = forest[receiver_of[j]];
          stack.clear();
          for (int c = 0; c < 4; ++c)
            stack.emplace_back(receiver.first_child + c, coefficients_[j] / ff, 1);
          while (!stack.empty()) {
            const auto [e, above, depth] = stack.back();
            stack.pop_back();
            const Element& el = forest[e];
            const double v =
                VisibilityFraction(*options.caster, el.triangle, el.input_triangle, source.triangle,
                                   source.input_triangle, options.visibility);
            ++evaluations[k];
            if (v != above) per_link[k].push_back({e, sources_[j], 0.0, ff * (v - above)});
            if (!el.is_leaf() && v > 0.0 && v < 1.0 && depth < options.max_levels)
              for (int c = 0; c < 4; ++c) stack.emplace_back(el.first_child + c, v, depth + 1);
          }
        }
      },
      /*min_chunk=*/16);
  std::vector<TableEntry> corrections;
  for (size_t k = 0; k < partial.size(); ++k) {
    leaf_visibility_pairs_ += evaluations[k];
    corrections.insert(corrections.end(), per_link[k].begin(), per_link[k].end());
  }
  leaf_visibility_rays_ = leaf_visibility_pairs_ * std::max(1, options.visibility.samples);
  return corrections;
}

void TransportOperator::NormalizeRows(const Eigen::VectorXd& unoccluded_sum, int quadrature_points,
                                      const ClusterTree* clusters) {
  const ElementForest& forest = forest_;
  // A leaf's own links were integrated at its own quadrature points; only
  // its ancestors' links were not. Re-integrating those at the leaf's points
  // gives the leaf's exact unoccluded row sum U over the same sources (the
  // sources of a leaf's links and its ancestors' partition everything it
  // sees), at a cost of one form factor per (leaf, ancestor link).
  const Eigen::VectorXd hierarchical_sum = PushToLeaves(unoccluded_sum) + cluster_row_sum_;
  // The cluster views read every triangle of a source cluster, for every
  // leaf, from the tree's roots in cluster order.
  const ClusterRoot* roots = cluster_sources_.empty() ? nullptr : clusters->root_geometry().data();
  std::vector<int64_t> cluster_spent(leaf_count(), 0);
  ParallelFor(
      leaf_count(), threads_,
      [&](int begin, int end) {
        for (int k = begin; k < end; ++k) {
          const Element& leaf = forest[leaves_[k]];
          double exact = unoccluded_sum[leaves_[k]] +
                         ClusterViewSum(leaves_[k], roots, quadrature_points, &cluster_spent[k]);
          for (int a = leaf.parent; a >= 0; a = forest[a].parent) {
            const int row = row_of_element_[a];
            if (row < 0) continue;
            for (int j = row_begin_[row]; j < row_begin_[row + 1]; ++j) {
              if (form_factors_[j] == 0.0) continue;  // A leaf-visibility correction.
              const Element& source = forest[sources_[j]];
              exact +=
                  TriangleToTriangleFormFactor(leaf.triangle, leaf.unit_normal, source.triangle,
                                               source.unit_normal, quadrature_points);
            }
          }
          const double s = hierarchical_sum[k];
          if (s > 0.0 && exact > 0.0) normalization_[k] = exact / s;
        }
      },
      /*min_chunk=*/16);
  cluster_view_form_factors_ =
      std::accumulate(cluster_spent.begin(), cluster_spent.end(), int64_t{0});
}

void TransportOperator::BalanceColumns() {
  // Sinkhorn–Knopp on the area-weighted leaf matrix M = diag(A) K: alternate
  // the source factors s (columns to A ⊙ R) and the row factors d (rows to
  // R), until the columns are within kTolerance with the rows exact. The
  // targets are consistent (both total Σ A R), and the link network's
  // reciprocal pattern (l sees m where m sees l) lets the iteration
  // converge; a leaf that sees nothing (R = 0) or is seen by nothing keeps
  // its factors. The factors correct quadrature errors of a few per cent, so
  // they are held within [1/kMaxFactor, kMaxFactor] of their start: where
  // the pattern is not reciprocal (a 1 mm² patch that sees a 100 m floor
  // whose own links never reach it) balancing would drive them to 0 or ∞.
  // If the columns do not come within kAccept, the visibility estimates are
  // not reciprocal (V_lm ≠ V_ml between differently refined links, as in a
  // furnished room), the row sums are no target for the columns, and the
  // operator stays row-normalised only (balanced() is false).
  // Converging runs take 10–20 iterations on the analytic boxes; one still
  // 1 % off after kStallIteration will not converge, and is cut short so a
  // large scene does not pay kMaxIterations sweeps for nothing.
  constexpr double kTolerance = 1e-10;
  constexpr double kAccept = 1e-6;
  constexpr int kMaxIterations = 100;
  constexpr int kStallIteration = 30;
  constexpr double kStallError = 1e-2;
  constexpr double kMaxFactor = 2.0;
  const int n = leaf_count();
  Eigen::VectorXd area(n);
  for (int k = 0; k < n; ++k) area[k] = forest_[leaves_[k]].area_m2;
  Eigen::VectorXd target = ApplyUnscaled(Eigen::VectorXd::Ones(n)).cwiseProduct(normalization_);
  // A leaf whose every view is cancelled by leaf-visibility corrections sees
  // nothing; rounding leaves it a row sum of ~1e-17, not 0.
  const double tiny = 1e-12 * std::max(1e-300, target.maxCoeff());
  for (int m = 0; m < n; ++m)
    if (target[m] < tiny) target[m] = 0.0;
  const Eigen::VectorXd row_start = normalization_;
  auto clamped = [&](double factor, double start) {
    return std::clamp(factor, start / kMaxFactor, start * kMaxFactor);
  };
  balance_error_ = 0.0;
  for (balance_iterations_ = 0;; ++balance_iterations_) {
    const Eigen::VectorXd columns =
        ApplyUnscaledTranspose(normalization_.cwiseProduct(area)).cwiseQuotient(area);
    balance_error_ = 0.0;
    for (int m = 0; m < n; ++m) {
      if (target[m] > 0.0 && columns[m] > 0.0)
        balance_error_ =
            std::max(balance_error_, std::abs(source_scale_[m] * columns[m] / target[m] - 1.0));
    }
    if (!(balance_error_ > kTolerance) || balance_iterations_ == kMaxIterations) break;
    if (balance_iterations_ >= kStallIteration && balance_error_ > kStallError) break;
    for (int m = 0; m < n; ++m)
      if (target[m] > 0.0 && columns[m] > 0.0)
        source_scale_[m] = clamped(target[m] / columns[m], 1.0);
    const Eigen::VectorXd rows = ApplyUnscaled(source_scale_).cwiseProduct(normalization_);
    for (int l = 0; l < n; ++l)
      if (target[l] > 0.0 && rows[l] > 0.0)
        normalization_[l] = clamped(normalization_[l] * target[l] / rows[l], row_start[l]);
  }
  balanced_ = balance_error_ <= kAccept;
  if (!balanced_) {
    normalization_ = row_start;
    source_scale_.setOnes();
  }
}

Eigen::VectorXd TransportOperator::ColumnSums() const {
  const int n = leaf_count();
  Eigen::VectorXd area(n);
  for (int k = 0; k < n; ++k) area[k] = forest_[leaves_[k]].area_m2;
  return ApplyUnscaledTranspose(normalization_.cwiseProduct(area))
      .cwiseProduct(source_scale_)
      .cwiseQuotient(area);
}

Eigen::VectorXd TransportOperator::ApplyUnscaled(const Eigen::VectorXd& leaf_radiosity) const {
  const Eigen::VectorXd radiosity = PullToElements(leaf_radiosity);
  Eigen::VectorXd gathered = Eigen::VectorXd::Zero(element_count());
  const int rows = static_cast<int>(receivers_.size());
  ParallelFor(
      rows, threads_,
      [&](int begin, int end) {
        for (int r = begin; r < end; ++r) {
          double sum = 0.0;
          for (int k = row_begin_[r]; k < row_begin_[r + 1]; ++k)
            sum += coefficients_[k] * radiosity[sources_[k]];
          gathered[receivers_[r]] = sum;
        }
      },
      /*min_chunk=*/256);
  ApplyClusters(radiosity.data(), 1, 1, threads_, gathered.data());
  return PushToLeaves(gathered);
}

Eigen::VectorXd TransportOperator::ApplyUnscaledTranspose(
    const Eigen::VectorXd& leaf_weights) const {
  const int n = element_count();
  // Push^T: each element collects the weights of the leaves below it
  // (children have larger indices than their parents).
  Eigen::VectorXd collected(n);
  for (int e = n - 1; e >= 0; --e) {
    const Element& el = forest_[e];
    if (el.is_leaf()) {
      collected[e] = leaf_weights[leaf_slot_[e]];
    } else {
      const int c = el.first_child;
      collected[e] = collected[c] + collected[c + 1] + collected[c + 2] + collected[c + 3];
    }
  }
  // Gather^T: scatter along the links, receiver to source (serial: sources
  // are shared between rows, and this runs only at set-up).
  Eigen::VectorXd scattered = Eigen::VectorXd::Zero(n);
  for (size_t r = 0; r < receivers_.size(); ++r) {
    const double w = collected[receivers_[r]];
    if (w == 0.0) continue;
    for (int k = row_begin_[r]; k < row_begin_[r + 1]; ++k)
      scattered[sources_[k]] += coefficients_[k] * w;
  }
  ApplyClustersTranspose(collected, &scattered);
  // Pull^T: a parent's value reaches each child with the child's area
  // fraction, a quarter.
  for (int e = 0; e < n; ++e) {
    const int parent = forest_[e].parent;
    if (parent >= 0) scattered[e] += 0.25 * scattered[parent];
  }
  Eigen::VectorXd leaf_values(leaf_count());
  for (int k = 0; k < leaf_count(); ++k) leaf_values[k] = scattered[leaves_[k]];
  return leaf_values;
}

Eigen::VectorXd TransportOperator::PullToElements(const Eigen::VectorXd& leaf_values) const {
  const int n = element_count();
  Eigen::VectorXd values(n);
  for (int e = n - 1; e >= 0; --e) {
    const Element& el = forest_[e];
    if (el.is_leaf()) {
      values[e] = leaf_values[leaf_slot_[e]];
    } else {
      // Children have equal areas (a quarter each), so the area-weighted
      // mean is the plain mean.
      const int c = el.first_child;
      values[e] = 0.25 * (values[c] + values[c + 1] + values[c + 2] + values[c + 3]);
    }
  }
  return values;
}

Eigen::VectorXd TransportOperator::PushToLeaves(const Eigen::VectorXd& element_values) const {
  const int n = element_count();
  Eigen::VectorXd accumulated(n);
  for (int e = 0; e < n; ++e) {
    const int parent = forest_[e].parent;
    accumulated[e] = element_values[e] + (parent >= 0 ? accumulated[parent] : 0.0);
  }
  Eigen::VectorXd leaf_values(leaf_count());
  for (int k = 0; k < leaf_count(); ++k) leaf_values[k] = accumulated[leaves_[k]];
  return leaf_values;
}

void TransportOperator::Apply(const Eigen::VectorXd& leaf_radiosity,
                              Eigen::VectorXd* leaf_irradiance) const {
  *leaf_irradiance =
      ApplyUnscaled(leaf_radiosity.cwiseProduct(source_scale_)).cwiseProduct(normalization_);
}

}  // namespace radiopt

namespace radiopt {

void TransportOperator::ApplyMulti(const Eigen::MatrixXd& leaf_radiosity,
                                   Eigen::MatrixXd* leaf_irradiance) const {
  leaf_irradiance->resize(leaf_count(), leaf_radiosity.cols());
  ApplyMulti(Eigen::Ref<const Eigen::MatrixXd>(leaf_radiosity),
             Eigen::Ref<Eigen::MatrixXd>(*leaf_irradiance));
}

void TransportOperator::ApplyMulti(const Eigen::Ref<const Eigen::MatrixXd>& leaf_radiosity,
                                   Eigen::Ref<Eigen::MatrixXd> leaf_irradiance, int threads) const {
  if (threads < 0) threads = threads_;
  const int n = element_count();
  const int leaves = leaf_count();
  const int m = static_cast<int>(leaf_radiosity.cols());
  // Columns are taken in tiles of kTile: within a tile, an element's values
  // are one contiguous run (a cache line), so each link reads one line, and
  // a tile's element buffer (elements × kTile doubles, about 1 MB for the
  // default scene) stays in cache while the links are gathered. A whole
  // block's rows (×50 columns) did not, and the gather then waited on
  // memory. Tiles run on the threads, each with its own buffers (kept per
  // thread: solvers call this hundreds of times with the same shape, and
  // fresh multi-megabyte allocations cost more in page faults than the
  // gathering).
  constexpr int kTile = kColumnTile;
  const int tiles = (m + kTile - 1) / kTile;
  const double* in = leaf_radiosity.data();
  double* out = leaf_irradiance.data();
  const size_t in_stride = static_cast<size_t>(leaf_radiosity.outerStride());
  const size_t out_stride = static_cast<size_t>(leaf_irradiance.outerStride());
  // Whole tiles run on the threads; tiles left over when they do not
  // divide evenly (7 tiles of the default goals' 51 columns on 2 threads:
  // one thread would run 4) run one by one with their link rows shared, as
  // a lone tile's (the colour channels' block) are.
  const int spread = threads > 1 && tiles > 1 ? tiles - tiles % threads : 0;
  // A tile of at most 4 columns (the colour channels' block, the 51
  // influence columns' last) runs 4 wide: half an 8-wide tile's buffers
  // and gathering, where the other half would be padding.
  constexpr int kNarrow = 4;
  auto run_tile = [&](auto width, int tile, int row_threads) {
    constexpr int kWidth = decltype(width)::value;
    thread_local std::vector<double> radiosity_buffer, accumulated_buffer;
    double* const radiosity =
        CacheLineAlignedRuns(&radiosity_buffer, static_cast<size_t>(n) * kWidth);
    double* const accumulated =
        CacheLineAlignedRuns(&accumulated_buffer, static_cast<size_t>(n) * kWidth);
    const int j0 = tile * kTile;
    const int w = std::min(kTile, m - j0);
    // Leaves: a transpose, each leaf's run written once from the
    // tile's columns (read as w sequential streams).
    const double* tile_in = in + static_cast<size_t>(j0) * in_stride;
    for (int k = 0; k < leaves; ++k) {
      double* run = radiosity + static_cast<size_t>(leaves_[k]) * kWidth;
      const double scale = source_scale_[k];
      for (int j = 0; j < w; ++j) run[j] = tile_in[j * in_stride + k] * scale;
    }
    // Interior elements: the mean of their four equal-area children.
    for (int e = n - 1; e >= 0; --e) {
      const int first_child = first_child_[e];
      if (first_child < 0) continue;
      double* row = radiosity + static_cast<size_t>(e) * kWidth;
      const double* c0 = radiosity + static_cast<size_t>(first_child) * kWidth;
      for (int j = 0; j < w; ++j)
        row[j] = 0.25 * (c0[j] + c0[kWidth + j] + c0[2 * kWidth + j] + c0[3 * kWidth + j]);
    }
    // Each row stores its receiver's run (rows write disjoint receivers),
    // so only the elements without a row are cleared: clearing the whole
    // buffer was a memset of about 1 MB per tile and traversal.
    for (int e : without_row_)
      std::fill_n(accumulated + static_cast<size_t>(e) * kWidth, kWidth, 0.0);
    const int rows = static_cast<int>(receivers_.size());
    // Rows write disjoint receivers: a tile run alone shares its rows
    // among the threads; tiles run side by side run them inline. The
    // pool's threads use this thread's buffers (the pointers above), not
    // their own thread-local ones.
    ParallelFor(
        rows, row_threads,
        [&](int row_begin, int row_end) {
          for (int r = row_begin; r < row_end; ++r) {
            // A row is summed in registers, a tile's run as SIMD
            // packets: summed through the tile buffer it was stored
            // after every link (the compiler cannot rule out that it
            // aliases the sources), and that was most of a traversal.
            // Each column's sum keeps its order, so the result is the
            // same to the bit.
            using Run = Eigen::Matrix<double, kWidth, 1>;
            Run row_sum = Run::Zero();
            for (int k = row_begin_[r]; k < row_begin_[r + 1]; ++k)
              row_sum +=
                  coefficients_[k] *
                  Eigen::Map<const Run>(radiosity + static_cast<size_t>(sources_[k]) * kWidth);
            Eigen::Map<Run>(accumulated + static_cast<size_t>(receivers_[r]) * kWidth) = row_sum;
          }
        },
        /*min_chunk=*/256);
    ApplyClusters(radiosity, kWidth, w, row_threads, accumulated);
    // Push down each tree, then read the leaves.
    for (int e = 0; e < n; ++e) {
      const int parent = parent_[e];
      if (parent < 0) continue;
      double* row = accumulated + static_cast<size_t>(e) * kWidth;
      const double* above = accumulated + static_cast<size_t>(parent) * kWidth;
      for (int j = 0; j < kWidth; ++j) row[j] += above[j];
    }
    double* tile_out = out + static_cast<size_t>(j0) * out_stride;
    for (int k = 0; k < leaves; ++k) {
      const double* run = accumulated + static_cast<size_t>(leaves_[k]) * kWidth;
      const double scale = normalization_[k];
      for (int j = 0; j < w; ++j) tile_out[j * out_stride + k] = run[j] * scale;
    }
  };
  auto run_tiles = [&](int tile_begin, int tile_end, int row_threads) {
    for (int tile = tile_begin; tile < tile_end; ++tile) {
      if (m - tile * kTile <= kNarrow)
        run_tile(std::integral_constant<int, kNarrow>(), tile, row_threads);
      else
        run_tile(std::integral_constant<int, kTile>(), tile, row_threads);
    }
  };
  ParallelFor(
      spread, threads, [&](int tile_begin, int tile_end) { run_tiles(tile_begin, tile_end, 1); },
      /*min_chunk=*/1);
  for (int tile = spread; tile < tiles; ++tile) run_tiles(tile, tile + 1, threads);
}

void TransportOperator::SetUpClusters(const ClusterTree* clusters,
                                      const std::vector<Link>* cluster_links) {
  cluster_row_sum_ = Eigen::VectorXd::Zero(leaf_count());
  if (clusters == nullptr || cluster_links == nullptr || cluster_links->empty()) return;
  const int count = clusters->size();
  cluster_first_child_.resize(count);
  cluster_root_begin_.resize(count);
  cluster_root_end_.resize(count);
  cluster_area_.resize(count);
  cluster_lower_.resize(count);
  cluster_upper_.resize(count);
  for (int c = 0; c < count; ++c) {
    const Cluster& cluster = (*clusters)[c];
    cluster_first_child_[c] = cluster.first_child;
    cluster_root_begin_[c] = cluster.root_begin;
    cluster_root_end_[c] = cluster.root_end;
    cluster_area_[c] = cluster.area_m2;
    cluster_lower_[c] = cluster.lower;
    cluster_upper_[c] = cluster.upper;
  }
  cluster_parent_.resize(count);
  for (int c = 0; c < count; ++c) cluster_parent_[c] = (*clusters)[c].parent;
  cluster_leaf_of_root_.resize(forest_.root_count());
  for (int r = 0; r < forest_.root_count(); ++r)
    cluster_leaf_of_root_[r] = clusters->LeafClusterOf(r);
  cluster_roots_ = clusters->roots();
  cluster_root_area_.resize(cluster_roots_.size());
  for (size_t k = 0; k < cluster_roots_.size(); ++k)
    cluster_root_area_[k] = forest_[cluster_roots_[k]].area_m2;
  const std::vector<Link>& links = *cluster_links;
  std::vector<int> order(links.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return links[a].receiver != links[b].receiver ? links[a].receiver < links[b].receiver
                                                  : links[a].source < links[b].source;
  });
  Eigen::VectorXd element_sum = Eigen::VectorXd::Zero(element_count());
  Eigen::VectorXd cluster_sum = Eigen::VectorXd::Zero(count);
  for (int k : order) {
    const Link& link = links[k];
    if (IsClusterNode(link.receiver)) {
      cluster_sum[ClusterOfNode(link.receiver)] += link.form_factor;
    } else {
      element_sum[link.receiver] += link.form_factor;
    }
    if (cluster_receivers_.empty() || cluster_receivers_.back() != link.receiver) {
      cluster_receivers_.push_back(link.receiver);
      cluster_row_begin_.push_back(static_cast<int>(cluster_sources_.size()));
    }
    cluster_sources_.push_back(link.source);
    cluster_coefficients_.push_back(link.form_factor * link.visibility);
  }
  cluster_row_begin_.push_back(static_cast<int>(cluster_sources_.size()));
  cluster_row_of_element_.assign(element_count(), -1);
  cluster_row_of_cluster_.assign(count, -1);
  for (size_t r = 0; r < cluster_receivers_.size(); ++r) {
    const int receiver = cluster_receivers_[r];
    if (IsClusterNode(receiver)) {
      cluster_row_of_cluster_[ClusterOfNode(receiver)] = static_cast<int>(r);
    } else {
      cluster_row_of_element_[receiver] = static_cast<int>(r);
    }
  }
  PushClusters(cluster_sum.data(), 1, 1, element_sum.data());
  cluster_row_sum_ = PushToLeaves(element_sum);
}

LinkCensus TransportOperator::Census() const {
  LinkCensus census;
  auto count = [](std::vector<int64_t>* histogram, int bucket) {
    if (static_cast<int>(histogram->size()) <= bucket) histogram->resize(bucket + 1, 0);
    ++(*histogram)[bucket];
  };
  for (size_t r = 0; r < receivers_.size(); ++r) {
    for (int k = row_begin_[r]; k < row_begin_[r + 1]; ++k) {
      if (form_factors_[k] == 0.0) continue;  // A leaf-visibility correction.
      ++census.element_element;
      count(&census.element_links_by_level,
            std::max(forest_[receivers_[r]].level, forest_[sources_[k]].level));
    }
  }
  auto triangles = [&](int node) {
    if (!IsClusterNode(node)) return 1;
    const int c = ClusterOfNode(node);
    return cluster_root_end_[c] - cluster_root_begin_[c];
  };
  for (size_t r = 0; r < cluster_receivers_.size(); ++r) {
    const int receiver = cluster_receivers_[r];
    for (int k = cluster_row_begin_[r]; k < cluster_row_begin_[r + 1]; ++k) {
      const int source = cluster_sources_[k];
      if (IsClusterNode(receiver)) {
        ++(IsClusterNode(source) ? census.cluster_cluster : census.cluster_element);
      } else {
        ++census.element_cluster;
      }
      int bucket = 0;
      for (int t = std::max(triangles(receiver), triangles(source)); t > 1; t /= 2) ++bucket;
      count(&census.cluster_links_by_size, bucket);
    }
  }
  return census;
}

double TransportOperator::ClusterViewSum(int leaf, const ClusterRoot* roots, int quadrature_points,
                                         int64_t* spent) const {
  if (cluster_sources_.empty()) return 0.0;
  const Element& receiver = forest_[leaf];
  double sum = 0.0;
  std::vector<int> stack;  // Source subclusters still to visit.
  auto add = [&](const Triangle& triangle, const Vec3& unit_normal) {
    sum += TriangleToTriangleFormFactor(receiver.triangle, receiver.unit_normal, triangle,
                                        unit_normal, quadrature_points);
    ++*spent;
  };
  auto add_row = [&](int row) {
    if (row < 0) return;
    for (int k = cluster_row_begin_[row]; k < cluster_row_begin_[row + 1]; ++k) {
      const int source = cluster_sources_[k];
      if (!IsClusterNode(source)) {
        add(forest_[source].triangle, forest_[source].unit_normal);
        continue;
      }
      // A source cluster's roots: their triangles are the cluster, whatever
      // their element trees below. Subclusters whose box lies strictly
      // behind the leaf's plane are skipped: each of their triangles'
      // form factors is exactly 0 (clipped away), and the children's root
      // ranges partition their parent's in order, so the sum is the same.
      stack.assign(1, ClusterOfNode(source));
      while (!stack.empty()) {
        const int c = stack.back();
        stack.pop_back();
        const Vec3& lo = cluster_lower_[c];
        const Vec3& hi = cluster_upper_[c];
        const Vec3& n = receiver.unit_normal;
        const Vec3 corner(n.x() > 0 ? hi.x() : lo.x(), n.y() > 0 ? hi.y() : lo.y(),
                          n.z() > 0 ? hi.z() : lo.z());
        // A margin far above rounding, so a triangle in the leaf's own
        // plane is never skipped on a rounding error.
        const double margin = 1e-9 * std::max(1.0, corner.cwiseAbs().maxCoeff());
        if (n.dot(corner - receiver.triangle.p0) < -margin) continue;
        const int first = cluster_first_child_[c];
        if (first < 0) {
          for (int j = cluster_root_begin_[c]; j < cluster_root_end_[c]; ++j)
            add(roots[j].triangle, roots[j].unit_normal);
        } else {
          stack.push_back(first + 1);  // Popped after the first child's.
          stack.push_back(first);
        }
      }
    }
  };
  int root = leaf;
  for (int e = leaf; e >= 0; e = parent_[e]) {
    root = e;
    add_row(cluster_row_of_element_[e]);
  }
  for (int c = cluster_leaf_of_root_[root]; c >= 0; c = cluster_parent_[c])
    add_row(cluster_row_of_cluster_[c]);
  return sum;
}

void TransportOperator::PullClusters(const double* radiosity, int stride, int width,
                                     double* cluster_radiosity) const {
  for (int c = cluster_count() - 1; c >= 0; --c) {
    double* out = cluster_radiosity + static_cast<size_t>(c) * stride;
    for (int j = 0; j < width; ++j) out[j] = 0.0;
    const int first = cluster_first_child_[c];
    if (first < 0) {
      for (int k = cluster_root_begin_[c]; k < cluster_root_end_[c]; ++k) {
        const double* in = radiosity + static_cast<size_t>(cluster_roots_[k]) * stride;
        for (int j = 0; j < width; ++j) out[j] += cluster_root_area_[k] * in[j];
      }
    } else {
      for (int child = first; child < first + 2; ++child) {
        const double* in = cluster_radiosity + static_cast<size_t>(child) * stride;
        for (int j = 0; j < width; ++j) out[j] += cluster_area_[child] * in[j];
      }
    }
    const double inverse_area = cluster_area_[c] > 0.0 ? 1.0 / cluster_area_[c] : 0.0;
    for (int j = 0; j < width; ++j) out[j] *= inverse_area;
  }
}

void TransportOperator::GatherClusters(const double* radiosity, const double* cluster_radiosity,
                                       int stride, int width, int threads, double* gathered,
                                       double* cluster_gathered) const {
  auto at = [&](int node, const double* elements, const double* clusters) {
    return IsClusterNode(node) ? clusters + static_cast<size_t>(ClusterOfNode(node)) * stride
                               : elements + static_cast<size_t>(node) * stride;
  };
  // Each row is one receiver's (rows write disjoint outputs), its links
  // summed in their order: the same bits on any number of threads.
  ParallelFor(
      static_cast<int>(cluster_receivers_.size()), threads,
      [&](int begin, int end) {
        for (int r = begin; r < end; ++r) {
          const int receiver = cluster_receivers_[r];
          double* sum =
              IsClusterNode(receiver)
                  ? cluster_gathered + static_cast<size_t>(ClusterOfNode(receiver)) * stride
                  : gathered + static_cast<size_t>(receiver) * stride;
          for (int k = cluster_row_begin_[r]; k < cluster_row_begin_[r + 1]; ++k) {
            const double coefficient = cluster_coefficients_[k];
            const double* source = at(cluster_sources_[k], radiosity, cluster_radiosity);
            for (int j = 0; j < width; ++j) sum[j] += coefficient * source[j];
          }
        }
      },
      /*min_chunk=*/256);
}

void TransportOperator::PushClusters(double* cluster_gathered, int stride, int width,
                                     double* gathered) const {
  for (int c = 0; c < cluster_count(); ++c) {
    const double* value = cluster_gathered + static_cast<size_t>(c) * stride;
    const int first = cluster_first_child_[c];
    if (first < 0) {
      for (int k = cluster_root_begin_[c]; k < cluster_root_end_[c]; ++k) {
        double* out = gathered + static_cast<size_t>(cluster_roots_[k]) * stride;
        for (int j = 0; j < width; ++j) out[j] += value[j];
      }
    } else {
      for (int child = first; child < first + 2; ++child) {
        double* out = cluster_gathered + static_cast<size_t>(child) * stride;
        for (int j = 0; j < width; ++j) out[j] += value[j];
      }
    }
  }
}

void TransportOperator::ApplyClusters(const double* radiosity, int stride, int width, int threads,
                                      double* gathered) const {
  if (cluster_sources_.empty()) return;
  thread_local std::vector<double> cluster_radiosity, cluster_gathered;
  const size_t size = static_cast<size_t>(cluster_count()) * stride;
  cluster_radiosity.assign(size, 0.0);
  cluster_gathered.assign(size, 0.0);
  PullClusters(radiosity, stride, width, cluster_radiosity.data());
  GatherClusters(radiosity, cluster_radiosity.data(), stride, width, threads, gathered,
                 cluster_gathered.data());
  PushClusters(cluster_gathered.data(), stride, width, gathered);
}

void TransportOperator::ApplyClustersTranspose(const Eigen::VectorXd& collected,
                                               Eigen::VectorXd* scattered) const {
  if (cluster_sources_.empty()) return;
  const int count = cluster_count();
  // Push^T: a cluster collects its roots' weights.
  Eigen::VectorXd cluster_collected = Eigen::VectorXd::Zero(count);
  for (int c = count - 1; c >= 0; --c) {
    const int first = cluster_first_child_[c];
    if (first < 0) {
      for (int k = cluster_root_begin_[c]; k < cluster_root_end_[c]; ++k)
        cluster_collected[c] += collected[cluster_roots_[k]];
    } else {
      cluster_collected[c] = cluster_collected[first] + cluster_collected[first + 1];
    }
  }
  // Gather^T.
  Eigen::VectorXd cluster_scattered = Eigen::VectorXd::Zero(count);
  for (size_t r = 0; r < cluster_receivers_.size(); ++r) {
    const int receiver = cluster_receivers_[r];
    const double w =
        IsClusterNode(receiver) ? cluster_collected[ClusterOfNode(receiver)] : collected[receiver];
    if (w == 0.0) continue;
    for (int k = cluster_row_begin_[r]; k < cluster_row_begin_[r + 1]; ++k) {
      const int source = cluster_sources_[k];
      if (IsClusterNode(source)) {
        cluster_scattered[ClusterOfNode(source)] += cluster_coefficients_[k] * w;
      } else {
        (*scattered)[source] += cluster_coefficients_[k] * w;
      }
    }
  }
  // Pull^T: a cluster's value reaches each child with its area fraction.
  for (int c = 0; c < count; ++c) {
    const double inverse_area = cluster_area_[c] > 0.0 ? 1.0 / cluster_area_[c] : 0.0;
    const double value = cluster_scattered[c] * inverse_area;
    const int first = cluster_first_child_[c];
    if (first < 0) {
      for (int k = cluster_root_begin_[c]; k < cluster_root_end_[c]; ++k)
        (*scattered)[cluster_roots_[k]] += cluster_root_area_[k] * value;
    } else {
      for (int child = first; child < first + 2; ++child)
        cluster_scattered[child] += cluster_area_[child] * value;
    }
  }
}

}  // namespace radiopt
