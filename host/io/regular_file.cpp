// Input files are opened only when they are regular files: a FIFO, a device (/dev/zero) or a
// socket would block or never end, and a folder is never what the user meant.
#include <filesystem>
#include <fstream>
#include <string>

#include "msstereo/io.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

void requireRegularFile(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);  // follows links: a link to /dev/zero fails
  if (!fs::exists(st)) throw InputError(what + " '" + path + "': file not found");
  if (fs::is_directory(st)) throw InputError(what + " '" + path + "': is a folder, not a file");
  if (!fs::is_regular_file(st))
    throw InputError(what + " '" + path +
                     "': not a regular file (a pipe, device or socket is not read)");
}

std::string readRegularFile(const std::string& path, const std::string& what,
                            std::uintmax_t max_bytes) {
  requireRegularFile(path, what);
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(what + " '" + path + "': cannot read size (" + ec.message() + ")");
  if (size > max_bytes)
    throw InputError(what + " '" + path + "': " + std::to_string(size) + " bytes, more than the " +
                     std::to_string(max_bytes) + " accepted");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(what + " '" + path + "': cannot open file");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  if (in.bad()) throw InputError(what + " '" + path + "': read error");
  return bytes;
}

}  // namespace msstereo
