#include "garment_prediction/core/atomic_file.h"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iomanip>

#include "garment_prediction/core/error.h"

namespace gp {

void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp);
    if (!out) throw FileError(path + ": cannot create");
    out << std::setprecision(9);
    write(out);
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

}  // namespace gp
