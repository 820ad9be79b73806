#pragma once
// The golden trajectory CSV format (shared/golden/envs/README.md): columns step, action,
// obs_0.. (float64, before the float32 cast), reward, terminated, truncated, state_0..,
// obs32_0.. (the float32 observation); doubles %.17g, float32 values %.9g, '\n' line ends.

#include <string>
#include <vector>

#include "fisherkit/envs/env.hpp"

namespace fisherkit::envs::tools {

std::string csv_header(int observation_size, int state_size);

std::string csv_row(int step, const std::string& action, const std::vector<double>& obs64,
                    double reward, bool terminated, bool truncated,
                    const std::vector<double>& state, const std::vector<float>& obs32);

}  // namespace fisherkit::envs::tools
