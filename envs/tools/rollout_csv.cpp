#include "rollout_csv.hpp"

#include <cstdio>

namespace fisherkit::envs::tools {
namespace {

void append(std::string& out, const char* format, double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, format, v);
  out += ',';
  out += buf;
}

}  // namespace

std::string csv_header(int observation_size, int state_size) {
  std::string h = "step,action";
  for (int i = 0; i < observation_size; ++i) h += ",obs_" + std::to_string(i);
  h += ",reward,terminated,truncated";
  for (int i = 0; i < state_size; ++i) h += ",state_" + std::to_string(i);
  for (int i = 0; i < observation_size; ++i) h += ",obs32_" + std::to_string(i);
  return h + '\n';
}

std::string csv_row(int step, const std::string& action, const std::vector<double>& obs64,
                    double reward, bool terminated, bool truncated,
                    const std::vector<double>& state, const std::vector<float>& obs32) {
  std::string row = std::to_string(step) + ',' + action;
  for (double v : obs64) append(row, "%.17g", v);
  append(row, "%.17g", reward);
  row += terminated ? ",1" : ",0";
  row += truncated ? ",1" : ",0";
  for (double v : state) append(row, "%.17g", v);
  // %.9g round-trips a float32 (printed through its exact double value, as Python does).
  for (float v : obs32) append(row, "%.9g", static_cast<double>(v));
  return row + '\n';
}

}  // namespace fisherkit::envs::tools
