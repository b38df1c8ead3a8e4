// Whole-file writes that are never seen half-written: the contents go to a
// temporary file in the same directory, are flushed to disk, then renamed
// over the target (rename is atomic within one file system).
#pragma once

#include <string>
#include <string_view>

namespace balance::clients {

/// Throws InputError naming the path when the file cannot be written.
void WriteFileAtomically(const std::string& path, std::string_view contents);

}  // namespace balance::clients
