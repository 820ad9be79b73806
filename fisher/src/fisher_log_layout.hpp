#pragma once
// The Fisher log's file layout (format_version 2), shared by the writer and the reader. The
// README, "Reading the Fisher log from Python", documents it for users.

#include <cstddef>

namespace fisherkit::fisher::detail {

inline constexpr int kFormatVersion = 2;

inline constexpr const char* kSnapshotsGroup = "snapshots";
inline constexpr const char* kSolveGroup = "solve";  // inside /snapshots

// Fixed-length string columns (NUL-padded); longer messages are cut (solver and status names
// are far shorter than their width).
inline constexpr std::size_t kNameBytes = 32;
inline constexpr std::size_t kMessageBytes = 256;

// Chunks of about this many bytes for the p-wide columns (at least one row each).
inline constexpr std::size_t kWideChunkBytes = 32 * 1024;
inline constexpr std::size_t kScalarChunkRows = 256;
inline constexpr std::size_t kSampleChunkRows = 1024;

}  // namespace fisherkit::fisher::detail
