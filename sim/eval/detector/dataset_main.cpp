// mpcde-detector-dataset: labelled simulator renders for training, in the YOLO directory layout.
//   OUT/images/NNNNNN.ppm  RGB, the simulator's RGB resolution
//   OUT/labels/NNNNNN.txt  "0 cx cy w h" per drone to detect, normalised to the image size
//   OUT/ignore/NNNNNN.txt  the same for drones a trainer should neither reward nor punish:
//                          mostly hidden, or only a few pixels
#include "mpcde/cpu_build/baseline_libm.hpp"
#include "mpcde/eval/scene_sampler.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace {

using mpcde::detector::SceneSpec;

// Fewer visible pixels than this and the drone is a speck: not something to teach.
constexpr int kMinLabelPixels = 8;

void write_ppm(const std::filesystem::path& path, const mpcde::sim::RgbFrame& frame) {
  std::ofstream out(path, std::ios::binary);
  out << "P6\n" << frame.width << " " << frame.height << "\n255\n";
  out.write(reinterpret_cast<const char*>(frame.rgb.data()), std::streamsize(frame.rgb.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

void write_box(std::ofstream& out, const mpcde::sim::DroneBox& b, const mpcde::sim::RgbFrame& frame) {
  char line[96];
  std::snprintf(line, sizeof line, "0 %.6f %.6f %.6f %.6f\n", 0.5 * (b.u_min + b.u_max) / frame.width,
                0.5 * (b.v_min + b.v_max) / frame.height, (b.u_max - b.u_min) / frame.width,
                (b.v_max - b.v_min) / frame.height);
  out << line;
}

}  // namespace

int main(int argc, char** argv) {
  mpcde::cpu_build::use_baseline_libm(argv);
  CLI::App app{"Renders labelled images of drones from the simulator (YOLO layout, PPM images).",
               "mpcde-detector-dataset"};
  std::string out_dir;
  int images = 0;
  uint64_t seed = 1;
  app.add_option("--out", out_dir, "output directory")->required();
  app.add_option("--images", images, "number of images")->required()->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "scene stream (evaluation uses others)");
  CLI11_PARSE(app, argc, argv);

  try {
    const std::filesystem::path root(out_dir);
    for (const char* sub : {"images", "labels", "ignore"}) std::filesystem::create_directories(root / sub);
    const SceneSpec spec;
    for (int i = 0; i < images; ++i) {
      const auto scene = mpcde::detector::sample_scene(spec, seed, i);
      const auto frame = mpcde::detector::render_rgb(spec, scene);
      char stem[16];
      std::snprintf(stem, sizeof stem, "%06d", i);
      write_ppm(root / "images" / (std::string(stem) + ".ppm"), frame);
      std::ofstream labels(root / "labels" / (std::string(stem) + ".txt"));
      std::ofstream ignore(root / "ignore" / (std::string(stem) + ".txt"));
      for (const auto& box : frame.drones) {
        const bool teach = !mpcde::detector::mostly_hidden(box) && box.visible_pixels >= kMinLabelPixels;
        write_box(teach ? labels : ignore, box, frame);
      }
      if ((i + 1) % 500 == 0) std::cerr << "mpcde-detector-dataset: " << i + 1 << "/" << images << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "mpcde-detector-dataset: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
