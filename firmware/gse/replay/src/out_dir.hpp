#pragma once
// aarvis-replay's output folder: it holds one run, and the tool deletes
// nothing it did not write.
//
// Every file and folder a run writes is listed (before it is written) in
// OUT/aarvis-replay.manifest, one relative path a line, folders ending in
// '/'. A new run into the same folder:
//   - refuses an output folder that is, contains or lies inside any input
//     (the recording, the assets, the configuration): input is never touched;
//   - refuses a folder holding anything the manifest does not list (a
//     folder that is not empty and has no manifest included), naming what;
//   - then removes the previous run's files, so no stale result survives.
// A run that fails removes what it wrote (discard()); results are written
// under a temporary name and renamed when complete (commit()).
#include <fstream>
#include <string>
#include <vector>

namespace aarvis::replay {

class OutDir {
 public:
  static constexpr const char* kManifest = "aarvis-replay.manifest";

  // Checks `dir` against the inputs (paths that must not overlap it) and its
  // contents; InputError naming what is wrong, with nothing changed.
  OutDir(std::string dir, const std::vector<std::string>& inputs);
  ~OutDir() = default;
  OutDir(const OutDir&) = delete;
  OutDir& operator=(const OutDir&) = delete;
  OutDir(OutDir&&) = delete;
  OutDir& operator=(OutDir&&) = delete;

  // Removes the previous run's files (the manifest's) and starts this run's
  // manifest. Call once the inputs are checked.
  void begin();
  const std::string& dir() const { return dir_; }
  std::string path(const std::string& rel) const { return dir_ + "/" + rel; }
  // Lists `rel` (a file, or a folder: created here) before it is written;
  // returns its path.
  std::string add(const std::string& rel);
  std::string add_dir(const std::string& rel);
  // A result file: add(rel) and its temporary name; write to temp_path(rel),
  // then commit(rel) renames it into place.
  std::string temp_path(const std::string& rel);
  void commit(const std::string& rel);
  // Removes everything this run wrote (a failed run leaves no result).
  void discard() noexcept;

 private:
  std::string dir_;
  std::vector<std::string> previous_;  // the previous run's manifest
  std::vector<std::string> written_;   // this run's
  std::ofstream manifest_;
  bool begun_ = false;
};

// Whether one of two paths is, or lies inside, the other (after resolving
// symbolic links and "..").
bool paths_overlap(const std::string& a, const std::string& b);

}  // namespace aarvis::replay
