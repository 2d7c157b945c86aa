#include "mpcde/depth_mapper/depth_mapper_module.hpp"

#include "mpcde/runtime/module_main.hpp"

int main(int argc, char** argv) {
  return mpcde::module_main<mpcde::depth_mapper::DepthMapperModule>(
      argc, argv, "depth_mapper",
      "Depth images to a robot-centred occupancy window, published as LOCAL_MAP.");
}
