// Per-label volume correction of the fairing (internal.h, docs/fairing.md "Volume"):
// Laplacian/Taubin steps shrink convex and thin parts (mean-curvature flow), a bias that owes
// nothing to the data; this adds to every step the smallest displacement that gives each
// label back its exact-partition volume. Doubles only (a step length, not a decision:
// validity stays the exact guard's).
#include <Eigen/Dense>

#include <algorithm>

#include "internal.h"

namespace xsect::fairing::detail {

VolumeKeeper::VolumeKeeper(const meshing::InterfaceMesh& m, const Point3& centre) : centre_(centre) {
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (const meshing::Label l : {m.label_front[t], m.label_back[t]})
      if (l != 0) labels_.push_back(l);
  std::sort(labels_.begin(), labels_.end());
  labels_.erase(std::unique(labels_.begin(), labels_.end()), labels_.end());
  target_ = volumes(m.vertices, m);
}

int VolumeKeeper::index(meshing::Label l) const {
  if (l == 0) return -1;
  const auto it = std::lower_bound(labels_.begin(), labels_.end(), l);
  return it != labels_.end() && *it == l ? static_cast<int>(it - labels_.begin()) : -1;
}

std::vector<double> VolumeKeeper::volumes(const std::vector<Point3>& p, const meshing::InterfaceMesh& m) const {
  std::vector<double> v(labels_.size(), 0.0);
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& q = m.triangles[t];
    // Signed volume of the tetrahedron (centre, q0, q1, q2): the triangle's normal points
    // out of label_back, so it adds to the back label and subtracts from the front one.
    const double d = dot(p[q[0]] - centre_, cross(p[q[1]] - centre_, p[q[2]] - centre_)) / 6.0;
    if (const int b = index(m.label_back[t]); b >= 0) v[b] += d;
    if (const int f = index(m.label_front[t]); f >= 0) v[f] -= d;
  }
  return v;
}

std::vector<Point3> VolumeKeeper::correction(const std::vector<Point3>& p, const meshing::InterfaceMesh& m,
                                             const std::vector<Point3>& step,
                                             const std::vector<std::array<double, 3>>& allowed) const {
  const std::size_t V = p.size(), L = labels_.size();
  std::vector<Point3> c(V, Point3{0, 0, 0});
  if (L == 0) return c;
  // Gradient of every label's volume with respect to every vertex: per triangle (i, j, k),
  // d/dp_i of det(p_i, p_j, p_k)/6 = (p_j - p_i) x (p_k - p_i)/6 summed over the closed fan
  // of i in that label's surface (the translation-invariant form).
  std::vector<std::vector<std::pair<int, Point3>>> grad(V);
  auto add = [&](std::int32_t i, int l, const Point3& g) {
    if (l < 0) return;
    for (auto& [k, v] : grad[i])
      if (k == l) { v = v + g; return; }
    grad[i].emplace_back(l, g);
  };
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& q = m.triangles[t];
    const int b = index(m.label_back[t]), f = index(m.label_front[t]);
    for (int r = 0; r < 3; ++r) {
      const std::int32_t i = q[r], j = q[(r + 1) % 3], k = q[(r + 2) % 3];
      if (allowed[i][0] == 0 && allowed[i][1] == 0 && allowed[i][2] == 0 && step[i] == Point3{0, 0, 0}) continue;
      const Point3 g = (1.0 / 6.0) * cross(p[j] - p[i], p[k] - p[i]);
      add(i, b, g);
      add(i, f, -1.0 * g);
    }
  }
  // Volume each label still needs after `step` (linearised), and the Gram matrix of the
  // allowed gradients: the least-squares displacement c_i = P_i sum_l phi_l grad_il with
  // sum_i grad_il . c_i = need_l solves M phi = need, M_lk = sum_i grad_il . P_i grad_ik.
  // (Tried: weights 1/|grad_i|, a uniform normal offset: rougher still and less accurate on
  // the oblique one-sphere stack, roughness 1.09 vs 0.86 rad², Dice 0.934 vs 0.938.)
  const std::vector<double> now = volumes(p, m);
  Eigen::VectorXd need(static_cast<Eigen::Index>(L));
  for (std::size_t l = 0; l < L; ++l) need[static_cast<Eigen::Index>(l)] = target_[l] - now[l];
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(L), static_cast<Eigen::Index>(L));
  auto proj = [&](std::size_t i, const Point3& g) {
    return Point3{allowed[i][0] * g.x, allowed[i][1] * g.y, allowed[i][2] * g.z};
  };
  for (std::size_t i = 0; i < V; ++i)
    for (const auto& [l, g] : grad[i]) {
      need[l] -= dot(g, step[i]);
      const Point3 pg = proj(i, g);
      for (const auto& [k, h] : grad[i]) M(l, k) += dot(pg, h);
    }
  // Minimum-norm least-squares solution (M is singular when a label has no movable vertex or
  // the labels of a component only trade volume among themselves).
  const Eigen::VectorXd phi = M.completeOrthogonalDecomposition().solve(need);
  for (std::size_t i = 0; i < V; ++i) {
    Point3 s{0, 0, 0};
    for (const auto& [l, g] : grad[i]) s = s + phi[l] * g;
    c[i] = proj(i, s);
  }
  return c;
}

}  // namespace xsect::fairing::detail
