// msstereo command-line entry: dispatch and the one place that turns errors into exit codes
// (2 = bad input or usage, 1 = internal error).
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <opencv2/core.hpp>

#include "cli/commands.hpp"
#include "cli/usage.hpp"
#include "msstereo/types.hpp"

int main(int argc, char** argv) {
  using namespace msstereo::cli;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "help" || args[0] == "-h") {
    std::cout << mainUsage();
    return args.empty() ? 2 : 0;
  }
  const std::string command = args[0];
  args.erase(args.begin());
  try {
    if (command == "process") return processCommand(args);
    if (command == "demo") return demoCommand(args);
    if (command == "eval") return evalCommand(args);
    if (command == "devices") return devicesCommand(args);
    if (command == "calibrate") return calibrateCommand(args);
    if (command == "synth") return synthCommand(args);
    if (command == "capture") return captureCommand(args);
    if (command == "cameras") return camerasCommand(args);
    if (command == "bag") {
      // Needs rosbag, so it is its own program (ros/), built beside this one with ROS.
      const auto exe =
          std::filesystem::read_symlink("/proc/self/exe").parent_path() / "msstereo_bag";
      std::vector<char*> argv_bag{const_cast<char*>(exe.c_str())};
      for (auto& a : args) argv_bag.push_back(a.data());
      argv_bag.push_back(nullptr);
      execv(exe.c_str(), argv_bag.data());
      throw msstereo::InputError("'bag' needs " + exe.string() + " (built when the ROS packages " +
                                 "of tools/setup.sh are installed): " + std::strerror(errno));
    }
    if (command == "version" || command == "--version") {
      if (!args.empty())
        throw msstereo::InputError("version takes no arguments, got '" + args[0] + "'");
      std::cout << "msstereo " << MSSTEREO_VERSION << "\n";
      return 0;
    }
    std::cerr << "msstereo: unknown command '" << command << "'\n" << mainUsage();
    return 2;
  } catch (const msstereo::InputError& e) {
    std::cerr << "msstereo " << command << ": error: " << e.what() << "\n";
    return 2;
  } catch (const cv::Exception& e) {
    std::cerr << "msstereo " << command << ": internal error (OpenCV): " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "msstereo " << command << ": internal error: " << e.what() << "\n";
    return 1;
  }
}
