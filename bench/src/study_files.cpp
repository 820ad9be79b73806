#include "fisherkit/bench/study_files.hpp"

#include "fisherkit/bench/inversion_study.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace fisherkit::bench {

namespace {

std::FILE* open_with_header(const std::filesystem::path& path, std::string_view header) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    throw std::runtime_error("cannot write " + path.string() + ": " + std::strerror(errno));
  }
  std::fprintf(f, "%.*s\n", static_cast<int>(header.size()), header.data());
  std::fflush(f);
  return f;
}

void check(std::FILE* f, const char* name) {
  if (std::ferror(f) != 0 || std::fflush(f) != 0) {
    throw std::runtime_error(std::string("writing ") + name + " failed: " + std::strerror(errno));
  }
}

}  // namespace

StudyFiles::StudyFiles(const std::filesystem::path& folder) {
  std::filesystem::create_directories(folder);
  per_update_.reset(open_with_header(folder / "per_update.csv", per_update_header));
  eigen_.reset(open_with_header(folder / "eigen.csv", eigen_header));
}

void StudyFiles::write(const UpdateReport& r) {
  for (const MethodMetrics& m : r.methods) {
    const std::string_view name = to_string(m.method);
    char krylov[64];
    if (m.krylov) {
      std::snprintf(krylov, sizeof krylov, "%.17g,%d", m.krylov->rtol, m.krylov->maxit);
    } else {
      std::snprintf(krylov, sizeof krylov, "nan,nan");
    }
    std::fprintf(per_update_.get(),
                 "%lld,%d,%.*s,%.17g,%.17g,%.17g,%d,%lld,%.17g,%.17g,%s,%s,%.17g\n",
                 static_cast<long long>(r.update), r.episode, static_cast<int>(name.size()),
                 name.data(), m.step_norm, m.angle_to_exact, m.relative_residual, m.iterations,
                 static_cast<long long>(m.operator_applications), m.seconds, m.angle_to_cross_check,
                 setting_label(m.setting).c_str(), krylov, m.damping);
  }
  check(per_update_.get(), "per_update.csv");
  for (const EigenMetrics& e : r.eigen) {
    std::fprintf(eigen_.get(),
                 "%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%lld,%lld,%lld,%.17g,%.17g,%.17g\n",
                 static_cast<long long>(r.update), e.damping, e.lambda_max_exact,
                 e.lambda_max_power, e.lambda_max_lanczos, e.lambda_max_paper,
                 static_cast<long long>(e.power_operator_applications),
                 static_cast<long long>(e.lanczos_operator_applications),
                 static_cast<long long>(e.paper_operator_applications), e.exact_step_norm,
                 e.lambda_max_cross_check, e.cross_check_step_difference);
  }
  check(eigen_.get(), "eigen.csv");
  ++rows_;
}

}  // namespace fisherkit::bench
