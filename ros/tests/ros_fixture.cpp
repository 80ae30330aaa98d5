#include "ros_fixture.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>

namespace rostest {
namespace {

namespace fs = std::filesystem;

int freeLoopbackPort() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  if (s < 0 || bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    throw std::runtime_error("no free loopback port");
  }
  const int port = ntohs(a.sin_port);
  close(s);
  return port;
}

const std::string& testRoot() {
  static const std::string root = [] {
    char tmpl[] = "/tmp/msstereo-ros-test-XXXXXX";
    const char* d = mkdtemp(tmpl);
    if (d == nullptr) throw std::runtime_error("mkdtemp failed");
    return std::string(d);
  }();
  return root;
}

// The roscore and this process's ROS node; torn down when the test program ends.
class RosEnvironment : public ::testing::Environment {
 public:
  void start() {
    if (roscore_) return;
    const int port = freeLoopbackPort();
    const std::string uri = "http://127.0.0.1:" + std::to_string(port) + "/";
    const std::string home = testRoot() + "/ros_home";
    fs::create_directories(home);
    setenv("ROS_MASTER_URI", uri.c_str(), 1);
    setenv("ROS_IP", "127.0.0.1", 1);
    unsetenv("ROS_HOSTNAME");
    setenv("ROS_HOME", home.c_str(), 1);
    setenv("ROS_LOG_DIR", (home + "/log").c_str(), 1);
    setenv("ROS_PACKAGE_PATH", MSSTEREO_ROS_PACKAGE_PATH ":/usr/share", 1);
    // Unbuffered, so a log line of a child is in its log file when it is printed.
    setenv("ROSCONSOLE_STDOUT_LINE_BUFFERED", "1", 1);
    setenv("PYTHONUNBUFFERED", "1", 1);
    roscore_ = std::make_unique<Child>(
        std::vector<std::string>{"roscore", "-p", std::to_string(port)}, home + "/roscore.log");
    int argc = 0;
    ros::init(argc, nullptr, "msstereo_ros_test",
              ros::init_options::NoSigintHandler | ros::init_options::AnonymousName);
    if (!waitFor([] { return ros::master::check(); }, 30.0)) {
      ADD_FAILURE() << "roscore did not come up on " << uri << ":\n" << roscore_->log();
      throw std::runtime_error("no roscore");
    }
    ros::start();
    spinner_ = std::make_unique<ros::AsyncSpinner>(2);
    spinner_->start();
  }
  void TearDown() override {
    if (spinner_) spinner_->stop();
    spinner_.reset();
    if (ros::isStarted()) ros::shutdown();
    if (roscore_) roscore_->stop(10.0);
    roscore_.reset();
    std::error_code ec;
    fs::remove_all(testRoot(), ec);
  }

 private:
  std::unique_ptr<Child> roscore_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
};

RosEnvironment* environment() {
  static RosEnvironment* env =
      static_cast<RosEnvironment*>(::testing::AddGlobalTestEnvironment(new RosEnvironment));
  return env;
}
// Registered before main runs, so that TearDown happens even if no test started ROS.
[[maybe_unused]] RosEnvironment* const kRegistered = environment();

}  // namespace

bool waitFor(const std::function<bool()>& condition, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!condition()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

std::string tempDir(const std::string& name) {
  const std::string d = testRoot() + "/" + name;
  fs::create_directories(d);
  return d;
}

int runCommand(const std::string& command, std::string* output) {
  const std::string cmd = "timeout 120 " + command + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return -1;
  std::string out;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = pclose(p);
  if (output != nullptr) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

Child::Child(const std::vector<std::string>& argv, const std::string& log_path,
             const std::map<std::string, std::string>& extra_env)
    : log_path_(log_path) {
  const pid_t parent = getpid();
  pid_ = fork();
  if (pid_ == 0) {
    // roslaunch (roscore) shuts its own children down on SIGTERM; the others just die.
    prctl(PR_SET_PDEATHSIG, argv[0] == "roscore" ? SIGTERM : SIGKILL);
    if (getppid() != parent) _exit(127);
    setpgid(0, 0);
    for (const auto& [k, v] : extra_env) setenv(k.c_str(), v.c_str(), 1);
    FILE* f = std::fopen(log_path.c_str(), "w");
    if (f != nullptr) {
      dup2(fileno(f), 1);
      dup2(fileno(f), 2);
    }
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    std::perror("execvp");
    _exit(127);
  }
}

Child::~Child() {
  stop();
}

bool Child::waitExit(double timeout_s, int* exit_code) {
  if (pid_ <= 0) return true;
  int status = 0;
  const bool done = waitFor(
      [&] {
        const pid_t r = waitpid(pid_, &status, WNOHANG);
        return r == pid_ || r < 0;
      },
      timeout_s);
  if (!done) return false;
  if (exit_code != nullptr) *exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  pid_ = -1;
  return true;
}

void Child::stop(double grace_s) {
  if (pid_ <= 0) return;
  kill(pid_, SIGINT);
  if (waitExit(grace_s, nullptr)) return;
  kill(-pid_, SIGKILL);
  kill(pid_, SIGKILL);
  waitExit(5.0, nullptr);
}

std::string Child::log() const {
  std::ifstream in(log_path_);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void startRos() {
  environment()->start();
}

}  // namespace rostest
