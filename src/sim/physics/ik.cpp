#include "sim/physics/ik.h"

#include <cmath>
#include <random>

namespace h2rat::sim {
namespace {

constexpr double kTwoPi = 6.283185307179586;

struct Attempt {
  ArmJoints q;
  double position_error;
  double orientation_error;
};

// Task-space error (position; orientation scaled by the weight) of q against the target.
Eigen::Matrix<double, 6, 1> task_error(const ArmKinematics& kin, const Eigen::Isometry3d& target, const ArmJoints& q,
                                       double weight, Attempt& a) {
  const Eigen::Isometry3d t = kin.tip_pose(q);
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = target.translation() - t.translation();
  e.tail<3>() = rotation_error(t.linear(), target.linear());
  a = {q, e.head<3>().norm(), e.tail<3>().norm()};
  e.tail<3>() *= weight;
  return e;
}

// Damped least squares with Levenberg-Marquardt damping: lambda shrinks while steps reduce the error and
// grows when they do not, so it is robust near singularities and still converges tightly away from them.
Attempt descend(const ArmKinematics& kin, const Eigen::Isometry3d& target, ArmJoints q, const IkOptions& o) {
  Attempt a{};
  Eigen::Matrix<double, 6, 1> e = task_error(kin, target, q, o.orientation_weight, a);
  double lambda = o.damping;
  for (int it = 0; it < o.max_iterations; ++it) {
    if (a.position_error < o.position_tolerance && a.orientation_error < o.orientation_tolerance) break;
    ArmJacobian j = kin.jacobian(q);
    j.bottomRows<3>() *= o.orientation_weight;
    const Eigen::Matrix<double, 6, 6> jjt = j * j.transpose() + lambda * lambda * Eigen::Matrix<double, 6, 6>::Identity();
    ArmJoints dq = j.transpose() * jjt.ldlt().solve(e);
    const double step = dq.cwiseAbs().maxCoeff();
    if (step > 0.3) dq *= 0.3 / step;  // keep the linearisation honest
    const ArmJoints trial = kin.clamp(q + dq);
    Attempt ta{};
    const Eigen::Matrix<double, 6, 1> te = task_error(kin, target, trial, o.orientation_weight, ta);
    if (te.squaredNorm() < e.squaredNorm()) {
      q = trial;
      e = te;
      a = ta;
      lambda = std::max(1e-4, lambda * 0.5);
    } else {
      lambda = std::min(1.0, lambda * 4.0);
    }
  }
  return a;
}

}  // namespace

IkResult solve_ik(const ArmKinematics& kin, const Eigen::Isometry3d& target, const ArmJoints& seed, const IkOptions& o) {
  IkResult best;
  std::mt19937 rng(o.random_seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double best_distance = 1e18;
  double best_failure = 1e18;
  int successes = 0;
  for (int attempt = 0; attempt <= o.restarts; ++attempt) {
    ArmJoints start = kin.clamp(seed);
    if (attempt > 0) {
      for (int j = 0; j < kArmDof; ++j) {
        const double lo = kin.continuous(j) ? seed[j] - kTwoPi / 2 : kin.lower(j);
        const double hi = kin.continuous(j) ? seed[j] + kTwoPi / 2 : kin.upper(j);
        start[j] = lo + (hi - lo) * unit(rng);
      }
    }
    Attempt a = descend(kin, target, start, o);
    ++best.attempts;
    const bool ok = a.position_error < o.position_tolerance && a.orientation_error < o.orientation_tolerance;
    if (!ok) {
      const double score = a.position_error + o.orientation_weight * a.orientation_error;
      if (!best.success && score < best_failure) {  // report the closest miss
        best_failure = score;
        best.q = a.q;
        best.position_error = a.position_error;
        best.orientation_error = a.orientation_error;
      }
      continue;
    }
    // Continuous joints: the same pose on the turn nearest the seed.
    for (int j = 0; j < kArmDof; ++j)
      if (kin.continuous(j)) a.q[j] = seed[j] + std::remainder(a.q[j] - seed[j], kTwoPi);
    const double distance = (a.q - seed).squaredNorm();
    if (!best.success || distance < best_distance) {
      best.success = true;
      best.q = a.q;
      best.position_error = a.position_error;
      best.orientation_error = a.orientation_error;
      best_distance = distance;
    }
    ++successes;
    // From the seed itself the solution is the nearest one; from random seeds, a few to choose from.
    if (attempt == 0 || successes >= 3) break;
  }
  return best;
}

}  // namespace h2rat::sim
