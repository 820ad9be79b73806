#include "hdf5_util.hpp"

#include <cstring>

namespace fisherkit::fisher::detail {

void silence_hdf5() {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

namespace {

herr_t innermost(unsigned n, const H5E_error2_t* err, void* data) {
  auto* out = static_cast<std::string*>(data);
  if (n == 0 && err->desc) *out = err->desc;
  return 0;
}

}  // namespace

std::string hdf5_reason() {
  std::string reason;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost, &reason);
  H5Eclear2(H5E_DEFAULT);
  return reason;
}

void Context::fail(const std::string& what) const {
  std::string msg = file;
  if (!where.empty()) msg += ": " + where;
  throw FisherLogError(msg + ": " + what);
}

void Context::check_fits(const std::string& what, std::uintmax_t elements,
                         std::size_t element_size) const {
  if (file_bytes == 0 || element_size == 0) return;
  if (elements > file_bytes / element_size)
    fail(what + " announces " + std::to_string(elements) + " elements of " +
         std::to_string(element_size) + " bytes, more than the file's " +
         std::to_string(file_bytes) + " bytes can hold");
}

void Context::fail_hdf5(const std::string& what) const {
  const std::string reason = hdf5_reason();
  fail(reason.empty() ? what : what + " (HDF5: " + reason + ")");
}

namespace {

Handle scalar_space(const Context& c) {
  return c.check(H5Screate(H5S_SCALAR), H5Sclose, "cannot create a dataspace");
}

Handle simple_space(const Context& c, const std::vector<hsize_t>& dims) {
  return c.check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose,
                 "cannot create a dataspace");
}

void write_attr(const Context& c, hid_t loc, const std::string& name, hid_t file_type,
                hid_t mem_type, hid_t space, const void* data) {
  Handle a = c.check(H5Acreate2(loc, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT),
                     H5Aclose, "cannot create attribute '" + name + "'");
  c.check(H5Awrite(a.get(), mem_type, data), "cannot write attribute '" + name + "'");
  if (!a.reset()) c.fail_hdf5("cannot close attribute '" + name + "'");
}

Handle open_attr(const Context& c, hid_t loc, const std::string& name) {
  const htri_t exists = H5Aexists(loc, name.c_str());
  if (exists < 0) c.fail_hdf5("cannot look up attribute '" + name + "'");
  if (exists == 0) c.fail("missing attribute '" + name + "'");
  return c.check(H5Aopen(loc, name.c_str(), H5P_DEFAULT), H5Aclose,
                 "cannot open attribute '" + name + "'");
}

// Number of elements of an attribute's dataspace; fails unless its rank is at most max_rank.
hssize_t attr_elements(const Context& c, hid_t attr, const std::string& name, int max_rank) {
  Handle space = c.check(H5Aget_space(attr), H5Sclose, "cannot read attribute '" + name + "'");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) c.fail_hdf5("cannot read the shape of attribute '" + name + "'");
  if (rank > max_rank) c.fail("attribute '" + name + "' has rank " + std::to_string(rank));
  const hssize_t count = H5Sget_simple_extent_npoints(space.get());
  if (count < 0) c.fail_hdf5("cannot read the shape of attribute '" + name + "'");
  return count;
}

H5T_class_t attr_class(const Context& c, hid_t attr, const std::string& name) {
  Handle type = c.check(H5Aget_type(attr), H5Tclose, "cannot read the type of '" + name + "'");
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls == H5T_NO_CLASS) c.fail_hdf5("cannot read the type of attribute '" + name + "'");
  return cls;
}

template <class T>
T read_scalar(const Context& c, hid_t loc, const std::string& name, hid_t mem_type,
              H5T_class_t want, const char* kind) {
  Handle a = open_attr(c, loc, name);
  if (attr_class(c, a.get(), name) != want) c.fail("attribute '" + name + "' is not " + kind);
  if (attr_elements(c, a.get(), name, 1) != 1)
    c.fail("attribute '" + name + "' is not a single value");
  T value{};
  c.check(H5Aread(a.get(), mem_type, &value), "cannot read attribute '" + name + "'");
  return value;
}

void write_data(const Context& c, hid_t loc, const std::string& name, hid_t file_type,
                hid_t mem_type, const void* data, const std::vector<hsize_t>& dims) {
  Handle space = simple_space(c, dims);
  Handle d = c.check(
      H5Dcreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose, "cannot create dataset '" + name + "'");
  c.check(H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
          "cannot write dataset '" + name + "'");
  if (!d.reset()) c.fail_hdf5("cannot close dataset '" + name + "'");
}

Handle open_dataset(const Context& c, hid_t loc, const std::string& name) {
  if (!has_link(c, loc, name)) c.fail("missing dataset '" + name + "'");
  return c.check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose,
                 "cannot open dataset '" + name + "'");
}

void read_data(const Context& c, hid_t loc, const std::string& name, hid_t mem_type,
               H5T_class_t want, void* data, std::size_t count) {
  Handle d = open_dataset(c, loc, name);
  Handle type = c.check(H5Dget_type(d.get()), H5Tclose, "cannot read the type of '" + name + "'");
  if (H5Tget_class(type.get()) != want) c.fail("dataset '" + name + "' has the wrong element type");
  Handle space = c.check(H5Dget_space(d.get()), H5Sclose, "cannot read dataset '" + name + "'");
  const hssize_t points = H5Sget_simple_extent_npoints(space.get());
  if (points < 0) c.fail_hdf5("cannot read the shape of dataset '" + name + "'");
  if (static_cast<std::size_t>(points) != count)
    c.fail("dataset '" + name + "' has " + std::to_string(points) + " elements, expected " +
           std::to_string(count));
  c.check_fits("dataset '" + name + "'", count, H5Tget_size(mem_type));
  c.check(H5Dread(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
          "cannot read dataset '" + name + "' (truncated or corrupt file?)");
}

}  // namespace

void write_attribute(const Context& c, hid_t loc, const std::string& name, double value) {
  Handle s = scalar_space(c);
  write_attr(c, loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, s.get(), &value);
}

void write_attribute(const Context& c, hid_t loc, const std::string& name, std::int64_t value) {
  Handle s = scalar_space(c);
  write_attr(c, loc, name, H5T_STD_I64LE, H5T_NATIVE_INT64, s.get(), &value);
}

void write_attribute(const Context& c, hid_t loc, const std::string& name, std::uint64_t value) {
  Handle s = scalar_space(c);
  write_attr(c, loc, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, s.get(), &value);
}

void write_attribute(const Context& c, hid_t loc, const std::string& name, int value) {
  Handle s = scalar_space(c);
  write_attr(c, loc, name, H5T_STD_I32LE, H5T_NATIVE_INT, s.get(), &value);
}

void write_attribute(const Context& c, hid_t loc, const std::string& name,
                     const std::vector<int>& values) {
  Handle s = simple_space(c, {static_cast<hsize_t>(values.size())});
  write_attr(c, loc, name, H5T_STD_I32LE, H5T_NATIVE_INT, s.get(), values.data());
}

void write_attribute(const Context& c, hid_t loc, const std::string& name,
                     const std::string& value) {
  // Fixed-length, so the text sits in the (checksummed) object header: variable-length strings
  // live in the global heap, which has no checksum and which HDF5 reads unchecked.
  Handle type = c.check(H5Tcopy(H5T_C_S1), H5Tclose, "cannot create a string type");
  c.check(H5Tset_size(type.get(), value.size() + 1), "cannot create a string type");
  c.check(H5Tset_strpad(type.get(), H5T_STR_NULLTERM), "cannot create a string type");
  c.check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "cannot create a string type");
  Handle s = scalar_space(c);
  write_attr(c, loc, name, type.get(), type.get(), s.get(), value.c_str());
}

void write_dataset(const Context& c, hid_t loc, const std::string& name, const double* data,
                   const std::vector<hsize_t>& dims) {
  write_data(c, loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data, dims);
}

void write_dataset(const Context& c, hid_t loc, const std::string& name, const int* data,
                   const std::vector<hsize_t>& dims) {
  write_data(c, loc, name, H5T_STD_I32LE, H5T_NATIVE_INT, data, dims);
}

bool has_attribute(const Context& c, hid_t loc, const std::string& name) {
  const htri_t exists = H5Aexists(loc, name.c_str());
  if (exists < 0) c.fail_hdf5("cannot look up attribute '" + name + "'");
  return exists > 0;
}

double read_double_attribute(const Context& c, hid_t loc, const std::string& name) {
  return read_scalar<double>(c, loc, name, H5T_NATIVE_DOUBLE, H5T_FLOAT, "a floating-point value");
}

std::int64_t read_int_attribute(const Context& c, hid_t loc, const std::string& name) {
  return read_scalar<std::int64_t>(c, loc, name, H5T_NATIVE_INT64, H5T_INTEGER, "an integer");
}

std::uint64_t read_uint_attribute(const Context& c, hid_t loc, const std::string& name) {
  return read_scalar<std::uint64_t>(c, loc, name, H5T_NATIVE_UINT64, H5T_INTEGER, "an integer");
}

std::vector<int> read_int_array_attribute(const Context& c, hid_t loc, const std::string& name) {
  Handle a = open_attr(c, loc, name);
  if (attr_class(c, a.get(), name) != H5T_INTEGER)
    c.fail("attribute '" + name + "' is not an integer array");
  const hssize_t count = attr_elements(c, a.get(), name, 1);
  c.check_fits("attribute '" + name + "'", static_cast<std::uintmax_t>(count), sizeof(int));
  std::vector<int> values(static_cast<std::size_t>(count));
  if (count > 0)
    c.check(H5Aread(a.get(), H5T_NATIVE_INT, values.data()),
            "cannot read attribute '" + name + "'");
  return values;
}

std::string read_string_attribute(const Context& c, hid_t loc, const std::string& name) {
  Handle a = open_attr(c, loc, name);
  Handle type = c.check(H5Aget_type(a.get()), H5Tclose, "cannot read the type of '" + name + "'");
  if (H5Tget_class(type.get()) != H5T_STRING) c.fail("attribute '" + name + "' is not a string");
  if (attr_elements(c, a.get(), name, 1) != 1)
    c.fail("attribute '" + name + "' is not a single string");
  const htri_t variable = H5Tis_variable_str(type.get());
  if (variable < 0) c.fail_hdf5("cannot read the type of attribute '" + name + "'");
  if (variable > 0) {
    Handle mem = c.check(H5Tcopy(H5T_C_S1), H5Tclose, "cannot create a string type");
    c.check(H5Tset_size(mem.get(), H5T_VARIABLE), "cannot create a string type");
    const H5T_cset_t cset = H5Tget_cset(type.get());  // HDF5 does not convert ASCII <-> UTF-8
    if (cset < 0) c.fail_hdf5("cannot read the type of attribute '" + name + "'");
    c.check(H5Tset_cset(mem.get(), cset), "cannot create a string type");
    char* p = nullptr;
    c.check(H5Aread(a.get(), mem.get(), &p), "cannot read attribute '" + name + "'");
    std::string value = p ? p : "";
    Handle space = scalar_space(c);
    H5Dvlen_reclaim(mem.get(), space.get(), H5P_DEFAULT, &p);
    return value;
  }
  const std::size_t size = H5Tget_size(type.get());
  if (size == 0) c.fail_hdf5("cannot read the type of attribute '" + name + "'");
  c.check_fits("attribute '" + name + "'", size, 1);
  std::vector<char> buf(size + 1, '\0');
  c.check(H5Aread(a.get(), type.get(), buf.data()), "cannot read attribute '" + name + "'");
  return std::string(buf.data(), strnlen(buf.data(), size));
}

bool has_link(const Context& c, hid_t loc, const std::string& name) {
  const htri_t exists = H5Lexists(loc, name.c_str(), H5P_DEFAULT);
  if (exists < 0) c.fail_hdf5("cannot look up '" + name + "'");
  return exists > 0;
}

std::vector<hsize_t> dataset_dims(const Context& c, hid_t loc, const std::string& name, int rank) {
  Handle d = open_dataset(c, loc, name);
  Handle space = c.check(H5Dget_space(d.get()), H5Sclose, "cannot read dataset '" + name + "'");
  const int r = H5Sget_simple_extent_ndims(space.get());
  if (r < 0) c.fail_hdf5("cannot read the shape of dataset '" + name + "'");
  if (r != rank)
    c.fail("dataset '" + name + "' has rank " + std::to_string(r) + ", expected " +
           std::to_string(rank));
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0)
    c.fail_hdf5("cannot read the shape of dataset '" + name + "'");
  return dims;
}

void read_dataset(const Context& c, hid_t loc, const std::string& name, double* data,
                  std::size_t count) {
  read_data(c, loc, name, H5T_NATIVE_DOUBLE, H5T_FLOAT, data, count);
}

void read_dataset(const Context& c, hid_t loc, const std::string& name, int* data,
                  std::size_t count) {
  read_data(c, loc, name, H5T_NATIVE_INT, H5T_INTEGER, data, count);
}

}  // namespace fisherkit::fisher::detail
