#include "garment_prediction/core/util/atomic_file.h"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "garment_prediction/core/util/error.h"

namespace gp {

void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp);
    if (!out) throw FileError(path + ": cannot create");
    out << std::setprecision(9);
    try {
      write(out);
    } catch (...) {
      out.close();
      std::remove(tmp.c_str());
      throw;
    }
    out.flush();
    if (!out) {
      out.close();
      std::remove(tmp.c_str());
      throw FileError(path + ": write failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw FileError(path + ": cannot rename the temporary file into place");
  }
}

void appendCsvRow(const std::string& path, const std::string& header, const std::string& row) {
  std::string old;
  {
    std::ifstream in(path, std::ios::binary);
    if (in) {
      std::ostringstream text;
      text << in.rdbuf();
      old = text.str();
      if (old.compare(0, header.size() + 1, header + "\n") != 0) {
        throw FileError(path + ": does not begin with the header '" + header.substr(0, 40) + "...', not appending");
      }
    }
  }
  writeFileAtomically(path, [&](std::ostream& out) { out << (old.empty() ? header + "\n" : old) << row << '\n'; });
}

}  // namespace gp
