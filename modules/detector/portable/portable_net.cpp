#include "mpcde/detector/portable_net.hpp"

#include "conv_kernel.hpp"
#include "portable/onnx_subset.pb.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <sstream>
#include <tuple>
#include <stdexcept>

namespace mpcde::detector {
namespace {

using portable::ConvShape;
using portable::kChannelBlock;

// ONNX TensorProto data types read here.
constexpr int kFloat = 1, kInt32 = 6, kInt64 = 7, kDouble = 11;

[[noreturn]] void fail(const std::string& what) { throw std::runtime_error(what); }

std::string shape_text(const std::vector<int>& shape) {
  std::string s = "[";
  for (std::size_t d = 0; d < shape.size(); ++d) s += (d ? ", " : "") + std::to_string(shape[d]);
  return s + "]";
}

// A model whose weights and activations take more floats than this is refused (the committed
// model's take 1.6 M at 320 x 320).
constexpr long kMaxFloats = 1L << 26;

// Tiles of a Winograd convolution's band (about): their transformed values and sums stay in a
// core's cache.
constexpr int kBandTiles = 64;

// Stops counting past kMaxFloats, so that no product of dimensions overflows.
long element_count(const std::vector<int>& shape) {
  long n = 1;
  for (int d : shape) n = std::min(n * d, kMaxFloats + 1);
  return n;
}

// A tensor of the graph: its shape, and its values when they are known before the input.
struct Value {
  std::vector<int> shape;
  std::vector<float> data;  // a constant's; an activation's are in each Frame
  bool constant = false;
  // Zeros around each [H][W] plane of an activation that only convolutions read: their padding,
  // written once. Its data then holds planes of [H + 2 margin][W + 2 margin].
  int margin = 0;
  long floats = 0;  // an activation's, margins included
};

// What a run of the network writes: every activation (the input's rows among them), and the
// convolutions' scratch. A plan's frames are one per thread, shared by the nets of that plan.
struct Frame {
  std::vector<std::vector<float>> data;    // per value: an activation's
  std::vector<std::vector<float>> padded;  // per step: its input copied into its padding, when it has no margin for it
  std::vector<int> run_of_row;             // scratch of convolve(): rows of equal input share a number
  std::vector<float> transformed, products;  // scratch of a Winograd convolution's band
  std::vector<float> winograd_scratch;       // of its kernels' transforms
  int64_t input_tag = -1;
};

Value tensor_value(const onnx::TensorProto& t) {
  Value v;
  v.constant = true;
  for (int64_t d : t.dims()) {
    if (d < 0 || d > (1 << 24)) fail("tensor '" + t.name() + "' has a dimension of " + std::to_string(d));
    v.shape.push_back(int(d));
  }
  const long n = element_count(v.shape);
  if (n > kMaxFloats) fail("tensor '" + t.name() + "' is too large");
  const std::string& raw = t.raw_data();
  auto read_raw = [&](auto sample) {
    using T = decltype(sample);
    if (long(raw.size()) != n * long(sizeof(T))) fail("tensor '" + t.name() + "' holds a wrong number of bytes");
    for (long k = 0; k < n; ++k) {
      T x;
      std::memcpy(&x, raw.data() + k * sizeof(T), sizeof(T));  // little-endian, as the host
      v.data.push_back(float(x));
    }
  };
  auto read_field = [&](const auto& field) {
    if (long(field.size()) != n) fail("tensor '" + t.name() + "' holds a wrong number of values");
    for (auto x : field) v.data.push_back(float(x));
  };
  switch (t.data_type()) {
    case kFloat: raw.empty() ? read_field(t.float_data()) : read_raw(float{}); break;
    case kDouble: raw.empty() ? read_field(t.double_data()) : read_raw(double{}); break;
    case kInt32: raw.empty() ? read_field(t.int32_data()) : read_raw(int32_t{}); break;
    case kInt64: raw.empty() ? read_field(t.int64_data()) : read_raw(int64_t{}); break;
    default: fail("tensor '" + t.name() + "' has data type " + std::to_string(t.data_type()) + ", not a number type read here");
  }
  return v;
}

class Attributes {
 public:
  explicit Attributes(const onnx::NodeProto& node) : node_(node) {
    for (const auto& a : node.attribute()) by_name_[a.name()] = &a;
  }
  bool has(const std::string& name) const { return by_name_.count(name) > 0; }
  int64_t integer(const std::string& name, int64_t otherwise) const {
    const auto* a = find(name);
    return a ? a->i() : otherwise;
  }
  std::string text(const std::string& name, const std::string& otherwise) const {
    const auto* a = find(name);
    return a ? a->s() : otherwise;
  }
  std::vector<int> integers(const std::string& name, std::vector<int> otherwise) const {
    const auto* a = find(name);
    if (!a) return otherwise;
    std::vector<int> v;
    for (int64_t x : a->ints()) {
      if (x < -(1 << 24) || x > (1 << 24)) fail(where() + ": attribute " + name + " out of range");
      v.push_back(int(x));
    }
    return v;
  }
  const onnx::TensorProto* tensor(const std::string& name) const {
    const auto* a = find(name);
    return a && a->has_t() ? &a->t() : nullptr;
  }
  std::string where() const { return "node '" + node_.name() + "' (" + node_.op_type() + ")"; }

 private:
  const onnx::AttributeProto* find(const std::string& name) const {
    const auto it = by_name_.find(name);
    return it == by_name_.end() ? nullptr : it->second;
  }
  const onnx::NodeProto& node_;
  std::map<std::string, const onnx::AttributeProto*> by_name_;
};

float sigmoid(float x) { return float(1.0 / (1.0 + std::exp(-double(x)))); }

const portable::Kernels& kernels_of(cpu_build::Build build) {
  switch (build) {
    case cpu_build::Build::kBaseline: return portable::kernels_baseline;
    case cpu_build::Build::kAvx2: return portable::kernels_avx2;
    case cpu_build::Build::kAvx512: return portable::kernels_avx512;
  }
  throw std::invalid_argument("unknown kernel build");
}

}  // namespace

std::vector<std::string> PortableNet::operators() {
  return {"Add", "Concat", "Constant", "Conv", "Mul", "Relu", "Reshape", "Resize", "Sigmoid"};
}

struct PortableNet::Impl {
  // One node of the plan: its operator applied to values, by index.
  struct Step {
    std::string op;
    std::vector<int> inputs;
    int output = -1;
    // Conv
    ConvShape conv;
    int pad_top = 0, pad_left = 0, pad_bottom = 0, pad_right = 0;
    std::vector<float> weights, bias;  // packed per kChannelBlock
    // A 3 x 3 convolution of stride 1 and an even output by Winograd's F(2 x 2, 3 x 3)
    // (winograd_convolve), in bands of rows of tiles: its transformed weights, 16 planes of
    // [out_channels][in_channels].
    bool winograd = false;
    int band_rows = 0;
    std::vector<float> winograd_weights;
    // Resize (nearest, integer factors), Concat
    int scale_y = 1, scale_x = 1;
    int axis = 0;
  };

  const uint64_t id = next_id();  // this plan's, never another's
  const portable::Kernels& kernels;
  std::vector<Value> values;
  std::vector<Step> steps;
  int input = -1, output = -1;

  static std::shared_ptr<const Impl> plan_of(const std::string& bytes, int input_size, cpu_build::Build build);
  static Frame& frame_of(const std::shared_ptr<const Impl>& plan);
  static uint64_t next_id() {
    static std::atomic<uint64_t> ids{0};
    return ++ids;
  }

  Impl(const onnx::ModelProto& model, int input_size, cpu_build::Build build)
      : kernels(kernels_of(build)) {
    if (!cpu_build::runs_here(build)) fail("the " + cpu_build::build_name(build) + " kernels do not run on this CPU");
    if (!model.has_graph()) fail("not a readable ONNX model (no graph)");
    for (const auto& opset : model.opset_import()) {
      if (!opset.domain().empty() && opset.domain() != "ai.onnx") {
        fail("operator set '" + opset.domain() + "' is not one the portable engine runs");
      }
    }
    const onnx::GraphProto& graph = model.graph();

    std::map<std::string, int> by_name;
    long floats = 0;  // of every value, weights and activations
    auto define = [&](const std::string& name, Value v) {
      if (by_name.count(name)) fail("value '" + name + "' is defined twice");
      floats += element_count(v.shape);
      if (floats > kMaxFloats) fail("needs more than " + std::to_string(kMaxFloats) + " floats at value '" + name + "'");
      by_name[name] = int(values.size());
      values.push_back(std::move(v));
      return int(values.size()) - 1;
    };
    for (const auto& t : graph.initializer()) define(t.name(), tensor_value(t));
    for (const auto& i : graph.input()) {
      if (by_name.count(i.name())) continue;  // an initializer listed as an input
      if (input >= 0) fail("has more than one input");
      input = define(i.name(), Value{{1, 3, input_size, input_size}, {}, false});
    }
    if (input < 0) fail("has no input");
    if (graph.output_size() != 1) fail("has " + std::to_string(graph.output_size()) + " outputs, not one");

    for (const auto& node : graph.node()) {
      const Attributes attributes(node);
      if (!node.domain().empty() && node.domain() != "ai.onnx") fail(attributes.where() + ": domain '" + node.domain() + "'");
      const auto known = operators();
      if (std::find(known.begin(), known.end(), node.op_type()) == known.end()) {
        fail("operator " + node.op_type() + " (node '" + node.name() +
             "') is not one the portable engine runs; engine=opencv runs it, but then flights differ between CPUs");
      }
      if (node.output_size() != 1) fail(attributes.where() + ": " + std::to_string(node.output_size()) + " outputs");
      Step step;
      step.op = node.op_type();
      for (const auto& name : node.input()) {
        if (name.empty()) {
          step.inputs.push_back(-1);  // an optional input left out
          continue;
        }
        const auto it = by_name.find(name);
        if (it == by_name.end()) fail(attributes.where() + ": input '" + name + "' is not defined before it");
        step.inputs.push_back(it->second);
      }
      Value out = plan(step, attributes);
      step.output = define(node.output(0), std::move(out));
      const bool all_constant = std::all_of(step.inputs.begin(), step.inputs.end(),
                                            [&](int i) { return i < 0 || values[i].constant; });
      if (step.op == "Constant") continue;
      if (all_constant) {  // folded once here
        Value& folded = values[step.output];
        folded.constant = true;
        folded.data.resize(element_count(folded.shape));
        Frame scratch;
        std::vector<float> padded;
        run(step, scratch, folded.data, padded);
        continue;
      }
      steps.push_back(std::move(step));
    }
    const auto it = by_name.find(graph.output(0).name());
    if (it == by_name.end()) fail("output '" + graph.output(0).name() + "' is not computed");
    output = it->second;
    // A detector's output is computed from the image; these are not, and the frame keeps no copy of them.
    if (values[output].constant) fail("output '" + graph.output(0).name() + "' is a constant, not computed from the input");
    if (output == input) fail("output '" + graph.output(0).name() + "' is the input itself");
    fuse_relus();
    lay_out_activations();
  }

  // Which steps read each value; the graph's output counts as a reader (-1).
  std::vector<std::vector<int>> readers() const {
    std::vector<std::vector<int>> by_value(values.size());
    for (std::size_t k = 0; k < steps.size(); ++k) {
      for (int i : steps[k].inputs) {
        if (i >= 0) by_value[i].push_back(int(k));
      }
    }
    by_value[output].push_back(-1);
    return by_value;
  }

  // A Relu that alone reads a convolution is done in the convolution's store.
  void fuse_relus() {
    const auto by_value = readers();
    std::vector<bool> fused(steps.size(), false);
    for (Step& conv : steps) {
      if (conv.op != "Conv" || by_value[conv.output].size() != 1 || by_value[conv.output][0] < 0) continue;
      const int reader = by_value[conv.output][0];
      if (steps[reader].op != "Relu") continue;
      conv.conv.relu = true;
      conv.output = steps[reader].output;
      fused[reader] = true;
    }
    std::vector<Step> kept;
    for (std::size_t k = 0; k < steps.size(); ++k) {
      if (!fused[k]) kept.push_back(std::move(steps[k]));
    }
    steps = std::move(kept);
  }

  // An activation (or the input) that only convolutions read gets a margin as wide as their
  // widest padding, so that they read it in place; every activation gets its memory.
  void lay_out_activations() {
    const auto by_value = readers();
    std::vector<bool> produced(values.size(), false), by_conv(values.size(), false);
    produced[input] = by_conv[input] = true;
    for (const Step& step : steps) {
      produced[step.output] = true;
      by_conv[step.output] = step.op == "Conv";
    }
    for (std::size_t v = 0; v < values.size(); ++v) {
      Value& value = values[v];
      if (value.constant || !produced[v]) continue;
      bool only_convs = by_conv[v] && value.shape.size() == 4;
      int margin = 0;
      for (int reader : by_value[v]) {
        if (reader < 0 || steps[reader].op != "Conv" || steps[reader].inputs[0] != int(v)) {
          only_convs = false;
          break;
        }
        const Step& r = steps[reader];
        margin = std::max({margin, r.pad_top, r.pad_left, r.pad_bottom, r.pad_right});
      }
      // A margin wider than the limit allows (a lopsided padding) is left out: its readers copy.
      const long with_margin = only_convs ? element_count({value.shape[0], value.shape[1], value.shape[2] + 2 * margin,
                                                           value.shape[3] + 2 * margin})
                                          : kMaxFloats + 1;
      value.margin = with_margin <= kMaxFloats ? margin : 0;
      value.floats = value.margin > 0 ? with_margin : element_count(value.shape);
    }
  }

  // A frame with every activation's memory, zeros in its margins.
  std::unique_ptr<Frame> new_frame() const {
    auto frame = std::make_unique<Frame>();
    frame->data.resize(values.size());
    for (std::size_t v = 0; v < values.size(); ++v) frame->data[v].assign(std::size_t(values[v].floats), 0.f);
    frame->padded.resize(steps.size());
    return frame;
  }

  // A value's numbers: a constant's, or an activation's in the frame.
  const std::vector<float>& data(const Frame& frame, int v) const {
    return values[v].constant ? values[v].data : frame.data[std::size_t(v)];
  }

  static bool needs_padding(const Step& step) {
    return step.pad_top > 0 || step.pad_left > 0 || step.pad_bottom > 0 || step.pad_right > 0;
  }

  const Value& at(const Step& step, std::size_t k, const Attributes& a) const {
    if (k >= step.inputs.size() || step.inputs[k] < 0) fail(a.where() + ": input " + std::to_string(k) + " missing");
    return values[step.inputs[k]];
  }

  // Checks the node, fills the step's parameters and returns its output's shape (and values, for
  // a Constant).
  Value plan(Step& step, const Attributes& a) {
    const std::string& op = step.op;
    Value out;
    if (op == "Constant") {
      const onnx::TensorProto* t = a.tensor("value");
      if (!t) fail(a.where() + ": only a tensor 'value' is read");
      return tensor_value(*t);
    }
    if (op == "Relu" || op == "Sigmoid") {
      out.shape = at(step, 0, a).shape;
      return out;
    }
    if (op == "Add" || op == "Mul") {
      const Value &x = at(step, 0, a), &y = at(step, 1, a);
      if (x.shape != y.shape && element_count(x.shape) != 1 && element_count(y.shape) != 1) {
        fail(a.where() + ": shapes " + shape_text(x.shape) + " and " + shape_text(y.shape) +
             " are neither equal nor one a single value");
      }
      out.shape = element_count(x.shape) == 1 ? y.shape : x.shape;
      return out;
    }
    if (op == "Conv") return plan_conv(step, a);
    if (op == "Resize") {
      const Value& x = at(step, 0, a);
      if (x.shape.size() != 4) fail(a.where() + ": input " + shape_text(x.shape) + " is not NCHW");
      if (a.text("mode", "nearest") != "nearest" ||
          a.text("coordinate_transformation_mode", "half_pixel") != "asymmetric" ||
          a.text("nearest_mode", "round_prefer_floor") != "floor") {
        fail(a.where() + ": only nearest with asymmetric coordinates and floor is run");
      }
      std::vector<float> scale;
      if (step.inputs.size() > 2 && step.inputs[2] >= 0 && !values[step.inputs[2]].data.empty()) {
        scale = values[step.inputs[2]].data;
      } else if (step.inputs.size() > 3 && step.inputs[3] >= 0) {
        const Value& sizes = values[step.inputs[3]];
        for (std::size_t d = 0; d < sizes.data.size() && d < 4; ++d) scale.push_back(sizes.data[d] / x.shape[d]);
      }
      if (scale.size() != 4 || scale[0] != 1 || scale[1] != 1 || !(scale[2] >= 1 && scale[2] <= 64) ||
          !(scale[3] >= 1 && scale[3] <= 64) ||
          scale[2] != std::floor(scale[2]) || scale[3] != std::floor(scale[3])) {
        fail(a.where() + ": only constant whole scale factors of height and width are run");
      }
      step.scale_y = int(scale[2]);
      step.scale_x = int(scale[3]);
      out.shape = {x.shape[0], x.shape[1], x.shape[2] * step.scale_y, x.shape[3] * step.scale_x};
      return out;
    }
    if (op == "Reshape") {
      const Value &x = at(step, 0, a), &target = at(step, 1, a);
      if (!target.constant) fail(a.where() + ": the shape is not a constant");
      long known = 1;
      int unknown = -1;
      for (std::size_t d = 0; d < target.data.size(); ++d) {
        const float entry = target.data[d];
        if (!(entry >= -1 && entry <= kMaxFloats)) fail(a.where() + ": shape entry " + std::to_string(entry));
        int n = int(entry);
        if (n == 0 && d < x.shape.size()) n = x.shape[d];
        if (n == -1 && unknown < 0) {
          unknown = int(d);
        } else if (n <= 0) {
          fail(a.where() + ": shape entry " + std::to_string(n));
        } else {
          known *= n;
        }
        out.shape.push_back(n);
      }
      if (unknown >= 0 && known > 0) out.shape[unknown] = int(element_count(x.shape) / known);
      if (element_count(out.shape) != element_count(x.shape)) {
        fail(a.where() + ": " + shape_text(x.shape) + " cannot become " + shape_text(out.shape));
      }
      return out;
    }
    if (op == "Concat") {
      const Value& first = at(step, 0, a);
      const int rank = int(first.shape.size());
      int axis = int(a.integer("axis", 0));
      if (axis < 0) axis += rank;
      if (axis < 0 || axis >= rank) fail(a.where() + ": axis out of range");
      step.axis = axis;
      out.shape = first.shape;
      out.shape[axis] = 0;
      for (std::size_t k = 0; k < step.inputs.size(); ++k) {
        std::vector<int> s = at(step, k, a).shape;
        if (int(s.size()) != rank) fail(a.where() + ": inputs of different rank");
        out.shape[axis] += s[axis];
        s[axis] = out.shape[axis];
        if (s != out.shape) fail(a.where() + ": shapes differ off the axis");
      }
      return out;
    }
    fail(a.where() + ": not planned");  // operators() and this function list the same operators
  }

  Value plan_conv(Step& step, const Attributes& a) {
    const Value &x = at(step, 0, a), &w = at(step, 1, a);
    if (x.shape.size() != 4 || x.shape[0] != 1) fail(a.where() + ": input " + shape_text(x.shape) + " is not [1, C, H, W]");
    if (!w.constant || w.shape.size() != 4) fail(a.where() + ": weights are not a constant [M, C, kH, kW]");
    if (a.integer("group", 1) != 1) fail(a.where() + ": grouped convolution is not run");
    if (a.text("auto_pad", "NOTSET") != "NOTSET") fail(a.where() + ": auto_pad is not run");
    const std::vector<int> dilations = a.integers("dilations", {1, 1});
    if (dilations != std::vector<int>{1, 1}) fail(a.where() + ": dilated convolution is not run");
    const std::vector<int> strides = a.integers("strides", {1, 1});
    const std::vector<int> pads = a.integers("pads", {0, 0, 0, 0});
    if (strides.size() != 2 || strides[0] < 1 || strides[1] < 1 || pads.size() != 4 ||
        *std::min_element(pads.begin(), pads.end()) < 0) {
      fail(a.where() + ": strides or pads are not those of a 2-D convolution");
    }
    const int out_channels = w.shape[0];
    if (w.shape[1] != x.shape[1]) {
      fail(a.where() + ": weights " + shape_text(w.shape) + " do not fit input " + shape_text(x.shape));
    }
    ConvShape& s = step.conv;
    s.in_channels = x.shape[1];
    s.in_height = x.shape[2] + pads[0] + pads[2];
    s.in_width = x.shape[3] + pads[1] + pads[3];
    s.out_channels = out_channels;
    s.kernel_height = w.shape[2];
    s.kernel_width = w.shape[3];
    s.stride_y = strides[0];
    s.stride_x = strides[1];
    if (s.in_height < s.kernel_height || s.in_width < s.kernel_width) {
      fail(a.where() + ": kernel larger than its input " + shape_text(x.shape));
    }
    if (element_count({s.in_channels, s.in_height, s.in_width}) > kMaxFloats) {
      fail(a.where() + ": its padded input needs more than " + std::to_string(kMaxFloats) + " floats");
    }
    s.out_height = (s.in_height - s.kernel_height) / s.stride_y + 1;
    s.out_width = (s.in_width - s.kernel_width) / s.stride_x + 1;
    step.pad_top = pads[0];
    step.pad_left = pads[1];
    step.pad_bottom = pads[2];
    step.pad_right = pads[3];
    step.winograd = s.kernel_height == 3 && s.kernel_width == 3 && s.stride_y == 1 && s.stride_x == 1 &&
                    s.out_height % 2 == 0 && s.out_width % 2 == 0;

    const int blocks = (out_channels + kChannelBlock - 1) / kChannelBlock;
    const int taps = s.in_channels * s.kernel_height * s.kernel_width;
    step.weights.assign(std::size_t(blocks) * taps * kChannelBlock, 0.f);
    step.bias.assign(std::size_t(blocks) * kChannelBlock, 0.f);
    for (int m = 0; m < out_channels; ++m) {
      for (int t = 0; t < taps; ++t) {
        step.weights[(std::size_t(m / kChannelBlock) * taps + t) * kChannelBlock + m % kChannelBlock] =
            w.data[std::size_t(m) * taps + t];
      }
    }
    if (step.inputs.size() > 2 && step.inputs[2] >= 0) {
      const Value& b = values[step.inputs[2]];
      if (!b.constant || element_count(b.shape) != out_channels) fail(a.where() + ": bias is not a constant [M]");
      std::copy(b.data.begin(), b.data.end(), step.bias.begin());
    }
    if (step.winograd) plan_winograd(step, w.data);
    Value out;
    out.shape = {1, out_channels, s.out_height, s.out_width};
    return out;
  }

  // Winograd's F(2 x 2, 3 x 3) (Lavin and Gray, 2016; conv_kernel.hpp): the weights' transform
  // G g G^T, taken in double.
  static void plan_winograd(Step& step, const std::vector<float>& w) {
    const ConvShape& s = step.conv;
    step.band_rows = std::max(1, kBandTiles / portable::tile_pitch(s));
    if (16 * band_run(step) * (s.in_channels + s.out_channels) > kMaxFloats) {
      step.winograd = false;  // the direct sum needs no room
      return;
    }
    const long set = long(s.out_channels) * s.in_channels;  // one of the 16
    step.winograd_weights.assign(16 * set, 0.f);
    constexpr double G[4][3] = {{1, 0, 0}, {0.5, 0.5, 0.5}, {0.5, -0.5, 0.5}, {0, 0, 1}};
    for (int m = 0; m < s.out_channels; ++m) {
      for (int c = 0; c < s.in_channels; ++c) {
        const float* g = w.data() + (long(m) * s.in_channels + c) * 9;
        double Gg[4][3] = {};
        for (int r = 0; r < 4; ++r) {
          for (int k = 0; k < 3; ++k) {
            for (int j = 0; j < 3; ++j) Gg[r][k] += G[r][j] * g[j * 3 + k];
          }
        }
        for (int r = 0; r < 4; ++r) {
          for (int q = 0; q < 4; ++q) {
            double u = 0;
            for (int k = 0; k < 3; ++k) u += Gg[r][k] * G[q][k];
            step.winograd_weights[(r * 4 + q) * set + long(m) * s.in_channels + c] = float(u);
          }
        }
      }
    }
  }

  // The band of output rows from `row` on: up to band_rows rows of tiles, and the input under them.
  static ConvShape band_of(const Step& step, const ConvShape& s, int row) {
    ConvShape band = s;
    band.out_height = std::min(2 * step.band_rows, s.out_height - row);
    band.in_height = band.out_height + 2;
    return band;
  }

  // The run of tiles of the first band, the fullest.
  static long band_run(const Step& step) { return portable::tile_run(band_of(step, step.conv, 0)); }

  // s: the convolution with its input's and output's strides; source and out at their first
  // value. A band of rows of tiles at a time, so that its transformed values and sums stay in the
  // cache between the three passes.
  void winograd_convolve(const Step& step, const ConvShape& s, const float* source, float* out, Frame& frame) const {
    const ConvShape first = band_of(step, s, 0);  // the fullest band
    const long most = portable::tile_run(first);
    if (long(frame.transformed.size()) < 16 * most * s.in_channels) frame.transformed.resize(16 * most * s.in_channels);
    if (long(frame.products.size()) < 16 * most * s.out_channels) frame.products.resize(16 * most * s.out_channels);
    const long scratch = std::max(portable::winograd_input_scratch(first), portable::winograd_output_scratch(first));
    if (long(frame.winograd_scratch.size()) < scratch) frame.winograd_scratch.resize(scratch);
    for (int row = 0; row < s.out_height; row += 2 * step.band_rows) {
      const ConvShape band = band_of(step, s, row);
      const long run = portable::tile_run(band);
      const long v_plane = run * s.in_channels, m_plane = run * s.out_channels;
      kernels.winograd_input(band, source + row * s.in_row, frame.transformed.data(), v_plane,
                             frame.winograd_scratch.data());
      kernels.winograd_sums(band, frame.transformed.data(), v_plane, step.winograd_weights.data(),
                            frame.products.data(), m_plane);
      kernels.winograd_output(band, frame.products.data(), m_plane, step.bias.data(), out + row * s.out_row,
                              frame.winograd_scratch.data());
    }
  }

  // The step, its output to `result` (the output value's numbers); `padded`: its scratch.
  void run(const Step& step, Frame& frame, std::vector<float>& result, std::vector<float>& padded) const {
    float* out = result.data();
    const long n = long(result.size());
    auto in = [&](std::size_t k) -> const std::vector<float>& { return data(frame, step.inputs[k]); };
    auto shape_of_input = [&](std::size_t k) -> const std::vector<int>& { return values[step.inputs[k]].shape; };
    if (step.op == "Relu") {
      const float* x = in(0).data();
      for (long i = 0; i < n; ++i) out[i] = x[i] > 0 ? x[i] : 0.f;
    } else if (step.op == "Sigmoid") {
      const float* x = in(0).data();
      for (long i = 0; i < n; ++i) out[i] = sigmoid(x[i]);
    } else if (step.op == "Add" || step.op == "Mul") {
      const std::vector<float>&x = in(0), &y = in(1);
      // One operand may be a single value; the loops are apart so that each is vectorised.
      const float* a = x.data();
      const float* b = y.data();
      const bool add = step.op == "Add";
      if (x.size() == 1) {
        for (long i = 0; i < n; ++i) out[i] = add ? a[0] + b[i] : a[0] * b[i];
      } else if (y.size() == 1) {
        for (long i = 0; i < n; ++i) out[i] = add ? a[i] + b[0] : a[i] * b[0];
      } else if (add) {
        for (long i = 0; i < n; ++i) out[i] = a[i] + b[i];
      } else {
        for (long i = 0; i < n; ++i) out[i] = a[i] * b[i];
      }
    } else if (step.op == "Conv") {
      convolve(step, values[step.inputs[0]], in(0), values[step.output], result, padded, frame);
    } else if (step.op == "Resize") {
      const std::vector<int>& x = shape_of_input(0);
      const int h = x[2], w = x[3], oh = h * step.scale_y, ow = w * step.scale_x;
      for (int c = 0; c < x[1]; ++c) {
        for (int y = 0; y < oh; ++y) {
          const float* row = in(0).data() + (long(c) * h + y / step.scale_y) * w;
          float* o = out + (long(c) * oh + y) * ow;
          for (int xi = 0; xi < w; ++xi) std::fill_n(o + xi * step.scale_x, step.scale_x, row[xi]);
        }
      }
    } else if (step.op == "Reshape") {
      std::copy(in(0).begin(), in(0).end(), out);
    } else if (step.op == "Concat") {
      const std::vector<int>& shape = values[step.output].shape;
      long outer = 1, inner = 1;
      for (int d = 0; d < step.axis; ++d) outer *= shape[d];
      for (std::size_t d = step.axis + 1; d < shape.size(); ++d) inner *= shape[d];
      long offset = 0;
      for (std::size_t k = 0; k < step.inputs.size(); ++k) {
        const long run_length = long(shape_of_input(k)[step.axis]) * inner;
        for (long o = 0; o < outer; ++o) {
          std::copy_n(in(k).data() + o * run_length, run_length, out + o * shape[step.axis] * inner + offset);
        }
        offset += run_length;
      }
    }
  }

  // The convolution, reading its input in place where it has a margin for the padding. By
  // Winograd's transform where the step says so; otherwise by direct sums, and an output row
  // whose input rows equal those of the row above (the letterbox's grey bands) is the same sum
  // of the same products: it is copied, not computed.
  void convolve(const Step& step, const Value& x, const std::vector<float>& x_data, const Value& y,
                std::vector<float>& y_data, std::vector<float>& padded, Frame& frame) const {
    ConvShape s = step.conv;
    const int height = x.shape[2], width = x.shape[3];
    const float* source;
    if (x.margin > 0 || !needs_padding(step)) {
      s.in_row = width + 2 * x.margin;
      s.in_plane = s.in_row * (height + 2 * x.margin);
      source = x_data.data() + (x.margin - step.pad_top) * s.in_row + (x.margin - step.pad_left);
    } else {
      s.in_row = s.in_width;
      s.in_plane = long(s.in_height) * s.in_width;
      if (padded.empty()) padded.assign(s.in_channels * s.in_plane, 0.f);  // its zeros stay
      for (int c = 0; c < s.in_channels; ++c) {
        for (int row = 0; row < height; ++row) {
          std::copy_n(x_data.data() + (long(c) * height + row) * width, width,
                      padded.data() + c * s.in_plane + (row + step.pad_top) * s.in_row + step.pad_left);
        }
      }
      source = padded.data();
    }
    s.out_row = s.out_width + 2 * y.margin;
    s.out_plane = s.out_row * (s.out_height + 2 * y.margin);
    float* out = y_data.data() + y.margin * s.out_row + y.margin;
    if (step.winograd) return winograd_convolve(step, s, source, out, frame);

    std::vector<int>& run_of_row = frame.run_of_row;

    run_of_row.assign(s.in_height, 0);
    for (int r = 1; r < s.in_height; ++r) {
      bool same = true;
      for (int c = 0; c < s.in_channels && same; ++c) {
        const float* row = source + c * s.in_plane + r * s.in_row;
        same = std::memcmp(row, row - s.in_row, sizeof(float) * s.in_width) == 0;
      }
      run_of_row[r] = run_of_row[r - 1] + (same ? 0 : 1);
    }
    auto repeats_row_above = [&](int row) {
      if (row == 0) return false;
      for (int ky = 0; ky < s.kernel_height; ++ky) {
        if (run_of_row[row * s.stride_y + ky] != run_of_row[(row - 1) * s.stride_y + ky]) return false;
      }
      return true;
    };
    int first_computed = 0;
    for (int row = 0; row < s.out_height; ++row) {
      if (!repeats_row_above(row)) continue;
      kernels.conv(s, source, step.weights.data(), step.bias.data(), out, first_computed, row);
      for (int m = 0; m < s.out_channels; ++m) {
        float* plane = out + m * s.out_plane;
        std::copy_n(plane + (row - 1) * s.out_row, s.out_width, plane + row * s.out_row);
      }
      first_computed = row + 1;
    }
    kernels.conv(s, source, step.weights.data(), step.bias.data(), out, first_computed, s.out_height);
  }

  float* input_row(Frame& frame, int channel, int y) const {
    const Value& in = values[input];
    if (channel < 0 || channel >= in.shape[1] || y < 0 || y >= in.shape[2]) {
      fail("no input row " + std::to_string(y) + " of channel " + std::to_string(channel));
    }
    const int row = in.shape[3] + 2 * in.margin;
    return frame.data[std::size_t(input)].data() +
           (long(channel) * (in.shape[2] + 2 * in.margin) + y + in.margin) * row + in.margin;
  }

  const std::vector<float>& forward(Frame& frame) const {
    for (std::size_t k = 0; k < steps.size(); ++k) {
      run(steps[k], frame, frame.data[std::size_t(steps[k].output)], frame.padded[k]);
    }
    return frame.data[std::size_t(output)];
  }
};

namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream bytes;
  if (!in || !(bytes << in.rdbuf())) fail("not a readable ONNX model");
  return bytes.str();
}

onnx::ModelProto parse_model(const std::string& bytes) {
  onnx::ModelProto model;
  if (!model.ParseFromString(bytes)) fail("not a readable ONNX model");
  return model;
}

}  // namespace

// Nets of the same model bytes, input size and kernels share one plan: read-only, so that the
// weights are in memory (and the caches) once, however many nets run it.
std::shared_ptr<const PortableNet::Impl> PortableNet::Impl::plan_of(const std::string& bytes, int input_size,
                                                                    cpu_build::Build build) {
  using Key = std::tuple<std::string, int, int>;
  static std::mutex mutex;
  static std::map<Key, std::weak_ptr<const Impl>> plans;
  Key key{bytes, input_size, int(build)};
  {
    const std::lock_guard<std::mutex> lock(mutex);
    const auto it = plans.find(key);
    if (it != plans.end()) {
      if (auto plan = it->second.lock()) return plan;
    }
  }
  auto plan = std::make_shared<const Impl>(parse_model(bytes), input_size, build);
  const std::lock_guard<std::mutex> lock(mutex);
  for (auto it = plans.begin(); it != plans.end();) it = it->second.expired() ? plans.erase(it) : std::next(it);
  plans[std::move(key)] = plan;
  return plan;
}

// A plan's frame on the calling thread: the nets of one plan take turns in it, so that its
// activations stay in the caches from one net's run to the next (six drones' detectors in one
// process ran 12 % slower per frame each with frames of their own).
Frame& PortableNet::Impl::frame_of(const std::shared_ptr<const Impl>& plan) {
  struct Entry {
    std::weak_ptr<const Impl> plan;
    std::unique_ptr<Frame> frame;
  };
  thread_local std::vector<Entry> frames;
  thread_local uint64_t last_id = 0;  // the plan last asked for, and its frame (input_row is asked per row)
  thread_local Frame* last_frame = nullptr;
  if (plan->id == last_id) return *last_frame;
  auto same = [&](const Entry& e) { return !e.plan.owner_before(plan) && !plan.owner_before(e.plan); };
  auto it = std::find_if(frames.begin(), frames.end(), same);
  if (it == frames.end()) {
    frames.erase(std::remove_if(frames.begin(), frames.end(), [](const Entry& e) { return e.plan.expired(); }),
                 frames.end());
    frames.push_back({plan, plan->new_frame()});
    it = frames.end() - 1;
  }
  last_id = plan->id;
  last_frame = it->frame.get();
  return *last_frame;
}

PortableNet::PortableNet(const std::string& path, int input_size, cpu_build::Build build)
    : impl_(Impl::plan_of(read_file(path), input_size, build)) {}
PortableNet::PortableNet(FromBytes, const std::string& bytes, int input_size, cpu_build::Build build)
    : impl_(Impl::plan_of(bytes, input_size, build)) {}
PortableNet::~PortableNet() = default;
PortableNet::PortableNet(PortableNet&&) noexcept = default;
PortableNet& PortableNet::operator=(PortableNet&&) noexcept = default;

const std::vector<float>& PortableNet::forward(const std::vector<float>& input) {
  const std::vector<int>& shape = impl_->values[impl_->input].shape;
  if (long(input.size()) != element_count(shape)) {
    fail("input of " + std::to_string(input.size()) + " values, not " + shape_text(shape));
  }
  Frame& frame = Impl::frame_of(impl_);
  frame.input_tag = -1;  // every row written anew
  const int channels = shape[1], height = shape[2], width = shape[3];
  for (int c = 0; c < channels; ++c) {
    for (int y = 0; y < height; ++y) {
      std::copy_n(input.data() + (long(c) * height + y) * width, width, impl_->input_row(frame, c, y));
    }
  }
  return impl_->forward(frame);
}
float* PortableNet::input_row(int channel, int y) { return impl_->input_row(Impl::frame_of(impl_), channel, y); }
int64_t& PortableNet::input_tag() { return Impl::frame_of(impl_).input_tag; }
const std::vector<float>& PortableNet::forward() { return impl_->forward(Impl::frame_of(impl_)); }
const std::vector<int>& PortableNet::output_shape() const { return impl_->values[impl_->output].shape; }

}  // namespace mpcde::detector
