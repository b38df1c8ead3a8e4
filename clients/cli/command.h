// The subcommand interface of balance-id. Each subcommand is one file
// (cmd_<name>.cc) defining a Command and a factory; commands.def lists them,
// one line each, and main.cc builds the CLI11 app from that list.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <iosfwd>
#include <memory>
#include <string>

#include "clients/transport/balance_client.h"

namespace balance::clients {

/// Exit statuses of balance-id (docs/clients.md).
enum ExitStatus : int {
  kExitOk = 0,
  /// Bad input or usage: flags, files, manifest (a one-line reason).
  kExitInput = 1,
  /// The server answered with an error (canonical code + field violations).
  kExitServer = 2,
  /// The server could not be reached (after the retries).
  kExitUnreachable = 3,
};

enum class OutputFormat { kTable, kJson, kCsv };

/// Options every subcommand shares (set on the top-level app).
struct GlobalOptions {
  ConnectionOptions connection;
  OutputFormat output = OutputFormat::kTable;
};

/// What a running subcommand gets: the shared options, a connection made
/// on first use, and the streams to print to.
struct Context {
  const GlobalOptions& global;
  std::function<BalanceClient&()> client;
  std::ostream& out;
  std::ostream& err;
};

class Command {
 public:
  virtual ~Command() = default;
  /// Adds the subcommand's flags and positionals to `app`.
  virtual void AddOptions(CLI::App& app) = 0;
  /// Runs after a successful parse; returns an ExitStatus. Throws
  /// InputError for bad input (exit 1).
  virtual int Run(Context& context) = 0;
};

struct CommandEntry {
  const char* name;
  const char* summary;
  std::unique_ptr<Command> (*make)();
};

/// Every subcommand, in the order of commands.def.
const std::vector<CommandEntry>& AllCommands();

}  // namespace balance::clients
