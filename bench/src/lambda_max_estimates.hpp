#pragma once
// Internal: λmax of the undamped F by power iteration, Lanczos and the paper's Appendix C, each on
// the matrix-free Fisher operator, with their operator applications, beside the exact value.

#include "fisherkit/bench/fisher_system.hpp"
#include "fisherkit/bench/inversion_study.hpp"
#include "fisherkit/bench/reference_step.hpp"
#include "fisherkit/bench/update_report.hpp"

namespace fisherkit::bench {

EigenMetrics estimate_lambda_max(const FisherSystem& system, const ReferenceStep& reference,
                                 const StudyOptions& options);

}  // namespace fisherkit::bench
