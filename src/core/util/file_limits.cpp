#include "garment_prediction/core/util/file_limits.h"

#include <sys/stat.h>

#include <fstream>
#include <sstream>

#include "garment_prediction/core/util/error.h"

namespace gp {

size_t checkedFileSize(const std::string& path, size_t max_bytes, const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw FileError(path + ": cannot open " + what + " (no such file)");
  if (!S_ISREG(st.st_mode)) throw FileError(path + ": not a regular file (expected a " + what + ")");
  const size_t size = static_cast<size_t>(st.st_size);
  if (size == 0) throw FileError(path + ": empty file (expected a " + what + ")");
  if (size > max_bytes) {
    throw FileError(path + ": " + std::to_string(size) + " bytes, more than the " + std::to_string(max_bytes / kMiB) +
                    " MiB a " + what + " may have");
  }
  return size;
}

namespace {
/// Offset of the first byte that breaks UTF-8, or npos.
size_t invalidUtf8(const std::string& s) {
  size_t i = 0;
  while (i < s.size()) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const int n = c < 0x80 ? 0 : (c >> 5) == 0x6 ? 1 : (c >> 4) == 0xE ? 2 : (c >> 3) == 0x1E ? 3 : -1;
    if (n < 0 || i + static_cast<size_t>(n) >= s.size() + (n == 0 ? 1 : 0)) return i;  // bad lead or cut short
    for (int k = 1; k <= n; ++k) {
      if ((static_cast<unsigned char>(s[i + k]) >> 6) != 0x2) return i;
    }
    i += n + 1;
  }
  return std::string::npos;
}
}  // namespace

std::string readTextFile(const std::string& path, size_t max_bytes, const std::string& what) {
  checkedFileSize(path, max_bytes, what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path + ": cannot open " + what);
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const size_t nul = text.find('\0');
  if (nul != std::string::npos) {
    throw FileError(path + ": byte " + std::to_string(nul) + " is NUL: binary data, not a " + what +
                    " (UTF-8 text expected)");
  }
  const size_t bad = invalidUtf8(text);
  if (bad != std::string::npos) {
    throw FileError(path + ": byte " + std::to_string(bad) + " is not UTF-8 (a " + what + " is UTF-8 text)");
  }
  return text;
}

}  // namespace gp
