#pragma once
// Tool runs shared by the test processes of one suite. CTest runs each test in its own process,
// possibly several at once, and a study run takes seconds to minutes: the first process (under a
// file lock) runs the tools and stamps the results with the tool's modification time; the others,
// and later test runs of the same build, reuse them while that stamp is current.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace fisherkit::test_support {

/// A folder below the temporary directory for `suite`'s shared runs of `tool`, one per build tree
/// (the name carries a hash of the tool's path), so the runs of two builds never meet.
inline std::filesystem::path shared_runs_root(const std::string& suite, const std::string& tool) {
  return std::filesystem::temp_directory_path() /
         ("fisherkit_test_" + suite + "_" + std::to_string(std::hash<std::string>{}(tool)));
}

/// One run: the folder below the root it writes (removed before it runs again) and the run itself,
/// returning the tool's exit status.
struct SharedRun {
  std::string folder;
  std::function<int()> run;
};

/// The exit status of each run, running them (in order) only when `root` holds no results stamped
/// with `tool`'s current modification time.
inline std::vector<int> run_once_per_build(const std::filesystem::path& root,
                                           const std::string& tool,
                                           const std::vector<SharedRun>& runs) {
  namespace fs = std::filesystem;
  fs::create_directories(root);
  const int fd = ::open((root / "lock").c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot open the lock file in " + root.string());
  ::flock(fd, LOCK_EX);
  const std::string stamp = std::to_string(fs::last_write_time(tool).time_since_epoch().count());
  std::vector<int> status(runs.size(), -1);
  std::ifstream marker_in(root / "stamp.txt");
  std::string old_stamp;
  marker_in >> old_stamp;
  for (int& s : status) marker_in >> s;
  if (!marker_in || old_stamp != stamp) {
    for (const SharedRun& r : runs) fs::remove_all(root / r.folder);
    for (std::size_t i = 0; i < runs.size(); ++i) status[i] = runs[i].run();
    std::ofstream marker(root / "stamp.txt");
    marker << stamp;
    for (int s : status) marker << ' ' << s;
  }
  ::flock(fd, LOCK_UN);
  ::close(fd);
  return status;
}

}  // namespace fisherkit::test_support
