#pragma once
// A POSIX file driver for HDF5 that makes each flush a crash-safe commit. HDF5 writes metadata in
// no particular order during a flush, and rewrites some blocks in place (a group's link storage,
// the superblock), so a process killed inside a flush can leave a file that references blocks it
// never wrote. This driver holds every write until the next flush and then writes:
//   1. the bytes the file has never held (new objects, new raw data), in any order;
//   2. the file's length up to HDF5's end of allocated space;
//   3. the superblock;
//   4. the rewrites of blocks the file already holds, in the order HDF5 issued them.
// A kill (which completes the write(2) in progress and makes no further one) during 1 or 2 leaves
// the previous commit untouched; after 3 the superblock covers every block written; 4 is, for
// the Fisher log (whose groups keep their links compactly in their own header, see
// fisher_log.cpp), one rewritten header per flush.

#include <hdf5.h>

namespace fisherkit::fisher::detail {

/// The driver's id, registered with HDF5 on first use.
hid_t ordered_commit_driver();

}  // namespace fisherkit::fisher::detail
