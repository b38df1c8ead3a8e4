// Prints a response message as canonical proto3 JSON, as "field,value" CSV
// rows, or as a readable table, all by reflection so every method (and any
// added later) prints without its own code.
#pragma once

#include <google/protobuf/message.h>

#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

#include "clients/cli/command.h"

namespace balance::clients {

/// Canonical proto3 JSON (camelCase names), one line.
std::string ToJson(const google::protobuf::Message& message);

/// (path, value) of every set scalar, depth first: "diagnostics.spectral_radius";
/// a balance.v1.Matrix becomes "closed_loop[i][j]" entries, repeated
/// fields "name[k]". Doubles print with 17 significant digits (exact).
std::vector<std::pair<std::string, std::string>> Flatten(const google::protobuf::Message& message);

/// Table: one "path  value" line per field, matrices as rows, repeated
/// numbers longer than 12 shown as "<n values>".
void PrintTable(const google::protobuf::Message& message, std::ostream& out);

/// The message in the chosen format, newline-terminated.
void PrintMessage(const google::protobuf::Message& message, OutputFormat format, std::ostream& out);

/// "error: CODE: message" plus one "  field: description" line per violation.
void PrintCallError(const CallStatus& status, const std::string& method, std::ostream& err);

/// Exit status for a failed call (2 server error, 3 unreachable).
int ExitStatusFor(const CallStatus& status);

/// Calls method, prints the response (or the error); returns the status.
int CallAndPrint(Context& context, const std::string& method,
                 const google::protobuf::Message& request, google::protobuf::Message* response);

}  // namespace balance::clients
