// Independent re-verification of a multiple-shooting solution (MODEL.md §3, §6): every segment
// is integrated again from its node at a tolerance 100× tighter than the solve, and every
// continuity, boundary and transversality equation is recomputed (also those a symmetry made
// redundant in the solve), together with the drift of H, the energy by two routes and the
// leg-box violation. Single shooting cannot do this job here: near the elastica the flow
// amplifies perturbations ~1e7 over one period.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "nauplius/shooting/problem/shooting_problem.h"

namespace nauplius::shooting {

// Acceptance tolerances for "converged" (all relative in the sense of ResidualScales).
inline constexpr double kVerifiedResidual = 1e-8;          // every equation (issue 4)
inline constexpr double kVerifiedHamiltonianDrift = 1e-8;  // max |H(t) − H(0)| / max(H(0), 1e-12)
inline constexpr double kVerifiedEnergyAgreement = 1e-8;   // |∫|u|² − 2HT| / max(E, 1e-12)
inline constexpr double kBoxTolerance = 1e-6;              // leg-box distance with --box
inline constexpr double kVerificationRtol = 1e-13;         // 100× tighter than kShootingRtol
inline constexpr double kVerificationAtol = 1e-15;

struct VerificationOptions {
  double rtol = kVerificationRtol;
  double atol = kVerificationAtol;
  bool require_box = false;
  int samples_per_segment = 64;  // for the box distance and trajectory output
};

struct Verification {
  bool integrated = false;  // every segment integrated without failure
  std::string message;      // integration failure, if any
  double residual = 0.0;    // max over all equations (scaled)
  double continuity_residual = 0.0;
  double boundary_residual = 0.0;        // boundary equations on q
  double transversality_residual = 0.0;  // transversality equations on p
  std::string worst_equation;
  double hamiltonian = 0.0;        // H(z(0))
  double hamiltonian_drift = 0.0;  // max |H(t) − H(0)| over all steps, relative
  double energy = 0.0;             // 2·H·T
  double energy_quadrature = 0.0;  // Σ ∫|u|² over the segments
  double box_violation = 0.0;      // max leg-box distance over the trajectory
  bool converged = false;
  std::vector<std::string> unmet;  // the tolerances not met, readable
  // Dense trajectory: t and z at samples (and every internal step) of every segment.
  std::vector<double> times;
  std::vector<Eigen::Matrix<double, 10, 1>> states;
};

Verification VerifyExtremal(const ShootingProblem& problem, const Nodes& nodes,
                            const VerificationOptions& options = {});

// Samples of (θ1, θ2) along the trajectory from the nodes (integrated at the solve
// tolerance), used to choose a box shift.
std::vector<Eigen::Vector2d> SampleLegAngles(const ShootingProblem& problem, const Nodes& nodes,
                                             int samples_per_segment = 32);

}  // namespace nauplius::shooting
