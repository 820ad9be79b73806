#include "hdf5_columns.hpp"

#include <vector>

namespace fisherkit::fisher::detail {

namespace {

int rank_of(hsize_t width) {
  return width == 0 ? 1 : 2;
}

// The file space of a column with `rows` rows, rows [first, first + count) selected.
Handle selected_rows(const Context& c, hid_t dataset, const std::string& name, hsize_t width,
                     hsize_t first, hsize_t count) {
  Handle space =
      c.check(H5Dget_space(dataset), H5Sclose, "cannot read the shape of dataset '" + name + "'");
  const hsize_t start[2] = {first, 0};
  const hsize_t extent[2] = {count, width};
  c.check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, extent, nullptr),
          "cannot select rows of dataset '" + name + "'");
  return space;
}

Handle memory_rows(const Context& c, hsize_t width, hsize_t count) {
  const hsize_t dims[2] = {count, width};
  return c.check(H5Screate_simple(rank_of(width), dims, nullptr), H5Sclose,
                 "cannot create a dataspace");
}

}  // namespace

Handle fixed_string_type(const Context& c, std::size_t bytes) {
  Handle t = c.check(H5Tcopy(H5T_C_S1), H5Tclose, "cannot create a string type");
  c.check(H5Tset_size(t.get(), bytes), "cannot size a string type");
  c.check(H5Tset_strpad(t.get(), H5T_STR_NULLPAD), "cannot pad a string type");
  return t;
}

ColumnWriter::ColumnWriter(const Context& c, hid_t loc, const std::string& name, hid_t file_type,
                           hsize_t width, hsize_t chunk_rows)
    : name_(name), width_(width) {
  const hsize_t dims[2] = {0, width};
  const hsize_t max_dims[2] = {H5S_UNLIMITED, width};
  const hsize_t chunk[2] = {chunk_rows, width};
  const Handle space = c.check(H5Screate_simple(rank_of(width), dims, max_dims), H5Sclose,
                               "cannot create a dataspace");
  const Handle dcpl =
      c.check(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "cannot create a dataset property list");
  c.check(H5Pset_chunk(dcpl.get(), rank_of(width), chunk), "cannot set the chunk shape");
  dataset_ = c.check(
      H5Dcreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
      H5Dclose, "cannot create dataset '" + name + "'");
}

void ColumnWriter::append(const Context& c, hid_t mem_type, const void* data, hsize_t count) {
  const hsize_t dims[2] = {rows_ + count, width_};
  c.check(H5Dset_extent(dataset_.get(), dims), "cannot extend dataset '" + name_ + "'");
  const Handle file_space = selected_rows(c, dataset_.get(), name_, width_, rows_, count);
  const Handle mem_space = memory_rows(c, width_, count);
  c.check(H5Dwrite(dataset_.get(), mem_type, mem_space.get(), file_space.get(), H5P_DEFAULT, data),
          "cannot write dataset '" + name_ + "'");
  rows_ += count;
}

void ColumnWriter::flush(const Context& c) const {
  c.check(H5Dflush(dataset_.get()), "cannot flush dataset '" + name_ + "'");
}

ColumnReader::ColumnReader(const Context& c, hid_t loc, const std::string& name,
                           H5T_class_t type_class, hsize_t width)
    : name_(name), width_(width) {
  if (!has_link(c, loc, name)) c.fail("missing dataset '" + name + "'");
  dataset_ = c.check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose,
                     "cannot open dataset '" + name + "'");
  const Handle type =
      c.check(H5Dget_type(dataset_.get()), H5Tclose, "cannot read the type of '" + name + "'");
  if (H5Tget_class(type.get()) != type_class)
    c.fail("dataset '" + name + "' has the wrong element type");
  const Handle space =
      c.check(H5Dget_space(dataset_.get()), H5Sclose, "cannot read the shape of '" + name + "'");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank != rank_of(width))
    c.fail("dataset '" + name + "' has rank " + std::to_string(rank) + ", expected " +
           std::to_string(rank_of(width)));
  hsize_t dims[2] = {0, 0};
  c.check(H5Sget_simple_extent_dims(space.get(), dims, nullptr) < 0 ? -1 : 0,
          "cannot read the shape of '" + name + "'");
  if (width != 0 && dims[1] != width)
    c.fail("dataset '" + name + "' has " + std::to_string(dims[1]) + " columns, expected " +
           std::to_string(width));
  rows_ = dims[0];
}

void ColumnReader::read(const Context& c, hid_t mem_type, void* data, hsize_t first,
                        hsize_t count) const {
  if (first + count > rows_)
    c.fail("dataset '" + name_ + "' has " + std::to_string(rows_) + " rows, row " +
           std::to_string(first + count - 1) + " was asked for");
  const Handle file_space = selected_rows(c, dataset_.get(), name_, width_, first, count);
  const Handle mem_space = memory_rows(c, width_, count);
  c.check(H5Dread(dataset_.get(), mem_type, mem_space.get(), file_space.get(), H5P_DEFAULT, data),
          "cannot read dataset '" + name_ + "'");
}

std::string ColumnReader::read_string(const Context& c, hsize_t i) const {
  const Handle type =
      c.check(H5Dget_type(dataset_.get()), H5Tclose, "cannot read the type of '" + name_ + "'");
  if (H5Tis_variable_str(type.get()) != 0) c.fail("dataset '" + name_ + "' is not fixed-length");
  const std::size_t bytes = H5Tget_size(type.get());
  if (bytes == 0 || bytes > (1u << 20)) c.fail("dataset '" + name_ + "' has an implausible size");
  std::vector<char> buffer(bytes);
  read(c, type.get(), buffer.data(), i);
  std::size_t n = 0;
  while (n < bytes && buffer[n] != '\0') ++n;
  return std::string(buffer.data(), n);
}

}  // namespace fisherkit::fisher::detail
