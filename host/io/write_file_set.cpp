// A set of files that appears in a folder all at once or not at all. Every file is first written
// into a hidden staging folder inside the target (so each move below is a rename within one file
// system); only when all of them exist are they moved into place, each earlier file of the same
// name set aside first and put back if a move fails. A failure at any point leaves the folder
// exactly as it was; files that are not part of the set are never touched.
#include <unistd.h>

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <atomic>
#include <exception>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "msstereo/io.hpp"
#include "msstereo/types.hpp"

namespace fs = std::filesystem;

namespace msstereo {
namespace {

std::string errorText(const std::error_code& ec) {
  return ec ? " (" + ec.message() + ")" : "";
}

// Named for this process and call, so parallel runs never share one; ".msstereo-tmp-" marks it
// as a temporary for anyone who finds one after a crash.
fs::path stagingFolder(const fs::path& dir) {
  static std::atomic<unsigned long> counter{0};
  return dir / (".msstereo-tmp-" + std::to_string(::getpid()) + "-" + std::to_string(++counter));
}

// Moves the staged files into `dir`. Every file of ours already there is first set aside into
// `backup`; on any failure the moves are undone in reverse order.
void commitStaged(const fs::path& dir, const fs::path& staging,
                  const std::vector<std::string>& written, const std::set<std::string>& ours) {
  const fs::path backup = staging / ".previous";
  std::error_code ec;
  fs::create_directory(backup, ec);
  if (ec) throw InputError("output folder '" + dir.string() + "': cannot stage" + errorText(ec));
  // Checked before anything moves: a folder under an output's name cannot be replaced.
  for (const std::string& name : ours) {
    const fs::file_status st = fs::symlink_status(dir / name, ec);
    if (fs::exists(st) && !fs::is_regular_file(st) && !fs::is_symlink(st))
      throw InputError("output file '" + (dir / name).string() +
                       "': exists and is not a file; nothing was written");
  }
  std::vector<std::string> set_aside, placed;
  const auto undo = [&]() {
    std::error_code ignored;
    for (auto it = placed.rbegin(); it != placed.rend(); ++it)
      fs::rename(dir / *it, staging / *it, ignored);
    for (auto it = set_aside.rbegin(); it != set_aside.rend(); ++it)
      fs::rename(backup / *it, dir / *it, ignored);
  };
  for (const std::string& name : ours) {
    if (!fs::exists(fs::symlink_status(dir / name, ec))) continue;
    fs::rename(dir / name, backup / name, ec);
    if (ec) {
      undo();
      throw InputError("output file '" + (dir / name).string() + "': cannot replace" +
                       errorText(ec));
    }
    set_aside.push_back(name);
  }
  for (const std::string& name : written) {
    fs::rename(staging / name, dir / name, ec);
    if (ec) {
      undo();
      throw InputError("output file '" + (dir / name).string() + "': cannot move into place" +
                       errorText(ec));
    }
    placed.push_back(name);
  }
}

// The files are independent: encoded and written in parallel (PNG and cloud encoding dominate a
// frame's output). The first error (in file order) is rethrown once all writers have stopped.
void writeStagedInParallel(const fs::path& staging, const std::vector<FileWriter>& files) {
  std::vector<std::exception_ptr> errors(files.size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(files.size())), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      try {
        files[i].write((staging / files[i].name).string());
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  });
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace

void writeFileSet(const std::string& dir_name, const std::vector<FileWriter>& files,
                  const std::vector<std::string>& stale_names) {
  const fs::path dir(dir_name);
  std::error_code ec;
  const bool existed = fs::exists(dir, ec);
  if (existed && !fs::is_directory(dir, ec))
    throw InputError("output folder '" + dir_name + "': exists and is not a folder");
  if (!existed && !fs::create_directories(dir, ec))
    throw InputError("output folder '" + dir_name + "': cannot create" + errorText(ec));
  const fs::path staging = stagingFolder(dir);
  const auto cleanup = [&]() {
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    if (!existed) fs::remove_all(dir, ignored);
  };
  if (!fs::create_directory(staging, ec)) {
    cleanup();
    throw InputError("output folder '" + dir_name + "': cannot write into it" + errorText(ec));
  }
  std::vector<std::string> names;
  std::set<std::string> ours(stale_names.begin(), stale_names.end());
  for (const FileWriter& f : files) {
    const bool repeated = std::find(names.begin(), names.end(), f.name) != names.end();
    if (f.name.empty() || f.name.find('/') != std::string::npos || repeated) {
      cleanup();
      throw std::logic_error("writeFileSet: bad or repeated file name '" + f.name + "'");
    }
    names.push_back(f.name);
    ours.insert(f.name);
  }
  try {
    writeStagedInParallel(staging, files);
    commitStaged(dir, staging, names, ours);
  } catch (...) {
    cleanup();
    throw;
  }
  fs::remove_all(staging, ec);
}

}  // namespace msstereo
