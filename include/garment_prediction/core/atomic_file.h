#pragma once
// Writing a file so that it is either complete or absent: a temporary name next to it, then a rename.

#include <functional>
#include <ostream>
#include <string>

namespace gp {

/// Calls `write` on a stream to `path` + ".tmp-<pid>" and renames it onto `path` when the stream is good.
/// Throws FileError naming `path`; nothing is left at `path` or the temporary name on failure.
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

}  // namespace gp
