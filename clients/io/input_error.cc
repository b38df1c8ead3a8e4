#include "clients/io/input_error.h"

namespace balance::clients {

void FailAt(const std::string& source, size_t line, const std::string& column,
            const std::string& reason) {
  std::string message = source;
  if (line > 0) message += ": line " + std::to_string(line);
  if (!column.empty()) message += (line > 0 ? ", column '" : ": column '") + column + "'";
  message += ": " + reason;
  throw InputError(message);
}

}  // namespace balance::clients
