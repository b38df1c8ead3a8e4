// balance-id: one command-line client for every method of the balance-id
// service, over gRPC (default) or REST. Subcommands come from commands.def.
// Prints results, counts and file/column/line positions, never sample values.
#include <CLI/CLI.hpp>

#include <cstdlib>
#include <iostream>
#include <memory>

#include "clients/cli/command.h"
#include "clients/cli/flag_checks.h"
#include "clients/io/input_error.h"
#include "clients/io/recording_reader.h"

namespace {

using namespace balance::clients;

constexpr const char* kFooter = R"(
Exit status: 0 ok; 1 bad input or usage (one line naming the file, column and
line); 2 the server answered an error (code and field violations);
3 the server could not be reached (after the retries).
Every subcommand has --help. Token: --token, --token-file or $BALANCE_ID_TOKEN.)";

std::string ReadTokenFile(const std::string& path) {
  std::string token = ReadWholeFile(path);
  const size_t nl = token.find('\n');
  if (nl != std::string::npos) token.resize(nl);
  while (!token.empty() && (token.back() == '\r' || token.back() == ' ')) token.pop_back();
  if (token.empty()) throw InputError(path + ": the token file is empty");
  return token;
}

int Main(int argc, char** argv) {
  CLI::App app{"balance-id: sway recordings in, balance-control results out.", "balance-id"};
  app.footer(kFooter);
  app.require_subcommand(1);
  app.fallthrough();
  GlobalOptions global;
  std::string rest, token_file;
  bool json = false, csv = false;
  const std::string group = "Connection";
  auto* grpc_option = app.add_option("--grpc,--grpc-addr", global.connection.grpc_target,
                                     "gRPC server HOST:PORT (the default transport)")
                          ->check(HostPortValidator())
                          ->capture_default_str()
                          ->group(group);
  app.add_option("--rest,--rest-addr", rest, "use REST at this base URL (http://HOST:PORT)")
      ->check(RestUrlValidator())
      ->excludes(grpc_option)
      ->group(group);
  app.add_flag("--rest-json", global.connection.rest_json, "REST with JSON bodies instead of protobuf")
      ->group(group);
  auto* token_option = app.add_option("--token", global.connection.token, "bearer token")
                           ->envname("BALANCE_ID_TOKEN")
                           ->group(group);
  app.add_option("--token-file", token_file, "bearer token from the first line of FILE")
      ->check(CLI::ExistingFile)
      ->excludes(token_option)
      ->group(group);
  app.add_option("--ca-cert,--tls-ca", global.connection.ca_cert_file,
                 "PEM CA bundle: TLS, verifying the server against it")
      ->check(CLI::ExistingFile)
      ->group(group);
  app.add_option("--timeout", global.connection.timeout_s, "per-call deadline in s")
      ->check(PositiveNumber())
      ->capture_default_str()
      ->group(group);
  app.add_option("--retries", global.connection.retries,
                 "retries on UNAVAILABLE / HTTP 502-504 / no connection (back-off 0.25 s doubling)")
      ->check(CLI::Range(0, 20))
      ->capture_default_str()
      ->group(group);
  auto* json_flag = app.add_flag("--json", json, "machine output: proto3 JSON")->group("Output");
  app.add_flag("--csv", csv, "machine output: field,value CSV")->excludes(json_flag)->group("Output");

  std::vector<std::pair<CLI::App*, std::unique_ptr<Command>>> commands;
  for (const CommandEntry& entry : AllCommands()) {
    CLI::App* sub = app.add_subcommand(entry.name, entry.summary);
    auto command = entry.make();
    command->AddOptions(*sub);
    commands.emplace_back(sub, std::move(command));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    if (error.get_exit_code() == 0) return app.exit(error);  // --help
    std::cerr << "balance-id: " << error.what() << " (see --help)\n";
    return kExitInput;
  }
  if (!rest.empty()) global.connection.rest_url = NormalizeRestUrl(rest);
  if (!token_file.empty()) global.connection.token = ReadTokenFile(token_file);
  global.output = json ? OutputFormat::kJson : csv ? OutputFormat::kCsv : OutputFormat::kTable;

  std::unique_ptr<BalanceClient> client;
  Context context{global,
                  [&]() -> BalanceClient& {
                    if (!client) client = MakeClient(global.connection);
                    return *client;
                  },
                  std::cout, std::cerr};
  for (auto& [sub, command] : commands) {
    if (sub->parsed()) return command->Run(context);
  }
  return kExitInput;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Main(argc, argv);
  } catch (const InputError& error) {
    std::cerr << "balance-id: " << error.what() << "\n";
    return kExitInput;
  } catch (const std::exception& error) {
    std::cerr << "balance-id: " << error.what() << "\n";
    return kExitInput;
  }
}
