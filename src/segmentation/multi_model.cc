#include "dymslam/segmentation/multi_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

namespace dymslam {

std::vector<double> ModelFamily::allResiduals(const ModelParams& model) const {
  std::vector<int> idx(size());
  std::iota(idx.begin(), idx.end(), 0);
  std::vector<double> r(idx.size());
  if (!idx.empty()) residuals(model, idx, r.data());
  return r;
}

std::vector<int> quantizeResiduals(const std::vector<double>& r_in, double theta, double residual_cap) {
  std::vector<int> q(r_in.size(), 0);
  if (r_in.empty()) return q;
  double rmin = std::numeric_limits<double>::infinity(), rmax = -rmin;
  auto val = [&](double r) { return residual_cap > 0 ? std::min(r, residual_cap) : r; };
  for (double r : r_in) {
    const double v = val(r);
    rmin = std::min(rmin, v);
    rmax = std::max(rmax, v);
  }
  if (!(rmax > rmin)) return q;
  const double s = theta / (rmax - rmin);
  for (std::size_t i = 0; i < r_in.size(); ++i) q[i] = static_cast<int>(std::floor((val(r_in[i]) - rmin) * s));
  return q;
}

std::vector<int> preferenceStrengths(const std::vector<double>& r, double theta, int lambda, double residual_cap) {
  std::vector<int> q = quantizeResiduals(r, theta, residual_cap);
  for (int& v : q) v = v <= lambda ? lambda + 1 - v : 0;
  return q;
}

int PreferenceSet::count() const {
  int c = 0;
  for (std::uint64_t w : bits) c += __builtin_popcountll(w);
  return c;
}

// POPCNT when the CPU has it (the build does not assume -march=native).
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
#define DYMSLAM_POPCNT_CLONES __attribute__((target_clones("popcnt", "default")))
#else
#define DYMSLAM_POPCNT_CLONES
#endif

DYMSLAM_POPCNT_CLONES
double jaccardDistance(const PreferenceSet& a, const PreferenceSet& b) {
  int inter = 0, uni = 0;
  const std::size_t n = std::min(a.bits.size(), b.bits.size());
  for (std::size_t k = 0; k < n; ++k) {
    inter += __builtin_popcountll(a.bits[k] & b.bits[k]);
    uni += __builtin_popcountll(a.bits[k] | b.bits[k]);
  }
  for (std::size_t k = n; k < a.bits.size(); ++k) uni += __builtin_popcountll(a.bits[k]);
  for (std::size_t k = n; k < b.bits.size(); ++k) uni += __builtin_popcountll(b.bits[k]);
  return uni == 0 ? 1.0 : 1.0 - static_cast<double>(inter) / uni;
}

std::vector<std::vector<int>> jLinkage(std::vector<PreferenceSet> rows) {
  const int n = static_cast<int>(rows.size());
  std::vector<std::vector<int>> members(n);
  for (int i = 0; i < n; ++i) members[i] = {i};
  if (n <= 1) return members;
  std::vector<float> d(static_cast<std::size_t>(n) * n, 1.f);
  auto D = [&](int i, int j) -> float& { return d[static_cast<std::size_t>(i) * n + j]; };
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) D(i, j) = D(j, i) = static_cast<float>(jaccardDistance(rows[i], rows[j]));
  std::vector<char> active(n, 1);
  std::vector<int> nn(n, -1);
  std::vector<float> nnd(n, 1.f);
  auto updateNn = [&](int i) {
    nn[i] = -1;
    nnd[i] = 2.f;
    for (int j = 0; j < n; ++j)
      if (j != i && active[j] && D(i, j) < nnd[i]) {
        nnd[i] = D(i, j);
        nn[i] = j;
      }
  };
  for (int i = 0; i < n; ++i) updateNn(i);
  constexpr float kOne = 1.f - 1e-6f;
  while (true) {
    int best = -1;
    for (int i = 0; i < n; ++i)
      if (active[i] && nn[i] >= 0 && (best < 0 || nnd[i] < nnd[best])) best = i;
    if (best < 0 || !(nnd[best] < kOne)) break;
    const int a = std::min(best, nn[best]), b = std::max(best, nn[best]);
    for (std::size_t k = 0; k < rows[a].bits.size(); ++k) rows[a].bits[k] &= rows[b].bits[k];
    members[a].insert(members[a].end(), members[b].begin(), members[b].end());
    members[b].clear();
    active[b] = 0;
    for (int k = 0; k < n; ++k)
      if (active[k] && k != a) D(a, k) = D(k, a) = static_cast<float>(jaccardDistance(rows[a], rows[k]));
    for (int k = 0; k < n; ++k) {
      if (!active[k] || k == a) continue;
      if (nn[k] == a || nn[k] == b) updateNn(k);
      else if (D(k, a) < nnd[k] || (D(k, a) == nnd[k] && a < nn[k])) {
        nnd[k] = D(k, a);
        nn[k] = a;
      }
    }
    updateNn(a);
  }
  std::vector<std::vector<int>> out;
  for (int i = 0; i < n; ++i)
    if (active[i]) {
      std::sort(members[i].begin(), members[i].end());
      out.push_back(std::move(members[i]));
    }
  std::sort(out.begin(), out.end(), [](const auto& x, const auto& y) { return x.front() < y.front(); });
  return out;
}

namespace {

class Engine {
 public:
  Engine(const ModelFamily& f, const MultiModelParams& p) : f_(f), p_(p), rng_(p.seed) {}

  MultiModelResult run() {
    MultiModelResult res;
    const int N = f_.size();
    const int m = f_.minimalSampleSize();
    const int min_size = std::max(p_.min_cluster_size, m);
    res.labels.assign(N, -1);
    res.n_hypotheses = p_.n_hypotheses;
    std::vector<int> all(N);
    std::iota(all.begin(), all.end(), 0);
    std::vector<ModelParams> models = fitModels(all, &res);
    // Outlier passes: the points no model explains are clustered again on their own
    // (a small structure can lose its cluster to a large one during linkage).
    for (int pass = 0; pass < p_.outlier_passes; ++pass) {
      std::vector<std::vector<int>> groups = assign(models, all);
      std::vector<char> used(N, 0);
      for (const auto& g : groups)
        for (int i : g) used[i] = 1;
      std::vector<int> rest;
      for (int i = 0; i < N; ++i)
        if (!used[i]) rest.push_back(i);
      if (static_cast<int>(rest.size()) < 2 * min_size) break;
      MultiModelResult tmp;
      std::vector<ModelParams> extra = fitModels(rest, &tmp);
      if (extra.empty()) break;
      models.insert(models.end(), extra.begin(), extra.end());
      groups = assign(models, all);
      pruneAndRefit(&models, &groups, all);
    }
    std::vector<std::vector<int>> groups = assign(models, all);
    std::vector<int> order(models.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return groups[a].size() > groups[b].size(); });
    for (int k : order) {
      if (static_cast<int>(groups[k].size()) < min_size) continue;
      const int label = static_cast<int>(res.models.size());
      for (int i : groups[k]) res.labels[i] = label;
      res.models.push_back(models[k]);
      res.members.push_back(groups[k]);
    }
    return res;
  }

  // Clustering + refinement on the data points `universe`; returns the refined models.
  std::vector<ModelParams> fitModels(const std::vector<int>& universe, MultiModelResult* res) {
    const int m = f_.minimalSampleSize();
    if (static_cast<int>(universe.size()) < std::max(m, 1)) return {};
    chooseSubset(universe);
    if (res->n_points_clustered == 0) res->n_points_clustered = static_cast<int>(sub_.size());
    buildNeighbours();

    // Initial hypotheses from the whole subset, then rounds of linkage + resampling.
    std::vector<ModelParams> hyps = sampleHypotheses({}, p_.n_hypotheses);
    std::vector<int> part(sub_.size(), -1), prev_part;
    std::vector<std::vector<int>> clusters;
    for (int round = 0; round < std::max(1, p_.rounds); ++round) {
      clusters = jLinkage(preferences(hyps));
      res->rounds_run = std::max(res->rounds_run, round + 1);
      for (std::size_t c = 0; c < clusters.size(); ++c)
        for (int i : clusters[c]) part[i] = static_cast<int>(c);
      if (round > 0 && part == prev_part) break;
      prev_part = part;
      if (round + 1 < p_.rounds) hyps = sampleHypotheses(clusters, p_.n_hypotheses);
    }

    // Refinement per cluster (local indices -> data points).
    std::vector<ModelParams> models;
    for (const auto& c : clusters) {
      if (static_cast<int>(c.size()) < std::max(p_.min_cluster_size, m)) continue;
      std::vector<int> pts;
      for (int i : c) pts.push_back(sub_[i]);
      ModelParams model;
      if (ransacRefine(pts, &model)) models.push_back(model);
    }
    std::vector<std::vector<int>> groups = assign(models, sub_);
    pruneAndRefit(&models, &groups, sub_);
    mergeClusters(&models, &groups);
    for (int it = 0; it < 2; ++it) {
      groups = assign(models, universe);
      pruneAndRefit(&models, &groups, universe);
    }
    return models;
  }

 private:
  void chooseSubset(const std::vector<int>& universe) {
    sub_ = universe;
    if (p_.max_points > 0 && static_cast<int>(sub_.size()) > p_.max_points) {
      std::shuffle(sub_.begin(), sub_.end(), rng_);
      sub_.resize(p_.max_points);
      std::sort(sub_.begin(), sub_.end());
    }
  }

  void buildNeighbours() {
    const int n = static_cast<int>(sub_.size());
    nbr_.assign(n, {});
    if (p_.locality_k <= 0) return;
    std::vector<Eigen::VectorXd> loc(n);
    for (int i = 0; i < n; ++i) loc[i] = f_.location(sub_[i]);
    if (n == 0 || loc[0].size() == 0) return;
    const int k = std::min(p_.locality_k, n - 1);
    std::vector<std::pair<double, int>> dist(n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) dist[j] = {j == i ? std::numeric_limits<double>::infinity() : (loc[i] - loc[j]).squaredNorm(), j};
      std::partial_sort(dist.begin(), dist.begin() + k, dist.end());
      nbr_[i].resize(k);
      for (int t = 0; t < k; ++t) nbr_[i][t] = dist[t].second;
    }
  }

  // One minimal sample (local indices) from `pool` (all subset points when empty);
  // locality: the seed's neighbours that lie in the pool.
  bool drawSample(const std::vector<int>& pool, const std::vector<int>* pool_mark, std::vector<int>* sample) {
    const int m = f_.minimalSampleSize();
    const int n = pool.empty() ? static_cast<int>(sub_.size()) : static_cast<int>(pool.size());
    if (n < m) return false;
    std::uniform_int_distribution<int> pick(0, n - 1);
    const int seed = pool.empty() ? pick(rng_) : pool[pick(rng_)];
    std::vector<int> cand;
    for (int j : nbr_[seed])
      if (!pool_mark || (*pool_mark)[j]) cand.push_back(j);
    sample->assign(1, seed);
    if (static_cast<int>(cand.size()) >= m - 1) {
      for (int t = 0; t < m - 1; ++t) {  // partial Fisher-Yates
        std::uniform_int_distribution<int> u(t, static_cast<int>(cand.size()) - 1);
        std::swap(cand[t], cand[u(rng_)]);
        sample->push_back(cand[t]);
      }
    } else {
      for (int guard = 0; static_cast<int>(sample->size()) < m && guard < 50 * m; ++guard) {
        const int j = pool.empty() ? pick(rng_) : pool[pick(rng_)];
        if (std::find(sample->begin(), sample->end(), j) == sample->end()) sample->push_back(j);
      }
      if (static_cast<int>(sample->size()) < m) return false;
    }
    return true;
  }

  bool hypothesis(const std::vector<int>& pool, const std::vector<int>* mark, ModelParams* model) {
    std::vector<int> s, pts;
    for (int attempt = 0; attempt < 20; ++attempt) {
      if (!drawSample(pool, mark, &s)) return false;
      pts.clear();
      for (int i : s) pts.push_back(sub_[i]);
      if (f_.isDegenerate(pts)) continue;
      if (f_.fit(pts, model)) return true;
    }
    return false;
  }

  std::vector<ModelParams> sampleHypotheses(const std::vector<std::vector<int>>& clusters, int M) {
    std::vector<ModelParams> hyps;
    hyps.reserve(M);
    const int m = f_.minimalSampleSize();
    int n_global = M;
    std::vector<const std::vector<int>*> usable;
    std::size_t total = 0;
    for (const auto& c : clusters)
      if (static_cast<int>(c.size()) >= std::max(m + 1, 3)) {
        usable.push_back(&c);
        total += c.size();
      }
    if (!usable.empty()) {
      n_global = static_cast<int>(std::lround(M * std::clamp(p_.global_sample_share, 0.0, 1.0)));
      const int n_local = M - n_global;
      std::vector<int> mark(sub_.size(), 0);
      for (const auto* c : usable) {
        const int share = static_cast<int>(std::ceil(static_cast<double>(n_local) * c->size() / total));
        for (int i : *c) mark[i] = 1;
        for (int t = 0; t < share && static_cast<int>(hyps.size()) < n_local; ++t) {
          ModelParams h;
          if (hypothesis(*c, &mark, &h)) hyps.push_back(h);
        }
        for (int i : *c) mark[i] = 0;
      }
    }
    for (int guard = 0; static_cast<int>(hyps.size()) < M && guard < 4 * M; ++guard) {
      ModelParams h;
      if (hypothesis({}, nullptr, &h)) hyps.push_back(h);
    }
    return hyps;
  }

  std::vector<PreferenceSet> preferences(const std::vector<ModelParams>& hyps) {
    const int n = static_cast<int>(sub_.size());
    const int M = static_cast<int>(hyps.size());
    std::vector<PreferenceSet> rows(n, PreferenceSet(M));
    std::vector<double> r(n);
    for (int j = 0; j < M; ++j) {
      f_.residuals(hyps[j], sub_, r.data());
      const std::vector<int> q = quantizeResiduals(r, p_.theta, p_.residual_cap);
      for (int i = 0; i < n; ++i)
        if (q[i] <= p_.lambda) rows[i].set(j);
    }
    return rows;
  }

  std::vector<int> inliersOf(const ModelParams& model, const std::vector<int>& pts) const {
    std::vector<double> r(pts.size());
    if (!pts.empty()) f_.residuals(model, pts, r.data());
    std::vector<int> in;
    for (std::size_t k = 0; k < pts.size(); ++k)
      if (r[k] <= p_.inlier_threshold) in.push_back(pts[k]);
    return in;
  }

  // RANSAC inside `pts` (data indices), then refits on the inliers.
  bool ransacRefine(const std::vector<int>& pts, ModelParams* model) {
    const int m = f_.minimalSampleSize();
    if (static_cast<int>(pts.size()) < m) return false;
    std::uniform_int_distribution<int> pick(0, static_cast<int>(pts.size()) - 1);
    std::vector<int> best_in;
    ModelParams h;
    std::vector<int> s;
    for (int it = 0; it < p_.ransac_iterations; ++it) {
      s.clear();
      for (int guard = 0; static_cast<int>(s.size()) < m && guard < 20 * m; ++guard) {
        const int j = pts[pick(rng_)];
        if (std::find(s.begin(), s.end(), j) == s.end()) s.push_back(j);
      }
      if (static_cast<int>(s.size()) < m || f_.isDegenerate(s) || !f_.fit(s, &h)) continue;
      std::vector<int> in = inliersOf(h, pts);
      if (in.size() > best_in.size()) {
        best_in = std::move(in);
        *model = h;
      }
      if (best_in.size() == pts.size()) break;
    }
    if (static_cast<int>(best_in.size()) < m) return false;
    for (int it = 0; it < 2; ++it) {
      if (!f_.fit(best_in, &h)) break;
      std::vector<int> in = inliersOf(h, pts);
      if (in.size() < best_in.size()) break;
      *model = h;
      best_in = std::move(in);
    }
    return true;
  }

  // Each point to the model of smallest residual within the threshold.
  std::vector<std::vector<int>> assign(const std::vector<ModelParams>& models, const std::vector<int>& pts) const {
    std::vector<std::vector<int>> groups(models.size());
    if (models.empty() || pts.empty()) return groups;
    std::vector<double> best(pts.size(), std::numeric_limits<double>::infinity());
    std::vector<int> arg(pts.size(), -1);
    std::vector<double> r(pts.size());
    for (std::size_t k = 0; k < models.size(); ++k) {
      f_.residuals(models[k], pts, r.data());
      for (std::size_t i = 0; i < pts.size(); ++i)
        if (r[i] <= p_.inlier_threshold && r[i] < best[i]) {
          best[i] = r[i];
          arg[i] = static_cast<int>(k);
        }
    }
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (arg[i] >= 0) groups[arg[i]].push_back(pts[i]);
    return groups;
  }

  // Drops clusters below the minimum size (their points are reassigned), refits the rest.
  void pruneAndRefit(std::vector<ModelParams>* models, std::vector<std::vector<int>>* groups, const std::vector<int>& pts) {
    const int min_size = std::max(p_.min_cluster_size, f_.minimalSampleSize());
    for (int pass = 0; pass < 3; ++pass) {
      std::vector<ModelParams> kept;
      bool dropped = false;
      for (std::size_t k = 0; k < models->size(); ++k) {
        if (static_cast<int>((*groups)[k].size()) < min_size) {
          dropped = true;
          continue;
        }
        ModelParams h;
        kept.push_back(f_.fit((*groups)[k], &h) ? h : (*models)[k]);
      }
      *models = std::move(kept);
      *groups = assign(*models, pts);
      if (!dropped) break;
    }
  }

  // Mean residual of the points under a model, residuals capped at the inlier threshold.
  double meanResidual(const ModelParams& model, const std::vector<int>& pts) const {
    if (pts.empty()) return 0;
    std::vector<double> r(pts.size());
    f_.residuals(model, pts, r.data());
    double s = 0;
    for (double v : r) s += std::min(v, p_.inlier_threshold);
    return s / pts.size();
  }
  double separateMean(const ModelParams& ma, const std::vector<int>& a, const ModelParams& mb, const std::vector<int>& b) const {
    const double n = static_cast<double>(a.size() + b.size());
    return n > 0 ? (meanResidual(ma, a) * a.size() + meanResidual(mb, b) * b.size()) / n : 0;
  }

  void mergeClusters(std::vector<ModelParams>* models, std::vector<std::vector<int>>* groups) {
    bool merged = true;
    while (merged && models->size() > 1) {
      merged = false;
      for (std::size_t a = 0; a < models->size() && !merged; ++a)
        for (std::size_t b = a + 1; b < models->size() && !merged; ++b) {
          std::vector<int> uni = (*groups)[a];
          uni.insert(uni.end(), (*groups)[b].begin(), (*groups)[b].end());
          ModelParams h;
          if (!f_.fit(uni, &h)) continue;
          // a few refits on the union's inliers
          std::vector<int> in = inliersOf(h, uni);
          for (int it = 0; it < 2 && static_cast<int>(in.size()) >= f_.minimalSampleSize(); ++it) {
            ModelParams h2;
            if (!f_.fit(in, &h2)) break;
            std::vector<int> in2 = inliersOf(h2, uni);
            if (in2.size() < in.size()) break;
            h = h2;
            in = std::move(in2);
          }
          if (in.size() >= p_.merge_inlier_ratio * uni.size() &&
              meanResidual(h, uni) <= p_.merge_residual_growth * separateMean((*models)[a], (*groups)[a], (*models)[b], (*groups)[b]) + 1e-12) {
            (*models)[a] = h;
            models->erase(models->begin() + b);
            *groups = assign(*models, sub_);
            merged = true;
          }
        }
    }
  }

  const ModelFamily& f_;
  MultiModelParams p_;
  std::mt19937 rng_;
  std::vector<int> sub_;                 // subset: data indices
  std::vector<std::vector<int>> nbr_;    // per subset point: neighbours (local indices)
};

}  // namespace

MultiModelResult fitMultipleModels(const ModelFamily& family, const MultiModelParams& params) {
  return Engine(family, params).run();
}

}  // namespace dymslam
