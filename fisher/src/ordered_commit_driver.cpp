#include "ordered_commit_driver.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <map>
#include <new>
#include <vector>

namespace fisherkit::fisher::detail {

namespace {

struct PendingWrite {
  haddr_t addr;
  std::vector<unsigned char> bytes;
};

struct OrderedFile {
  H5FD_t base;  // first: HDF5 sees an H5FD_t*
  int fd = -1;
  dev_t device = 0;
  ino_t inode = 0;
  haddr_t eoa = 0;
  haddr_t size = 0;                    // the file's length on disk
  std::map<haddr_t, haddr_t> written;  // byte ranges [first, end) the file has held, merged
  std::vector<PendingWrite> pending;   // since the last commit, in HDF5's order
};

OrderedFile* as_file(H5FD_t* f) {
  return reinterpret_cast<OrderedFile*>(f);
}
const OrderedFile* as_file(const H5FD_t* f) {
  return reinterpret_cast<const OrderedFile*>(f);
}

bool overlaps_written(const OrderedFile& f, haddr_t first, haddr_t end) {
  auto it = f.written.upper_bound(first);
  if (it != f.written.begin()) {
    auto prev = std::prev(it);
    if (prev->second > first) return true;
  }
  return it != f.written.end() && it->first < end;
}

void mark_written(OrderedFile& f, haddr_t first, haddr_t end) {
  auto it = f.written.upper_bound(first);
  if (it != f.written.begin()) {
    auto prev = std::prev(it);
    if (prev->second >= first) {
      first = prev->first;
      end = std::max(end, prev->second);
      it = f.written.erase(prev);
    }
  }
  while (it != f.written.end() && it->first <= end) {
    end = std::max(end, it->second);
    it = f.written.erase(it);
  }
  f.written.emplace(first, end);
}

bool write_all(int fd, const unsigned char* p, std::size_t n, haddr_t addr) {
  while (n > 0) {
    const ssize_t w = ::pwrite(fd, p, n, static_cast<off_t>(addr));
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<std::size_t>(w);
    addr += static_cast<haddr_t>(w);
  }
  return true;
}

bool commit(OrderedFile& f) {
  std::vector<const PendingWrite*> fresh, rewrites;
  for (const PendingWrite& w : f.pending) {
    const haddr_t end = w.addr + w.bytes.size();
    (overlaps_written(f, w.addr, end) ? rewrites : fresh).push_back(&w);
  }
  for (const PendingWrite* w : fresh)
    if (!write_all(f.fd, w->bytes.data(), w->bytes.size(), w->addr)) return false;
  if (f.eoa > f.size) {
    if (::ftruncate(f.fd, static_cast<off_t>(f.eoa)) != 0) return false;
    f.size = f.eoa;
  }
  std::stable_partition(rewrites.begin(), rewrites.end(),
                        [](const PendingWrite* w) { return w->addr == 0; });
  for (const PendingWrite* w : rewrites)
    if (!write_all(f.fd, w->bytes.data(), w->bytes.size(), w->addr)) return false;
  for (const PendingWrite& w : f.pending) {
    mark_written(f, w.addr, w.addr + w.bytes.size());
    f.size = std::max<haddr_t>(f.size, w.addr + w.bytes.size());
  }
  f.pending.clear();
  return true;
}

herr_t fail() {
  return -1;
}

H5FD_t* open_file(const char* name, unsigned flags, hid_t, haddr_t) {
  int o = (flags & H5F_ACC_RDWR) ? O_RDWR : O_RDONLY;
  if (flags & H5F_ACC_TRUNC) o |= O_TRUNC;
  if (flags & H5F_ACC_CREAT) o |= O_CREAT;
  if (flags & H5F_ACC_EXCL) o |= O_EXCL;
  const int fd = ::open(name, o, 0666);
  if (fd < 0) return nullptr;
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    return nullptr;
  }
  auto* f = new (std::nothrow) OrderedFile();
  if (f == nullptr) {
    ::close(fd);
    return nullptr;
  }
  f->fd = fd;
  f->device = st.st_dev;
  f->inode = st.st_ino;
  f->size = static_cast<haddr_t>(st.st_size);
  if (f->size > 0) f->written.emplace(0, f->size);
  return &f->base;
}

herr_t close_file(H5FD_t* file) {
  OrderedFile* f = as_file(file);
  const bool ok = commit(*f);
  const bool closed = ::close(f->fd) == 0;
  delete f;
  return ok && closed ? 0 : fail();
}

int compare(const H5FD_t* a, const H5FD_t* b) {
  const OrderedFile* x = as_file(a);
  const OrderedFile* y = as_file(b);
  if (x->device != y->device) return x->device < y->device ? -1 : 1;
  if (x->inode != y->inode) return x->inode < y->inode ? -1 : 1;
  return 0;
}

herr_t query(const H5FD_t*, unsigned long* flags) {
  *flags = H5FD_FEAT_AGGREGATE_METADATA | H5FD_FEAT_DATA_SIEVE | H5FD_FEAT_AGGREGATE_SMALLDATA;
  return 0;
}

haddr_t get_eoa(const H5FD_t* file, H5FD_mem_t) {
  return as_file(file)->eoa;
}

herr_t set_eoa(H5FD_t* file, H5FD_mem_t, haddr_t addr) {
  as_file(file)->eoa = addr;
  return 0;
}

haddr_t get_eof(const H5FD_t* file, H5FD_mem_t) {
  const OrderedFile* f = as_file(file);
  haddr_t eof = f->size;
  for (const PendingWrite& w : f->pending) eof = std::max<haddr_t>(eof, w.addr + w.bytes.size());
  return eof;
}

herr_t get_handle(H5FD_t* file, hid_t, void** handle) {
  *handle = &as_file(file)->fd;
  return 0;
}

herr_t read(H5FD_t* file, H5FD_mem_t, hid_t, haddr_t addr, size_t size, void* buffer) {
  OrderedFile* f = as_file(file);
  auto* out = static_cast<unsigned char*>(buffer);
  std::size_t done = 0;
  while (done < size) {
    const ssize_t r = ::pread(f->fd, out + done, size - done, static_cast<off_t>(addr + done));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return fail();
    if (r == 0) break;
    done += static_cast<std::size_t>(r);
  }
  std::memset(out + done, 0, size - done);    // past the end of the file reads as zeros
  for (const PendingWrite& w : f->pending) {  // later writes win
    const haddr_t first = std::max<haddr_t>(addr, w.addr);
    const haddr_t end = std::min<haddr_t>(addr + size, w.addr + w.bytes.size());
    if (first < end)
      std::memcpy(out + (first - addr), w.bytes.data() + (first - w.addr), end - first);
  }
  return 0;
}

herr_t write(H5FD_t* file, H5FD_mem_t, hid_t, haddr_t addr, size_t size, const void* buffer) {
  OrderedFile* f = as_file(file);
  const auto* p = static_cast<const unsigned char*>(buffer);
  try {
    f->pending.push_back({addr, std::vector<unsigned char>(p, p + size)});
  } catch (const std::bad_alloc&) {
    return fail();
  }
  return 0;
}

herr_t flush(H5FD_t* file, hid_t, hbool_t) {
  return commit(*as_file(file)) ? 0 : fail();
}

// HDF5 asks for the file's length to match its allocated space. A longer file waits for the next
// commit (step 2); a shorter one happens only at close, when HDF5 hands back the unused end of
// its allocation blocks, and the file is cut there, after the final commit, so that a reopened
// file's length is exactly what its superblock covers.
herr_t truncate(H5FD_t* file, hid_t, hbool_t closing) {
  OrderedFile* f = as_file(file);
  if (!closing || f->eoa >= f->size) return 0;
  if (!commit(*f)) return fail();
  if (::ftruncate(f->fd, static_cast<off_t>(f->eoa)) != 0) return fail();
  f->size = f->eoa;
  return 0;
}

H5FD_class_t make_class() {
  H5FD_class_t c;
  std::memset(&c, 0, sizeof c);
  c.name = "fisherkit_ordered_commit";
  c.maxaddr = (static_cast<haddr_t>(1) << (8 * sizeof(off_t) - 1)) - 1;
  c.fc_degree = H5F_CLOSE_WEAK;
  c.open = open_file;
  c.close = close_file;
  c.cmp = compare;
  c.query = query;
  c.get_eoa = get_eoa;
  c.set_eoa = set_eoa;
  c.get_eof = get_eof;
  c.get_handle = get_handle;
  c.read = read;
  c.write = write;
  c.flush = flush;
  c.truncate = truncate;
  const H5FD_mem_t map[H5FD_MEM_NTYPES] = H5FD_FLMAP_DICHOTOMY;
  std::copy(std::begin(map), std::end(map), std::begin(c.fl_map));
  return c;
}

}  // namespace

hid_t ordered_commit_driver() {
  static const H5FD_class_t cls = make_class();
  static const hid_t id = H5FDregister(&cls);
  return id;
}

}  // namespace fisherkit::fisher::detail
