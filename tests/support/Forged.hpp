#pragma once

#include <cmath>
#include <limits>

#include "sinew/v1/wire.pb.h"

namespace sinew::test {

// What a lying worker answers in place of an evaluation of `task`. Kinds 0
// to 3 are results no honest worker sends (a NaN, +inf or -inf fitness, a
// NaN metric); 4 is an internal error for a task honest workers evaluate; 5
// is a plausible lie (fitness 1e6 with its metric), which only a second
// evaluation tells apart.
inline v1::Result forged(const v1::Task& task, int kind) {
  v1::Result r;
  *r.mutable_id() = task.id();
  r.set_outcome(v1::OUTCOME_OK);
  r.set_fitness(1e6);
  auto* m = r.add_metrics();
  m->set_name("distance");
  m->set_value(1e6);
  switch (kind) {
    case 0:
      r.set_fitness(std::numeric_limits<double>::quiet_NaN());
      break;
    case 1:
      r.set_fitness(std::numeric_limits<double>::infinity());
      break;
    case 2:
      r.set_fitness(-std::numeric_limits<double>::infinity());
      break;
    case 3:
      m->set_value(std::numeric_limits<double>::quiet_NaN());
      break;
    case 4:
      r.set_outcome(v1::OUTCOME_INTERNAL_ERROR);
      r.set_fitness(0);
      r.clear_metrics();
      r.set_error("lying");
      break;
    default:
      break;
  }
  return r;
}

}  // namespace sinew::test
