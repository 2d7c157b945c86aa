#include "mpcde/detector/box_detector.hpp"

#include "mpcde/detector/portable_net.hpp"

#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace mpcde::detector {
namespace {

constexpr double kLetterboxGrey = 114;  // YOLO's letterbox padding

// A byte's value as the network's input takes it, float(b / 255.0), looked up.
const std::array<float, 256> kUnitOfByte = [] {
  std::array<float, 256> unit{};
  for (int b = 0; b < 256; ++b) unit[b] = float(b / 255.0);
  return unit;
}();

// Where the image lies in the square input, rounded as Ultralytics' letterbox rounds (Python's
// round: half to even, as nearbyint in the default mode).
struct Letterbox {
  double scale;
  int width, height, left, top;

  Letterbox(int image_width, int image_height, int size)
      : scale(std::min(double(size) / image_width, double(size) / image_height)),
        width(int(std::nearbyint(image_width * scale))),
        height(int(std::nearbyint(image_height * scale))),
        left(int(std::nearbyint((size - width) / 2.0 - 0.1))),
        top(int(std::nearbyint((size - height) / 2.0 - 0.1))) {}
};

// Silences OpenCV's log while alive: a model that does not fit the input makes OpenCV log its
// shapes as errors, and the exception that follows says it all.
class QuietOpenCv {
 public:
  QuietOpenCv() : previous_(cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT)) {}
  ~QuietOpenCv() { cv::utils::logging::setLogLevel(previous_); }
  QuietOpenCv(const QuietOpenCv&) = delete;
  QuietOpenCv& operator=(const QuietOpenCv&) = delete;

 private:
  cv::utils::logging::LogLevel previous_;
};

std::string shape_of(const std::vector<int>& shape) {
  std::string s = "[";
  for (std::size_t d = 0; d < shape.size(); ++d) s += (d ? ", " : "") + std::to_string(shape[d]);
  return s + "]";
}

}  // namespace

std::string committed_model_path() { return MPCDE_DETECTOR_MODEL; }

double iou(const ImageBox& a, const ImageBox& b) {
  const double w = std::min(a.u_max, b.u_max) - std::max(a.u_min, b.u_min);
  const double h = std::min(a.v_max, b.v_max) - std::max(a.v_min, b.v_min);
  if (w <= 0 || h <= 0) return 0;
  const double area_a = double(a.u_max - a.u_min) * (a.v_max - a.v_min);
  const double area_b = double(b.u_max - b.u_min) * (b.v_max - b.v_min);
  return w * h / (area_a + area_b - w * h);
}

struct BoxDetector::Impl {
  BoxDetectorConfig config;
  std::unique_ptr<PortableNet> portable;  // engine "portable"
  cv::dnn::Net net;                       // engine "opencv"
  int num_classes = 0;
  int output_count = 0;  // N, the candidates
  cv::Mat canvas;  // the letterboxed input, reused (engine "opencv")
  cv::Mat opencv_output;

  explicit Impl(const BoxDetectorConfig& c) : config(c) {
    const std::string name = "detector model '" + config.model_path + "'";
    if (!std::filesystem::is_regular_file(config.model_path)) throw std::runtime_error(name + ": no such file");
    if (config.input_size <= 0) throw std::runtime_error(name + ": input_size must be positive");
    std::vector<int> shape;
    if (config.engine == "portable") {
      try {
        portable = std::make_unique<PortableNet>(config.model_path, config.input_size);
      } catch (const std::runtime_error& e) {
        const std::string why = e.what();
        if (why.rfind("not a readable", 0) == 0) throw std::runtime_error(name + ": " + why);
        throw std::runtime_error(name + ": does not run on a " + std::to_string(config.input_size) + " x " +
                                 std::to_string(config.input_size) + " input (" + why + ")");
      }
      shape = portable->output_shape();
    } else if (config.engine == "opencv") {
      shape = open_with_opencv(name);
    } else {
      throw std::runtime_error("detector engine '" + config.engine + "' is neither portable nor opencv");
    }
    if (shape.size() != 3 || shape[0] != 1 || shape[1] < 5) {
      throw std::runtime_error(name + ": output " + shape_of(shape) +
                               " is not [1, 4 + classes, N] floats (the YOLOv8 / YOLO11 export layout)");
    }
    num_classes = shape[1] - 4;
    output_count = shape[2];
  }

  std::vector<int> open_with_opencv(const std::string& name) {
    if (config.threads > 0) cv::setNumThreads(config.threads);
    try {
      net = cv::dnn::readNetFromONNX(config.model_path);
    } catch (const cv::Exception& e) {
      throw std::runtime_error(name + ": not a readable ONNX model (" + e.err + ")");
    }
    if (net.empty()) throw std::runtime_error(name + ": not a readable ONNX model");
    net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    cv::Mat output;
    try {
      const QuietOpenCv quiet;
      net.setInput(cv::Mat(std::vector<int>{1, 3, config.input_size, config.input_size}, CV_32F, cv::Scalar(0)));
      output = net.forward();
    } catch (const cv::Exception& e) {
      throw std::runtime_error(name + ": does not run on a " + std::to_string(config.input_size) + " x " +
                               std::to_string(config.input_size) + " input (" + e.err + ")");
    }
    if (output.type() != CV_32F) return {};
    return std::vector<int>(output.size.p, output.size.p + output.dims);
  }

  // The letterboxed image through the network: [1, 4 + classes, n], row-major. `image` is the
  // part `fit` places, already resized to it.
  const float* infer(const cv::Mat& image, const Letterbox& fit, bool bgr) {
    const int size = config.input_size;
    if (!portable) {
      cv::copyMakeBorder(image, canvas, fit.top, size - fit.height - fit.top, fit.left, size - fit.width - fit.left,
                         cv::BORDER_CONSTANT, cv::Scalar::all(kLetterboxGrey));
      net.setInput(cv::dnn::blobFromImage(canvas, 1 / 255.0, cv::Size(), cv::Scalar(), bgr, false));
      opencv_output = net.forward();
      return opencv_output.ptr<float>();
    }
    // The input's grey bands stay written while images keep their place (input_tag: the
    // letterbox's place, 16 bits each: a side of more floats is past the engine's limit).
    const int64_t place = int64_t(fit.left) | int64_t(fit.top) << 16 | int64_t(fit.width) << 32 |
                          int64_t(fit.height) << 48;
    if (portable->input_tag() != place) {
      const float grey = kUnitOfByte[std::size_t(kLetterboxGrey)];
      for (int c = 0; c < 3; ++c) {
        for (int y = 0; y < size; ++y) std::fill_n(portable->input_row(c, y), size, grey);
      }
      portable->input_tag() = place;
    }
    for (int y = 0; y < fit.height; ++y) {
      const uint8_t* row = image.ptr<uint8_t>(y);
      for (int c = 0; c < 3; ++c) {
        float* input = portable->input_row(bgr ? 2 - c : c, fit.top + y) + fit.left;  // the model takes RGB
        for (int x = 0; x < fit.width; ++x) input[x] = kUnitOfByte[row[3 * x + c]];
      }
    }
    return portable->forward().data();
  }

  std::vector<ImageBox> detect(const RgbView& image) {
    if (!image.data || image.width <= 0 || image.height <= 0) {
      throw std::invalid_argument("BoxDetector::detect: empty image");
    }
    const int size = config.input_size;
    const Letterbox fit(image.width, image.height, size);
    const cv::Mat source(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.data));
    cv::Mat resized = source;
    if (fit.width != image.width || fit.height != image.height) {
      cv::resize(source, resized, cv::Size(fit.width, fit.height), 0, 0, cv::INTER_LINEAR);
    }
    const float* attributes = infer(resized, fit, image.bgr);
    // Row r of the [1, 4 + classes, n] output holds attribute r of every candidate.
    const int n = output_count;
    std::vector<ImageBox> candidates;
    std::vector<cv::Rect2d> rects;  // shifted apart per class, so one NMS call keeps classes apart
    std::vector<float> scores;
    const double class_shift = 2.0 * (image.width + image.height);
    for (int k = 0; k < n; ++k) {
      int best = 0;
      for (int c = 1; c < num_classes; ++c) {
        if (attributes[(4 + c) * n + k] > attributes[(4 + best) * n + k]) best = c;
      }
      const float score = attributes[(4 + best) * n + k];
      if (!(score >= config.score_threshold)) continue;
      const double cx = attributes[k], cy = attributes[n + k];
      const double w = attributes[2 * n + k], h = attributes[3 * n + k];
      ImageBox b;
      b.u_min = float(std::clamp((cx - w / 2 - fit.left) / fit.scale, 0.0, double(image.width)));
      b.u_max = float(std::clamp((cx + w / 2 - fit.left) / fit.scale, 0.0, double(image.width)));
      b.v_min = float(std::clamp((cy - h / 2 - fit.top) / fit.scale, 0.0, double(image.height)));
      b.v_max = float(std::clamp((cy + h / 2 - fit.top) / fit.scale, 0.0, double(image.height)));
      if (!(b.u_max > b.u_min && b.v_max > b.v_min)) continue;  // wholly in the padding
      b.score = score;
      b.class_id = best;
      candidates.push_back(b);
      rects.emplace_back(b.u_min + best * class_shift, b.v_min, b.u_max - b.u_min, b.v_max - b.v_min);
      scores.push_back(score);
    }
    std::vector<int> kept;
    cv::dnn::NMSBoxes(rects, scores, float(config.score_threshold), float(config.nms_iou), kept);
    std::vector<ImageBox> boxes;
    for (int k : kept) boxes.push_back(candidates[k]);
    std::sort(boxes.begin(), boxes.end(), [](const ImageBox& a, const ImageBox& b) { return a.score > b.score; });
    return boxes;
  }
};

BoxDetector::BoxDetector(const BoxDetectorConfig& config) : impl_(std::make_unique<Impl>(config)) {}
BoxDetector::~BoxDetector() = default;
BoxDetector::BoxDetector(BoxDetector&&) noexcept = default;
BoxDetector& BoxDetector::operator=(BoxDetector&&) noexcept = default;

std::vector<ImageBox> BoxDetector::detect(const RgbView& image) { return impl_->detect(image); }
int BoxDetector::num_classes() const { return impl_->num_classes; }
const BoxDetectorConfig& BoxDetector::config() const { return impl_->config; }

}  // namespace mpcde::detector
