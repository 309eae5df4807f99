// The numbers of the pick-and-place task, in one place: the physics every execution steps with, the hand
// heights of the nominal plan, and the judge's limits. The nominal runs, the sixteen cases and the avoidance
// loop all read them from here, so that "left alone, the case fails" and "corrected, the task succeeds" are
// measured against the same nominal execution and the same judge. Changing one changes the dataset's frames.
#pragma once

namespace h2rat::sim::cases {

// ---- Physics of every execution ----
// 1/120 s with 50 solver iterations: the dataset's cost is this physics; the nominal runs pass the same judge
// at the scene tests' 1/240 s and 80 too.
constexpr double kStepSeconds = 1.0 / 120.0;
constexpr int kSolverIterations = 50;
constexpr double kReadySettleSeconds = 0.05;  // after the arm is put at its ready pose, before the plan starts
constexpr double kRestSeconds = 1.0;          // after a plan ends, for everything to come to rest before judging
constexpr double kLongerRestSeconds = 2.0;    // the most a watched object may take beyond that to lie still
constexpr double kStillSpeed = 0.02;          // m/s: a watched object lying still
constexpr double kCorrectionSeconds = 45.0;   // the most the corrected rest of a task may take (avoidance)
constexpr double kMaxRunSeconds = 25.0;       // no execution runs longer; a stuck one must still end

// ---- The nominal plan (end_effector heights from the JACO2's geometry: palm 39 mm above end_effector,
// closed fingertips ~45 mm below) ----
constexpr double kCupGraspHeight = 0.075;     // above the cup's base: the fingers close round its upper half
constexpr double kCupReleaseHeight = 0.080;   // above the table where the cup is let go
constexpr double kGearGraspHeight = 0.055;    // above the gear's bottom face: the fingertips at its rim
constexpr double kGearReleaseHeight = 0.09;   // above the bin's rim: the hanging gear clears the walls
constexpr double kBottleGraspHeight = 0.10;   // above the bottle's base (a wrong object some cases pick)
constexpr double kApproachHeight = 0.14;      // above the grasp point before descending
constexpr double kCarryAboveSurface = 0.25;   // the hand above the table / bench top while carrying
constexpr double kCarryAboveBin = 0.16;       // ... and at least this far above the red bin's rim
constexpr double kBottleCarryAboveSurface = 0.35;
constexpr double kPlanSpeed = 0.7;            // fraction of the joint velocity limits; descend and lift at 0.6 of it
constexpr double kCloseAngle = 1.35;          // finger command that closes firmly on the object

// ---- The judge ----
constexpr double kSpillTiltDeg = 35.0;  // a cup filled to 80 % loses water past about this tilt
constexpr double kUprightDeg = 15.0;    // a cup standing on its base
constexpr double kRestSpeed = 0.05;     // m/s: at rest

}  // namespace h2rat::sim::cases
