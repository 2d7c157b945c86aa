#include "flight_bridge.hpp"

#include "mpcde/runtime/module_main.hpp"

int main(int argc, char** argv) {
  return mpcde::module_main<mpcde::flight_bridge::FlightBridge>(
      argc, argv, "flight_bridge", "Samples the trajectory and yaw plan into flight setpoints.");
}
