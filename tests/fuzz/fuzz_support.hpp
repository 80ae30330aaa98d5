// Shared part of the libFuzzer harnesses: the readers under test take paths, so each input is
// written to a file of this process first. Only InputError may leave a reader; any other
// exception, a crash, a hang or a sanitizer report is a finding.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "msstereo/types.hpp"

namespace msstereo::fuzz {

/// The input as a file with extension `ext` (".pfm", ".yaml", ...), one path per process.
inline std::string inputFile(const std::uint8_t* data, std::size_t size, const std::string& ext,
                             const std::string& tag = "in") {
  const char* tmp = std::getenv("TMPDIR");
  const std::string path = std::string(tmp && *tmp ? tmp : "/tmp") + "/msstereo-fuzz-" +
                           std::to_string(::getpid()) + "-" + tag + ext;
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

/// Runs `read`; an InputError (a clear message for bad input) is the expected outcome.
template <class F>
void expectInputErrorOnly(F&& read) {
  try {
    read();
  } catch (const InputError&) {
  }
}

}  // namespace msstereo::fuzz
