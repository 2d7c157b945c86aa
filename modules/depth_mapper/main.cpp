#include "depth_mapper.hpp"

#include "mpcde/runtime/module_main.hpp"

int main(int argc, char** argv) {
  return mpcde::module_main<mpcde::depth_mapper::DepthMapper>(
      argc, argv, "depth_mapper",
      "Depth images to a robot-centred occupancy window, published as LOCAL_MAP.");
}
