// Joint-space trajectories for the arm: a piecewise-linear path through joint waypoints, timed so that no
// joint exceeds its velocity limit (times a speed fraction) and the path speed ramps up and down with a
// bounded acceleration (a trapezoid along the path), so that carried objects are not jerked.
#pragma once

#include <vector>

#include "sim/physics/kinematics.h"

namespace h2rat::sim {

class JointTrajectory {
 public:
  JointTrajectory() = default;
  // `velocity_limits` in rad/s; `speed` in (0, 1] scales them; `ramp_time` is how long the path speed takes
  // to go from rest to full speed. Throws std::invalid_argument on an empty path or bad numbers.
  JointTrajectory(std::vector<ArmJoints> waypoints, const ArmJoints& velocity_limits, double speed = 1.0,
                  double ramp_time = 0.4);

  bool empty() const { return waypoints_.empty(); }
  double duration() const { return duration_; }
  // Set-point position and velocity at time t (clamped to [0, duration]).
  void sample(double t, ArmJoints& q, ArmJoints& qd) const;
  const std::vector<ArmJoints>& waypoints() const { return waypoints_; }

 private:
  double path_parameter(double t, double& rate) const;  // s(t) in [0, length_] and ds/dt

  std::vector<ArmJoints> waypoints_;
  std::vector<double> s_;  // cumulative path parameter at each waypoint (seconds at full speed)
  double length_ = 0.0;
  double ramp_ = 0.4;
  double duration_ = 0.0;
};

}  // namespace h2rat::sim
