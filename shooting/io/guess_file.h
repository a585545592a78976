// `shoot --guess FILE`: the JSON of an earlier `shoot` (q0, p0, and nodes when present) or a
// CSV trajectory t,x,y,phi,theta1,theta2,px,py,pphi,ptheta1,ptheta2 (CLI.md).
#pragma once

#include <string>

#include "nauplius/shooting/problem/shooting_problem.h"

namespace nauplius::shooting {

// Node guesses for `problem` from the file. Throws std::invalid_argument naming the file and
// the problem (unreadable, malformed, missing keys, wrong sizes, bad times).
shooting::Nodes ReadGuess(const std::string& path, const shooting::ShootingProblem& problem);

}  // namespace nauplius::shooting
