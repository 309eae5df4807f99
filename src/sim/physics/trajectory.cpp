#include "sim/physics/trajectory.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace h2rat::sim {

JointTrajectory::JointTrajectory(std::vector<ArmJoints> waypoints, const ArmJoints& velocity_limits, double speed,
                                 double ramp_time)
    : waypoints_(std::move(waypoints)), ramp_(ramp_time) {
  if (waypoints_.empty()) throw std::invalid_argument("joint trajectory: no waypoints");
  if (!(speed > 0.0 && speed <= 1.0)) throw std::invalid_argument("joint trajectory: speed must be in (0, 1]");
  if (!(ramp_time > 0.0)) throw std::invalid_argument("joint trajectory: ramp time must be positive");
  for (int j = 0; j < kArmDof; ++j)
    if (!(velocity_limits[j] > 0.0)) throw std::invalid_argument("joint trajectory: velocity limits must be positive");
  s_.assign(waypoints_.size(), 0.0);
  for (size_t i = 1; i < waypoints_.size(); ++i) {
    // The segment's duration at full path speed: the slowest joint at its (scaled) limit sets it.
    const ArmJoints dq = (waypoints_[i] - waypoints_[i - 1]).cwiseAbs();
    const double segment = (dq.array() / (velocity_limits.array() * speed)).maxCoeff();
    s_[i] = s_[i - 1] + segment;
  }
  length_ = s_.back();
  // Trapezoid in s: accelerate at 1/ramp to rate 1, cruise, decelerate; a triangle if the path is short.
  if (length_ >= ramp_) {
    duration_ = length_ + ramp_;
  } else {
    duration_ = 2.0 * std::sqrt(length_ * ramp_);
  }
}

double JointTrajectory::path_parameter(double t, double& rate) const {
  t = std::clamp(t, 0.0, duration_);
  const double accel = 1.0 / ramp_;
  if (length_ >= ramp_) {
    if (t < ramp_) {
      rate = accel * t;
      return 0.5 * accel * t * t;
    }
    if (t <= duration_ - ramp_) {
      rate = 1.0;
      return 0.5 * ramp_ + (t - ramp_);
    }
    const double left = duration_ - t;
    rate = accel * left;
    return length_ - 0.5 * accel * left * left;
  }
  const double half = 0.5 * duration_;
  if (t < half) {
    rate = accel * t;
    return 0.5 * accel * t * t;
  }
  const double left = duration_ - t;
  rate = accel * left;
  return length_ - 0.5 * accel * left * left;
}

void JointTrajectory::sample(double t, ArmJoints& q, ArmJoints& qd) const {
  if (waypoints_.size() == 1 || length_ <= 0.0) {
    q = waypoints_.back();
    qd.setZero();
    return;
  }
  double rate = 0.0;
  const double s = std::clamp(path_parameter(t, rate), 0.0, length_);
  size_t i = std::upper_bound(s_.begin(), s_.end(), s) - s_.begin();
  i = std::clamp<size_t>(i, 1, waypoints_.size() - 1);
  const double span = s_[i] - s_[i - 1];
  if (span <= 0.0) {
    q = waypoints_[i];
    qd.setZero();
    return;
  }
  const double f = (s - s_[i - 1]) / span;
  q = waypoints_[i - 1] + f * (waypoints_[i] - waypoints_[i - 1]);
  qd = (waypoints_[i] - waypoints_[i - 1]) / span * rate;
}

}  // namespace h2rat::sim
