#pragma once
// Little helpers for the checkpoint's binary sections: raw native-endian values, length-prefixed
// strings and vectors. A short read throws std::runtime_error naming what was being read. The
// streams read from must be seekable (files, string streams): a length prefix or a count is
// checked against the bytes left before it sizes anything, so a corrupt one is refused instead of
// allocated.

#include <Eigen/Core>

#include <cstdint>
#include <ios>
#include <istream>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace fisherkit::agent::binary {

template <class T>
void write(std::ostream& out, const T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  out.write(reinterpret_cast<const char*>(&v), sizeof(T));
}

template <class T>
T read(std::istream& in, const char* what) {
  static_assert(std::is_trivially_copyable_v<T>);
  T v{};
  if (!in.read(reinterpret_cast<char*>(&v), sizeof(T)))
    throw std::runtime_error(std::string("checkpoint truncated while reading ") + what);
  return v;
}

inline void write_string(std::ostream& out, const std::string& s) {
  write<std::uint64_t>(out, s.size());
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
}

/// The bytes between the read position and the end of the stream (the position is kept).
inline std::uint64_t bytes_left(std::istream& in, const char* what) {
  const std::streamoff here = in.tellg();
  if (here < 0)
    throw std::runtime_error(std::string("checkpoint unreadable before ") + what +
                             " (the stream has no position)");
  in.seekg(0, std::ios::end);
  const std::streamoff end = in.tellg();
  in.seekg(here);
  if (!in || end < here)
    throw std::runtime_error(std::string("checkpoint unreadable before ") + what +
                             " (the stream has no end)");
  return static_cast<std::uint64_t>(end - here);
}

/// A u64 count of items of `item_bytes` bytes each, refused unless that many bytes are left.
inline std::uint64_t read_length(std::istream& in, const char* what, std::uint64_t item_bytes) {
  const auto n = read<std::uint64_t>(in, what);
  const std::uint64_t left = bytes_left(in, what);
  if (n > left / item_bytes) {
    const bool fits = n <= std::numeric_limits<std::uint64_t>::max() / item_bytes;
    throw std::runtime_error(
        std::string("checkpoint corrupt at ") + what + ": " +
        (fits ? std::to_string(n * item_bytes) + " bytes"
              : std::to_string(n) + " items of " + std::to_string(item_bytes) + " bytes") +
        " announced, " + std::to_string(left) + " left");
  }
  return n;
}

/// An i64 counter of the run (episodes, steps, updates): refused when negative, or so large that
/// counting on would overflow (no run comes near 2^62).
inline std::int64_t read_counter(std::istream& in, const char* what) {
  const auto v = read<std::int64_t>(in, what);
  if (v < 0 || v > (std::int64_t{1} << 62))
    throw std::runtime_error(std::string("checkpoint corrupt at ") + what + ": " +
                             std::to_string(v) + " is not a count");
  return v;
}

inline std::string read_string(std::istream& in, const char* what) {
  const auto n = read_length(in, what, 1);
  std::string s(n, '\0');
  if (n > 0 && !in.read(s.data(), static_cast<std::streamsize>(n)))
    throw std::runtime_error(std::string("checkpoint truncated while reading ") + what);
  return s;
}

template <class T>
void write_array(std::ostream& out, const T* data, std::uint64_t n) {
  write<std::uint64_t>(out, n);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(n * sizeof(T)));
}

template <class T>
std::vector<T> read_vector(std::istream& in, const char* what) {
  const auto n = read_length(in, what, sizeof(T));
  std::vector<T> v(n);
  if (n > 0 &&
      !in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T))))
    throw std::runtime_error(std::string("checkpoint truncated while reading ") + what);
  return v;
}

inline void write_vector(std::ostream& out, const Eigen::VectorXd& v) {
  write_array(out, v.data(), static_cast<std::uint64_t>(v.size()));
}

inline Eigen::VectorXd read_eigen(std::istream& in, const char* what) {
  const auto v = read_vector<double>(in, what);
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

}  // namespace fisherkit::agent::binary
