#pragma once
// Little helpers for the checkpoint's binary sections: raw native-endian values, length-prefixed
// strings and vectors. A short read throws std::runtime_error naming what was being read.

#include <Eigen/Core>

#include <cstdint>
#include <istream>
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

inline std::string read_string(std::istream& in, const char* what) {
  const auto n = read<std::uint64_t>(in, what);
  if (n > (1ULL << 32)) throw std::runtime_error(std::string("checkpoint corrupt at ") + what);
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
  const auto n = read<std::uint64_t>(in, what);
  if (n > (1ULL << 34) / sizeof(T))
    throw std::runtime_error(std::string("checkpoint corrupt at ") + what);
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
