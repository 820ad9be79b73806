#pragma once
// Private helpers of the Fisher log: extendible, chunked datasets whose rows are appended one
// snapshot at a time (the only change a SWMR writer may make), and checked row reads.

#include "hdf5_util.hpp"

#include <string>

namespace fisherkit::fisher::detail {

/// A fixed-length, NUL-padded string type of `bytes` bytes (its own handle).
Handle fixed_string_type(const Context& c, std::size_t bytes);

/// Dataset `name` in `loc`: rows × width elements of `file_type` (width 0: a 1-D column of
/// scalars), created empty with an unlimited first dimension.
class ColumnWriter {
 public:
  ColumnWriter(const Context& c, hid_t loc, const std::string& name, hid_t file_type, hsize_t width,
               hsize_t chunk_rows);
  /// Extends by `count` rows and writes them from `data` (count × width values of `mem_type`).
  void append(const Context& c, hid_t mem_type, const void* data, hsize_t count = 1);
  /// Writes the dataset's raw data and metadata to the file.
  void flush(const Context& c) const;
  hsize_t rows() const { return rows_; }

 private:
  std::string name_;
  Handle dataset_;
  hsize_t width_;
  hsize_t rows_ = 0;
};

/// An existing column, checked on opening: rank 1 (width 0) or 2 with `width` columns, and of
/// `type_class`. Reads name the dataset and the rows asked for.
class ColumnReader {
 public:
  ColumnReader() = default;
  ColumnReader(const Context& c, hid_t loc, const std::string& name, H5T_class_t type_class,
               hsize_t width);
  hsize_t rows() const { return rows_; }
  const std::string& name() const { return name_; }
  /// Rows [first, first + count) into `data` as `mem_type` (count × width values).
  void read(const Context& c, hid_t mem_type, void* data, hsize_t first, hsize_t count = 1) const;
  /// Row `i` of a fixed-length string column, without its padding.
  std::string read_string(const Context& c, hsize_t i) const;

 private:
  std::string name_;
  Handle dataset_;
  hsize_t width_ = 0;
  hsize_t rows_ = 0;
};

}  // namespace fisherkit::fisher::detail
