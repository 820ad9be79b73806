#pragma once
// A small, strict CSV reader for the files fisherkit's runs write: one header line, comma-separated
// fields without quoting, every row as wide as the header. Anything else is rejected with the file
// and line, so a half-written or hand-edited file never silently turns into wrong statistics.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace fisherkit::analysis {

class CsvTable {
 public:
  /// Reads `file`. Blank lines are skipped; surrounding spaces and a trailing '\r' are trimmed.
  /// Throws InputError if the file is missing or unreadable, empty (no header), holds a line that
  /// is not UTF-8 (its text goes into JSON summaries), has a duplicate or
  /// empty column name, a row whose field count differs from the header's, any of
  /// `required_columns` missing from the header, or no data rows at all.
  static CsvTable read(const std::filesystem::path& file,
                       const std::vector<std::string>& required_columns);

  const std::filesystem::path& file() const { return file_; }
  const std::vector<std::string>& header() const { return header_; }
  std::size_t rows() const { return rows_.size(); }
  bool has_column(std::string_view name) const;
  /// Index of a column; InputError naming the file if it is absent.
  std::size_t column(std::string_view name) const;
  /// 1-based line number in the file of data row `row` (for messages).
  std::size_t line(std::size_t row) const { return lines_.at(row); }

  const std::string& text(std::size_t row, std::size_t column) const;
  /// The field as a double ("nan" and "inf" are accepted as what they say). InputError naming
  /// file, line and column if the field is empty or not entirely a number.
  double number(std::size_t row, std::size_t column) const;
  /// The field as an integer (a double with no fractional part, like "12" or "12.0").
  std::int64_t integer(std::size_t row, std::size_t column) const;
  /// Every value of a numeric column, in file order.
  std::vector<double> numbers(std::string_view column) const;

 private:
  std::filesystem::path file_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<std::size_t> lines_;
};

}  // namespace fisherkit::analysis
