#include "mpcde/flight_bridge/flight_bridge_module.hpp"

#include "mpcde/runtime/module_main.hpp"

int main(int argc, char** argv) {
  return mpcde::module_main<mpcde::flight_bridge::FlightBridgeModule>(
      argc, argv, "flight_bridge", "Samples the trajectory and yaw plan into flight setpoints.");
}
