#include "mpcde/detector/detector_module.hpp"

#include "mpcde/runtime/module_main.hpp"

int main(int argc, char** argv) {
  return mpcde::module_main<mpcde::detector::DetectorModule>(
      argc, argv, "detector", "Finds neighbouring drones in RGB images and locates them with depth.");
}
