#pragma once
// The input limits of the robot world (design.md §5.4, issue 19). Box2D computes in float and its
// assertions abort the process, so everything a file, an option or a call can set is checked
// against these bounds before Box2D sees it; a value outside them is a std::invalid_argument
// (Python: ValueError) that names the field, the value and the allowed range. Nothing is clamped.
#include <cstddef>

namespace rapidadapt::limits {

// Every coordinate an arena or a call sets (walls, obstacles, wanderer positions, the start, the
// bounds, regions, World::place) lies in [-kMaxCoordinate, kMaxCoordinate] metres: at 1 km a
// float still resolves 0.06 mm, far below a sub-step's travel.
inline constexpr double kMaxCoordinate = 1000.0;
// A body (robot or wanderer) that gets farther than this from the origin (an arena without
// enclosing walls) stops the world: World::advance throws std::runtime_error.
inline constexpr double kMaxRuntimeCoordinate = 2.0 * kMaxCoordinate;
// Wall and obstacle edges shorter than this are degenerate: a "segment" wall that short is
// refused, and polygon/polyline points that repeat their predecessor within it are dropped.
inline constexpr double kMinEdge = 1e-3;
// Wanderers are octagons of this circumradius (Box2D welds polygon vertices closer than 2.5 mm).
inline constexpr double kMinWandererRadius = 0.02;
inline constexpr double kMaxWandererRadius = 100.0;
// The robot's footprint (WorldConfig length and width).
inline constexpr double kMinRobotSize = 0.02;
inline constexpr double kMaxRobotSize = 100.0;
// Speeds (robot behaviors, drive(), wanderers) and turn rates, in magnitude; also no body may
// move more than kMaxStepTranslation in one physics sub-step nor turn more than kMaxStepRotationDeg
// (Box2D's b2_maxTranslation / b2_maxRotation, beyond which it would silently slow the body).
inline constexpr double kMaxSpeed = 50.0;             // m/s
inline constexpr double kMaxTurnRateDeg = 3600.0;     // deg/s
inline constexpr double kMaxStepTranslation = 2.0;    // m per sub-step
inline constexpr double kMaxStepRotationDeg = 90.0;   // deg per sub-step
// Sensors: range and mount offsets.
inline constexpr double kMaxSensorRange = 1000.0;  // m
inline constexpr double kMaxMountOffset = 100.0;   // m, |x| and |y| of a mount in the robot frame
// Counts: static edges (wall segments plus obstacle edges; world construction is near-linear in
// them), points of one polygon or polyline, wanderers, robot positions kept for render().
inline constexpr std::size_t kMaxStaticEdges = 100000;
inline constexpr std::size_t kMaxOutlinePoints = 10000;
inline constexpr std::size_t kMaxWanderers = 1000;
inline constexpr std::size_t kMaxTrailCapacity = 10000000;
inline constexpr int kMaxSolverIterations = 1000;  // velocity and position iterations
// An arena file is read only if it is a regular file of at most this many bytes.
inline constexpr std::size_t kMaxArenaFileBytes = std::size_t(64) << 20;

}  // namespace rapidadapt::limits
