#include "mpcde/tracker/tracker_module.hpp"

#include "mpcde/runtime/module_main.hpp"

int main(int argc, char** argv) {
  return mpcde::module_main<mpcde::tracker::TrackerModule>(
      argc, argv, "tracker", "Tracks and predicts neighbouring drones from their detections.");
}
