// Swimming with prescribed leg angles for n legs (docs/model.md §2, §7, §10), shared by
// `nauplius simulate` and `nauplius.simulate`: the leg path from a CSV file (its columns
// theta1 … thetaN give the number of legs), the model's rotational resistance M33 by name,
// and the run as one JSON document.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "nauplius/core/stop_token.h"
#include "nauplius/core/swimmer_model.h"
#include "nauplius/hamiltonian/ode_solver.h"
#include "nauplius/hamiltonian/prescribed_stroke.h"

namespace nauplius::shooting {

// The leg path of a CSV file with columns t, theta1, …, thetaN (N = 1..6: the longest run of
// consecutive names; other columns are ignored). Throws core::InputError naming the file.
hamiltonian::LegPath LegPathFromCsv(const std::string& file);

// M33 of docs/model.md (2.2) for `legs` legs: "default" (core::DefaultModel), "paper" (2, as
// printed), "derived" (2n/3, resistive-force theory, docs/model.md §10) or a positive number.
// Throws core::InputError otherwise (core::ValidateModel then checks M33 > n/2).
double RotationalResistanceNamed(const std::string& choice, int legs);

// The model of `path`'s legs with M33 named by `choice` (RotationalResistanceNamed), checked
// by core::ValidateModel.
core::SwimmerModel StrokeModel(const hamiltonian::LegPath& path, const std::string& choice);

// A prescribed stroke's outcome: `summary` is {"status": "ok" | "integration_failed",
// "reason", "legs", "rotational_resistance", "qT", "energy", "net_rotation",
// "net_displacement", "T", "steps", "rtol"}; with samples_per_piece > 0 the trajectory rows
// (t, x, y, phi, theta1..N, u1..N, named by `columns`), kept out of the JSON so that a long
// CSV is not built as JSON first.
struct StrokeRun {
  nlohmann::json summary;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
};
StrokeRun SimulateRun(const core::SwimmerModel& model, const hamiltonian::LegPath& path,
                      const Eigen::Vector3d& pose0,
                      const hamiltonian::IntegratorOptions& integrator, int samples_per_piece);

}  // namespace nauplius::shooting
