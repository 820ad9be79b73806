#pragma once
// Writing outputs without losing what was there: every file is written to a temporary name beside
// its destination and renamed over it only when complete.
#include <filesystem>
#include <string>
#include <string_view>

namespace fisherkit::analysis {

/// Writes `content` to `file` atomically (temporary file + rename). std::runtime_error naming the
/// file if it cannot be written. Creates missing parent folders.
void write_text_file(const std::filesystem::path& file, std::string_view content);

/// A double with `%.17g` (round-trips exactly); "nan" / "inf" / "-inf" for non-finite values.
std::string format_double(double value);
/// A double for gnuplot data files: `%.17g`, and "NaN" for non-finite values (gnuplot skips it).
std::string format_plot_value(double value);
/// A double for Markdown tables: whole numbers in full, others `%.4g`; "–" for NaN.
std::string format_short(double value);

}  // namespace fisherkit::analysis
