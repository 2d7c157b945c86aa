# The runtime every module and the simulator link: buses, module base, parameters, config
# reading, message helpers and the channel registry.
add_library(mpcde_runtime
  src/bus.cpp
  src/channels.cpp
  src/config.cpp
  src/inputs.cpp
  src/lcm_wire.cpp
  src/memory.cpp
  src/messages.cpp
  src/module.cpp
  src/params.cpp)
target_include_directories(mpcde_runtime PUBLIC include)
target_link_libraries(mpcde_runtime PUBLIC
  mpcde_lcmtypes mpcde_cpu_build Eigen3::Eigen yaml-cpp spdlog::spdlog CLI11::CLI11)

mpcde_add_test(runtime_test
  SOURCES test/config_test.cpp test/params_test.cpp test/module_test.cpp test/bus_test.cpp
          test/inputs_test.cpp test/memory_test.cpp test/lcm_wire_test.cpp
  LIBS mpcde_runtime)
