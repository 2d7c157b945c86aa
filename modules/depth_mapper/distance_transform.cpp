#include "distance_transform.hpp"

#include <algorithm>
#include <stdexcept>

namespace mpcde::depth_mapper {
namespace {

// The lower envelope, at integer q in [first, last), of parabolas y(q) = (q - apex)^2 + value
// added with increasing apexes (Meijster, Roerdink & Hesselink's scan): each parabola keeps the
// first q where it is the lowest, so that evaluating is a plain loop per parabola and adding
// needs one integer division.
class LowerEnvelope {
 public:
  explicit LowerEnvelope(int capacity) : apex_(capacity), value_(capacity), start_(capacity) {}

  void reset(int first, int last) {
    top_ = -1;
    first_ = first;
    last_ = last;
  }
  bool empty() const { return top_ < 0; }

  void add(int32_t apex, int32_t value) {
    // Drop the parabolas the new one undercuts where they begin.
    while (top_ >= 0 && at(top_, start_[top_]) > square(start_[top_] - apex) + value) --top_;
    if (top_ < 0) {
      push(apex, value, first_);
      return;
    }
    // The first q from which the new one is strictly lower than the top one.
    const int32_t num = square(apex) - square(apex_[top_]) + value - value_[top_];
    const int32_t start = floor_div(num, 2 * (apex - apex_[top_])) + 1;
    if (start < last_) push(apex, value, start);
  }

  // OUT[q - first] = envelope at q, for q in [first, last).
  void evaluate(int32_t* out) const {
    for (int k = 0; k <= top_; ++k) {
      const int32_t end = k < top_ ? start_[k + 1] : last_;
      for (int32_t q = start_[k]; q < end; ++q) out[q - first_] = at(k, q);
    }
  }

 private:
  static int32_t square(int32_t x) { return x * x; }
  static int32_t floor_div(int32_t num, int32_t den) {  // den > 0
    return num / den - (num % den < 0);
  }
  int32_t at(int k, int32_t q) const { return square(q - apex_[k]) + value_[k]; }
  void push(int32_t apex, int32_t value, int32_t start) {
    ++top_;
    apex_[top_] = apex;
    value_[top_] = value;
    start_[top_] = start;
  }

  std::vector<int32_t> apex_, value_, start_;
  int top_ = -1;
  int32_t first_ = 0, last_ = 0;
};

// One line in place: line[q] = min over r of line[r] + (q - r)^2, skipping kNoFeature entries.
// A zero entry splits the line: nothing beyond a zero can win on the zero's far side, so each
// run of non-zero entries is solved alone against the zeros that bound it. In maps most lines are
// mostly zeros for most fields, which makes this much cheaper than one envelope per line.
// Returns whether anything was rewritten.
bool transform_line(int32_t* line, int n, bool outside_is_feature, LowerEnvelope& envelope) {
  bool rewritten = false;
  bool zero_before = outside_is_feature;
  int zero_before_at = -1;
  int q = 0;
  while (q < n) {
    if (line[q] == 0) {
      zero_before = true;
      zero_before_at = q++;
      continue;
    }
    int end = q;
    while (end < n && line[end] != 0) ++end;
    envelope.reset(q, end);
    if (zero_before) envelope.add(zero_before_at, 0);
    for (int r = q; r < end; ++r) {
      if (line[r] != kNoFeature) envelope.add(r, line[r]);
    }
    if (end < n || outside_is_feature) envelope.add(end, 0);
    if (!envelope.empty()) {
      envelope.evaluate(line + q);
      rewritten = true;
    }
    q = end;
  }
  return rewritten;
}

}  // namespace

void squared_distance_transform(const Eigen::Vector3i& size, const std::vector<CellState>& cells,
                                StateSet features, bool outside_is_feature,
                                std::vector<int32_t>& out) {
  if ((size.array() < 1).any() || (size.array() > kMaxGridSide).any() ||
      cells.size() != std::size_t(size.prod())) {
    throw std::invalid_argument("squared_distance_transform: grid size and cells do not match");
  }
  const int nx = size.x(), ny = size.y(), nz = size.z();
  const int64_t slab = int64_t(nx) * ny;
  out.resize(cells.size());

  // Along x: the distance to the nearest feature of the row, by one sweep each way. Later
  // passes keep 0 exactly on features, so a line needs work only if it holds a non-feature:
  // note which lines along y (per i, k) and along z (per i, j) do.
  constexpr int32_t kFar = 1 << 20;  // from here on: no feature in the row (rows are shorter)
  const int32_t before_row = outside_is_feature ? 0 : kFar;
  std::vector<uint8_t> y_line_busy(std::size_t(nx) * nz, 0), z_line_busy(slab, 0);
  std::vector<uint8_t> is_feature(nx);
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      const CellState* in = cells.data() + k * slab + int64_t(j) * nx;
      int32_t* d = out.data() + k * slab + int64_t(j) * nx;
      for (int i = 0; i < nx; ++i) is_feature[i] = (features >> int(in[i])) & 1;
      int32_t run = before_row;
      for (int i = 0; i < nx; ++i) {
        run = is_feature[i] ? 0 : run + 1;
        d[i] = run;
      }
      run = before_row;
      for (int i = nx - 1; i >= 0; --i) {
        run = is_feature[i] ? 0 : run + 1;
        d[i] = std::min(d[i], run);
      }
      uint8_t* y_busy = y_line_busy.data() + int64_t(k) * nx;
      uint8_t* z_busy = z_line_busy.data() + int64_t(j) * nx;
      for (int i = 0; i < nx; ++i) {
        const uint8_t busy = !is_feature[i];
        y_busy[i] |= busy;
        z_busy[i] |= busy;
        d[i] = d[i] < kFar ? d[i] * d[i] : kNoFeature;
      }
    }
  }

  // Along y, then z: gather each strided line, transform it, scatter it back if it changed.
  LowerEnvelope envelope(std::max(ny, nz) + 2);
  std::vector<int32_t> line(std::max(ny, nz));
  auto transform = [&](int32_t* base, int length, int64_t stride) {
    for (int q = 0; q < length; ++q) line[q] = base[q * stride];
    if (!transform_line(line.data(), length, outside_is_feature, envelope)) return;
    for (int q = 0; q < length; ++q) base[q * stride] = line[q];
  };
  for (int k = 0; k < nz; ++k) {
    for (int i = 0; i < nx; ++i) {
      if (y_line_busy[int64_t(k) * nx + i]) transform(out.data() + k * slab + i, ny, nx);
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      if (z_line_busy[int64_t(j) * nx + i]) transform(out.data() + int64_t(j) * nx + i, nz, slab);
    }
  }
}

}  // namespace mpcde::depth_mapper
