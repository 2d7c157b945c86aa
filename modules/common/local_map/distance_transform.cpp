#include "mpcde/local_map/distance_transform.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <stdexcept>

// Every value here is a whole number below 2^24 or infinite, so float arithmetic on it is exact:
// the builds (mpcde/cpu_build) differ in the width of their instructions only, never in a value.
// They are one body inlined into a function per instruction set (GCC's target attribute), within
// this one file: a file compiled with wider flags would also emit the library templates it
// uses (std::vector's) in those instructions, for the linker to pick for every caller.

// The vector helpers below take and return AVX registers in a file built for the baseline; the
// compilers warn that such a call would change the ABI, but there is no such call: every one is
// always inlined into its build's function.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace mpcde::local_map {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Each build's SIMD register of floats (GCC and Clang lower their vector extensions to its
// instructions); wider vector types than the build's registers would go element by element.
using Sse2Vec = float __attribute__((vector_size(16)));
using Avx2Vec = float __attribute__((vector_size(32)));
using Avx512Vec = float __attribute__((vector_size(64)));
constexpr int kChunk = 32;  // neighbouring cells of a row searched together
// A longer search costs more than the lower envelopes of its lines (measured on forest maps with
// the AVX-512 build).
constexpr int kMaxSteps = 40;
// A search asks whether it is done every this many steps: asking costs more than a step, and the
// steps past the end change nothing. kMaxSteps + 1 is a step that asks, so a search falls back
// to the envelopes exactly where asking at every step would.
constexpr int kStepsPerTest = 4;
static_assert(kMaxSteps % kStepsPerTest == 0);

template <class Vec>
[[gnu::always_inline]] inline Vec splat(float x) {
  return Vec{} + x;
}
template <class Vec>
[[gnu::always_inline]] inline Vec load(const float* p) {
  Vec v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class Vec>
[[gnu::always_inline]] inline void store(float* p, Vec v) {
  std::memcpy(p, &v, sizeof v);
}
template <class Vec>
[[gnu::always_inline]] inline Vec vmin(Vec a, Vec b) {
  return a < b ? a : b;
}
template <class Vec>
[[gnu::always_inline]] inline Vec vmax(Vec a, Vec b) {
  return a > b ? a : b;
}
// The largest lane, by halving in registers (a comparison's lanes read back through memory
// stalled the searches).
[[gnu::always_inline]] inline float lane_max(Sse2Vec v) {
  v = vmax(v, __builtin_shufflevector(v, v, 2, 3, 0, 1));
  v = vmax(v, __builtin_shufflevector(v, v, 1, 0, 3, 2));
  return v[0];
}
[[gnu::always_inline]] inline float lane_max(Avx2Vec v) {
  using Half = Sse2Vec;
  return lane_max(vmax(Half(__builtin_shufflevector(v, v, 0, 1, 2, 3)), Half(__builtin_shufflevector(v, v, 4, 5, 6, 7))));
}
[[gnu::always_inline]] inline float lane_max(Avx512Vec v) {
  return lane_max(vmax(Avx2Vec(__builtin_shufflevector(v, v, 0, 1, 2, 3, 4, 5, 6, 7)),
                       Avx2Vec(__builtin_shufflevector(v, v, 8, 9, 10, 11, 12, 13, 14, 15))));
}

// One pass along an axis for kChunk neighbouring cells q of a row, from the signed squares V of
// the passes before: min over r on the axis of (q - r)^2 + (r on q's side ? |V[r]| : 0), a cell
// on the other side being its own nearest cell of that side. Searching outwards, the candidates
// at distance t are at least t^2: the search ends once t^2 reaches every cell's best.
template <class Vec>
class ChunkSearch {
  static constexpr int kVecLanes = int(sizeof(Vec) / sizeof(float));
  static constexpr int kVecs = kChunk / kVecLanes;

 public:
  // CELLS: the chunk's values; the outside layer is EDGE_SQUARED away from cells not on its side.
  [[gnu::always_inline]] ChunkSearch(const float* cells, float outside_side, float edge_squared)
      : cells_(cells) {
    for (int v = 0; v < kVecs; ++v) {
      const Vec value = load<Vec>(cells + v * kVecLanes);
      side_[v] = value < 0 ? splat<Vec>(-1) : splat<Vec>(1);
      const Vec edge = side_[v] != outside_side ? splat<Vec>(edge_squared) : splat<Vec>(kInf);
      best_[v] = vmin(value * side_[v], edge);
    }
  }

  // Searches the cells at CELLS[+-t * STRIDE], for t up to REACH_DOWN and REACH_UP. False,
  // leaving the result unfinished, when the search would take more than kMaxSteps steps.
  [[gnu::always_inline]] bool run(int64_t stride, int reach_down, int reach_up) {
    for (int t = 1; t <= std::max(reach_down, reach_up); ++t) {
      if ((t - 1) % kStepsPerTest == 0 && !open(float(t * t))) break;
      if (t > kMaxSteps) return false;
      if (t <= reach_down) relax(cells_ - t * stride, float(t * t));
      if (t <= reach_up) relax(cells_ + t * stride, float(t * t));
    }
    return true;
  }

  [[gnu::always_inline]] void store_signed(float* out) const {
    for (int v = 0; v < kVecs; ++v) store(out + v * kVecLanes, side_[v] * best_[v]);
  }

 private:
  [[gnu::always_inline]] bool open(float t_squared) const {
    Vec most = best_[0];
    for (int v = 1; v < kVecs; ++v) most = vmax(most, best_[v]);
    return lane_max(most) > t_squared;
  }
  // R[l]: the candidate at distance t on cell l's axis.
  [[gnu::always_inline]] void relax(const float* r, float t_squared) {
    const Vec t = splat<Vec>(t_squared);
    for (int v = 0; v < kVecs; ++v) {
      best_[v] = vmin(best_[v], vmax(side_[v] * load<Vec>(r + v * kVecLanes) + t, t));
    }
  }

  const float* cells_;
  Vec side_[kVecs];  // +1 or -1
  Vec best_[kVecs];
};

// The lower envelopes of one line: apexes, values and the first q where each parabola is lowest.
struct Envelope {
  std::vector<int32_t> apex, value, start;
  void reserve(int line_length) {  // a run's parabolas, the two bounds and a sentinel start
    apex.resize(line_length + 3);
    value.resize(line_length + 3);
    start.resize(line_length + 3);
  }
};

// The same pass for the run V[first, last) of cells on SIDE, in place: the lower envelope of the
// parabolas (q - r)^2 + |V[r]| and (q - r)^2 at the cells of the other side that bound the run
// (LEFT: first - 1, RIGHT: last), which nothing beyond them can undercut. Parabolas come with
// increasing apexes (Meijster, Roerdink & Hesselink's scan), so adding one needs one division.
void solve_run(float* v, int first, int last, bool left, bool right, float side, Envelope& e) {
  int32_t* apex = e.apex.data();
  int32_t* value = e.value.data();
  int32_t* start = e.start.data();
  int top = -1;
  auto square = [](int32_t x) { return x * x; };
  auto at = [&](int k, int32_t q) { return square(q - apex[k]) + value[k]; };
  auto add = [&](int32_t a, int32_t f) {
    // Drop the parabolas the new one undercuts where they begin.
    while (top >= 0 && at(top, start[top]) > square(start[top] - a) + f) --top;
    int32_t from = first;
    if (top >= 0) {
      // The first q from which the new one is strictly lower than the top one. The quotient is
      // at least the top one's start, so not negative: the division floors it.
      from = (square(a) - square(apex[top]) + f - value[top]) / (2 * (a - apex[top])) + 1;
      if (from >= last) return;
    }
    ++top;
    apex[top] = a;
    value[top] = f;
    start[top] = from;
  };
  if (left) add(first - 1, 0);
  for (int r = first; r < last; ++r) {
    const float magnitude = side * v[r];
    if (magnitude != kInf) add(r, int32_t(magnitude));
  }
  if (right) add(last, 0);
  if (top < 0) return;
  start[top + 1] = last;
  for (int k = 0; k <= top; ++k) {
    for (int q = start[k]; q < start[k + 1]; ++q) v[q] = side * float(at(k, q));
  }
}

// The pass for a whole line of signed squares, in place, one run of cells on one side at a time.
void solve_line(float* v, int n, float outside_side, Envelope& envelope) {
  for (int first = 0, last; first < n; first = last) {
    const bool negative = v[first] < 0;
    for (last = first + 1; last < n && (v[last] < 0) == negative;) ++last;
    const float side = negative ? -1.f : 1.f;
    const bool outside_bounds = side != outside_side;
    solve_run(v, first, last, first > 0 || outside_bounds, last < n || outside_bounds, side,
              envelope);
  }
}

// Kept per thread: fresh megabytes for every map cost more in page faults than the passes.
struct Scratch {
  std::vector<float> side;      // one slab: +1 for cells not in the set, -1 for those in it
  std::vector<float> along_y;   // after the pass along y, in the grid's order
  std::vector<float> along_yz;  // after the pass along z, each row between kChunk outside cells
  std::vector<float> line;
  Envelope envelope;
};

// The chunks that cover a row of N >= kChunk cells; the last one overlaps its predecessor.
int chunk_count(int n) { return (n + kChunk - 1) / kChunk; }
int chunk_start(int m, int n) { return std::min(m * kChunk, n - kChunk); }

// Along z, by lower envelopes, for the COUNT columns from IN (LAYER apart) to OUT (OUT_LAYER).
void solve_columns(const float* in, int64_t layer, float* out, int64_t out_layer, int nz,
                   int count, float outside_side, Scratch& s) {
  float* line = s.line.data();
  for (int l = 0; l < count; ++l) {
    for (int k = 0; k < nz; ++k) line[k] = in[k * layer + l];
    solve_line(line, nz, outside_side, s.envelope);
    for (int k = 0; k < nz; ++k) out[k * out_layer + l] = line[k];
  }
}

// The whole transform, searching in registers of Vec, for the builds below to inline.
template <class Vec>
[[gnu::always_inline]] inline void transform(const Eigen::Vector3i& size,
                                             const std::vector<CellState>& cells, StateSet set,
                                             bool outside_in_set, std::vector<float>& out) {
  if ((size.array() < 1).any() || (size.array() > kMaxGridSide).any() ||
      cells.size() != std::size_t(size.prod())) {
    throw std::invalid_argument(
        "signed_squared_distance_transform: grid size and cells do not match");
  }
  const int nx = size.x(), ny = size.y(), nz = size.z();
  const int64_t slab = int64_t(nx) * ny;
  const int padded_row = nx + 2 * kChunk;
  const int64_t padded_layer = int64_t(padded_row) * ny;
  const float outside_side = outside_in_set ? -1.f : 1.f;
  thread_local Scratch s;
  s.side.resize(slab);
  s.along_y.resize(cells.size());
  s.along_yz.resize(padded_layer * nz);
  s.line.resize(std::max({nx, ny, nz}));
  s.envelope.reserve(std::max({nx, ny, nz}));
  out.resize(cells.size());

  // Along y: the distance to the other side within the column, by one sweep each way, for the
  // columns of a slab together. (Selects rather than table lookups, and both operands computed
  // before selecting, let the compiler vectorise these loops.)
  float side_of[3];
  for (int state = 0; state < 3; ++state) side_of[state] = (set >> state) & 1 ? -1.f : 1.f;
  bool other_side_seen = false;  // a cell not on the outside's side
  for (int k = 0; k < nz; ++k) {
    const CellState* c = cells.data() + k * slab;
    float* side = s.side.data();
    for (int64_t i = 0; i < slab; ++i) {
      side[i] = c[i] == CellState::kUnknown ? side_of[0]
                : c[i] == CellState::kFree  ? side_of[1]
                                            : side_of[2];
    }
    other_side_seen = other_side_seen || std::any_of(side, side + slab, [&](float v) {
                        return v != outside_side;
                      });
    float* d = s.along_y.data() + k * slab;
    for (int i = 0; i < nx; ++i) d[i] = side[i] != outside_side ? 1.f : kInf;
    for (int j = 1; j < ny; ++j) {
      const float* below = side + (j - 1) * nx;
      const float* here = side + j * nx;
      const float* from = d + (j - 1) * nx;
      float* to = d + j * nx;
      for (int i = 0; i < nx; ++i) {
        const float longer = from[i] + 1.f;
        to[i] = here[i] == below[i] ? longer : 1.f;
      }
    }
    float* from_above = s.line.data();
    const float* top = side + slab - nx;
    for (int i = 0; i < nx; ++i) from_above[i] = top[i] != outside_side ? 1.f : kInf;
    for (int j = ny - 1; j >= 0; --j) {
      const float* here = side + j * nx;
      float* to = d + j * nx;
      if (j < ny - 1) {
        for (int i = 0; i < nx; ++i) {
          const float longer = from_above[i] + 1.f;
          from_above[i] = here[i] == here[i + nx] ? longer : 1.f;
        }
      }
      for (int i = 0; i < nx; ++i) {
        const float nearest = std::min(to[i], from_above[i]);
        to[i] = here[i] * nearest * nearest;
      }
    }
  }
  // Every cell, like the outside, on one side: none has a cell of the other side.
  if (!other_side_seen) {
    std::fill(out.begin(), out.end(), outside_side * kInf);
    return;
  }

  // Along z, for a chunk of columns at a time, or by lower envelopes where a search runs long.
  for (int j = 0; j < ny; ++j) {
    const float* in = s.along_y.data() + int64_t(j) * nx;
    float* to = s.along_yz.data() + int64_t(j) * padded_row + kChunk;
    if (nx < kChunk) {
      solve_columns(in, slab, to, padded_layer, nz, nx, outside_side, s);
      continue;
    }
    for (int m = 0; m < chunk_count(nx); ++m) {
      const int i0 = chunk_start(m, nx);
      bool searched = true;
      for (int k = 0; k < nz && searched; ++k) {
        const float edge = float(std::min(k + 1, nz - k));  // to the outside layer
        ChunkSearch<Vec> search(in + k * slab + i0, outside_side, edge * edge);
        searched = search.run(slab, k, nz - 1 - k);
        search.store_signed(to + k * padded_layer + i0);
      }
      if (!searched) {
        solve_columns(in + i0, slab, to + i0, padded_layer, nz, kChunk, outside_side, s);
      }
    }
  }

  // Along x, into OUT, for a chunk of a row at a time, or by lower envelopes for the row where a
  // search runs long. Outside cells pad the rows, so the searches read them like any other.
  for (int64_t row = 0; row < int64_t(ny) * nz; ++row) {
    float* in = s.along_yz.data() + row * padded_row + kChunk;
    std::fill(in - kChunk, in, outside_side * kInf);
    std::fill(in + nx, in + nx + kChunk, outside_side * kInf);
    float* to = out.data() + row * nx;
    bool searched = nx >= kChunk;
    for (int m = 0; searched && m < chunk_count(nx); ++m) {
      const int i0 = chunk_start(m, nx);
      ChunkSearch<Vec> search(in + i0, outside_side, kInf);
      searched = search.run(1, i0 + kChunk, nx - i0);
      search.store_signed(to + i0);
    }
    if (searched) continue;
    std::copy(in, in + nx, to);
    solve_line(to, nx, outside_side, s.envelope);
  }
}

// Flattened, so that the searches and the lower envelopes are built for each one's instructions.
[[gnu::flatten]] void transform_baseline(const Eigen::Vector3i& size,
                                         const std::vector<CellState>& cells, StateSet set,
                                         bool outside_in_set, std::vector<float>& out) {
  transform<Sse2Vec>(size, cells, set, outside_in_set, out);
}
[[gnu::flatten, gnu::target("avx2")]] void transform_avx2(const Eigen::Vector3i& size,
                                                          const std::vector<CellState>& cells,
                                                          StateSet set, bool outside_in_set,
                                                          std::vector<float>& out) {
  transform<Avx2Vec>(size, cells, set, outside_in_set, out);
}
[[gnu::flatten, gnu::target("avx512f")]] void transform_avx512(const Eigen::Vector3i& size,
                                                               const std::vector<CellState>& cells,
                                                               StateSet set, bool outside_in_set,
                                                               std::vector<float>& out) {
  transform<Avx512Vec>(size, cells, set, outside_in_set, out);
}

}  // namespace

void signed_squared_distance_transform(const Eigen::Vector3i& size,
                                       const std::vector<CellState>& cells, StateSet set,
                                       bool outside_in_set, std::vector<float>& out,
                                       cpu_build::Build build) {
  if (!cpu_build::runs_here(build)) {
    throw std::invalid_argument("signed_squared_distance_transform: the " +
                                cpu_build::build_name(build) + " build does not run on this CPU");
  }
  switch (build) {
    case cpu_build::Build::kBaseline: return transform_baseline(size, cells, set, outside_in_set, out);
    case cpu_build::Build::kAvx2: return transform_avx2(size, cells, set, outside_in_set, out);
    case cpu_build::Build::kAvx512: return transform_avx512(size, cells, set, outside_in_set, out);
  }
  throw std::invalid_argument("signed_squared_distance_transform: unknown build");
}

void signed_squared_distance_transform(const Eigen::Vector3i& size,
                                       const std::vector<CellState>& cells, StateSet set,
                                       bool outside_in_set, std::vector<float>& out) {
  static const cpu_build::Build chosen = cpu_build::chosen_build();
  signed_squared_distance_transform(size, cells, set, outside_in_set, out, chosen);
}

}  // namespace mpcde::local_map
