#include "prism_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mpcde::sim {
namespace {

constexpr double kMinEdge = 0.01;  // m; Box2D welds vertices closer than a few mm

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

void check_height(double z_min, double z_max) {
  if (!std::isfinite(z_min) || !std::isfinite(z_max) || !(z_max > z_min)) {
    throw std::invalid_argument("prism: need finite z_min < z_max, got [" + std::to_string(z_min) +
                                ", " + std::to_string(z_max) + "]");
  }
}

// Strictly convex and counter-clockwise, turning exactly once (rejects self-intersecting stars).
void check_ccw_convex(const std::vector<Eigen::Vector2d>& v) {
  const int n = int(v.size());
  if (n < 3 || n > kMaxPolygonVertices) {
    throw std::invalid_argument("polygon: need 3 to " + std::to_string(kMaxPolygonVertices) +
                                " vertices, got " + std::to_string(n));
  }
  double turning = 0;
  for (int i = 0; i < n; ++i) {
    if (!v[i].allFinite()) throw std::invalid_argument("polygon: non-finite vertex");
    const Eigen::Vector2d e1 = v[(i + 1) % n] - v[i];
    const Eigen::Vector2d e2 = v[(i + 2) % n] - v[(i + 1) % n];
    if (e1.norm() < kMinEdge) throw std::invalid_argument("polygon: an edge is shorter than 1 cm");
    if (!(cross(e1, e2) > 1e-9 * e1.norm() * e2.norm())) {
      throw std::invalid_argument("polygon: vertices are not strictly convex");
    }
    turning += std::atan2(cross(e1, e2), e1.dot(e2));
  }
  if (std::abs(turning - 2 * M_PI) > 1e-6) throw std::invalid_argument("polygon: self-intersecting");
}

}  // namespace

Prism make_cylinder(Eigen::Vector2d center, double radius, double z_min, double z_max) {
  if (!center.allFinite() || !std::isfinite(radius) || !(radius > 0)) {
    throw std::invalid_argument("cylinder: need a finite center and radius > 0");
  }
  check_height(z_min, z_max);
  Prism p;
  p.shape = Prism::Shape::kCylinder;
  p.center = center;
  p.radius = radius;
  p.z_min = z_min;
  p.z_max = z_max;
  return p;
}

Prism make_box(Eigen::Vector2d center, Eigen::Vector2d size, double yaw, double z_min, double z_max) {
  if (!center.allFinite() || !size.allFinite() || !std::isfinite(yaw) || !(size.minCoeff() > 0)) {
    throw std::invalid_argument("box: need a finite center, yaw and positive size");
  }
  const Eigen::Vector2d ax = 0.5 * size.x() * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
  const Eigen::Vector2d ay = 0.5 * size.y() * Eigen::Vector2d(-std::sin(yaw), std::cos(yaw));
  return make_polygon({center - ax - ay, center + ax - ay, center + ax + ay, center - ax + ay}, z_min, z_max);
}

Prism make_polygon(std::vector<Eigen::Vector2d> vertices, double z_min, double z_max) {
  double twice_area = 0;
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    twice_area += cross(vertices[i], vertices[(i + 1) % vertices.size()]);
  }
  if (twice_area < 0) std::reverse(vertices.begin(), vertices.end());
  check_ccw_convex(vertices);
  check_height(z_min, z_max);
  Prism p;
  p.shape = Prism::Shape::kPolygon;
  for (const auto& v : vertices) p.center += v / double(vertices.size());
  for (const auto& v : vertices) p.radius = std::max(p.radius, (v - p.center).norm());
  p.vertices = std::move(vertices);
  p.z_min = z_min;
  p.z_max = z_max;
  return p;
}

namespace detail {

PrismGeom prepare(const Prism& prism) {
  check_height(prism.z_min, prism.z_max);
  PrismGeom g;
  g.z_min = prism.z_min;
  g.z_max = prism.z_max;
  g.center = prism.center;
  g.radius = prism.radius;
  if (prism.shape == Prism::Shape::kCylinder) {
    if (!prism.center.allFinite() || !(prism.radius > 0) || !std::isfinite(prism.radius)) {
      throw std::invalid_argument("cylinder: need a finite center and radius > 0");
    }
    return g;
  }
  check_ccw_convex(prism.vertices);
  g.cylinder = false;
  g.edges = int(prism.vertices.size());
  for (int i = 0; i < g.edges; ++i) {
    const Eigen::Vector2d& a = prism.vertices[i];
    const Eigen::Vector2d e = prism.vertices[(i + 1) % g.edges] - a;
    g.vertex[i] = a;
    g.normal[i] = Eigen::Vector2d(e.y(), -e.x()).normalized();  // outward for CCW
    g.offset[i] = g.normal[i].dot(a);
  }
  return g;
}

double footprint_sdf(const PrismGeom& g, const Eigen::Vector2d& p) {
  if (g.cylinder) return (p - g.center).norm() - g.radius;
  // Inside, the nearest boundary point lies on the closest edge line; outside, on an edge that
  // faces p, so only those need the exact point-segment distance.
  double worst = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < g.edges; ++i) worst = std::max(worst, g.normal[i].dot(p) - g.offset[i]);
  if (worst <= 0) return worst;
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < g.edges; ++i) {
    if (g.normal[i].dot(p) - g.offset[i] <= 0) continue;
    const Eigen::Vector2d& a = g.vertex[i];
    const Eigen::Vector2d e = g.vertex[(i + 1) % g.edges] - a;
    const double s = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + s * e - p).norm());
  }
  return best;
}

double prism_sdf(const PrismGeom& g, const Eigen::Vector3d& p) {
  const double horizontal = footprint_sdf(g, p.head<2>());
  const double vertical = std::max(g.z_min - p.z(), p.z() - g.z_max);  // negative inside the span
  if (horizontal <= 0 && vertical <= 0) return std::max(horizontal, vertical);
  return std::hypot(std::max(horizontal, 0.0), std::max(vertical, 0.0));
}

double segment_sdf(const PrismGeom& g, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                   double stop_below) {
  const Eigen::Vector3d ab = b - a;
  auto f = [&](double s) { return prism_sdf(g, a + s * ab); };
  double best = std::min(f(0), f(1));
  const double length = ab.norm();
  if (best < stop_below || length == 0) return best;
  constexpr double kInvPhi = 0.6180339887498949;
  double lo = 0, hi = 1;
  double x1 = hi - kInvPhi, x2 = lo + kInvPhi;
  double f1 = f(x1), f2 = f(x2);
  while ((hi - lo) * length > 1e-12 && (hi - lo) > 1e-15) {
    best = std::min({best, f1, f2});
    if (best < stop_below) break;
    if (f1 < f2) {
      hi = x2, x2 = x1, f2 = f1;
      x1 = hi - kInvPhi * (hi - lo), f1 = f(x1);
    } else {
      lo = x1, x1 = x2, f1 = f2;
      x2 = lo + kInvPhi * (hi - lo), f2 = f(x2);
    }
  }
  return std::min({best, f1, f2});
}

bool ray_entry(const PrismGeom& g, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
               double t_max, double& t, Eigen::Vector3d& normal) {
  // Clip [0, t_max] by the height slab and then by the footprint; the last constraint to raise
  // the entry names the face crossed.
  const Eigen::Vector2d o2 = o.head<2>(), d2 = d.head<2>();
  // A line that misses a cylinder's circle misses it whatever the slab says: most rays a camera
  // tests against a trunk do, and this test takes no division.
  Eigen::Vector2d rel = Eigen::Vector2d::Zero();
  double c = 0, qa = 0, qb = 0, disc = 0;
  if (g.cylinder) {
    rel = o2 - g.center;
    c = rel.squaredNorm() - g.radius * g.radius;
    qa = d2.squaredNorm();
    qb = rel.dot(d2);
    disc = qb * qb - qa * c;
    if (qa >= 1e-24 && disc < 0) return false;
  }
  double enter = 0, exit = t_max;
  Eigen::Vector3d n = -d;
  if (d.z() == 0) {
    if (o.z() < g.z_min || o.z() > g.z_max) return false;
  } else {
    const double a = (g.z_min - o.z()) / d.z(), b = (g.z_max - o.z()) / d.z();
    const double near = std::min(a, b);
    if (near > enter) enter = near, n = Eigen::Vector3d(0, 0, d.z() > 0 ? -1 : 1);
    exit = std::min(exit, std::max(a, b));
    if (enter > exit) return false;
  }
  if (g.cylinder) {
    if (qa < 1e-24) {  // vertical: the footprint is all or nothing
      if (c > 0) return false;
    } else {
      const double root = std::sqrt(disc);
      const double near = (-qb - root) / qa;
      if (near > enter) {
        enter = near;
        const Eigen::Vector2d radial = (rel + near * d2) / g.radius;
        n = Eigen::Vector3d(radial.x(), radial.y(), 0);
      }
      exit = std::min(exit, (-qb + root) / qa);
    }
  } else {
    for (int i = 0; i < g.edges; ++i) {
      const double room = g.offset[i] - g.normal[i].dot(o2);  // >= 0 on the inner side
      const double rate = g.normal[i].dot(d2);
      if (std::abs(rate) < 1e-15) {
        if (room < 0) return false;
        continue;
      }
      const double s = room / rate;
      if (rate < 0) {
        if (s > enter) enter = s, n = Eigen::Vector3d(g.normal[i].x(), g.normal[i].y(), 0);
      } else {
        exit = std::min(exit, s);
      }
    }
  }
  if (enter > exit) return false;
  t = enter;
  normal = n;
  return true;
}

}  // namespace detail
}  // namespace mpcde::sim
