// The compiled part of `import nauplius` (docs/python.md): thin calls into the same library
// functions the command line uses (ResolveProblem, RunShoot, RunSweep, RunNormalFlow, the
// bracket and abnormal checks), returning the same JSON documents as text (so the Python
// values equal the CLI's to the last digit) plus NumPy arrays for trajectories.
//
// Long calls run on a worker thread with the GIL released while the calling thread polls
// Python's signal handlers: Ctrl-C cancels the run's stop token, the worker finishes its
// current right-hand side, and KeyboardInterrupt is raised. core::InputError derives from
// std::invalid_argument, which pybind11 turns into ValueError.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <tuple>

#include "nauplius/abnormal/abnormal_json.h"
#include "nauplius/core/errors.h"
#include "nauplius/core/growth_vector.h"
#include "nauplius/core/heap_reuse.h"
#include "nauplius/core/lie_brackets.h"
#include "nauplius/hamiltonian/flow_run.h"
#include "nauplius/shooting/io/analyze_run.h"
#include "nauplius/shooting/io/atlas_run.h"
#include "nauplius/shooting/io/figure_spec.h"
#include "nauplius/shooting/io/files.h"
#include "nauplius/shooting/io/guess_file.h"
#include "nauplius/shooting/io/problem_spec.h"
#include "nauplius/shooting/io/result_json.h"
#include "nauplius/shooting/io/shoot_run.h"
#include "nauplius/shooting/io/simulate_run.h"
#include "nauplius/shooting/problem/value_expression.h"
#include "nauplius/shooting/search/sweep.h"

namespace py = pybind11;
using namespace nauplius;

namespace {

// The library's input errors name the command line's flags (`--max-seconds`, `--case NAME`);
// in Python the same check names the keyword argument (`max_seconds`, `case`). `--from` is
// `from_` (a Python keyword), a flag's placeholder (NAME, TEXT, FILE, K, LHS) is dropped.
std::string KeywordNames(const std::string& message) {
  static const std::regex flag(R"(--([A-Za-z][A-Za-z0-9-]*)( (NAME|TEXT|FILE|K|LHS)\b)?)");
  std::string out;
  auto last = message.cbegin();
  for (std::sregex_iterator it(message.begin(), message.end(), flag), end; it != end; ++it) {
    out.append(last, message.cbegin() + it->position());
    std::string name = (*it)[1].str();
    for (char& c : name) c = c == '-' ? '_' : c;
    if (name == "from") name = "from_";
    if (name == "no_second_order") name = "second_order=False";
    out += name;
    last = message.cbegin() + it->position() + it->length();
  }
  out.append(last, message.cend());
  return out;
}

// A run's progress as Python sees it: one dict per report (keys in docs/python.md).
py::dict ProgressDict(const shooting::SearchProgress& p) {
  py::dict d;
  d["stage"] = p.stage;
  d["done"] = p.done;
  d["total"] = p.total;
  d["converged"] = p.converged;
  d["best_energy"] = p.converged > 0 ? py::object(py::float_(p.best_energy)) : py::none();
  d["elapsed"] = p.elapsed;
  d["stage_eta"] = p.stage_eta >= 0.0 ? py::object(py::float_(p.stage_eta)) : py::none();
  return d;
}

py::dict ProgressDict(const shooting::AtlasProgress& p) {
  py::dict d;
  d["stage"] = p.stage;
  d["done"] = p.done;
  d["total"] = p.total;
  d["solved_sites"] = p.solved_sites;
  d["sites"] = p.sites;
  d["elapsed"] = p.seconds;
  d["eta"] = p.eta_seconds >= 0.0 ? py::object(py::float_(p.eta_seconds)) : py::none();
  return d;
}

// A sweep's progress: each point the continuation reports (shooting::ContinuationOptions::
// progress), with the interval it moves through and the point limit.
struct SweepProgress {
  int points = 0, max_points = 0;
  double value = 0.0, energy = 0.0, from = 0.0, to = 0.0, elapsed = 0.0;
};

py::dict ProgressDict(const SweepProgress& p) {
  py::dict d;
  d["stage"] = "points";
  d["done"] = p.points;
  d["total"] = p.max_points;
  d["value"] = p.value;
  d["energy"] = p.energy;
  d["from"] = p.from;
  d["to"] = p.to;
  d["elapsed"] = p.elapsed;
  return d;
}

// The latest progress of a run, handed from its worker threads to Python's thread: workers
// only store it; the waiting loop of RunInterruptible, which takes the GIL every 20 ms anyway,
// calls the Python callback with it — Python code never runs on a worker thread.
class ProgressOutbox {
 public:
  virtual ~ProgressOutbox() = default;
  virtual std::optional<py::dict> Take() = 0;  // the fresh report, if any (GIL held)
};

template <typename Progress>
class ProgressMailbox final : public ProgressOutbox {
 public:
  void Post(const Progress& progress) {
    std::lock_guard<std::mutex> lock(mutex_);
    latest_ = progress;
    fresh_ = true;
  }
  std::optional<py::dict> Take() override {
    Progress p;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!fresh_) return std::nullopt;
      fresh_ = false;
      p = latest_;
    }
    return ProgressDict(p);
  }

 private:
  std::mutex mutex_;
  Progress latest_;
  bool fresh_ = false;
};

// Calls `callback` (GIL held) with the outbox's fresh report; false when the callback raised
// (the Python error is then set, to be thrown by the caller).
bool DeliverProgress(ProgressOutbox* outbox, const py::object& callback) {
  if (outbox == nullptr || callback.is_none()) return true;
  try {
    if (std::optional<py::dict> d = outbox->Take()) callback(*d);
    return true;
  } catch (py::error_already_set& e) {
    e.restore();
    return false;
  }
}

// Runs work(stop) on a worker thread without the GIL; Ctrl-C (or an exception raised by the
// progress callback) cancels `stop`, and the Python error is raised once the worker stopped.
template <typename Work>
auto RunInterruptible(double max_seconds, Work work, ProgressOutbox* outbox = nullptr,
                      const py::object& progress = py::none())
    -> decltype(work(core::StopToken{})) {
  std::atomic<bool> cancel{false};
  const core::StopToken stop = core::StopToken::After(max_seconds, &cancel);
  using Result = decltype(work(stop));
  std::optional<Result> result;
  std::exception_ptr error;
  bool done = false;
  std::mutex mutex;
  std::condition_variable finished;
  bool interrupted = false;
  {
    py::gil_scoped_release release;
    std::thread worker([&] {
      try {
        result.emplace(work(stop));
      } catch (...) {
        error = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(mutex);
      done = true;
      finished.notify_one();
    });
    // Wake at once when the work is done, else every 20 ms to run Python's signal handlers
    // and the progress callback.
    std::unique_lock<std::mutex> lock(mutex);
    while (!finished.wait_for(lock, std::chrono::milliseconds(20), [&] { return done; })) {
      lock.unlock();
      {
        py::gil_scoped_acquire acquire;
        if (!interrupted && (PyErr_CheckSignals() != 0 || !DeliverProgress(outbox, progress))) {
          interrupted = true;
          cancel = true;
        }
      }
      lock.lock();
    }
    lock.unlock();
    worker.join();
  }
  if (!interrupted && !DeliverProgress(outbox, progress)) interrupted = true;  // the last one
  if (interrupted) throw py::error_already_set();
  if (error) std::rethrow_exception(error);
  return std::move(*result);
}

hamiltonian::IntegratorOptions Integrator(double rtol, double atol, const std::string& method,
                                          long max_steps) {
  hamiltonian::IntegratorOptions integrator;
  integrator.rtol = rtol;
  integrator.atol = atol;
  integrator.method = hamiltonian::ParseIntegrationMethod(method);
  integrator.max_steps = max_steps;
  hamiltonian::ValidateOptions(integrator);
  return integrator;
}

shooting::ProblemSpec Problem(const std::optional<std::string>& bc,
                              const std::optional<std::string>& case_name,
                              const std::optional<std::string>& horizon, std::optional<bool> box,
                              std::optional<int> nodes, const std::string& examples) {
  if (bc.has_value() == case_name.has_value()) {
    throw core::InputError("give exactly one of --case NAME and --bc TEXT");
  }
  shooting::ProblemRequest request;
  request.bc = bc.value_or("");
  request.case_name = case_name.value_or("");
  if (bc && request.bc.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw core::InputError("--bc: empty boundary conditions (give at least one equation)");
  }
  request.horizon = horizon;
  request.box = box;
  request.segments = nodes.value_or(shooting::kDefaultSegments);
  request.examples_directory = examples.empty() ? shooting::DefaultExamplesDirectory() : examples;
  return shooting::ResolveProblem(request);
}

double Value(const std::string& text, const std::string& option) {
  try {
    return shooting::EvaluateExpression(text);
  } catch (const std::invalid_argument& e) {
    throw core::InputError(option + ": " + e.what());
  }
}

py::array_t<double> Rows(const std::vector<std::vector<double>>& rows, std::size_t width) {
  py::array_t<double> array({rows.size(), width});
  auto view = array.mutable_unchecked<2>();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t j = 0; j < width; ++j) view(i, j) = rows[i][j];
  }
  return array;
}

// (json text, trajectory rows of the best extremal, their column names).
py::tuple Shoot(const std::optional<std::string>& bc, const std::optional<std::string>& case_name,
                const std::optional<std::string>& horizon, std::optional<bool> box,
                std::optional<int> nodes, const std::optional<std::string>& guess, int starts,
                unsigned seed, int threads, int shoot_best, double energy_window, int random_starts,
                double max_seconds, int max_iterations, double rtol, double atol,
                const std::string& method, long max_steps, const std::string& examples,
                bool second_order, bool require_local_min, double conjugate_horizon,
                const py::object& progress) {
  const shooting::ProblemSpec spec = Problem(bc, case_name, horizon, box, nodes, examples);
  shooting::ShootSettings settings;
  if (require_local_min && !second_order) {
    throw core::InputError("require_local_min needs the second-order test (second_order=True)");
  }
  if (!(conjugate_horizon >= 0.0) || conjugate_horizon > shooting::kMaxHorizon) {
    throw core::InputError("conjugate_horizon must be in [0, 10000]");
  }
  settings.second_order = second_order;
  settings.require_local_min = require_local_min;
  settings.conjugate_scan_horizon = conjugate_horizon;
  settings.integrator = Integrator(rtol, atol, method, max_steps);
  settings.search.starts = starts;
  settings.search.seed = seed;
  settings.search.threads = threads;
  settings.search.shoot_best = shoot_best;
  settings.search.energy_window = energy_window;
  settings.search.random_costate_starts = random_starts;
  settings.max_iterations = max_iterations;
  settings.segments_given = nodes.has_value();
  if (!(max_seconds >= 0.0))
    throw core::InputError("--max-seconds must be a number >= 0 (0: no limit)");
  ProgressMailbox<shooting::SearchProgress> mailbox;
  if (!progress.is_none()) {
    settings.search.progress = [&mailbox](const shooting::SearchProgress& p) { mailbox.Post(p); };
  }
  auto outputs = RunInterruptible(
      max_seconds,
      [&](const core::StopToken& stop) {
        settings.stop = stop;
        const auto run = shooting::RunShoot(spec, settings, guess, "guess");
        std::pair<std::string, shooting::TrajectoryTable> out;
        out.first = shooting::ShootJson(spec, run->report).dump();
        if (run->report.best) out.second = shooting::Trajectory(*run->report.best);
        return out;
      },
      &mailbox, progress);
  const auto& table = outputs.second;
  return py::make_tuple(outputs.first, Rows(table.rows, table.header.size()), table.header);
}

std::string Sweep(const std::optional<std::string>& bc, const std::optional<std::string>& case_name,
                  const std::optional<std::string>& horizon, std::optional<bool> box,
                  std::optional<int> nodes, const std::string& vary, const std::string& from,
                  const std::string& to, int steps, int probe_every, const std::string& method,
                  int max_points, bool second_order, unsigned seed, int threads, double max_seconds,
                  double rtol, double atol, const std::optional<std::string>& start_guess,
                  const std::string& examples, const py::object& progress) {
  const shooting::ProblemSpec spec = Problem(bc, case_name, horizon, box, nodes, examples);
  shooting::SweepRequest request;
  request.equation = spec.problem.bc.FindEquation(vary);
  shooting::ContinuationOptions& c = request.continuation;
  c.from = Value(from, "--from");
  c.to = Value(to, "--to");
  if (method == "arclength") {
    c.method = shooting::ContinuationMethod::kPseudoArclength;
  } else if (method == "natural") {
    c.method = shooting::ContinuationMethod::kNatural;
  } else {
    throw core::InputError("--continuation must be 'arclength' or 'natural', got '" + method + "'");
  }
  c.steps = steps;
  c.max_points = max_points;
  c.threads = threads;
  c.probe_every = probe_every;
  c.flow.integrator = Integrator(rtol, atol, "adams", hamiltonian::kDefaultMaxSteps);
  request.box = spec.box;
  request.second_order = second_order;
  request.search.seed = seed;
  request.search.threads = threads;
  if (start_guess) {
    shooting::ShootingProblem at_from = spec.problem;
    at_from.bc.SetValue(request.equation, c.from);
    const shooting::Guess guess = shooting::ParseGuess(*start_guess, "from_solution", at_from);
    request.start = guess.nodes;
    request.start_structure = guess.structure;
  }
  if (!(max_seconds >= 0.0))
    throw core::InputError("--max-seconds must be a number >= 0 (0: no limit)");
  ProgressMailbox<SweepProgress> mailbox;
  const auto started = std::chrono::steady_clock::now();
  if (!progress.is_none()) {
    c.progress = [&mailbox, &c, started](int point, double value, double energy) {
      const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - started;
      // `point` is the index of the point reported: point + 1 points so far.
      mailbox.Post({point + 1, c.point_limit(), value, energy, c.from, c.to, elapsed.count()});
    };
  }
  return RunInterruptible(
      max_seconds,
      [&](const core::StopToken& stop) {
        c.flow.integrator.stop = stop;
        c.verification = shooting::VerificationOptions::TighterThan(rtol, atol, false);
        c.verification.stop = stop;
        c.Validate();
        request.search.stop = stop;
        const shooting::SweepOutcome outcome = shooting::RunSweep(spec.problem, request);
        nlohmann::json doc = shooting::SweepJson(spec, vary, method, outcome, probe_every);
        if (!outcome.started) {
          doc["status"] = "no_start";
          doc["reason"] = outcome.reason;
          doc["completed"] = false;
        }
        return doc.dump();
      },
      &mailbox, progress);
}

// The atlas's JSON (shooting/io/atlas_run.h); out: "" for no folder.
std::string Atlas(const std::string& bc, const std::string& grid,
                  const std::optional<std::string>& horizon, std::optional<bool> box,
                  std::optional<int> nodes, const std::string& out, int tile, int check_every,
                  int max_rounds, bool rotation, bool second_order, int starts, unsigned seed,
                  int threads, double max_seconds, double rtol, double atol,
                  const std::string& examples, const py::object& progress) {
  if (bc.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw core::InputError("bc: empty boundary conditions (give at least one equation)");
  }
  shooting::ProblemRequest request;
  request.bc = bc;
  request.horizon = horizon;
  request.box = box;
  request.segments = nodes.value_or(shooting::kDefaultSegments);
  request.examples_directory = examples.empty() ? shooting::DefaultExamplesDirectory() : examples;
  const shooting::AtlasProblem problem = shooting::ResolveAtlasProblem(request, grid);
  shooting::AtlasSettings settings;
  settings.shoot.integrator = Integrator(rtol, atol, "adams", hamiltonian::kDefaultMaxSteps);
  settings.shoot.search.starts = starts;
  settings.shoot.search.seed = seed;
  settings.shoot.search.threads = threads;
  settings.shoot.segments_given = nodes.has_value();
  settings.atlas.tile = tile;
  settings.atlas.check_spacing = check_every;
  settings.atlas.threads = threads;
  settings.atlas.max_rounds = max_rounds;
  settings.atlas.use_rotation = rotation;
  settings.second_order = second_order;
  settings.out_dir = out;
  if (!(max_seconds >= 0.0))
    throw core::InputError("max_seconds must be a number >= 0 (0: no limit)");
  ProgressMailbox<shooting::AtlasProgress> mailbox;
  if (!progress.is_none()) {
    settings.atlas.progress = [&mailbox](const shooting::AtlasProgress& p) { mailbox.Post(p); };
  }
  return RunInterruptible(
      max_seconds,
      [&](const core::StopToken& stop) {
        settings.shoot.stop = stop;
        const auto run = shooting::RunAtlasInFolder(problem, settings);
        return shooting::AtlasJson(problem, *run, settings.out_dir).dump();
      },
      &mailbox, progress);
}

// Prescribed leg angles (shooting/io/simulate_run.h): a CSV file, a built-in example or
// breakpoint times with one column of angles per leg; the run's JSON summary, the trajectory's
// column names and its rows.
py::tuple Simulate(const std::string& file, const std::string& example,
                   const Eigen::VectorXd& times, const Eigen::MatrixXd& angles,
                   const Eigen::VectorXd& q0, int samples, const std::string& m33, double rtol,
                   double atol) {
  if (q0.size() != 3) throw core::InputError("q0: expected (x, y, phi), 3 values");
  hamiltonian::LegPath path;
  if (!example.empty()) {
    if (example != "triangle") {
      throw core::InputError("unknown example '" + example + "' (known: triangle)");
    }
    path = hamiltonian::TriangleStroke();
  } else if (!file.empty()) {
    path = shooting::LegPathFromCsv(file);
  } else {
    if (angles.cols() < 1 || angles.cols() > core::kMaxLegs) {
      throw core::InputError("legs: one column of angles per leg, 1 to " +
                             std::to_string(core::kMaxLegs) + " legs, got " +
                             std::to_string(angles.cols()));
    }
    if (times.size() != angles.rows()) {
      throw core::InputError("t: " + std::to_string(times.size()) + " times for " +
                             std::to_string(angles.rows()) + " rows of leg angles");
    }
    path.times = times;
    path.angles = angles;
    hamiltonian::ValidateLegPath(path);
  }
  const shooting::StrokeRun run = shooting::SimulateRun(
      shooting::StrokeModel(path, m33), path, Eigen::Vector3d(q0),
      Integrator(rtol, atol, "adams", hamiltonian::kDefaultMaxSteps), samples);
  Eigen::MatrixXd trajectory(static_cast<Eigen::Index>(run.rows.size()),
                             static_cast<Eigen::Index>(run.columns.size()));
  for (std::size_t r = 0; r < run.rows.size(); ++r) {
    for (std::size_t c = 0; c < run.columns.size(); ++c)
      trajectory(Eigen::Index(r), Eigen::Index(c)) = run.rows[r][c];
  }
  return py::make_tuple(run.summary.dump(), run.columns, trajectory);
}

py::dict Flow(const Eigen::VectorXd& q0, const Eigen::VectorXd& p0, double horizon,
              bool sensitivities, int samples, double rtol, double atol,
              const std::string& method) {
  if (q0.size() != 5 || p0.size() != 5) throw core::InputError("q0 and p0 need 5 values each");
  hamiltonian::FlowOptions options;
  options.integrator = Integrator(rtol, atol, method, hamiltonian::kDefaultMaxSteps);
  Eigen::VectorXd z0(10);
  z0 << q0, p0;
  const hamiltonian::FlowRun run = RunInterruptible(0.0, [&](const core::StopToken& stop) {
    options.integrator.stop = stop;
    return hamiltonian::RunNormalFlow(options, z0, horizon, samples, sensitivities);
  });
  py::dict out;
  out["status"] = run.ok() ? "ok" : "integration_failed";
  out["reason"] = run.status.ok() ? run.stm_status.message : run.status.message;
  out["qT"] = Eigen::VectorXd(run.z_end.head(5));
  out["pT"] = Eigen::VectorXd(run.z_end.tail(5));
  out["H0"] = run.h0;
  out["H_drift"] = run.h_drift;
  out["H_drift_relative"] = run.h0 > 0.0 ? run.h_drift / run.h0 : 0.0;
  out["energy"] = run.energy;
  out["energy_quadrature"] = run.energy_quadrature;
  out["T"] = horizon;
  out["steps"] = run.status.steps;
  out["trajectory"] = Rows(run.samples, 14);
  if (sensitivities) out["stm"] = run.stm;
  return out;
}

py::dict Brackets(double phi, double theta1, double theta2) {
  const core::SwimmerModel model;
  Eigen::VectorXd q(5);
  q << 0.0, 0.0, phi, theta1, theta2;
  const Eigen::Matrix<double, 5, 10> fields = core::PaperFields(model, q);
  py::dict named;
  for (int k = 0; k < 10; ++k)
    named[py::str(core::PaperFieldName(k))] = Eigen::VectorXd(fields.col(k));
  const core::GrowthVector growth = core::SmallGrowthVector(model, q);
  const double psi = theta1 - theta2;
  const double factor = core::PaperDeterminantFactor(psi);
  const double det = core::FrameDeterminant(model, q);
  py::dict out;
  out["state"] = q;
  out["fields"] = named;
  out["det"] = det;
  out["det_paper_factor"] = factor;
  out["det_over_paper_factor"] = factor != 0.0 ? py::object(py::float_(det / factor)) : py::none();
  out["growth_vector"] = growth.dims;
  out["set"] = core::SingularSetName(core::ClassifyByGrowth(growth));
  out["convention"] = core::kBracketConvention;
  out["psi"] = psi;
  return out;
}

// n ≠ 2 legs at (x, y) = 0 and (φ, θ1..θn) = values: the control fields and the growth vector.
py::dict ManyLegBrackets(const Eigen::VectorXd& values) {
  if (values.size() < 2 || values.size() > core::kMaxLegs + 1) {
    throw core::InputError("brackets: state must be (phi, theta1, ..., thetaN), N = 1 to " +
                           std::to_string(core::kMaxLegs));
  }
  const core::SwimmerModel model = core::DefaultModel(static_cast<int>(values.size()) - 1);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.state_dim());
  q.tail(values.size()) = values;
  const core::GrowthVector growth = core::SmallGrowthVector(model, q);
  py::dict out;
  out["legs"] = model.legs;
  out["rotational_resistance"] = model.rotational_resistance;
  out["state"] = q;
  out["control_fields"] = Eigen::MatrixXd(core::ControlFields(model, q));
  out["growth_vector"] = growth.dims;
  out["full_rank"] = growth.full_rank;
  return out;
}

std::string AbnormalVerify() {
  const abnormal::AbnormalReport report = RunInterruptible(
      0.0, [](const core::StopToken&) { return abnormal::VerifyAbnormalClaims(); });
  return abnormal::AbnormalReportJson(report).dump();
}

}  // namespace

PYBIND11_MODULE(_nauplius, m) {
  m.doc() = "Compiled core of the nauplius Python package (use `import nauplius`).";
  // Process-wide, like the command-line program (core/heap_reuse.h, docs/python.md).
  core::KeepFreedMemoryForReuse();
  py::register_exception_translator([](std::exception_ptr error) {
    try {
      if (error) std::rethrow_exception(error);
    } catch (const core::InputError& e) {
      PyErr_SetString(PyExc_ValueError, KeywordNames(e.what()).c_str());
    }
  });
  m.def("shoot", &Shoot, py::arg("bc"), py::arg("case_name"), py::arg("T"), py::arg("box"),
        py::arg("nodes"), py::arg("guess"), py::arg("starts"), py::arg("seed"), py::arg("threads"),
        py::arg("shoot_best"), py::arg("energy_window"), py::arg("random_starts"),
        py::arg("max_seconds"), py::arg("max_iterations"), py::arg("rtol"), py::arg("atol"),
        py::arg("method"), py::arg("max_steps"), py::arg("examples"), py::arg("second_order"),
        py::arg("require_local_min"), py::arg("conjugate_horizon"), py::arg("progress"));
  m.def(
      "analyze",
      [](const std::string& text, double conjugate_horizon, double max_seconds) {
        return RunInterruptible(max_seconds, [&](const core::StopToken& stop) {
          shooting::AnalyzeSettings settings;
          settings.scan_horizon = conjugate_horizon;
          settings.stop = stop;
          return shooting::AnalyzeShootJson(text, "extremal", settings).document.dump();
        });
      },
      py::arg("text"), py::arg("conjugate_horizon"), py::arg("max_seconds"));
  // (converged, energy, trajectory rows, their column names) of a saved shoot JSON's
  // extremal, re-verified from its nodes as they are (nauplius.load).
  m.def(
      "reverify",
      [](const std::string& text, double max_seconds) {
        auto outcome = RunInterruptible(max_seconds, [&](const core::StopToken& stop) {
          const shooting::Extremal e = shooting::ReverifyShootJson(text, "result file", stop);
          return std::make_tuple(e.converged(), e.energy(), shooting::Trajectory(e));
        });
        const auto& table = std::get<2>(outcome);
        return py::make_tuple(std::get<0>(outcome), std::get<1>(outcome),
                              Rows(table.rows, table.header.size()), table.header);
      },
      py::arg("text"), py::arg("max_seconds"));
  m.def("sweep", &Sweep, py::arg("bc"), py::arg("case_name"), py::arg("T"), py::arg("box"),
        py::arg("nodes"), py::arg("vary"), py::arg("from_"), py::arg("to"), py::arg("steps"),
        py::arg("probe_every"), py::arg("method"), py::arg("max_points"), py::arg("second_order"),
        py::arg("seed"), py::arg("threads"), py::arg("max_seconds"), py::arg("rtol"),
        py::arg("atol"), py::arg("start"), py::arg("examples"), py::arg("progress"));
  m.def("atlas", &Atlas, py::arg("bc"), py::arg("grid"), py::arg("T"), py::arg("box"),
        py::arg("nodes"), py::arg("out"), py::arg("tile"), py::arg("check_every"),
        py::arg("max_rounds"), py::arg("rotation"), py::arg("second_order"), py::arg("starts"),
        py::arg("seed"), py::arg("threads"), py::arg("max_seconds"), py::arg("rtol"),
        py::arg("atol"), py::arg("examples"), py::arg("progress"));
  m.def("figure_spec", [] { return shooting::FigureSpecJson().dump(); });
  m.def("flow", &Flow, py::arg("q0"), py::arg("p0"), py::arg("T"), py::arg("sensitivities"),
        py::arg("samples"), py::arg("rtol"), py::arg("atol"), py::arg("method"));
  m.def("simulate", &Simulate, py::arg("file"), py::arg("example"), py::arg("times"),
        py::arg("angles"), py::arg("q0"), py::arg("samples"), py::arg("rotational_resistance"),
        py::arg("rtol"), py::arg("atol"));
  m.def("many_leg_brackets", &ManyLegBrackets, py::arg("state"));
  m.def("brackets", &Brackets, py::arg("phi"), py::arg("theta1"), py::arg("theta2"));
  // The CLI's reader of input files (regular files of bounded size; docs/guarantees.md), as
  // bytes: a FIFO, /dev/zero or a missing file is a ValueError, never a hang.
  m.def(
      "read_input_file",
      [](const std::string& path, const std::string& what) {
        return py::bytes(shooting::ReadInputFile(path, what));
      },
      py::arg("path"), py::arg("what"));
  m.def("abnormal_verify", &AbnormalVerify);
  m.attr("__version__") = NAUPLIUS_VERSION;
  m.attr("default_shoot_rtol") = shooting::kShootingRtol;
  m.attr("default_shoot_atol") = shooting::kShootingAtol;
  m.attr("default_flow_rtol") = hamiltonian::kDefaultRtol;
  m.attr("default_flow_atol") = hamiltonian::kDefaultAtol;
  m.attr("default_starts") = shooting::kDefaultStarts;
  m.attr("default_shoot_best") = shooting::kDefaultShootBest;
  m.attr("default_energy_window") = shooting::kDefaultEnergyWindow;
  m.attr("default_segments") = shooting::kDefaultSegments;
  m.attr("default_max_steps") = hamiltonian::kDefaultMaxSteps;
}
