// Subcommand entry points; each returns the process exit code.
#pragma once

#include <string>
#include <vector>

namespace msstereo::cli {

int processCommand(const std::vector<std::string>& args);
int demoCommand(const std::vector<std::string>& args);
int evalCommand(const std::vector<std::string>& args);
int devicesCommand(const std::vector<std::string>& args);
int calibrateCommand(const std::vector<std::string>& args);
int synthCommand(const std::vector<std::string>& args);
int captureCommand(const std::vector<std::string>& args);
int camerasCommand(const std::vector<std::string>& args);

}  // namespace msstereo::cli
