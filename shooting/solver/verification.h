// Independent re-verification of a multiple-shooting solution (docs/methods.md §M4, and
// docs/box.md §B6 for multi-arc extremals): every segment is integrated again from its node at
// a tolerance 100× tighter than the solve, and every equation of the shooting system is
// recomputed from those integrations (also those a symmetry made redundant in the solve),
// together with the drift of H, the energy by two routes, the leg-box violation, and for
// constrained extremals the sign of every multiplier. Single shooting cannot do this job here:
// near the elastica the flow amplifies perturbations ~1e7 over one period.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "nauplius/core/stop_token.h"
#include "nauplius/shooting/problem/arc_structure.h"
#include "nauplius/shooting/problem/shooting_problem.h"

namespace nauplius::shooting {

// Acceptance tolerances for "converged" (all relative in the sense of ResidualScales).
inline constexpr double kVerifiedResidual = 1e-8;          // every equation
inline constexpr double kVerifiedHamiltonianDrift = 1e-8;  // max |H(t) − H(0)| / max(H(0), 1e-12)
inline constexpr double kVerifiedEnergyAgreement = 1e-8;   // |∫|u|² − 2HT| / max(E, 1e-12)
inline constexpr double kBoxTolerance = 1e-9;              // leg-box distance with --box
// A multiplier counts as having the right sign down to −this × its scale (max(1, |p|)):
// multipliers of a verified extremal carry the residual's error, ~1e-10.
inline constexpr double kMultiplierSignTolerance = 1e-7;
inline constexpr double kVerificationRtol = 1e-13;  // 100× tighter than kShootingRtol
inline constexpr double kVerificationAtol = 1e-15;

struct VerificationOptions {
  double rtol = kVerificationRtol;
  double atol = kVerificationAtol;
  bool require_box = false;
  int samples_per_segment = 64;  // for the box distance and trajectory output
  // Segments re-integrated in parallel (1 ≤ threads ≤ core::kMaxThreads; the numbers do not
  // depend on it).
  int threads = 2;
  core::StopToken stop;

  // The verification of a solve at integrator tolerances (rtol, atol): 100× tighter, but not
  // below what double precision allows (1e-15).
  static VerificationOptions TighterThan(double rtol, double atol, bool require_box);
};

// Which acceptance test failed.
enum class UnmetKind {
  kIntegration,  // a segment could not be re-integrated
  kResidual,     // an equation of the shooting system
  kHamiltonianDrift,
  kEnergy,          // quadrature of |u|² against 2HT
  kBox,             // the legs leave the box (with require_box)
  kArcOrder,        // junction times out of order (an arc of negative length)
  kMultiplierSign,  // a boundary-arc or endpoint multiplier with the wrong sign
};
struct Unmet {
  UnmetKind kind;
  std::string message;
};

// η(t) ≥ 0 on a boundary arc (docs/box.md eq. B3): its range over the samples.
struct ArcMultiplier {
  int arc = 0;
  Face face;
  double t0 = 0.0, t1 = 0.0;
  double eta_min = 0.0, eta_max = 0.0;
};

// The multiplier of a leg pinned to a face at an end (eq. B7), signed so that ≥ 0 is the
// necessary condition.
struct EndpointMultiplier {
  bool at_end = false;
  Face face;
  double value = 0.0;
};

struct Verification {
  double rtol = 0.0, atol = 0.0;  // the tolerances it integrated at
  bool integrated = false;        // every segment integrated without failure
  std::string message;            // integration failure, if any
  double residual = 0.0;          // max over all equations (scaled)
  double continuity_residual = 0.0;
  double boundary_residual = 0.0;        // boundary equations on q (and node conditions)
  double transversality_residual = 0.0;  // transversality equations on p
  std::string worst_equation;
  double hamiltonian = 0.0;        // H(z(0))
  double hamiltonian_drift = 0.0;  // max |H(t) − H(0)| over all steps, relative
  double energy = 0.0;             // 2·H·T
  double energy_quadrature = 0.0;  // Σ ∫|u|² over the segments
  double box_violation = 0.0;      // max leg-box distance over the trajectory
  std::vector<ArcMultiplier> arc_multipliers;
  std::vector<EndpointMultiplier> endpoint_multipliers;
  bool converged = false;
  std::vector<Unmet> unmet;  // the tolerances not met
  // Dense trajectory: t, z and the arc index at samples (and every internal step) of every
  // segment. On boundary arcs p_θ of the resting leg is the true costate (P_i = 0).
  std::vector<double> times;
  std::vector<Eigen::Matrix<double, 10, 1>> states;
  std::vector<int> arcs;

  // Frees the dense trajectory (times, states, arcs); the numbers above stay. For results held
  // by the thousand (atlas points), whose trajectories are brought back by verifying again.
  void DropTrajectory();

  // Converged except that the legs leave the box.
  bool only_box_unmet() const { return unmet.size() == 1 && unmet[0].kind == UnmetKind::kBox; }
  std::vector<std::string> unmet_messages() const;
};

// nodes: 10 × (K+1), K = structure.total_segments(); the structure carries the junction times.
Verification VerifyExtremal(const ShootingProblem& problem, const ArcStructure& structure,
                            const Nodes& nodes, const VerificationOptions& options = {});
// One interior arc of problem.segments segments.
Verification VerifyExtremal(const ShootingProblem& problem, const Nodes& nodes,
                            const VerificationOptions& options = {});

// Samples of (θ1, θ2) along the trajectory from the nodes (integrated at the solve
// tolerance, under the run's deadline `stop`, segments on up to `threads` threads), used to
// choose a box shift; nothing when an integration failed or was stopped.
std::optional<std::vector<Eigen::Vector2d>> SampleLegAngles(const ShootingProblem& problem,
                                                            const Nodes& nodes,
                                                            const core::StopToken& stop,
                                                            int samples_per_segment = 32,
                                                            int threads = 2);

}  // namespace nauplius::shooting
