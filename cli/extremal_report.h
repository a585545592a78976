// How `shoot` shows an extremal to people: a few lines of text (enough digits to reproduce
// it), and the figure in the layout of the paper's figures (xy path, φ(t), θ-plane with the
// box and the singular lines S1, S2, θ1(t), θ2(t), controls; boundary arcs drawn in red).
// The JSON and CSV come from the library (shooting/io/result_json.h).
#pragma once

#include <ostream>
#include <string>

#include "nauplius/shooting/io/problem_spec.h"
#include "nauplius/shooting/solver/extremal.h"

namespace nauplius::cli {

// A few lines for people: verdict, energy, verification, q(0), p(0) (17 digits), q(T), one
// line per arc.
void PrintExtremal(std::ostream& out, const shooting::ProblemSpec& spec,
                   const shooting::Extremal& extremal);

// The trajectory as CSV (t, q, p, u, arc). Throws core::IoError if unwritable.
void WriteTrajectoryCsv(const std::string& path, const shooting::Extremal& extremal);

// The six panels of shooting/io/figure_spec.h through gnuplot (pngcairo for .png, svg for
// .svg, pdfcairo for .pdf), with the conjugate times in (0, T] marked on the time panels.
// Throws core::InputError for another extension, core::IoError when gnuplot fails.
void PlotExtremal(const std::string& path, const shooting::ProblemSpec& spec,
                  const shooting::Extremal& extremal,
                  const std::vector<double>& conjugate_times = {});

}  // namespace nauplius::cli
