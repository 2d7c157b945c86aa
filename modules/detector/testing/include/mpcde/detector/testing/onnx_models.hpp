// Small ONNX models built in code, for the engine's tests and its fuzzer's seeds.
#pragma once

#include "portable/onnx_subset.pb.h"

#include <string>
#include <vector>

namespace mpcde::detector::test_models {

inline onnx::TensorProto float_tensor(const std::string& name, const std::vector<int>& shape,
                                      const std::vector<float>& values) {
  onnx::TensorProto t;
  t.set_name(name);
  t.set_data_type(1);  // FLOAT
  for (int d : shape) t.add_dims(d);
  t.set_raw_data(std::string(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float)));
  return t;
}

inline onnx::NodeProto& add_node(onnx::GraphProto& graph, const std::string& op, const std::vector<std::string>& inputs,
                                 const std::string& output) {
  onnx::NodeProto& node = *graph.add_node();
  node.set_op_type(op);
  node.set_name(output);
  for (const auto& i : inputs) node.add_input(i);
  node.add_output(output);
  return node;
}

inline void add_ints(onnx::NodeProto& node, const std::string& name, const std::vector<int>& values) {
  auto* a = node.add_attribute();
  a->set_name(name);
  for (int v : values) a->add_ints(v);
}

inline void add_int(onnx::NodeProto& node, const std::string& name, int64_t value) {
  auto* a = node.add_attribute();
  a->set_name(name);
  a->set_i(value);
}

inline void add_text(onnx::NodeProto& node, const std::string& name, const std::string& value) {
  auto* a = node.add_attribute();
  a->set_name(name);
  a->set_s(value);
}

struct Conv {
  int in_channels, out_channels, kernel, stride, pad;
};

// Input "x", one node OP (a Conv's attributes) with weights w and bias b, output "y".
inline onnx::ModelProto one_conv(const Conv& c, const std::vector<float>& w, const std::vector<float>& b,
                                 const std::string& op = "Conv") {
  onnx::ModelProto model;
  onnx::GraphProto& graph = *model.mutable_graph();
  graph.add_input()->set_name("x");
  graph.add_output()->set_name("y");
  *graph.add_initializer() = float_tensor("w", {c.out_channels, c.in_channels, c.kernel, c.kernel}, w);
  *graph.add_initializer() = float_tensor("b", {c.out_channels}, b);
  onnx::NodeProto& node = add_node(graph, op, {"x", "w", "b"}, "y");
  add_ints(node, "kernel_shape", {c.kernel, c.kernel});
  add_ints(node, "strides", {c.stride, c.stride});
  add_ints(node, "pads", {c.pad, c.pad, c.pad, c.pad});
  return model;
}

// Every operator the engine runs, on an input [1, 3, S, S] with S even: a strided Conv, Relu,
// nearest Resize back to S, Add, Sigmoid, Mul by a Constant, Reshape to [1, 4, S^2] and Concat.
inline onnx::ModelProto every_operator() {
  const Conv c{3, 4, 3, 2, 1};
  std::vector<float> w(4 * 3 * 9), b(4);
  for (std::size_t k = 0; k < w.size(); ++k) w[k] = float(int(k % 7) - 3) / 8;
  for (std::size_t k = 0; k < b.size(); ++k) b[k] = float(k) / 4;
  onnx::ModelProto model = one_conv(c, w, b);
  onnx::GraphProto& graph = *model.mutable_graph();
  graph.mutable_output(0)->set_name("out");
  graph.mutable_node(0)->set_output(0, "conv");
  add_node(graph, "Relu", {"conv"}, "relu");
  *graph.add_initializer() = float_tensor("scales", {4}, {1, 1, 2, 2});
  onnx::NodeProto& resize = add_node(graph, "Resize", {"relu", "", "scales"}, "up");
  add_text(resize, "mode", "nearest");
  add_text(resize, "coordinate_transformation_mode", "asymmetric");
  add_text(resize, "nearest_mode", "floor");
  add_node(graph, "Add", {"up", "up"}, "sum");
  add_node(graph, "Sigmoid", {"sum"}, "score");
  onnx::NodeProto& half = add_node(graph, "Constant", {}, "half");
  auto* value = half.add_attribute();
  value->set_name("value");
  *value->mutable_t() = float_tensor("", {}, {0.5f});
  add_node(graph, "Mul", {"score", "half"}, "scaled");
  onnx::TensorProto shape;
  shape.set_name("shape");
  shape.set_data_type(7);  // INT64
  for (int64_t d : {1, 4, -1}) shape.add_int64_data(d);
  shape.add_dims(3);
  *graph.add_initializer() = shape;
  add_node(graph, "Reshape", {"scaled", "shape"}, "flat");
  add_int(add_node(graph, "Concat", {"flat", "flat"}, "out"), "axis", 2);
  return model;
}

}  // namespace mpcde::detector::test_models
