// Drone boxes in an RGB image from an ONNX object detector in the YOLOv8 / YOLO11 export layout
// (one output [1, 4 + classes, N]: centre-x, centre-y, width, height in input pixels, then the
// class scores), run by the portable engine (portable_net.hpp: the same boxes on every CPU) or by
// OpenCV's DNN module. OpenCV stays out of this header: it compiles slowly.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace mpcde::detector {

struct ImageBox {
  float u_min = 0, v_min = 0, u_max = 0, v_max = 0;  // pixel edges in the image (not the input)
  float score = 0;
  int class_id = 0;

  float centre_u() const { return 0.5f * (u_min + u_max); }
  float centre_v() const { return 0.5f * (v_min + v_max); }
};

double iou(const ImageBox& a, const ImageBox& b);

// Row-major, interleaved 8-bit colour.
struct RgbView {
  const uint8_t* data = nullptr;
  int width = 0, height = 0;
  bool bgr = false;  // channel order blue, green, red
};

struct BoxDetectorConfig {
  std::string model_path;
  int input_size = 320;          // pixels, the square input the model was exported for
  double score_threshold = 0.5;  // best class score a box needs
  double nms_iou = 0.5;          // boxes of one class overlapping a better one more are dropped
  int threads = 1;               // OpenCV's worker threads (a per-process setting); 0: all cores
  // "portable": PortableNet, bit-identical on every x86-64 CPU, for the operators of plain conv
  // nets; "opencv": OpenCV's DNN, any operator it knows, with results that depend on the CPU.
  std::string engine = "portable";
};

// The model trained on simulator renders that ships in model/ (absolute path, fixed at build time).
std::string committed_model_path();

class BoxDetector {
 public:
  // Loads the model and runs it once: throws std::runtime_error, naming the file, when it is
  // missing or unreadable, does not run at input_size, or has another output layout.
  explicit BoxDetector(const BoxDetectorConfig& config);
  ~BoxDetector();
  BoxDetector(BoxDetector&&) noexcept;
  BoxDetector& operator=(BoxDetector&&) noexcept;

  // Letterboxes the image into the square input as YOLO training does (aspect kept, grey 114
  // padding, RGB scaled to 0..1), runs the model, thresholds, and suppresses overlaps per class.
  // Boxes come back in image pixels, best first.
  std::vector<ImageBox> detect(const RgbView& image);

  int num_classes() const;
  const BoxDetectorConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mpcde::detector
