#pragma once

#include <limits>
#include <span>
#include <string>

#include "sinew/v1/wire.pb.h"

namespace sinew {

// Appends the metric (name, value) to `result`.
void add_metric(v1::Result& result, const char* name, double value);

// The value of the named metric in `result`, or `missing` if it has none.
double metric(const v1::Result& result, const std::string& name,
              double missing = std::numeric_limits<double>::quiet_NaN());

// An individual evaluated in several trials (experiment key `trials`), each
// under its own evaluation seed: its result is one Result whose fitness and
// metrics are the means over the trials, summed in trial order (so the same
// trials give the same bits), and whose outcome and error are those of the
// first trial that was not OK, or OK. The id is the first trial's. The
// metrics are the first trial's names, matched by name in the others (one
// missing from a trial counts as 0 there). An empty span gives an empty
// Result.
v1::Result combine_trials(std::span<const v1::Result> trials);

}  // namespace sinew
