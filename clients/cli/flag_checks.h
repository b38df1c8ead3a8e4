// Strict checks of flag values: numbers must be whole numbers (no trailing
// text), addresses host:port with a numeric port, URLs http(s)://host:port.
#pragma once

#include <CLI/CLI.hpp>

#include <google/protobuf/message.h>

#include <string>
#include <vector>

namespace balance::clients {

/// A finite number > 0 (>= 0 for NonNegativeNumber) with no trailing text.
CLI::Validator PositiveNumber();
CLI::Validator NonNegativeNumber();

/// host:port (port 1-65535, digits only); IPv6 as [addr]:port.
CLI::Validator HostPortValidator();
/// http://host[:port][/] or https://...; a bare host:port means http.
CLI::Validator RestUrlValidator();
/// "http://" + value when it has no scheme.
std::string NormalizeRestUrl(const std::string& value);

/// Parses "1.5,-2" into exactly `expected` numbers (0 = any count >= 1).
/// Throws InputError naming `flag` on anything else.
std::vector<double> ParseNumberList(const std::string& text, const std::string& flag,
                                    size_t expected);

/// Fills `request` from canonical proto3 JSON in `path` (unknown fields are
/// an error). Throws InputError naming the file.
void LoadRequestJson(const std::string& path, google::protobuf::Message* request);

/// Writes `request` as indented proto3 JSON (atomically).
void SaveRequestJson(const std::string& path, const google::protobuf::Message& request);

}  // namespace balance::clients
