// aarvis-calib's command line: every argument is either understood or
// refused (usage, exit 2); -h/--help is usage on stdout and exit 0.
#include <algorithm>
#include <string>
#include <vector>

#include "calib_check.hpp"

namespace aarvis::calib_tool {

namespace {

const char* const kUsage =
    "usage: aarvis-calib check FILE [--strict]   validate, print, sanity checks\n"
    "       aarvis-calib convert IN OUT          ROS camera_info (or OpenCV) -> OpenCV YAML\n"
    "       aarvis-calib -h | --help\n"
    "exit: 0 ok, 1 refused or I/O error, 2 usage, 3 warnings with --strict\n";

bool is_help(const std::string& a) { return a == "-h" || a == "--help"; }

int usage(const std::string& why, std::string& err) {
  err += "aarvis-calib: " + why + "\n" + kUsage;
  return 2;
}

}  // namespace

int run(const std::vector<std::string>& args, std::string& out, std::string& err) {
  if (std::any_of(args.begin(), args.end(), is_help)) {
    out += kUsage;
    return 0;
  }
  if (args.empty()) return usage("no command", err);
  const std::string& cmd = args[0];
  // Positional arguments after the command, and --strict (check only).
  std::vector<std::string> files;
  bool strict = false;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (cmd == "check" && a == "--strict") {
      strict = true;
    } else if (a.size() > 1 && a[0] == '-') {
      std::string why = "unknown option '";
      why.append(a).append("' for ").append(cmd);
      return usage(why, err);
    } else {
      files.push_back(a);
    }
  }
  if (cmd == "check") {
    if (files.size() != 1) {
      return usage(files.empty() ? "check needs one FILE"
                                 : "check takes one FILE; extra argument '" + files[1] + "'",
                   err);
    }
    const CheckReport r = check(files[0]);
    (r.loaded ? out : err) += format_report(r);
    if (!r.loaded) return 1;
    return strict && !r.warnings.empty() ? 3 : 0;
  }
  if (cmd == "convert") {
    if (files.size() != 2) {
      return usage(files.size() < 2 ? "convert needs IN and OUT"
                                    : "convert takes IN and OUT; extra argument '" + files[2] + "'",
                   err);
    }
    const std::string e = convert_to_opencv(files[0], files[1]);
    if (!e.empty()) {
      err += "aarvis-calib: " + e + "\n";
      return 1;
    }
    out += "wrote " + files[1] + " (OpenCV FileStorage)\n";
    return 0;
  }
  return usage("unknown command '" + cmd + "'", err);
}

}  // namespace aarvis::calib_tool
