#include "detector.hpp"

#include "mpcde/runtime/module_main.hpp"

int main(int argc, char** argv) {
  return mpcde::module_main<mpcde::detector::Detector>(
      argc, argv, "detector", "Finds neighbouring drones in RGB images and locates them with depth.");
}
