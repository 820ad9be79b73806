#pragma once
// The study's files, the contract with the analysis library: per_update.csv and eigen.csv, each
// written row by row and flushed, so a killed run keeps every update it finished.
//
// per_update.csv has one row per (update, method, setting): `setting` is the label of the
// combination (s0, s1, …, listed in run.json's "settings"), `rtol` and `maxit` are the Krylov
// settings it ran with — nan for the methods that do not read them (exact methods, K-FAC), which
// run once per damping under its first setting — and `damping` the d of its system. The columns
// are appended after those of the single-setting study, so readers by position keep working.
// eigen.csv has one row per (update, damping), in the order of the damping list; the λmax
// columns, estimated once per update, repeat across its dampings.

#include "fisherkit/bench/update_report.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string_view>

namespace fisherkit::bench {

inline constexpr std::string_view per_update_header =
    "update,episode,method,step_norm,angle_to_exact,relative_residual,iterations,"
    "operator_applications,seconds,angle_to_cross_check,setting,rtol,maxit,damping";
inline constexpr std::string_view eigen_header =
    "update,damping,lambda_max_exact,lambda_max_power,lambda_max_lanczos,lambda_max_paper,"
    "power_operator_applications,lanczos_operator_applications,paper_operator_applications,"
    "exact_step_norm,lambda_max_cross_check,cross_check_step_difference";

/// Writes per_update.csv and eigen.csv in a folder (created if missing; files truncated).
/// Doubles with %.17g; a non-finite value is written as nan / inf (pandas reads both).
class StudyFiles {
 public:
  explicit StudyFiles(const std::filesystem::path& folder);
  void write(const UpdateReport& report);
  std::int64_t rows_written() const { return rows_; }

 private:
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::unique_ptr<std::FILE, Closer> per_update_;
  std::unique_ptr<std::FILE, Closer> eigen_;
  std::int64_t rows_ = 0;
};

}  // namespace fisherkit::bench
