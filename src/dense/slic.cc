#include "dymslam/dense/slic.h"

#include <algorithm>
#include <cfloat>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace dymslam {

double Superpixels::distance(int i, int j) const {
  const Superpixel& p = sp[i];
  const Superpixel& q = sp[j];
  const double dL = p.L - q.L, da = p.a - q.a, db = p.b - q.b;
  const double dx = p.x - q.x, dy = p.y - q.y;
  double d = (dL * dL + da * da + db * db) * w_colour + (dx * dx + dy * dy) * w_space;
  if (p.inv_depth > 0 && q.inv_depth > 0) {
    const double di = p.inv_depth - q.inv_depth;
    d += di * di * w_depth;
  }
  return d;
}

namespace {

struct Centre {
  float L, a, b, x, y, inv;
};

struct Acc {
  double L = 0, a = 0, b = 0, x = 0, y = 0, inv = 0;
  int n = 0, nd = 0;
};

}  // namespace

Result<Superpixels> SlicDepth::compute(const cv::Mat& bgr, const cv::Mat& depth, bool use_depth) {
  if (bgr.empty()) return Error{"SLIC: empty image"};
  if (bgr.depth() != CV_8U || (bgr.channels() != 3 && bgr.channels() != 1))
    return Error{"SLIC: image must be 8-bit BGR or grey"};
  const bool have_depth = use_depth && !depth.empty();
  if (have_depth && (depth.size() != bgr.size() || depth.type() != CV_32F))
    return Error{"SLIC: depth must be CV_32F of the image's size"};
  const int W = bgr.cols, H = bgr.rows, N = W * H;

  // Lab planes and inverse depth.
  cv::Mat lab;
  if (bgr.channels() == 3) {
    cv::cvtColor(bgr, lab, cv::COLOR_BGR2Lab);
  } else {
    cv::Mat c3;
    cv::cvtColor(bgr, c3, cv::COLOR_GRAY2BGR);
    cv::cvtColor(c3, lab, cv::COLOR_BGR2Lab);
  }
  L_.resize(N);
  A_.resize(N);
  B_.resize(N);
  inv_.assign(N, 0.f);
  for (int y = 0; y < H; ++y) {
    const cv::Vec3b* p = lab.ptr<cv::Vec3b>(y);
    const float* z = have_depth ? depth.ptr<float>(y) : nullptr;
    for (int x = 0; x < W; ++x) {
      const int i = y * W + x;
      L_[i] = p[x][0];
      A_[i] = p[x][1];
      B_[i] = p[x][2];
      if (z && z[x] > 0) inv_[i] = 1.f / z[x];
    }
  }

  const double S = std::sqrt(double(N) / params_.slic_superpixels);
  const int nx = std::max(1, static_cast<int>(std::lround(W / S)));
  const int ny = std::max(1, static_cast<int>(std::lround(H / S)));
  const double sx = double(W) / nx, sy = double(H) / ny;
  const float wc = static_cast<float>(1.0 / (params_.slic_nu * params_.slic_nu));
  const float ws = static_cast<float>(1.0 / (S * S));
  const float wd = static_cast<float>(1.0 / (params_.slic_nd * params_.slic_nd));

  // Seeds on the grid, moved to the lowest colour gradient of their 3x3 neighbourhood.
  std::vector<Centre> C;
  C.reserve(nx * ny);
  auto grad = [&](int x, int y) {
    const int i = y * W + x;
    const float gx = L_[i + 1] - L_[i - 1], gy = L_[i + W] - L_[i - W];
    const float ax = A_[i + 1] - A_[i - 1], ay = A_[i + W] - A_[i - W];
    const float bx = B_[i + 1] - B_[i - 1], by = B_[i + W] - B_[i - W];
    return gx * gx + gy * gy + ax * ax + ay * ay + bx * bx + by * by;
  };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      int cx = std::min(W - 1, static_cast<int>((i + 0.5) * sx));
      int cy = std::min(H - 1, static_cast<int>((j + 0.5) * sy));
      if (cx >= 2 && cx < W - 2 && cy >= 2 && cy < H - 2) {
        float best = FLT_MAX;
        int bx = cx, by = cy;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const float g = grad(cx + dx, cy + dy);
            if (g < best) best = g, bx = cx + dx, by = cy + dy;
          }
        cx = bx;
        cy = by;
      }
      const int k = cy * W + cx;
      C.push_back({L_[k], A_[k], B_[k], float(cx), float(cy), inv_[k]});
    }
  const int K = static_cast<int>(C.size());

  label_.assign(N, -1);
  dist_.assign(N, FLT_MAX);
  std::vector<Acc> acc(K);
  const int R = static_cast<int>(std::ceil(S));
  const int iters = params_.slic_iterations;
  // Local restrict pointers: the compiler keeps them in registers (no reload of the members).
  const float* __restrict Lp = L_.data();
  const float* __restrict Ap = A_.data();
  const float* __restrict Bp = B_.data();
  const float* __restrict Ip = inv_.data();
  float* __restrict Dp = dist_.data();
  int* __restrict Kp = label_.data();
  for (int it = 0; it <= iters; ++it) {
    const bool final_pass = it == iters;
    const int st = final_pass ? 1 : params_.slic_subsample;
    std::fill(dist_.begin(), dist_.end(), FLT_MAX);
    for (int k = 0; k < K; ++k) {
      const Centre& c = C[k];
      const int icx = static_cast<int>(c.x), icy = static_cast<int>(c.y);
      int x0 = std::max(0, icx - R), x1 = std::min(W - 1, icx + R);
      int y0 = std::max(0, icy - R), y1 = std::min(H - 1, icy + R);
      x0 = (x0 + st - 1) / st * st;
      y0 = (y0 + st - 1) / st * st;
      const bool cd = c.inv > 0;
      for (int y = y0; y <= y1; y += st) {
        const float dy = y - c.y;
        const float dyy = dy * dy * ws;
        const int row = y * W;
        if (st == 1) {
          for (int x = x0; x <= x1; ++x) {
            const int i = row + x;
            const float dL = Lp[i] - c.L, da = Ap[i] - c.a, db = Bp[i] - c.b;
            const float dx = x - c.x;
            const float di = (cd && Ip[i] > 0) ? Ip[i] - c.inv : 0.f;
            const float d = (dL * dL + da * da + db * db) * wc + dx * dx * ws + dyy + di * di * wd;
            const bool better = d < Dp[i];
            Dp[i] = better ? d : Dp[i];
            Kp[i] = better ? k : Kp[i];
          }
          continue;
        }
        for (int x = x0; x <= x1; x += st) {
          const int i = row + x;
          const float dL = Lp[i] - c.L, da = Ap[i] - c.a, db = Bp[i] - c.b;
          const float dx = x - c.x;
          const float di = (cd && Ip[i] > 0) ? Ip[i] - c.inv : 0.f;
          const float d = (dL * dL + da * da + db * db) * wc + dx * dx * ws + dyy + di * di * wd;
          if (d < Dp[i]) {
            Dp[i] = d;
            Kp[i] = k;
          }
        }
      }
    }
    if (final_pass) break;
    for (Acc& a : acc) a = Acc();
    for (int y = 0; y < H; y += st)
      for (int x = 0; x < W; x += st) {
        const int i = y * W + x;
        const int k = label_[i];
        if (k < 0) continue;
        Acc& a = acc[k];
        a.L += L_[i];
        a.a += A_[i];
        a.b += B_[i];
        a.x += x;
        a.y += y;
        ++a.n;
        if (inv_[i] > 0) {
          a.inv += inv_[i];
          ++a.nd;
        }
      }
    for (int k = 0; k < K; ++k) {
      const Acc& a = acc[k];
      if (a.n == 0) continue;
      C[k] = {float(a.L / a.n), float(a.a / a.n), float(a.b / a.n), float(a.x / a.n), float(a.y / a.n),
              a.nd ? float(a.inv / a.nd) : 0.f};
    }
  }

  // Connectivity: 4-connected components; those smaller than S^2/4 join the adjacent
  // component most similar in colour and inverse depth.
  relabel_.assign(N, -1);
  const int min_size = std::max(1, static_cast<int>(S * S / 4));
  int next = 0;
  std::vector<int> comp, cand;
  std::vector<Acc> fin;
  fin.reserve(K + 16);
  const int nbx[4] = {-1, 1, 0, 0}, nby[4] = {0, 0, -1, 1};
  auto add = [&](Acc& a, int i) {
    a.L += L_[i];
    a.a += A_[i];
    a.b += B_[i];
    a.x += i % W;
    a.y += i / W;
    ++a.n;
    if (inv_[i] > 0) {
      a.inv += inv_[i];
      ++a.nd;
    }
  };
  for (int start = 0; start < N; ++start) {
    if (relabel_[start] >= 0) continue;
    const int old = label_[start];
    comp.clear();
    cand.clear();
    comp.push_back(start);
    relabel_[start] = next;
    for (std::size_t h = 0; h < comp.size(); ++h) {
      const int i = comp[h];
      const int x = i % W, y = i / W;
      for (int n = 0; n < 4; ++n) {
        const int xx = x + nbx[n], yy = y + nby[n];
        if (xx < 0 || xx >= W || yy < 0 || yy >= H) continue;
        const int j = yy * W + xx;
        if (relabel_[j] >= 0) {
          if (relabel_[j] != next && std::find(cand.begin(), cand.end(), relabel_[j]) == cand.end())
            cand.push_back(relabel_[j]);
          continue;
        }
        if (label_[j] != old) continue;
        relabel_[j] = next;
        comp.push_back(j);
      }
    }
    Acc a;
    for (int i : comp) add(a, i);
    if (static_cast<int>(comp.size()) < min_size && !cand.empty()) {
      int best = cand[0];
      double best_d = DBL_MAX;
      for (int c : cand) {
        const Acc& b = fin[c];
        const double dL = a.L / a.n - b.L / b.n, da = a.a / a.n - b.a / b.n, db = a.b / a.n - b.b / b.n;
        double d = (dL * dL + da * da + db * db) * wc;
        if (a.nd && b.nd) {
          const double di = a.inv / a.nd - b.inv / b.nd;
          d += di * di * wd;
        }
        if (d < best_d) best_d = d, best = c;
      }
      for (int i : comp) relabel_[i] = best;
      Acc& b = fin[best];
      b.L += a.L, b.a += a.a, b.b += a.b, b.x += a.x, b.y += a.y, b.inv += a.inv;
      b.n += a.n, b.nd += a.nd;
    } else {
      fin.push_back(a);
      ++next;
    }
  }

  Superpixels out;
  out.step = S;
  out.w_colour = wc;
  out.w_space = ws;
  out.w_depth = wd;
  out.labels.create(H, W, CV_32S);
  for (int y = 0; y < H; ++y) {
    int* lp = out.labels.ptr<int>(y);
    for (int x = 0; x < W; ++x) lp[x] = relabel_[y * W + x];
  }
  out.sp.resize(next);
  for (int k = 0; k < next; ++k) {
    const Acc& a = fin[k];
    Superpixel& s = out.sp[k];
    s.count = a.n;
    s.depth_count = a.nd;
    if (a.n) {
      s.L = float(a.L / a.n);
      s.a = float(a.a / a.n);
      s.b = float(a.b / a.n);
      s.x = float(a.x / a.n);
      s.y = float(a.y / a.n);
    }
    s.inv_depth = a.nd ? float(a.inv / a.nd) : 0.f;
  }
  return out;
}

}  // namespace dymslam
