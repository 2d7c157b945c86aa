#include "mpcde/sim/camera.hpp"

#include "mpcde/geometry/camera_model.hpp"
#include "mpcde/sim/portable_random.hpp"
#include "texture_kernel.hpp"
#include "prism_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>

namespace mpcde::sim {

const texture::Kernels& texture::kernels_of(cpu_build::Build build) {
  switch (build) {
    case cpu_build::Build::kBaseline: return kernels_baseline;
    case cpu_build::Build::kAvx2: return kernels_avx2;
    case cpu_build::Build::kAvx512: return kernels_avx512;
  }
  return kernels_baseline;
}

// The camera-frame rays of a resolution's pixels, the same every frame: x / z of each column's
// centre, y / z of each row's, and 1 / |(x, y, 1)|, each ray's optical-axis component (a square
// root and a division a pixel, which took a fifth of an RGB frame's own time every frame).
struct PixelRays {
  explicit PixelRays(const Intrinsics& K) : width(K.width) {
    for (int i = 0; i < K.width; ++i) column_x.push_back((i + 0.5 - K.cx) / K.fx);
    for (int j = 0; j < K.height; ++j) row_y.push_back((j + 0.5 - K.cy) / K.fy);
    for (double y : row_y) {
      for (double x : column_x) axial.push_back(1 / std::sqrt(x * x + y * y + 1));
    }
  }
  int width;
  std::vector<double> column_x, row_y, axial;  // axial: row by row
};

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDeg = M_PI / 180;
constexpr int kTile = 16;            // pixels per side of a tile sharing one obstacle list
constexpr double kNearPlane = 1e-3;  // m along the axis; nearer surfaces are not drawn
const double kFogCutoff = std::log(256.0);  // fog distances after which a colour is below 1/256
const double kCosSunRadius = std::cos(1.5 * kDeg);

// ---------------------------------------------------------------------------------------------
// The quadrotor: body, two crossed arm bars, four motors and four rotor discs, each a prism in
// the body frame (x forward, z up) of a drone of kModelRadius, scaled to each drone.

constexpr double kModelRadius = 0.15;    // rotor tip from the centre
constexpr double kRotorRadius = 0.06;
constexpr double kMotorReach = kModelRadius - kRotorRadius;  // motor axis from the centre
constexpr double kModelBottom = -0.022;  // underside of the body
constexpr double kRotorBottom = 0.026, kModelTop = 0.031;
constexpr double kModelBound = 0.16;     // bounding sphere: hypot(kModelRadius, kModelTop) < 0.16

enum class Material { kBody, kArm, kMotor, kRotorFront, kRotorRear };

struct Part {
  detail::PrismGeom geom;
  Material material;
};

// Every part lies inside this flat cylinder: a cheap second test after the bounding sphere.
const detail::PrismGeom& quadrotor_envelope() {
  static const detail::PrismGeom envelope =
      detail::prepare(make_cylinder({0, 0}, kModelRadius, kModelBottom, kModelTop));
  return envelope;
}

std::vector<Part> build_quadrotor() {
  std::vector<Part> parts;
  auto add = [&](const Prism& p, Material m) { parts.push_back({detail::prepare(p), m}); };
  add(make_box({0, 0}, {0.10, 0.07}, 0, kModelBottom, -kModelBottom), Material::kBody);
  for (double yaw : {M_PI / 4, -M_PI / 4}) {
    add(make_box({0, 0}, {2 * kMotorReach, 0.014}, yaw, -0.006, 0.006), Material::kArm);
  }
  const double arm = kMotorReach / std::sqrt(2.0);  // motor offset along x and y
  for (int sx : {1, -1}) {
    for (int sy : {1, -1}) {
      const Eigen::Vector2d motor(sx * arm, sy * arm);
      add(make_cylinder(motor, 0.012, -0.010, kRotorBottom), Material::kMotor);
      add(make_cylinder(motor, kRotorRadius, kRotorBottom, kModelTop),
          sx > 0 ? Material::kRotorFront : Material::kRotorRear);
    }
  }
  return parts;
}

const std::vector<Part>& quadrotor() {
  static const std::vector<Part> parts = build_quadrotor();
  return parts;
}

// ---------------------------------------------------------------------------------------------
// One frame's scene as the camera sees it: obstacle candidates per image tile (from the screen
// rectangle of each prism's bounding box) and the drones in view, so that a pixel only tests
// what can project onto it.

struct PixelRect {
  int i0, j0, i1, j1;  // inclusive
};

struct DroneInView {
  const DroneBody* body;
  PixelRect rect;
  Eigen::Matrix3d to_body, to_world;
  double scale;                  // radius / kModelRadius
  Eigen::Vector3d rel;           // camera origin - drone centre
  double sphere_c;               // |rel|^2 - bound^2, for the bounding-sphere test
  Eigen::Vector3d origin_model;  // camera origin in the model frame
};

// The nearest part of a drone on a pixel's ray; drone < 0 where the ray meets none nearer than
// the world.
struct DroneHit {
  double t = kInf;
  int drone = -1;  // index among the drones in view
  int part = -1;   // index into quadrotor()
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};

// Distance to the nearest surface a pixel's ray meets (world or drone), inf for none.
double nearest_t(const RayHit& world, const DroneHit& drone) {
  if (drone.drone >= 0) return drone.t;
  return world.surface == RayHit::Surface::kNone ? kInf : world.distance;
}

class FrameTracer {
 public:
  // `reach`: the longest ray any pixel will trace; `rays`: K's.
  FrameTracer(const World& world, const std::vector<DroneBody>& drones, const Eigen::Isometry3d& pose,
              const Intrinsics& K, const PixelRays& rays, double reach)
      : world_(world), K_(K), rays_(rays), origin_(pose.translation()), R_(pose.linear()),
        tiles_x_((K.width + kTile - 1) / kTile), tiles_(tiles_x_ * ((K.height + kTile - 1) / kTile)) {
    // Nearest first, so that each tile's list is in the order raycast_among stops early in.
    for (const World::RayCandidate& candidate : world.ray_candidates(world.obstacles_near(origin_.head<2>(), reach), origin_)) {
      const int k = candidate.obstacle;
      const Prism& p = world.obstacles()[k];
      Eigen::Vector2d lo = p.center.array() - p.radius, hi = p.center.array() + p.radius;
      if (p.shape == Prism::Shape::kPolygon) {
        lo = hi = p.vertices[0];
        for (const auto& v : p.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
      }
      const auto rect = rect_of_box({lo.x(), lo.y(), p.z_min}, {hi.x(), hi.y(), p.z_max});
      if (!rect) continue;
      for (int ty = rect->j0 / kTile; ty <= rect->j1 / kTile; ++ty) {
        for (int tx = rect->i0 / kTile; tx <= rect->i1 / kTile; ++tx) tiles_[ty * tiles_x_ + tx].push_back(candidate);
      }
    }
    for (const DroneBody& body : drones) {
      if (!(body.radius > 0)) throw std::invalid_argument("DroneBody: radius must be positive");
      DroneInView v;
      v.body = &body;
      v.scale = body.radius / kModelRadius;
      const double bound = kModelBound * v.scale;
      const Eigen::Vector3d centre = body.pose.translation();
      v.rel = origin_ - centre;
      if (v.rel.norm() - bound > reach) continue;
      const auto rect = rect_of_box(centre.array() - bound, centre.array() + bound);
      if (!rect) continue;
      v.rect = *rect;
      v.to_world = body.pose.linear();
      v.to_body = v.to_world.transpose();
      v.sphere_c = v.rel.squaredNorm() - bound * bound;
      v.origin_model = v.to_body * v.rel / v.scale;
      drones_.push_back(v);
    }
  }

  // Unit ray through the centre of pixel (i, j), in W; `axial` is its optical-axis component.
  Eigen::Vector3d ray(int i, int j, double& axial) const {
    const double x = rays_.column_x[i], y = rays_.row_y[j];
    axial = rays_.axial[std::size_t(j) * rays_.width + i];
    return (x * R_.col(0) + y * R_.col(1) + R_.col(2)) * axial;
  }

  // The nearest world surface and drone part along each ray d[i] of row j, within t_max[i]:
  // the world a tile's pixels at a time, then each drone over the pixels it may cover.
  // on_drone(k) is told of every ray that meets drone k, hidden or not. drone[] must hold
  // DroneHit{} where this row's drones may cover (clear_drone_hits puts it back after a row).
  template <class OnDrone>
  void trace_row(int j, const Eigen::Vector3d* d, const double* t_max, RayHit* world, DroneHit* drone,
                 OnDrone&& on_drone) const {
    const int ty = j / kTile;
    for (int i0 = 0; i0 < K_.width; i0 += kTile) {
      world_.raycast_among(tiles_[ty * tiles_x_ + i0 / kTile], origin_, d + i0, t_max + i0,
                           std::min(kTile, K_.width - i0), world + i0);
    }
    const auto& parts = quadrotor();
    for (int k = 0; k < int(drones_.size()); ++k) {
      const DroneInView& v = drones_[k];
      if (j < v.rect.j0 || j > v.rect.j1) continue;
      for (int i = v.rect.i0; i <= v.rect.i1; ++i) {
        const double b = d[i].dot(v.rel);
        const double disc = b * b - v.sphere_c;
        if (disc < 0) continue;
        const double root = std::sqrt(disc);
        if (-b + root < 0 || -b - root > t_max[i]) continue;
        const Eigen::Vector3d dm = v.to_body * d[i];
        double best = t_max[i] / v.scale;
        double t_envelope;
        Eigen::Vector3d n_envelope;
        if (!detail::ray_entry(quadrotor_envelope(), v.origin_model, dm, best, t_envelope, n_envelope)) continue;
        int part = -1;
        Eigen::Vector3d normal;
        for (int p = 0; p < int(parts.size()); ++p) {
          double t;
          Eigen::Vector3d n;
          if (detail::ray_entry(parts[p].geom, v.origin_model, dm, best, t, n) && (part < 0 || t < best)) {
            best = t, part = p, normal = n;
          }
        }
        if (part < 0) continue;
        const double t = best * v.scale;
        on_drone(k);
        if (t < nearest_t(world[i], drone[i])) drone[i] = {t, k, part, v.to_world * normal};
      }
    }
  }

  // DroneHit{} again where trace_row(j) may have written: a whole row's worth of hits is most of
  // a frame's memory traffic, and drones cover a few of its pixels.
  void clear_drone_hits(int j, DroneHit* drone) const {
    for (const DroneInView& v : drones_) {
      if (j >= v.rect.j0 && j <= v.rect.j1) std::fill(drone + v.rect.i0, drone + v.rect.i1 + 1, DroneHit{});
    }
  }

  const std::vector<DroneInView>& drones() const { return drones_; }

 private:
  // Pixels a box can cover: the projection of its part in front of the near plane (corners
  // there plus edge crossings of the plane), one pixel of margin; nullopt when off-image.
  std::optional<PixelRect> rect_of_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const {
    Eigen::Vector3d c[8];
    for (int n = 0; n < 8; ++n) {
      const Eigen::Vector3d corner(n & 1 ? hi.x() : lo.x(), n & 2 ? hi.y() : lo.y(), n & 4 ? hi.z() : lo.z());
      c[n] = R_.transpose() * (corner - origin_);
    }
    double u0 = kInf, v0 = kInf, u1 = -kInf, v1 = -kInf;
    auto add = [&](const Eigen::Vector3d& p) {
      const double u = K_.fx * p.x() / p.z() + K_.cx, v = K_.fy * p.y() / p.z() + K_.cy;
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    };
    for (int n = 0; n < 8; ++n) {
      if (c[n].z() >= kNearPlane) add(c[n]);
      for (int bit : {1, 2, 4}) {
        const int m = n | bit;
        if (m == n || (c[n].z() >= kNearPlane) == (c[m].z() >= kNearPlane)) continue;
        add(c[n] + (kNearPlane - c[n].z()) / (c[m].z() - c[n].z()) * (c[m] - c[n]));
      }
    }
    if (!(u0 <= u1)) return std::nullopt;
    // Clamp before converting: near-plane points project very far out.
    auto pixel = [](double x, int size) { return int(std::floor(std::clamp(x, -2.0, size + 2.0))); };
    const PixelRect r{std::max(0, pixel(u0, K_.width) - 1), std::max(0, pixel(v0, K_.height) - 1),
                      std::min(K_.width - 1, pixel(u1, K_.width) + 1),
                      std::min(K_.height - 1, pixel(v1, K_.height) + 1)};
    if (r.i0 > r.i1 || r.j0 > r.j1) return std::nullopt;
    return r;
  }

  const World& world_;
  Intrinsics K_;
  const PixelRays& rays_;
  Eigen::Vector3d origin_;
  Eigen::Matrix3d R_;
  int tiles_x_;
  std::vector<std::vector<World::RayCandidate>> tiles_;
  std::vector<DroneInView> drones_;
};

// ---------------------------------------------------------------------------------------------
// Depth noise.

// Standard normal deviates by Box-Muller from uniform01 (portable), one pair per two calls.
class Gaussian {
 public:
  explicit Gaussian(std::mt19937_64& rng) : rng_(rng) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double r = std::sqrt(-2 * std::log(1 - detail::uniform01(rng_)));  // 1 - u in (0, 1]
    const double phi = 2 * M_PI * detail::uniform01(rng_);
    spare_ = r * std::sin(phi);
    has_spare_ = true;
    return r * std::cos(phi);
  }

 private:
  std::mt19937_64& rng_;
  bool has_spare_ = false;
  double spare_ = 0;
};

// ---------------------------------------------------------------------------------------------
// RGB shading.

// floor() inline: without SSE4.1 std::floor is a library call.
int64_t floor_int(double x) {
  const int64_t i = int64_t(x);
  return i - (x < double(i));
}

const Eigen::Vector3d kAccents[] = {{0.90, 0.15, 0.10}, {0.95, 0.55, 0.05}, {0.20, 0.80, 0.20},
                                    {0.10, 0.75, 0.85}, {0.20, 0.35, 0.95}, {0.85, 0.20, 0.80},
                                    {0.95, 0.85, 0.10}, {0.90, 0.90, 0.90}};

class Shader {
  // The textured surfaces, by the noise they read.
  enum class Texture { kNone, kFloor, kBarkTop, kBarkAround, kBarkAlong };

 public:
  Shader(const Appearance& a, const World& world, const texture::Kernels& kernels)
      : a_(a), obstacles_(world.obstacles()), light_(a.light_direction.normalized()), kernels_(kernels) {
    for (std::size_t k = 0; k < obstacles_.size(); ++k) {
      const Prism& prism = obstacles_[k];
      Bark b;
      b.seed = a_.texture_seed + uint64_t(k) * 0x9E3779B97F4A7C15ull;
      b.tone = 0.8 + 0.4 * texture::lattice(int64_t(k), 0, a_.texture_seed);
      const double girth = 2 * M_PI * prism.radius;
      b.coarse = std::max<int64_t>(3, int64_t(9 * girth + 0.5));
      b.fine = std::max<int64_t>(3, int64_t(25 * girth + 0.5));
      bark_.push_back(b);
    }
  }

  // Channels in [0, 1] to bytes (texture_kernel.hpp).
  void to_bytes(long count, const double* channels, uint8_t* out) const { kernels_.to_bytes(count, channels, out); }

  // Room for a row's shading, reused from row to row.
  struct Scratch {
    std::vector<int> pixel;                     // turns(): the pixels on a trunk's side
    std::vector<double> dy, dx, gathered, turn;
    std::vector<double> x, y, noise;            // the row's noise queries and their values
    std::vector<Texture> texture;               // per pixel
    std::vector<uint64_t> seed;
    std::vector<int64_t> period;
    long asked = 0;

    // Room for `most` queries, none asked.
    void clear(long most) {
      for (auto* v : {&x, &y, &noise}) v->resize(std::size_t(most));
      seed.resize(std::size_t(most)), period.resize(std::size_t(most));
      asked = 0;
    }
    void ask(double qx, double qy, uint64_t qseed, int64_t qperiod = 0) {
      x[asked] = qx, y[asked] = qy, seed[asked] = qseed, period[asked] = qperiod;
      ++asked;
    }
  };

  // The colours of a row's `count` pixels, from their world and drone hits and rays d: first the
  // row's turns and noise queries, then the noise of them all at once (texture_kernel.hpp), then
  // each pixel's colour.
  void shade_row(const RayHit* world, const DroneHit* drone, const Eigen::Vector3d* d,
                 const std::vector<DroneInView>& drones, int count, Scratch& scratch, Eigen::Vector3d* colour) const {
    turns(world, count, scratch);
    scratch.clear(2 * long(count));  // a pixel asks two at most
    scratch.texture.resize(std::size_t(count));
    for (int i = 0; i < count; ++i) {
      scratch.texture[i] = texture_of(world[i], drone[i]);
      ask_noise(scratch.texture[i], world[i], scratch.turn[i], scratch);
    }
    kernels_.value_noise(scratch.asked, {scratch.x.data(), scratch.y.data(), scratch.seed.data(), scratch.period.data()},
                         scratch.noise.data());
    const double* noise = scratch.noise.data();
    for (int i = 0; i < count; ++i) {
      const Texture texture = scratch.texture[i];
      colour[i] = texture == Texture::kNone ? untextured(drone[i], d[i], drones)
                                            : fog(lit(albedo(texture, world[i], noise), world[i].normal), world[i].distance);
      noise += queries_of(texture);
    }
  }

 private:
  Texture texture_of(const RayHit& world, const DroneHit& drone) const {
    if (drone.drone >= 0) return Texture::kNone;
    if (world.surface == RayHit::Surface::kFloor) return Texture::kFloor;
    if (world.surface != RayHit::Surface::kObstacle) return Texture::kNone;
    if (top_or_bottom(world.normal)) return Texture::kBarkTop;
    return on_trunk_side(world) ? Texture::kBarkAround : Texture::kBarkAlong;
  }

  static int queries_of(Texture texture) {
    return texture == Texture::kNone ? 0 : texture == Texture::kFloor || texture == Texture::kBarkTop ? 1 : 2;
  }

  // The noise a textured hit reads. Bark: streaks long in height, short around the trunk, at a
  // coarse and a fine scale. `turn`: the hit's turns(), read on a trunk's side.
  void ask_noise(Texture texture, const RayHit& hit, double turn, Scratch& scratch) const {
    const Eigen::Vector3d& p = hit.point;
    if (texture == Texture::kNone) return;
    if (texture == Texture::kFloor) return scratch.ask(3 * p.x(), 3 * p.y(), a_.texture_seed);
    const Bark& bark = bark_[hit.obstacle];
    if (texture == Texture::kBarkTop) return scratch.ask(9 * p.x(), 9 * p.y(), bark.seed);
    if (texture == Texture::kBarkAround) {
      scratch.ask(turn * bark.coarse, 0.7 * p.z(), bark.seed, bark.coarse);
      return scratch.ask(turn * bark.fine, 2.5 * p.z(), bark.seed + 1, bark.fine);
    }
    const Eigen::Vector3d& n = hit.normal;
    const double along = p.x() * -n.y() + p.y() * n.x();
    scratch.ask(9 * along, 0.7 * p.z(), bark.seed);
    scratch.ask(25 * along, 2.5 * p.z(), bark.seed + 1);
  }

  // A textured hit's albedo from its noise, queries_of(texture) values from `noise` on.
  Eigen::Vector3d albedo(Texture texture, const RayHit& hit, const double* noise) const {
    if (texture == Texture::kFloor) {
      const Eigen::Vector3d& p = hit.point;
      const int64_t cell = floor_int(p.x() / a_.floor_tile_m) + floor_int(p.y() / a_.floor_tile_m);
      const double grain = noise[0] - 0.5;
      return ((cell & 1) ? a_.floor_a : a_.floor_b) * (1 + 1.2 * a_.texture_contrast * grain);
    }
    const double grain = texture == Texture::kBarkTop ? noise[0] : 0.65 * noise[0] + 0.35 * noise[1];
    return a_.obstacle_base * bark_[hit.obstacle].tone * (1 + 3 * a_.texture_contrast * (grain - 0.5));
  }

  // Drones, the sky and the ceiling (painted as sky).
  Eigen::Vector3d untextured(const DroneHit& drone, const Eigen::Vector3d& d,
                             const std::vector<DroneInView>& drones) const {
    if (drone.drone < 0) return sky(d);
    const Eigen::Vector3d& n = drone.normal;
    Eigen::Vector3d c = lit(drone_albedo(quadrotor()[drone.part].material, drones[drone.drone].body->id), n);
    // A plastic highlight helps the shape read at a few pixels.
    const double n_dot_h = n.dot((light_ - d).normalized());
    if (n_dot_h > 0 && n.dot(light_) > 0) {
      const double p8 = std::pow(n_dot_h, 8);  // exponent 24
      c += Eigen::Vector3d::Constant(0.25 * p8 * p8 * p8);
    }
    return fog(c, drone.t);
  }

  // scratch.turn[i]: where pixel i's hit lies around its trunk (texture_kernel.hpp), for each
  // pixel on a trunk's side, the row's such pixels gathered for the kernel. Other pixels' turns
  // are left as they were.
  void turns(const RayHit* world, int count, Scratch& scratch) const {
    for (auto* v : {&scratch.dy, &scratch.dx, &scratch.gathered, &scratch.turn}) v->resize(std::size_t(count));
    scratch.pixel.resize(std::size_t(count));
    int n = 0;
    for (int i = 0; i < count; ++i) {
      if (!on_trunk_side(world[i])) continue;
      const Eigen::Vector2d& centre = obstacles_[world[i].obstacle].center;
      scratch.pixel[n] = i;
      scratch.dy[n] = world[i].point.y() - centre.y();
      scratch.dx[n] = world[i].point.x() - centre.x();
      ++n;
    }
    kernels_.turns(n, scratch.dy.data(), scratch.dx.data(), scratch.gathered.data());
    for (int k = 0; k < n; ++k) scratch.turn[scratch.pixel[k]] = scratch.gathered[k];
  }

  Eigen::Vector3d sky(const Eigen::Vector3d& d) const {
    Eigen::Vector3d c = a_.sky_horizon + std::sqrt(std::max(0.0, d.z())) * (a_.sky_top - a_.sky_horizon);
    const double s = std::max(0.0, d.dot(light_));
    if (s > kCosSunRadius) return {1.0, 0.97, 0.88};  // sun disc
    const double s2 = s * s, s4 = s2 * s2, halo = s4 * s4;   // cheap pow(s, 8)
    return c + 0.25 * halo * Eigen::Vector3d(1.0, 0.9, 0.7);
  }

  static bool top_or_bottom(const Eigen::Vector3d& normal) { return std::abs(normal.z()) > 0.5; }

  // A hit on a cylinder's side: where the bark reads the turn around the trunk.
  bool on_trunk_side(const RayHit& hit) const {
    return hit.surface == RayHit::Surface::kObstacle && !top_or_bottom(hit.normal) &&
           obstacles_[hit.obstacle].shape == Prism::Shape::kCylinder;
  }

  static Eigen::Vector3d drone_albedo(Material m, int id) {
    switch (m) {
      case Material::kBody: return {0.10, 0.10, 0.11};
      case Material::kArm: return {0.05, 0.05, 0.05};
      case Material::kMotor: return {0.35, 0.35, 0.37};
      case Material::kRotorFront: return kAccents[((id % 8) + 8) % 8];
      case Material::kRotorRear: return {0.18, 0.18, 0.20};
    }
    return {};
  }

  Eigen::Vector3d lit(const Eigen::Vector3d& albedo, const Eigen::Vector3d& n) const {
    return albedo * (a_.ambient + a_.diffuse * std::max(0.0, n.dot(light_)));
  }

  Eigen::Vector3d fog(const Eigen::Vector3d& c, double distance) const {
    const double keep = std::exp(-distance / a_.fog_distance_m);
    return keep * c + (1 - keep) * a_.sky_horizon;
  }

  // What an obstacle's bark does not take from the pixel: its noise seed, tone, and streaks
  // around a trunk (coarse and fine).
  struct Bark {
    uint64_t seed;
    double tone;
    int64_t coarse, fine;
  };

  const Appearance& a_;
  const std::vector<Prism>& obstacles_;
  Eigen::Vector3d light_;
  const texture::Kernels& kernels_;
  std::vector<Bark> bark_;  // per obstacle
};



// Draws in separate statements: argument evaluation order is unspecified.
Eigen::Vector3d jitter(std::mt19937_64& rng, const Eigen::Vector3d& base, double brightness, double tint) {
  const double scale = detail::uniform(rng, 1 - brightness, 1 + brightness);
  Eigen::Vector3d c;
  for (int k = 0; k < 3; ++k) c[k] = (base[k] + detail::uniform(rng, -tint, tint)) * scale;
  return c.cwiseMax(0.0).cwiseMin(1.0);
}

}  // namespace

// ---------------------------------------------------------------------------------------------

Intrinsics intrinsics_of(const CameraSpec& spec) { return intrinsics_of(spec, spec.width, spec.height); }

Intrinsics intrinsics_of(const CameraSpec& spec, int width, int height) {
  Intrinsics K;
  K.width = width;
  K.height = height;
  K.fx = 0.5 * width / std::tan(0.5 * spec.hfov_deg * kDeg);
  K.fy = 0.5 * height / std::tan(0.5 * spec.vfov_deg * kDeg);
  K.cx = 0.5 * width;
  K.cy = 0.5 * height;
  return K;
}

Eigen::Isometry3d body_to_camera_optical(double forward_offset_m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = geometry::body_to_optical_rotation();
  T.translation() = Eigen::Vector3d(forward_offset_m, 0, 0);
  return T;
}

Appearance Appearance::standard() { return Appearance{}; }

Appearance Appearance::random(uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto u = [&](double lo, double hi) { return detail::uniform(rng, lo, hi); };
  Appearance a;
  const double azimuth = u(0, 2 * M_PI);
  const double elevation = u(20 * kDeg, 75 * kDeg);
  a.light_direction = {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth), std::sin(elevation)};
  a.ambient = u(0.25, 0.5);
  a.diffuse = u(0.5, 0.85);
  const double overcast = std::pow(u(0, 1), 2);  // mostly clear skies
  const Eigen::Vector3d blue = jitter(rng, {0.25, 0.47, 0.85}, 0.1, 0.05);
  a.sky_top = blue + overcast * (Eigen::Vector3d(0.66, 0.68, 0.71) - blue);
  a.sky_horizon = a.sky_top + 0.6 * (Eigen::Vector3d(0.88, 0.90, 0.92) - a.sky_top);
  const Eigen::Vector3d grounds[] = {{0.30, 0.42, 0.18}, {0.52, 0.48, 0.28}, {0.42, 0.32, 0.22},
                                     {0.46, 0.45, 0.42}, {0.22, 0.32, 0.16}};  // grass, dry grass, dirt, gravel, moss
  a.floor_a = jitter(rng, grounds[rng() % 5], 0.15, 0.03);
  a.floor_b = a.floor_a * u(0.7, 0.9);
  const Eigen::Vector3d barks[] = {{0.40, 0.29, 0.19}, {0.25, 0.19, 0.14}, {0.45, 0.43, 0.40}, {0.48, 0.30, 0.20}};
  a.obstacle_base = jitter(rng, barks[rng() % 4], 0.15, 0.03);
  a.floor_tile_m = u(0.5, 2.0);
  a.fog_distance_m = u(15, 60);
  a.texture_contrast = u(0.2, 0.5);
  a.texture_seed = rng();
  return a;
}

// Each resolution's PixelRays, made once: the renderer's copies share them, and the drones'
// cameras render on several threads.
struct CameraRenderer::PixelRayCache {
  std::mutex mutex;
  std::map<std::pair<int, int>, PixelRays> by_size;
};

const PixelRays& CameraRenderer::pixel_rays(const Intrinsics& K) const {
  const std::lock_guard<std::mutex> lock(pixel_rays_->mutex);
  return pixel_rays_->by_size.try_emplace({K.width, K.height}, K).first->second;  // map nodes stay put
}

CameraRenderer::CameraRenderer(CameraSpec spec, cpu_build::Build build)
    : spec_(spec), build_(build), pixel_rays_(std::make_shared<PixelRayCache>()) {
  const bool ok = spec.hfov_deg > 0 && spec.hfov_deg < 180 && spec.vfov_deg > 0 && spec.vfov_deg < 180 &&
                  spec.width > 0 && spec.height > 0 && spec.min_range_m >= 0 &&
                  spec.max_range_m > spec.min_range_m && std::isfinite(spec.max_range_m) &&
                  spec.depth_noise_per_m2 >= 0 && spec.dropout_probability >= 0 && spec.dropout_probability <= 1;
  if (!ok) throw std::invalid_argument("CameraSpec: malformed (see camera.hpp)");
}

const CameraSpec& CameraRenderer::spec() const { return spec_; }

DepthFrame CameraRenderer::render_depth(const World& world, const std::vector<DroneBody>& drones,
                                        const Eigen::Isometry3d& camera_pose, std::mt19937_64& rng) const {
  const Intrinsics K = intrinsics_of(spec_);
  // Corner rays are the most oblique: they go farthest for a given z-depth.
  const double corner_axial = 1 / std::hypot(1.0, K.cx / K.fx, K.cy / K.fy);
  const FrameTracer tracer(world, drones, camera_pose, K, pixel_rays(K), spec_.max_range_m / corner_axial);
  Gaussian gaussian(rng);
  DepthFrame frame;
  frame.width = K.width;
  frame.height = K.height;
  frame.depth_m.assign(std::size_t(K.width) * K.height, 0.0f);
  auto in_range = [&](double z) { return z >= spec_.min_range_m && z <= spec_.max_range_m; };
  std::vector<Eigen::Vector3d> rays(std::size_t(K.width));
  std::vector<double> axial(std::size_t(K.width)), t_max(std::size_t(K.width));
  std::vector<RayHit> world_hits(std::size_t(K.width));
  std::vector<DroneHit> drone_hits(std::size_t(K.width));
  for (int j = 0; j < K.height; ++j) {
    for (int i = 0; i < K.width; ++i) {
      rays[i] = tracer.ray(i, j, axial[i]);
      t_max[i] = spec_.max_range_m / axial[i];
    }
    tracer.trace_row(j, rays.data(), t_max.data(), world_hits.data(), drone_hits.data(), [](int) {});
    for (int i = 0; i < K.width; ++i) {
      const double z = nearest_t(world_hits[i], drone_hits[i]) * axial[i];
      if (!in_range(z)) continue;
      if (detail::uniform01(rng) < spec_.dropout_probability) continue;
      const double measured = z + spec_.depth_noise_per_m2 * z * z * gaussian();
      if (in_range(measured)) frame.depth_m[std::size_t(j) * K.width + i] = float(measured);
    }
    tracer.clear_drone_hits(j, drone_hits.data());
  }
  return frame;
}

RgbFrame CameraRenderer::render_rgb(const World& world, const std::vector<DroneBody>& drones,
                                    const Eigen::Isometry3d& camera_pose, const Appearance& appearance,
                                    int width, int height) const {
  if (width <= 0 || height <= 0) throw std::invalid_argument("render_rgb: width and height must be positive");
  if (!(appearance.fog_distance_m > 0) || !(appearance.floor_tile_m > 0) || !(appearance.light_direction.norm() > 0)) {
    throw std::invalid_argument("render_rgb: need fog_distance_m > 0, floor_tile_m > 0 and a light direction");
  }
  const Intrinsics K = intrinsics_of(spec_, width, height);
  const double reach = kFogCutoff * appearance.fog_distance_m;  // beyond, everything is fog colour
  const FrameTracer tracer(world, drones, camera_pose, K, pixel_rays(K), reach);
  const Shader shade(appearance, world, texture::kernels_of(build_));

  struct Tally {
    int visible = 0, total = 0;
    int i0 = std::numeric_limits<int>::max(), j0 = std::numeric_limits<int>::max(), i1 = -1, j1 = -1;
  };
  std::vector<Tally> tally(tracer.drones().size());
  RgbFrame frame;
  frame.width = width;
  frame.height = height;
  frame.rgb.resize(std::size_t(width) * height * 3);
  // A row is traced, then shaded: each pass is one kind of work, pixel after pixel, which the
  // processor overlaps better than the two interleaved.
  std::vector<Eigen::Vector3d> rays(static_cast<std::size_t>(width));
  const std::vector<double> t_max(static_cast<std::size_t>(width), reach);
  std::vector<RayHit> world_hits(static_cast<std::size_t>(width));
  std::vector<DroneHit> drone_hits(static_cast<std::size_t>(width));
  std::vector<Eigen::Vector3d> colours(static_cast<std::size_t>(width));
  Shader::Scratch scratch;
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      double axial;
      rays[i] = tracer.ray(i, j, axial);
    }
    tracer.trace_row(j, rays.data(), t_max.data(), world_hits.data(), drone_hits.data(), [&](int k) { ++tally[k].total; });
    shade.shade_row(world_hits.data(), drone_hits.data(), rays.data(), tracer.drones(), width, scratch, colours.data());
    for (int i = 0; i < width; ++i) {
      const DroneHit& drone = drone_hits[i];
      if (drone.drone >= 0) {
        Tally& t = tally[drone.drone];
        ++t.visible;
        t.i0 = std::min(t.i0, i), t.i1 = std::max(t.i1, i), t.j0 = std::min(t.j0, j), t.j1 = std::max(t.j1, j);
      }
    }
    static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "a row's colours are its channels in turn");
    shade.to_bytes(3L * width, colours.data()->data(), &frame.rgb[std::size_t(j) * width * 3]);
    tracer.clear_drone_hits(j, drone_hits.data());
  }
  const Eigen::Vector3d origin = camera_pose.translation();
  for (std::size_t k = 0; k < tally.size(); ++k) {
    const Tally& t = tally[k];
    if (t.visible == 0) continue;
    const DroneBody& body = *tracer.drones()[k].body;
    frame.drones.push_back({body.id, double(t.i0), double(t.j0), double(t.i1 + 1), double(t.j1 + 1), t.visible,
                            t.total, (body.pose.translation() - origin).norm()});
  }
  return frame;
}

}  // namespace mpcde::sim
