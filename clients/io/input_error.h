// The one error type of the client's local checks (bad files, flags,
// manifests): what was wrong, where (file, line, column), never a value
// from the recording. The CLI maps it to exit status 1.
#pragma once

#include <stdexcept>
#include <string>

namespace balance::clients {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& reason) : std::runtime_error(reason) {}
};

/// "source: line 17, column 'COPx[cm]': reason" (parts left out when
/// empty / 0), as an InputError.
[[noreturn]] void FailAt(const std::string& source, size_t line,
                         const std::string& column, const std::string& reason);

}  // namespace balance::clients
