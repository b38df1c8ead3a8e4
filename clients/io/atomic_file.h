// Whole-file writes that are never seen half-written: the contents go to a
// temporary file in the same directory, are (optionally) flushed to disk, then renamed
// over the target (rename is atomic within one file system).
#pragma once

#include <string>
#include <string_view>

namespace balance::clients {

/// Throws InputError naming the path when the file cannot be written.
/// With durable, the data is flushed to disk before the rename (survives a
/// power loss, at the price of a disk flush); without, the rename alone
/// still guarantees that a killed process leaves the old or the new file.
void WriteFileAtomically(const std::string& path, std::string_view contents, bool durable = true);

}  // namespace balance::clients
