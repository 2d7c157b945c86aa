#include "mpcde/scripted_pilot/scripted_pilot_module.hpp"

#include "mpcde/runtime/module_main.hpp"

int main(int argc, char** argv) {
  return mpcde::module_main<mpcde::scripted_pilot::ScriptedPilotModule>(
      argc, argv, "scripted_pilot", "Flies each mission as a straight line (no perception).");
}
