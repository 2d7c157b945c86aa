#include "mpcde/logs/truth_timeline.hpp"

#include <algorithm>
#include <set>

namespace mpcde::logs {
namespace {

const DroneTruth* find(const std::vector<DroneTruth>& drones, int id) {
  for (const DroneTruth& d : drones) {
    if (d.id == id) return &d;
  }
  return nullptr;
}

// Between samples A (at 0) and B (at H seconds), at fraction U of the way.
DroneTruth interpolate(const DroneTruth& a, const DroneTruth& b, double h, double u) {
  const double u2 = u * u, u3 = u2 * u;
  DroneTruth d;
  d.id = a.id;
  d.position = (2 * u3 - 3 * u2 + 1) * a.position + (u3 - 2 * u2 + u) * h * a.velocity +
               (-2 * u3 + 3 * u2) * b.position + (u3 - u2) * h * b.velocity;
  d.velocity = (6 * u2 - 6 * u) / h * (a.position - b.position) +
               (3 * u2 - 4 * u + 1) * a.velocity + (3 * u2 - 2 * u) * b.velocity;
  d.attitude = a.attitude.slerp(u, b.attitude);
  return d;
}

}  // namespace

Eigen::Isometry3d DroneTruth::pose() const {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = attitude.toRotationMatrix();
  p.translation() = position;
  return p;
}

bool TruthTimeline::add(const world_truth_t& msg) {
  if (!frames_.empty() && msg.utime <= frames_.back().utime) return false;
  Frame frame{msg.utime, {}};
  for (const drone_truth_t& t : msg.drones) {
    DroneTruth d;
    d.id = t.id;
    d.position = Eigen::Map<const Eigen::Vector3d>(t.pose.position);
    const double* q = t.pose.orientation;  // w, x, y, z
    d.attitude = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    d.velocity = Eigen::Map<const Eigen::Vector3d>(t.velocity);
    if (!d.position.allFinite() || !d.attitude.coeffs().allFinite() || !d.velocity.allFinite() ||
        !(d.attitude.norm() > 0)) {
      return false;
    }
    d.attitude.normalize();
    frame.drones.push_back(d);
  }
  frames_.push_back(std::move(frame));
  return true;
}

double TruthTimeline::span_s() const {
  return empty() ? 0 : double(last_utime() - first_utime()) * 1e-6;
}

std::vector<int> TruthTimeline::ids() const {
  std::set<int> ids;
  for (const Frame& f : frames_) {
    for (const DroneTruth& d : f.drones) ids.insert(d.id);
  }
  return {ids.begin(), ids.end()};
}

bool TruthTimeline::bracket(int64_t utime, const Frame*& before, const Frame*& after) const {
  const auto next = std::lower_bound(frames_.begin(), frames_.end(), utime,
                                     [](const Frame& f, int64_t t) { return f.utime < t; });
  if (next == frames_.end()) return false;
  if (next->utime == utime) {
    before = after = &*next;
    return true;
  }
  if (next == frames_.begin()) return false;
  before = &*(next - 1);
  after = &*next;
  return true;
}

std::optional<std::vector<DroneTruth>> TruthTimeline::at(int64_t utime) const {
  const Frame *before, *after;
  if (!bracket(utime, before, after)) return std::nullopt;
  if (before == after) return before->drones;
  const double h = double(after->utime - before->utime) * 1e-6;
  const double u = double(utime - before->utime) / double(after->utime - before->utime);
  std::vector<DroneTruth> drones;
  for (const DroneTruth& a : before->drones) {
    if (const DroneTruth* b = find(after->drones, a.id)) drones.push_back(interpolate(a, *b, h, u));
  }
  return drones;
}

std::optional<DroneTruth> TruthTimeline::drone_at(int id, int64_t utime) const {
  const Frame *before, *after;
  if (!bracket(utime, before, after)) return std::nullopt;
  const DroneTruth* a = find(before->drones, id);
  const DroneTruth* b = find(after->drones, id);
  if (!a || !b) return std::nullopt;
  if (before == after) return *a;
  const double h = double(after->utime - before->utime) * 1e-6;
  return interpolate(*a, *b, h, double(utime - before->utime) / double(after->utime - before->utime));
}

}  // namespace mpcde::logs
