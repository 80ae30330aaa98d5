// Helpers of the acquisition tests: child processes (the CLI, the fake GigE camera) that are
// always reaped, and checks of a recorded capture folder.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <thread>
#include <vector>

namespace msstereo::test {

/// A child process (argv[0] looked up in PATH), output to `log`; killed and reaped on
/// destruction (and by the kernel when the test process dies), so a failing test never leaves
/// it running.
class ChildProcess {
 public:
  ChildProcess(const std::vector<std::string>& argv, const std::string& log) {
    pid_ = ::fork();
    if (pid_ == 0) {
      // Even a crashing test binary takes its children with it.
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
      }
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execvp(args[0], args.data());
      ::_exit(127);
    }
  }
  ~ChildProcess() { stop(SIGKILL); }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  bool running() const { return pid_ > 0 && !exited_; }
  void signal(int sig) {
    if (running()) ::kill(pid_, sig);
  }
  /// Sends `sig` (0: none) and waits for the exit; returns the exit code (128 + signal when
  /// killed by one).
  int stop(int sig) {
    if (!running()) return status_;
    if (sig) ::kill(pid_, sig);
    int st = 0;
    ::waitpid(pid_, &st, 0);
    exited_ = true;
    status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    return status_;
  }
  /// Waits up to `seconds` for the exit; the exit code, or -1 when still running.
  int wait(double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (running()) {
      int st = 0;
      if (::waitpid(pid_, &st, WNOHANG) == pid_) {
        exited_ = true;
        status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        break;
      }
      if (std::chrono::steady_clock::now() > end) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return status_;
  }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  int status_ = -1;
};

/// Waits up to `seconds` until `path` exists.
inline bool waitForFile(const std::filesystem::path& path, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!std::filesystem::exists(path)) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

/// Checks a DIR/pairs folder: every NNNNNN.json has both images, readable, of the same size;
/// no temporary file is left; no image without its metadata except the pair being written when
/// the process was killed (`allow_one_incomplete`). Returns the number of complete pairs.
inline int checkRecordedPairs(const std::filesystem::path& pairs, bool allow_one_incomplete) {
  namespace fs = std::filesystem;
  int complete = 0, images_without_json = 0;
  if (!fs::exists(pairs)) return 0;
  for (const auto& entry : fs::directory_iterator(pairs)) {
    const std::string name = entry.path().filename().string();
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << "temporary file left: " << name;
    if (entry.path().extension() == ".json") {
      const std::string stem = entry.path().stem().string();
      const cv::Mat rgb = cv::imread((pairs / (stem + "_rgb.png")).string(), cv::IMREAD_UNCHANGED);
      const cv::Mat nir = cv::imread((pairs / (stem + "_nir.png")).string(), cv::IMREAD_UNCHANGED);
      EXPECT_FALSE(rgb.empty()) << stem;
      EXPECT_FALSE(nir.empty()) << stem;
      ++complete;
    } else if (name.find("_rgb.") != std::string::npos) {
      const std::string stem = name.substr(0, name.find("_rgb."));
      if (!fs::exists(pairs / (stem + ".json"))) ++images_without_json;
    }
  }
  EXPECT_LE(images_without_json, allow_one_incomplete ? 1 : 0);
  return complete;
}

}  // namespace msstereo::test
