#pragma once
// Private helpers of the Fisher log: RAII HDF5 handles and checked reads/writes. Every HDF5 call
// is checked; failures become FisherLogError with the file, the object and HDF5's own reason.

#include "fisherkit/fisher/fisher_log.hpp"

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

namespace fisherkit::fisher::detail {

/// Turns off HDF5's automatic error printing (we report errors ourselves).
void silence_hdf5();

/// The innermost message on HDF5's error stack (and clears it); empty when there is none.
std::string hdf5_reason();

class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(Handle&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      closer_ = o.closer_;
      o.id_ = -1;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  /// Closes now; returns false when HDF5 reports a failure.
  bool reset() {
    bool ok = true;
    if (id_ >= 0 && closer_) ok = closer_(id_) >= 0;
    id_ = -1;
    return ok;
  }

 private:
  hid_t id_ = -1;
  Closer closer_ = nullptr;
};

/// Context for error messages: "<file>: <where>: <what> (<HDF5 reason>)".
struct Context {
  std::string file;
  std::string where;
  /// The file's size in bytes: what a dataset or attribute read from it can hold at most, checked
  /// before anything is allocated for it (0: not checked, e.g. while writing).
  std::uintmax_t file_bytes = 0;
  /// Fails unless `elements` values of `element_size` bytes fit in file_bytes ("<what> announces
  /// N elements, more than the file's B bytes can hold").
  void check_fits(const std::string& what, std::uintmax_t elements, std::size_t element_size) const;
  [[noreturn]] void fail(const std::string& what) const;
  [[noreturn]] void fail_hdf5(const std::string& what) const;
  void check(herr_t status, const std::string& what) const {
    if (status < 0) fail_hdf5(what);
  }
  Handle check(hid_t id, Handle::Closer closer, const std::string& what) const {
    if (id < 0) fail_hdf5(what);
    return Handle(id, closer);
  }
};

// Writing.
void write_attribute(const Context& c, hid_t loc, const std::string& name, double value);
void write_attribute(const Context& c, hid_t loc, const std::string& name, std::int64_t value);
void write_attribute(const Context& c, hid_t loc, const std::string& name, std::uint64_t value);
void write_attribute(const Context& c, hid_t loc, const std::string& name, int value);
void write_attribute(const Context& c, hid_t loc, const std::string& name,
                     const std::vector<int>& values);
void write_attribute(const Context& c, hid_t loc, const std::string& name,
                     const std::string& value);
void write_dataset(const Context& c, hid_t loc, const std::string& name, const double* data,
                   const std::vector<hsize_t>& dims);
void write_dataset(const Context& c, hid_t loc, const std::string& name, const int* data,
                   const std::vector<hsize_t>& dims);

// Reading: each checks that the object exists and has the expected class and shape.
bool has_attribute(const Context& c, hid_t loc, const std::string& name);
double read_double_attribute(const Context& c, hid_t loc, const std::string& name);
std::int64_t read_int_attribute(const Context& c, hid_t loc, const std::string& name);
std::uint64_t read_uint_attribute(const Context& c, hid_t loc, const std::string& name);
std::vector<int> read_int_array_attribute(const Context& c, hid_t loc, const std::string& name);
std::string read_string_attribute(const Context& c, hid_t loc, const std::string& name);
bool has_link(const Context& c, hid_t loc, const std::string& name);
/// The dataset's dimensions (fails unless it exists and its rank is `rank`).
std::vector<hsize_t> dataset_dims(const Context& c, hid_t loc, const std::string& name, int rank);
void read_dataset(const Context& c, hid_t loc, const std::string& name, double* data,
                  std::size_t count);
void read_dataset(const Context& c, hid_t loc, const std::string& name, int* data,
                  std::size_t count);

}  // namespace fisherkit::fisher::detail
