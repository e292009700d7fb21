// Generic multi-model fitting (unknown number of models), as used by DymSLAM for
// multi-motion segmentation; independent of rigid motion (tests also fit 2D lines
// and 3D planes).
//
// Method:
//  1. Work on at most `max_points` points (a seeded random subset; the others are
//     assigned by residual at the end).
//  2. Hypotheses from minimal samples drawn with spatial locality: a random seed
//     point plus points among its `locality_k` nearest neighbours (by
//     ModelFamily::location; uniform sampling when locations are empty).
//  3. Residual matrix R (points x hypotheses). Per hypothesis column j the
//     residuals are quantized:
//         q_ij = floor((r_ij - rmin_j) / (rmax_j - rmin_j) * theta)
//     (r clamped at `residual_cap` first when that is > 0; q = 0 for the whole
//     column when rmax_j == rmin_j). Truncation at lambda: the preference strength
//         s_ij = lambda + 1 - q_ij  if q_ij <= lambda,   0 otherwise,
//     i.e. the KEPT values are q in {0, ..., lambda} (0 = best); everything with
//     q > lambda becomes "no preference". Point i prefers hypothesis j iff s_ij > 0;
//     the engine uses these binary preferences as bitsets (with lambda ~ 1 the
//     strengths are nearly binary anyway).
//  4. J-linkage: agglomerative clustering of the preference rows with the Jaccard
//     distance 1 - |A n B| / |A u B|; the merged cluster's preference set is the
//     intersection; stops when every pair is at distance 1.
//  5. Alternation: new hypotheses are sampled inside the current clusters
//     (proportional to their size, plus a share of global samples) and the points
//     are clustered again, until the partition stops changing or `rounds` is hit.
//  6. RANSAC + refit per cluster (inlier threshold on the model's residual),
//     reassignment of the points to the model of smallest residual, small clusters
//     -> outliers, merging of cluster pairs whose union one refitted model explains
//     (fraction of union points within the threshold >= merge_inlier_ratio, and the
//     mean residual, capped at the threshold, at most merge_residual_growth times that
//     of the two separate models).
//  7. Outlier passes: steps 1-6 again on the points no model explains (a small
//     structure can lose its linkage cluster to a large one); the new models join.
// Deterministic for a given seed. Thread-free.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace dymslam {

using ModelParams = Eigen::VectorXd;

// A family of models over a fixed data set of size() points.
class ModelFamily {
 public:
  virtual ~ModelFamily() = default;
  virtual int size() const = 0;
  virtual int minimalSampleSize() const = 0;
  // Optional quick rejection of a (minimal) sample before fitting.
  virtual bool isDegenerate(const std::vector<int>& sample) const { return false; }
  // Fits a model to the given points: a minimal sample, or many points (refit, least
  // squares). Returns false when the points do not determine a model.
  virtual bool fit(const std::vector<int>& points, ModelParams* model) const = 0;
  // Residuals (>= 0, units of the thresholds) of the given points: out[k] for points[k].
  virtual void residuals(const ModelParams& model, const std::vector<int>& points, double* out) const = 0;
  // Location used for sampling with spatial locality (any fixed dimension); empty
  // vector: no locality.
  virtual Eigen::VectorXd location(int i) const { return Eigen::VectorXd(); }

  // Residuals of all points.
  std::vector<double> allResiduals(const ModelParams& model) const;
};

struct MultiModelParams {
  int max_points = 600;         // points clustered directly (the rest assigned by residual)
  int n_hypotheses = 300;       // M per round
  int locality_k = 20;          // neighbour pool of a sample's seed point (0: uniform sampling)
  double theta = 200;           // quantization levels over [rmin, rmax]
  int lambda = 1;               // truncation: q <= lambda is kept
  double residual_cap = 0;      // > 0: residuals clamped at this before quantizing
  int rounds = 3;               // linkage / resampling rounds (>= 1)
  double global_sample_share = 0.2;  // share of hypotheses sampled globally in rounds > 1
  double inlier_threshold = 1;  // residual threshold of the refinement
  int ransac_iterations = 60;   // per cluster
  int min_cluster_size = 8;     // smaller clusters are outliers
  double merge_inlier_ratio = 0.9;
  double merge_residual_growth = 1.2;  // and its mean residual grows at most by this factor
  int outlier_passes = 1;       // re-run on the points no model explains (0: off)
  std::uint32_t seed = 1;
};

struct MultiModelResult {
  std::vector<int> labels;                // per point: cluster index, -1 outlier
  std::vector<ModelParams> models;        // per cluster (sorted by size, largest first)
  std::vector<std::vector<int>> members;  // per cluster: point indices
  int n_points_clustered = 0;             // subset size used for linkage
  int n_hypotheses = 0;                   // hypotheses per round
  int rounds_run = 0;
};

MultiModelResult fitMultipleModels(const ModelFamily& family, const MultiModelParams& params);

// ---- building blocks (exposed for tests and benchmarks) ----

// Quantized residuals q of one hypothesis column (see above).
std::vector<int> quantizeResiduals(const std::vector<double>& r, double theta, double residual_cap = 0);
// Preference strengths s = lambda + 1 - q for q <= lambda, else 0.
std::vector<int> preferenceStrengths(const std::vector<double>& r, double theta, int lambda,
                                     double residual_cap = 0);

// A set of preferred hypotheses as a bitset.
struct PreferenceSet {
  std::vector<std::uint64_t> bits;
  explicit PreferenceSet(int n_hypotheses = 0) : bits((n_hypotheses + 63) / 64, 0) {}
  void set(int j) { bits[j >> 6] |= std::uint64_t(1) << (j & 63); }
  bool test(int j) const { return (bits[j >> 6] >> (j & 63)) & 1u; }
  int count() const;
};

// Jaccard distance 1 - |a n b| / |a u b| (1 when both are empty).
double jaccardDistance(const PreferenceSet& a, const PreferenceSet& b);

// J-linkage over preference rows; returns the clusters (point indices, ascending),
// ordered by their smallest member.
std::vector<std::vector<int>> jLinkage(std::vector<PreferenceSet> rows);

}  // namespace dymslam
