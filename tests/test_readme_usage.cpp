// The README's usage blocks are the CLI's own --help text: every fenced block of README.md that
// starts with "usage: msstereo CMD" must equal `msstereo CMD --help` line for line, so an option
// added to the CLI without the README (or the other way round) fails here.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using Lines = std::vector<std::string>;

// The fenced blocks of a Markdown text whose first line starts with "usage: msstereo ", by the
// command named there. A command with two such blocks is an error (which one would be right?).
std::map<std::string, Lines> usageBlocks(std::istream& in, std::vector<std::string>& errors) {
  std::map<std::string, Lines> blocks;
  Lines block;
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("```", 0) == 0) {
      if (inside && !block.empty() && block[0].rfind("usage: msstereo ", 0) == 0) {
        std::istringstream words(block[0]);
        std::string usage, program, command;
        words >> usage >> program >> command;
        if (!blocks.emplace(command, block).second)
          errors.push_back("two usage blocks for '" + command + "'");
      }
      inside = !inside;
      block.clear();
      continue;
    }
    if (inside) block.push_back(line);
  }
  return blocks;
}

Lines splitLines(const std::string& text) {
  Lines lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// stdout and the exit status of a shell command.
std::string runCommand(const std::string& cmd, int& status) {
  std::string out;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return status = -1, out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) out.append(buf, n);
  const int raw = ::pclose(pipe);
  status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return out;
}

// "" when equal, else the first differing line of each.
std::string firstDifference(const Lines& readme, const Lines& help) {
  for (std::size_t i = 0; i < std::max(readme.size(), help.size()); ++i) {
    const std::string a = i < readme.size() ? readme[i] : "<end of block>";
    const std::string b = i < help.size() ? help[i] : "<end of --help>";
    if (a != b) return "line " + std::to_string(i + 1) + ":\n  README: " + a + "\n  --help: " + b;
  }
  return "";
}

}  // namespace

TEST(CliReadme, BlockParserFindsUsageBlocksOnly) {
  std::istringstream md(
      "# t\n```\nusage: msstereo demo [--out DIR]\n  --out DIR  x\n```\n"
      "```\nmsstereo demo --out d\n```\n```yaml\nusage: msstereo eval\n```\n");
  std::vector<std::string> errors;
  const auto blocks = usageBlocks(md, errors);
  EXPECT_TRUE(errors.empty());
  ASSERT_EQ(blocks.size(), 2u);
  EXPECT_EQ(blocks.at("demo"), (Lines{"usage: msstereo demo [--out DIR]", "  --out DIR  x"}));
  EXPECT_EQ(firstDifference(blocks.at("demo"), Lines{"usage: msstereo demo [--out DIR]"}),
            "line 2:\n  README:   --out DIR  x\n  --help: <end of --help>");
}

TEST(CliReadme, UsageBlocksEqualHelp) {
  std::ifstream readme(fs::path(MSSTEREO_SOURCE_DIR) / "README.md");
  ASSERT_TRUE(readme) << MSSTEREO_SOURCE_DIR << "/README.md";
  std::vector<std::string> errors;
  const auto blocks = usageBlocks(readme, errors);
  for (const std::string& e : errors) ADD_FAILURE() << e;
  // The commands documented with a block today; losing one is a failure too.
  for (const char* command : {"process", "demo", "eval", "synth", "capture"})
    EXPECT_TRUE(blocks.count(command)) << "README has no usage block for '" << command << "'";
  const fs::path cli = MSSTEREO_CLI;
  for (const auto& [command, block] : blocks) {
    SCOPED_TRACE(command);
    // `bag` is a separate program (ros/), built only with the ROS packages.
    if (command == "bag" && !fs::exists(cli.parent_path() / "msstereo_bag")) {
      std::printf("README block of 'bag' not compared: msstereo_bag is not built\n");
      continue;
    }
    int status = -1;
    const std::string help =
        runCommand("'" + cli.string() + "' " + command + " --help 2>/dev/null", status);
    EXPECT_EQ(status, 0);
    EXPECT_EQ(firstDifference(block, splitLines(help)), "")
        << "README.md's usage block differs from `msstereo " << command << " --help`";
  }
}
