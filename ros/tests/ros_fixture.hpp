// Test fixture of the ROS tests: a roscore of this test process on a free loopback port (started
// on first use, stopped at exit), child processes that cannot outlive the test, and waits on a
// condition with a timeout instead of sleeps.
#pragma once

#include <sys/types.h>

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace rostest {

/// Polls `condition` every 10 ms until it holds or `timeout_s` passes; returns whether it held.
bool waitFor(const std::function<bool()>& condition, double timeout_s);

/// A fresh folder under the test's temporary folder.
std::string tempDir(const std::string& name);

/// Runs a shell command; returns its exit code and puts stdout + stderr in `output`.
int runCommand(const std::string& command, std::string* output = nullptr);

/// A child process with its stdout and stderr in a log file; killed (SIGKILL) when this object or
/// the test process dies.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::string& log_path,
        const std::map<std::string, std::string>& extra_env = {});
  ~Child();
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  /// Waits up to `timeout_s` for the child to exit; returns false if it is still running.
  bool waitExit(double timeout_s, int* exit_code);
  /// SIGINT, then SIGKILL after `grace_s`.
  void stop(double grace_s = 5.0);
  std::string log() const;
  bool logContains(const std::string& text) const { return log().find(text) != std::string::npos; }

 private:
  pid_t pid_ = -1;
  std::string log_path_;
};

/// Starts the roscore (once per test process) and initialises this process as a ROS node with
/// an asynchronous spinner. Safe to call from every test.
void startRos();

}  // namespace rostest
