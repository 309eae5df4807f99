// Inverse kinematics of the arm's 6-joint chain to a full end_effector pose (position and orientation),
// by damped least squares from the given seed, then from seeded random restarts; joint limits are enforced
// at every iteration, and continuous joints are wrapped to the turn nearest the seed (least motion).
#pragma once

#include <cstdint>

#include "sim/physics/kinematics.h"

namespace h2rat::sim {

struct IkOptions {
  int max_iterations = 200;
  double position_tolerance = 2e-4;     // m
  double orientation_tolerance = 2e-3;  // rad
  double damping = 0.03;                // DLS lambda (in the weighted task space)
  double orientation_weight = 0.2;      // m per rad: how much an orientation error counts against position
  int restarts = 16;                    // random seeds tried after the given seed fails
  std::uint32_t random_seed = 1;        // restarts are reproducible
};

struct IkResult {
  bool success = false;
  ArmJoints q = ArmJoints::Zero();
  double position_error = 0.0;     // m
  double orientation_error = 0.0;  // rad
  int attempts = 0;
};

// `target` is the end_effector frame in the arm's base frame.
IkResult solve_ik(const ArmKinematics& kinematics, const Eigen::Isometry3d& target, const ArmJoints& seed,
                  const IkOptions& options = {});

}  // namespace h2rat::sim
