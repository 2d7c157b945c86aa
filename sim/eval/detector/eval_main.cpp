// mpcde-detector-eval: precision, recall and 3-D error of a model on held-out simulator renders.
#include "mpcde/cpu_build/baseline_libm.hpp"
#include "mpcde/eval/evaluation.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

int main(int argc, char** argv) {
  mpcde::cpu_build::use_baseline_libm(argv);
  using namespace mpcde::detector;
  CLI::App app{"Evaluates a detector model on simulator renders the training set does not contain.",
               "mpcde-detector-eval"};
  BoxDetectorConfig config;
  config.model_path = committed_model_path();
  LocalizerConfig localizer;
  EvaluationCriteria criteria;
  int images = 500;
  uint64_t seed = 999;
  app.add_option("--model", config.model_path, "ONNX model (default: the committed one)");
  app.add_option("--input-size", config.input_size, "the model's square input (pixels)");
  app.add_option("--score-threshold", config.score_threshold, "best class score a box needs");
  app.add_option("--images", images, "scenes to render")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "scene stream; training uses 1 (retrain.sh)");
  app.add_option("--max-distance", criteria.max_distance_m, "counted drones: at most this far (m)");
  app.add_option("--min-width", criteria.min_width_px, "counted drones: at least this wide (pixels)");
  CLI11_PARSE(app, argc, argv);
  if (seed == 1) std::cerr << "mpcde-detector-eval: warning: seed 1 is the training stream\n";

  try {
    BoxDetector detector(config);
    const EvaluationResult r = evaluate(detector, localizer, SceneSpec{}, seed, images, criteria);
    std::printf("images %d (seed %llu), counted drones %d (within %.1f m, >= %.0f px wide, not mostly hidden)\n",
                r.frames, static_cast<unsigned long long>(seed), r.counted_drones, criteria.max_distance_m,
                criteria.min_width_px);
    std::printf("true positives %d, false positives %d, false negatives %d\n", r.true_positives,
                r.false_positives, r.false_negatives);
    std::printf("precision %.4f, recall %.4f at IoU %.2f, score threshold %.2f\n", r.precision(), r.recall(),
                criteria.match_iou, config.score_threshold);
    std::printf("3-D position error: median %.3f m, 90th percentile %.3f m\n", r.position_error_quantile(0.5),
                r.position_error_quantile(0.9));
  } catch (const std::exception& e) {
    std::cerr << "mpcde-detector-eval: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
