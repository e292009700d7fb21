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
  cv::Mat& lab = lab_;  // reused: fresh buffers cost page faults every frame
  if (bgr.channels() == 3) {
    cv::cvtColor(bgr, lab, cv::COLOR_BGR2Lab);
  } else {
    cv::cvtColor(bgr, grey3_, cv::COLOR_GRAY2BGR);
    cv::cvtColor(grey3_, lab, cv::COLOR_BGR2Lab);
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

  const int R = static_cast<int>(std::ceil(S));
  const int iters = params_.slic_iterations;
  const int st = std::max(1, params_.slic_subsample);

  // The iterations run on the subsampled grid (every st-th pixel in x and y), stored densely
  // so that the inner loops vectorise; coordinates stay in full-resolution pixels.
  const int Ws = (W + st - 1) / st, Hs = (H + st - 1) / st, Ns = Ws * Hs;
  Ls_.resize(Ns);
  As_.resize(Ns);
  Bs_.resize(Ns);
  Is_.resize(Ns);
  Ms_.resize(Ns);
  M_.resize(N);
  for (int i = 0; i < N; ++i) M_[i] = inv_[i] > 0 ? 1.f : 0.f;
  for (int ys = 0; ys < Hs; ++ys)
    for (int xs = 0; xs < Ws; ++xs) {
      const int i = ys * st * W + xs * st, j = ys * Ws + xs;
      Ls_[j] = L_[i];
      As_[j] = A_[i];
      Bs_[j] = B_[i];
      Is_[j] = inv_[i];
      Ms_[j] = M_[i];
    }
  xcoord_.resize(std::max(W, Ws));
  std::vector<Acc> acc(K);
  // One assignment pass over a (w x h) plane whose pixel (xg, yg) lies at (xg*step, yg*step).
  auto assign = [&](const float* __restrict Lp, const float* __restrict Ap, const float* __restrict Bp,
                    const float* __restrict Ip, const float* __restrict Mp, int w, int h, int step, float* __restrict Dp, int* __restrict Kp) {
    std::fill(Dp, Dp + w * h, FLT_MAX);
    std::fill(Kp, Kp + w * h, -1);
    float* __restrict X = xcoord_.data();
    for (int x = 0; x < w; ++x) X[x] = static_cast<float>(x * step);
    for (int k = 0; k < K; ++k) {
      const Centre c = C[k];
      const int icx = static_cast<int>(c.x), icy = static_cast<int>(c.y);
      const int x0 = (std::max(0, icx - R) + step - 1) / step, x1 = std::min(W - 1, icx + R) / step;
      const int y0 = (std::max(0, icy - R) + step - 1) / step, y1 = std::min(H - 1, icy + R) / step;
      const float cinv = c.inv > 0 ? c.inv : 0.f;
      const float wdk = c.inv > 0 ? wd : 0.f;  // no depth at the centre: no depth term
      const int xe = std::min(x1, w - 1), ye = std::min(y1, h - 1);
      for (int yg = y0; yg <= ye; ++yg) {
        const float dy = yg * step - c.y;
        const float dyy = dy * dy * ws;
        const int row = yg * w;
        for (int xg = x0; xg <= xe; ++xg) {
          const int i = row + xg;
          const float dL = Lp[i] - c.L, da = Ap[i] - c.a, db = Bp[i] - c.b;
          const float dx = X[xg] - c.x;
          const float di = (Ip[i] - cinv) * Mp[i];  // Mp: 1 where the pixel has depth, else 0
          const float d = (dL * dL + da * da + db * db) * wc + dx * dx * ws + dyy + di * di * wdk;
          const float old = Dp[i];
          Kp[i] = d < old ? k : Kp[i];
          Dp[i] = std::min(d, old);
        }
      }
    }
  };
  dist_.resize(std::max(N, Ns));
  labels_s_.resize(Ns);
  for (int it = 0; it < iters; ++it) {
    assign(Ls_.data(), As_.data(), Bs_.data(), Is_.data(), Ms_.data(), Ws, Hs, st, dist_.data(), labels_s_.data());
    for (Acc& a : acc) a = Acc();
    for (int ys = 0; ys < Hs; ++ys)
      for (int xs = 0; xs < Ws; ++xs) {
        const int j = ys * Ws + xs;
        const int k = labels_s_[j];
        if (k < 0) continue;
        Acc& a = acc[k];
        a.L += Ls_[j];
        a.a += As_[j];
        a.b += Bs_[j];
        a.x += xs * st;
        a.y += ys * st;
        ++a.n;
        if (Is_[j] > 0) {
          a.inv += Is_[j];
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
  // Final assignment at full resolution.
  label_.resize(N);
  assign(L_.data(), A_.data(), B_.data(), inv_.data(), M_.data(), W, H, 1, dist_.data(), label_.data());

  // Connectivity: 4-connected components; those smaller than S^2/4 join the adjacent
  // component most similar in colour and inverse depth.
  // The component ids are written straight into the output label image; its buffer is reused
  // when no caller still holds the previous one.
  if (labels_buf_.rows != H || labels_buf_.cols != W || labels_buf_.type() != CV_32S || !labels_buf_.isContinuous() ||
      labels_buf_.u == nullptr || labels_buf_.u->refcount > 1)
    labels_buf_ = cv::Mat(H, W, CV_32S);  // (create() would reuse the shared buffer)
  int* __restrict rl = labels_buf_.ptr<int>();
  std::fill(rl, rl + N, -1);
  const int min_size = std::max(1, static_cast<int>(S * S / 4));
  int next = 0;
  std::vector<int> comp, cand;
  std::vector<Acc> fin;
  fin.reserve(K + 16);
  const int* __restrict ol = label_.data();
  for (int start = 0; start < N; ++start) {
    if (rl[start] >= 0) continue;
    const int old = ol[start];
    comp.clear();
    cand.clear();
    comp.push_back(start);
    rl[start] = next;
    Acc a;
    // A neighbour j of the component: joined when unvisited with the same label, else a
    // candidate for the merge when it belongs to an earlier component.
    auto visit = [&](int j) {
      const int r = rl[j];
      if (r >= 0) {
        if (r != next && (cand.empty() || cand.back() != r) && std::find(cand.begin(), cand.end(), r) == cand.end())
          cand.push_back(r);
        return;
      }
      if (ol[j] != old) return;
      rl[j] = next;
      comp.push_back(j);
    };
    for (std::size_t h = 0; h < comp.size(); ++h) {
      const int i = comp[h];
      const int y = i / W, x = i - y * W;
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
      if (x > 0) visit(i - 1);
      if (x + 1 < W) visit(i + 1);
      if (y > 0) visit(i - W);
      if (y + 1 < H) visit(i + W);
    }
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
      for (int i : comp) rl[i] = best;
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
  out.labels = labels_buf_;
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
