// Cost of the simulator's inner loop per drone: one controller evaluation and one model step.
#include "mpcde/sim/controller.hpp"

#include <benchmark/benchmark.h>

#include <cmath>

namespace {

using mpcde::sim::AttitudeCommand;
using mpcde::sim::ControllerGains;
using mpcde::sim::Quadrotor;
using mpcde::sim::QuadrotorParams;
using mpcde::sim::Setpoint;
using mpcde::sim::TrackingController;

constexpr double kDt = 0.002;

// A circle of radius 2 m at 1 m/s, so every branch of the controller and the model does work.
Setpoint circle(double t) {
  const double w = 0.5;
  const double c = std::cos(w * t);
  const double s = std::sin(w * t);
  Setpoint sp;
  sp.position = {2 * c, 2 * s, 2};
  sp.velocity = {-2 * w * s, 2 * w * c, 0};
  sp.acceleration = {-2 * w * w * c, -2 * w * w * s, 0};
  sp.jerk = {2 * w * w * w * s, -2 * w * w * w * c, 0};
  sp.yaw = w * t;
  sp.yaw_rate = w;
  return sp;
}

void BM_ControllerAndModelStep(benchmark::State& state) {
  const QuadrotorParams params;
  Quadrotor quad(params, Quadrotor::hovering_at({2, 0, 2}, 0, params));
  const TrackingController controller(ControllerGains{}, params);
  double t = 0;
  for (auto _ : state) {
    quad.step(kDt, controller.compute(quad.state(), circle(t)));
    t += kDt;
  }
  benchmark::DoNotOptimize(quad.state().position);
}
BENCHMARK(BM_ControllerAndModelStep);

void BM_Controller(benchmark::State& state) {
  const QuadrotorParams params;
  const TrackingController controller(ControllerGains{}, params);
  const auto hover = Quadrotor::hovering_at({2, 0, 2}, 0, params);
  const Setpoint sp = circle(1.0);
  for (auto _ : state) benchmark::DoNotOptimize(controller.compute(hover, sp));
}
BENCHMARK(BM_Controller);

void BM_ModelStep(benchmark::State& state) {
  const QuadrotorParams params;
  Quadrotor quad(params, Quadrotor::hovering_at({0, 0, 0}, 0, params));
  // Tilted and turning, so the lag, the rate limits and the drag all act.
  const AttitudeCommand cmd{params.gravity * 1.2,
                            Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX())), 0.5};
  for (auto _ : state) quad.step(kDt, cmd);
  benchmark::DoNotOptimize(quad.state().position);
}
BENCHMARK(BM_ModelStep);

}  // namespace
