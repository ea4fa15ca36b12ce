#include "cdf_mppi/cdf/GridCdf.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

namespace {

constexpr double kFar = 1e30;  // stands for "no site" in the distance transform

/// One pass of the Felzenszwalb-Huttenlocher squared distance transform along
/// a line of `f.size()` samples `spacing` apart: out[q] = min_p spacing^2 (q -
/// p)^2 + f[p], arg[q] = that p.
void distanceTransform1d(const std::vector<double>& f, double spacing, std::vector<double>& out,
                         std::vector<int>& arg, std::vector<int>& v, std::vector<double>& z) {
  const int n = static_cast<int>(f.size());
  const double h2 = spacing * spacing;
  const auto intersect = [&](int q, int p) {
    return ((f[q] + h2 * q * q) - (f[p] + h2 * p * p)) / (2.0 * h2 * (q - p));
  };
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  for (int q = 1; q < n; ++q) {
    double s = intersect(q, v[k]);
    while (s <= z[k])
      s = intersect(q, v[--k]);
    v[++k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q)
      ++k;
    out[q] = h2 * (q - v[k]) * (q - v[k]) + f[v[k]];
    arg[q] = v[k];
  }
}

}  // namespace

GridCdf::GridCdf(std::shared_ptr<const RobotModel> robot, std::vector<Sphere> obstacles,
                 int resolution)
    : DistanceField(std::move(obstacles)),
      robot_(std::move(robot)),
      contacts_(*robot_),
      n_(resolution) {
  if (robot_->dof() != 2)
    throw Error("GridCdf: robot '" + robot_->name() + "' has " + std::to_string(robot_->dof()) +
                " joints; the grid field is for 2-DoF robots");
  if (n_ < 16) throw Error("GridCdf: resolution " + std::to_string(n_) + " is below 16 nodes");
  lower_ = robot_->lowerLimits();
  spacing_ = (robot_->upperLimits() - robot_->lowerLimits()) / (n_ - 1);
  for (const Sphere& ball : this->obstacles())
    layers_.push_back(buildLayer(ball));
}

Eigen::Vector2d GridCdf::nodePosition(int i, int j) const {
  return lower_ + Eigen::Vector2d(i * spacing_[0], j * spacing_[1]);
}

double GridCdf::clearance(const Eigen::VectorXd& q, const Sphere& ball, ContactSet::Workspace& ws,
                          int* body) const {
  return contacts_.clearance(q.data(), ball, ws, body);
}

double GridCdf::clearance(const Eigen::VectorXd& q, const Sphere& ball, int* body) const {
  ContactSet::Workspace ws;
  return clearance(q, ball, ws, body);
}

GridCdf::Layer GridCdf::buildLayer(const Sphere& ball) const {
  const int n = n_;
  ContactSet::Workspace ws;
  std::vector<double> g(static_cast<std::size_t>(n) * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      g[i * n + j] = clearance(nodePosition(i, j), ball, ws);

  Layer layer;
  const auto addCrossing = [&](int a, int b, const Eigen::VectorXd& qa, const Eigen::VectorXd& qb) {
    // Regula falsi (Illinois) on the exact clearance along the edge.
    double ta = 0.0, tb = 1.0, ga = g[a], gb = g[b];
    int side = 0;
    double t = 0.5;
    for (int iter = 0; iter < 40 && tb - ta > 1e-12; ++iter) {
      t = (ta * gb - tb * ga) / (gb - ga);
      const double gt = clearance(qa + t * (qb - qa), ball, ws);
      if (std::abs(gt) < 1e-13) break;
      if ((gt > 0) == (ga > 0)) {
        ta = t, ga = gt;
        if (side == -1) gb /= 2;
        side = -1;
      } else {
        tb = t, gb = gt;
        if (side == 1) ga /= 2;
        side = 1;
      }
    }
    const Eigen::Vector2d q = qa + t * (qb - qa);
    int body = 0, link = -1;
    clearance(q, ball, ws, &body);
    contacts_.clearance(q.data(), ball, body, ws, nullptr, &link);
    layer.crossings.push_back({q, t < 0.5 ? a : b, body, link});
  };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const int a = i * n + j;
      if (i + 1 < n && (g[a] > 0) != (g[a + n] > 0))
        addCrossing(a, a + n, nodePosition(i, j), nodePosition(i + 1, j));
      if (j + 1 < n && (g[a] > 0) != (g[a + 1] > 0))
        addCrossing(a, a + 1, nodePosition(i, j), nodePosition(i, j + 1));
    }
  }
  std::stable_sort(layer.crossings.begin(), layer.crossings.end(),
                   [](const Crossing& x, const Crossing& y) { return x.node < y.node; });
  layer.firstCrossing.assign(g.size(), -1);
  for (int k = static_cast<int>(layer.crossings.size()) - 1; k >= 0; --k)
    layer.firstCrossing[layer.crossings[k].node] = k;
  if (layer.crossings.empty()) return layer;

  // Two separable passes: along q2 within each q1 column, then along q1.
  std::vector<double> f(n), d(n);
  std::vector<int> arg(n), v(n), columnArg(g.size());
  std::vector<double> z(n + 1), columnDist(g.size());
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j)
      f[j] = layer.firstCrossing[i * n + j] >= 0 ? 0.0 : kFar;
    distanceTransform1d(f, spacing_[1], d, arg, v, z);
    for (int j = 0; j < n; ++j)
      columnDist[i * n + j] = d[j], columnArg[i * n + j] = arg[j];
  }
  layer.nearestNode.resize(g.size());
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i)
      f[i] = columnDist[i * n + j];
    distanceTransform1d(f, spacing_[0], d, arg, v, z);
    for (int i = 0; i < n; ++i)
      layer.nearestNode[i * n + j] = arg[i] * n + columnArg[arg[i] * n + j];
  }
  layer.nodeDistance.resize(g.size());
  for (int node = 0; node < n * n; ++node) {
    const Eigen::Vector2d at = nodePosition(node / n, node % n);
    double best = std::numeric_limits<double>::infinity();
    const int site = layer.nearestNode[node];
    for (int k = layer.firstCrossing[site];
         k < static_cast<int>(layer.crossings.size()) && layer.crossings[k].node == site; ++k)
      best = std::min(best, (at - layer.crossings[k].q).norm());
    layer.nodeDistance[node] = static_cast<float>(g[node] > 0 ? best : -best);
  }
  return layer;
}

void GridCdf::prepare(FieldWorkspace& ws) const {
  ws.order.reserve(obstacles().size());
}

void GridCdf::nearest(const Eigen::VectorXd& q, FieldWorkspace& ws, FieldValue& out) const {
  trackBelow(q, std::numeric_limits<double>::infinity(), ws, out);
}

void GridCdf::trackBelow(const Eigen::VectorXd& q, double cap, FieldWorkspace& ws,
                         FieldValue& out) const {
  checkWorkspace(ws);
  out.distance = std::numeric_limits<double>::infinity();
  out.obstacle = out.selfPair = out.link = -1;
  // Every ball's lower bound, from its value at the node nearest q.
  const int node = nearestNodeIndex(q);
  const double slack = boundSlack(q, node);
  ws.order.clear();
  for (std::size_t i = 0; i < obstacles().size(); ++i) {
    const Layer& layer = layers_[i];
    const double bound = layer.crossings.empty() ? -std::numeric_limits<double>::infinity()
                                                 : layer.nodeDistance[node] - slack;
    ws.order.emplace_back(bound, static_cast<int>(i));
  }
  std::sort(ws.order.begin(), ws.order.end());
  FieldValue& candidate = ws.candidate;
  for (const auto& [bound, i] : ws.order) {
    if (bound > out.distance) break;
    if (bound >= cap) {  // nothing below the cap: the bound answers
      out.distance = bound;
      out.obstacle = out.link = -1;
      break;
    }
    evaluate(q, static_cast<std::size_t>(i), ws, candidate);
    // Ties go to the first ball, as in DistanceField::nearest().
    if (candidate.distance < out.distance ||
        (candidate.distance == out.distance && candidate.obstacle < out.obstacle))
      std::swap(out, candidate);
  }
  if (out.obstacle < 0) out.gradient.setZero(q.size());
}

double GridCdf::boundSlack(const Eigen::VectorXd& q, int node) const {
  // The field is 1-Lipschitz, so it moves by at most |q - node| from the
  // node. A node's value is the distance to one crossing of the node the
  // distance transform found nearest: at most half an edge from that node,
  // as the nearest crossing is from its own, and every point of the curve
  // within a cell's diagonal of a crossing. Three diagonals bound those
  // errors.
  return (q.head<2>() - nodePosition(node / n_, node % n_)).norm() + 3.0 * spacing_.norm();
}

int GridCdf::nearestNodeIndex(const Eigen::VectorXd& q) const {
  const auto index = [&](int k) {
    const double u = (q[k] - lower_[k]) / spacing_[k] + 0.5;
    return u <= 0.0 ? 0 : std::min(static_cast<int>(u), n_ - 1);
  };
  return index(0) * n_ + index(1);
}

double GridCdf::certifiedDistance(const Eigen::VectorXd& q, FieldWorkspace& ws) const {
  nearest(q, ws, ws.value);
  return ws.value.distance - spacing_.norm();
}

double GridCdf::collisionDepth(const Eigen::VectorXd& q, FieldWorkspace& ws,
                               double* certified) const {
  checkWorkspace(ws);
  // A node value above nearest()'s slack proves q free without a query, and
  // the excess is a certified radius.
  const int node = nearestNodeIndex(q);
  const double margin = boundSlack(q, node);
  double depth = 0.0, radius = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < obstacles().size(); ++i) {
    const Layer& layer = layers_[i];
    if (!layer.crossings.empty() && layer.nodeDistance[node] > margin) {
      radius = std::min(radius, layer.nodeDistance[node] - margin);
      continue;
    }
    evaluate(q, i, ws, ws.value);
    depth = std::min(depth, ws.value.distance);
    radius = std::min(radius, ws.value.distance - spacing_.norm());  // as certifiedDistance
  }
  if (certified) *certified = depth < 0 ? 0.0 : std::max(0.0, radius);
  return depth;
}

void GridCdf::evaluate(const Eigen::VectorXd& q, std::size_t obstacle, FieldWorkspace& ws,
                       FieldValue& out) const {
  checkWorkspace(ws);
  const Layer& layer = layers_[obstacle];
  const Sphere& ball = obstacles()[obstacle];
  int insideBody = 0;
  const double g = clearance(q, ball, ws.robot, &insideBody);
  const double sign = g > 0 ? 1.0 : -1.0;
  out.obstacle = static_cast<int>(obstacle);
  out.gradient.setZero(2);
  if (layer.crossings.empty()) {  // never in contact, or always
    out.distance = sign * std::numeric_limits<double>::infinity();
    out.link = contacts_.body(insideBody).capsules.front().link;
    return;
  }
  const Eigen::Array2d u = ((q.head<2>() - lower_).array() / spacing_.array()).floor();
  const int i0 = std::clamp(static_cast<int>(u[0]), 0, n_ - 2);
  const int j0 = std::clamp(static_cast<int>(u[1]), 0, n_ - 2);
  double best = std::numeric_limits<double>::infinity();
  const Crossing* nearest = nullptr;
  for (int corner = 0; corner < 4; ++corner) {
    const int site = layer.nearestNode[(i0 + corner / 2) * n_ + j0 + corner % 2];
    const int si = site / n_, sj = site % n_;
    for (int a = std::max(0, si - 1); a <= std::min(n_ - 1, si + 1); ++a) {
      for (int b = std::max(0, sj - 1); b <= std::min(n_ - 1, sj + 1); ++b) {
        const int node = a * n_ + b;
        for (int k = layer.firstCrossing[node];
             k >= 0 && k < static_cast<int>(layer.crossings.size()) &&
             layer.crossings[k].node == node;
             ++k) {
          const double dist = (q.head<2>() - layer.crossings[k].q).norm();
          if (dist < best) best = dist, nearest = &layer.crossings[k];
        }
      }
    }
  }
  // Polish: project q onto the curve from the nearest grid crossing, in the
  // coordinates that move the body in contact. The point reached must lie on
  // the boundary of the whole collision region.
  const int dims = contacts_.dimension(nearest->body);
  Eigen::Vector2d contact = nearest->q;
  const ContactSet::Projection polished =
      contacts_.project(q.head(dims), nearest->q.head(dims), ball, nearest->body, ws.robot, 12,
                        1e-7, 2 * spacing_.maxCoeff());
  if (polished.converged && polished.distance < best) {
    contact.head(dims) = polished.q;
    contact.tail(2 - dims) = q.tail(2 - dims);
    if (contacts_.clearance(contact.data(), ball, ws.robot) > -1e-7)
      best = polished.distance;
    else
      contact = nearest->q;
  }
  out.distance = sign * best;
  out.link = nearest->link;
  if (best > 1e-12) {
    out.gradient = sign * (q - contact) / best;
  } else {
    // On the curve itself: the clearance's own gradient is the curve normal.
    contacts_.clearance(q.data(), ball, nearest->body, ws.robot, out.gradient.data());
    if (out.gradient.norm() > 0) out.gradient.normalize();
  }
}

}  // namespace cdf_mppi
