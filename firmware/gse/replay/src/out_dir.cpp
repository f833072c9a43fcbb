#include "out_dir.hpp"

#include <algorithm>
#include <filesystem>
#include <set>
#include <utility>

#include "replay.hpp"

namespace aarvis::replay {

namespace fs = std::filesystem;

namespace {

fs::path resolved(const std::string& p) {
  std::error_code ec;
  fs::path r = fs::weakly_canonical(fs::absolute(p), ec);
  if (ec) r = fs::absolute(p).lexically_normal();
  if (r.filename().empty()) r = r.parent_path();  // "a/b/" -> "a/b"
  return r;
}

// p is q or an ancestor of q (component-wise).
bool is_prefix(const fs::path& p, const fs::path& q) {
  auto it = q.begin();
  for (const auto& c : p) {
    if (it == q.end() || *it != c) return false;
    ++it;
  }
  return true;
}

// A manifest line must name something inside the folder.
bool inside(const std::string& rel) {
  if (rel.empty() || rel[0] == '/') return false;
  const fs::path p(rel);
  return std::none_of(p.begin(), p.end(), [](const fs::path& c) { return c == ".."; });
}

std::string list_some(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size() && i < 5; ++i) s += (i > 0 ? ", " : "") + v[i];
  if (v.size() > 5) s += ", ... (" + std::to_string(v.size()) + " in all)";
  return s;
}

}  // namespace

bool paths_overlap(const std::string& a, const std::string& b) {
  const fs::path ra = resolved(a);
  const fs::path rb = resolved(b);
  return is_prefix(ra, rb) || is_prefix(rb, ra);
}

OutDir::OutDir(std::string dir, const std::vector<std::string>& inputs) : dir_(std::move(dir)) {
  if (dir_.empty()) throw InputError("--out: empty output folder name");
  for (const std::string& in : inputs) {
    if (in.empty()) continue;
    if (paths_overlap(dir_, in)) {
      throw InputError(dir_ + ": the output folder overlaps the input " + in +
                       " (it is, contains or lies inside it): give an --out apart from every "
                       "input; aarvis-replay never writes into or deletes its input");
    }
  }
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(dir_, ec))) return;  // a new folder
  if (!fs::is_directory(dir_, ec)) throw InputError(dir_ + ": --out exists and is not a folder");
  const std::string manifest = path(kManifest);
  std::set<std::string> listed;
  if (fs::exists(fs::symlink_status(manifest, ec))) {
    std::ifstream m(manifest);
    if (!m || !fs::is_regular_file(fs::symlink_status(manifest, ec))) {
      throw InputError(manifest + ": cannot read the output folder's manifest");
    }
    int n = 0;
    for (std::string line; std::getline(m, line);) {
      ++n;
      if (line.empty() || line[0] == '#') continue;
      if (!inside(line)) {
        std::string msg = manifest;
        msg += ":" + std::to_string(n) + ": '" + line +
               "' is not a path inside the output folder: not a manifest aarvis-replay wrote; "
               "give a new --out";
        throw InputError(msg);
      }
      previous_.push_back(line);
      listed.insert(line);
    }
  }
  // Everything in the folder must be the previous run's (folders listed with
  // a trailing '/'); symbolic links are entries, never followed.
  std::vector<std::string> foreign;
  fs::recursive_directory_iterator it(dir_, ec);
  for (std::size_t guard = 0; !ec && it != fs::recursive_directory_iterator() && guard < 10000000;
       ++guard) {
    const std::string rel = it->path().lexically_relative(dir_).generic_string();
    const bool is_dir = it->is_directory(ec) && !it->is_symlink(ec);
    if (rel != kManifest && listed.count(is_dir ? rel + "/" : rel) == 0) {
      foreign.push_back(is_dir ? rel + "/" : rel);
      if (is_dir) it.disable_recursion_pending();  // its contents are foreign too
    }
    it.increment(ec);
  }
  if (ec) throw InputError(dir_ + ": cannot read the output folder: " + ec.message());
  if (!foreign.empty()) {
    throw InputError(dir_ + ": the output folder holds " + std::to_string(foreign.size()) +
                     " entr" + (foreign.size() == 1 ? "y" : "ies") +
                     " aarvis-replay did not write (" + list_some(foreign) +
                     "); nothing was changed: give a new or empty --out, or move them away");
  }
}

void OutDir::begin() {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw InputError(dir_ + ": cannot create: " + ec.message());
  // The previous run's files, then its folders deepest first (each is empty
  // by then: the constructor found nothing else in them).
  std::vector<std::string> dirs;
  for (const std::string& rel : previous_) {
    if (rel.back() == '/') {
      dirs.push_back(rel);
    } else {
      fs::remove(path(rel), ec);
      if (ec) throw InputError(path(rel) + ": cannot remove the previous run's file: " + ec.message());
    }
  }
  std::sort(dirs.begin(), dirs.end(),
            [](const std::string& a, const std::string& b) { return a.size() > b.size(); });
  for (const std::string& rel : dirs) fs::remove(path(rel), ec);
  previous_.clear();
  begun_ = true;
  manifest_.open(path(kManifest), std::ios::trunc);
  manifest_ << "# aarvis-replay: what the last run into this folder wrote (the next run removes "
               "these, and only these)\n";
  manifest_.flush();
  if (!manifest_) throw InputError(path(kManifest) + ": cannot write the manifest");
}

std::string OutDir::add(const std::string& rel) {
  if (std::find(written_.begin(), written_.end(), rel) == written_.end()) {
    written_.push_back(rel);
    manifest_ << rel << '\n';
    manifest_.flush();
    if (!manifest_) throw InputError(path(kManifest) + ": cannot write the manifest");
  }
  return path(rel);
}

std::string OutDir::add_dir(const std::string& rel) {
  // Each level once: "scenario/", then "scenario/frames/".
  fs::path sofar;
  for (const auto& c : fs::path(rel)) {
    sofar /= c;
    (void)add(sofar.generic_string() + "/");
  }
  std::error_code ec;
  fs::create_directories(path(rel), ec);
  if (ec) throw InputError(path(rel) + ": cannot create: " + ec.message());
  return path(rel);
}

std::string OutDir::temp_path(const std::string& rel) {
  (void)add(rel);
  return add(rel + ".part");
}

void OutDir::commit(const std::string& rel) {
  std::error_code ec;
  fs::rename(path(rel + ".part"), path(rel), ec);
  if (ec) throw InputError(path(rel) + ": cannot rename into place: " + ec.message());
}

void OutDir::discard() noexcept {
  if (!begun_) return;  // nothing written: the previous run's files stay listed
  manifest_.close();
  bool all = true;
  std::error_code ec;
  std::vector<std::string> dirs;
  for (const std::string& rel : written_) {
    if (rel.back() == '/') {
      dirs.push_back(rel);
    } else if (fs::exists(fs::symlink_status(path(rel), ec)) && !fs::remove(path(rel), ec)) {
      all = false;
    }
  }
  std::sort(dirs.begin(), dirs.end(),
            [](const std::string& a, const std::string& b) { return a.size() > b.size(); });
  for (const std::string& rel : dirs) {
    if (fs::exists(path(rel), ec) && !fs::remove(path(rel), ec)) all = false;
  }
  if (all) fs::remove(path(kManifest), ec);
  written_.clear();
}

}  // namespace aarvis::replay
