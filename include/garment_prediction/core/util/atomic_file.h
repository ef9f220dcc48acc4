#pragma once
// Writing a file so that it is either complete or absent: a temporary name next to it, then a rename.

#include <functional>
#include <ostream>
#include <string>

namespace gp {

/// Calls `write` on a stream to `path` + ".tmp-<pid>" and renames it onto `path` when the stream is good.
/// Throws FileError naming `path` (or rethrows what `write` threw); on failure `path` keeps what it had and the
/// temporary file is removed.
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

/// Appends one CSV line `row` to `path` (with `header` as the first line of a new file) by rewriting the whole
/// file through writeFileAtomically, so an interrupted run never leaves half a row. Throws FileError if an
/// existing file does not begin with `header` (rows of another table).
void appendCsvRow(const std::string& path, const std::string& header, const std::string& row);

}  // namespace gp
