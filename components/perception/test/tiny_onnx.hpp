#pragma once
// Writes tiny, valid ONNX models by hand (protobuf wire format), so the YOLO
// backend's load, input check, inference and decoding run for real without a
// trained network or the onnx Python package.
//
// The model: input "images" [1, 2, in_h, in_w] -> Conv (weights 0, bias =
// `head`, kernel = stride = `stride`) -> Reshape to `out_shape`. Every anchor
// therefore outputs the same (cx, cy, w, h, scores...) = head.
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace swarmsight::perception::testing {

class Pb {
 public:
  Pb& varint(uint64_t v) {
    while (v >= 0x80) {
      s_.push_back(static_cast<char>((v & 0x7f) | 0x80));
      v >>= 7;
    }
    s_.push_back(static_cast<char>(v));
    return *this;
  }
  Pb& i(int field, int64_t v) { return key(field, 0).varint(static_cast<uint64_t>(v)); }
  Pb& bytes(int field, const std::string& b) {
    key(field, 2).varint(b.size());
    s_ += b;
    return *this;
  }
  Pb& msg(int field, const Pb& m) { return bytes(field, m.s_); }
  const std::string& str() const { return s_; }

 private:
  Pb& key(int field, int wt) { return varint(static_cast<uint64_t>(field) << 3 | wt); }
  std::string s_;
};

inline Pb tensor_f(const std::string& name, const std::vector<int64_t>& dims, const std::vector<float>& v) {
  Pb t;
  for (int64_t d : dims) t.i(1, d);
  t.i(2, 1);  // FLOAT
  t.bytes(8, name);
  t.bytes(9, std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float)));
  return t;
}
inline Pb tensor_i64(const std::string& name, const std::vector<int64_t>& v) {
  Pb t;
  t.i(1, static_cast<int64_t>(v.size()));
  t.i(2, 7);  // INT64
  t.bytes(8, name);
  t.bytes(9, std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(int64_t)));
  return t;
}
inline Pb value_info(const std::string& name, const std::vector<int64_t>& dims) {
  Pb shape;
  for (int64_t d : dims) shape.msg(1, Pb().i(1, d));
  Pb tensor;
  tensor.i(1, 1).msg(2, shape);
  return Pb().bytes(1, name).msg(2, Pb().msg(1, tensor));
}
inline Pb ints_attr(const std::string& name, const std::vector<int64_t>& v) {
  Pb a;
  a.bytes(1, name);
  for (int64_t x : v) a.i(8, x);
  a.i(20, 7);  // INTS
  return a;
}

inline std::string tiny_yolo_model(int in_w, int in_h, int stride, const std::vector<float>& head,
                                   const std::vector<int64_t>& out_shape) {
  const int64_t c_out = static_cast<int64_t>(head.size());
  Pb conv;
  conv.bytes(1, "images").bytes(1, "W").bytes(1, "B").bytes(2, "feat").bytes(3, "conv").bytes(4, "Conv");
  conv.msg(5, ints_attr("kernel_shape", {stride, stride})).msg(5, ints_attr("strides", {stride, stride}));
  Pb reshape;
  reshape.bytes(1, "feat").bytes(1, "shape").bytes(2, "output0").bytes(3, "reshape").bytes(4, "Reshape");
  Pb graph;
  graph.msg(1, conv).msg(1, reshape).bytes(2, "tiny_yolo");
  graph.msg(5, tensor_f("W", {c_out, 2, stride, stride}, std::vector<float>(c_out * 2 * stride * stride, 0.0f)));
  graph.msg(5, tensor_f("B", {c_out}, head));
  graph.msg(5, tensor_i64("shape", out_shape));
  graph.msg(11, value_info("images", {1, 2, in_h, in_w}));
  graph.msg(12, value_info("output0", out_shape));
  Pb model;
  model.i(1, 7).bytes(2, "swarmsight-test").msg(7, graph).msg(8, Pb().i(2, 13));
  return model.str();
}

/// A square in x in model in the layout of a YOLOv8 export: [1, col.size(),
/// anchors] with the anchors of the stride 8, 16, 32 grids (21 at 32 x 32),
/// every anchor outputting `col` (one in x in convolution, bias = the rows
/// repeated per anchor, reshaped row-major).
inline std::string tiny_yolo_uniform_model(int in, const std::vector<float>& col) {
  int64_t anchors = 0;
  for (int s = 8; s <= 32; s *= 2) anchors += static_cast<int64_t>((in + s - 1) / s) * ((in + s - 1) / s);
  std::vector<float> head;
  for (float v : col) head.insert(head.end(), static_cast<size_t>(anchors), v);
  return tiny_yolo_model(in, in, in, head, {1, static_cast<int64_t>(col.size()), anchors});
}

inline void write_file(const std::string& path, const std::string& content) {
  std::ofstream(path, std::ios::binary) << content;
}

}  // namespace swarmsight::perception::testing
