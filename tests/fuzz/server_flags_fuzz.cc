// Server flag parsing (server/app/config.cc): the input is argv, split at
// NUL bytes. Parsing either succeeds with a valid config or fails with a
// message; it never crashes or throws.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "server/app/config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<std::string> args{"balance-id-server"};
  std::string current;
  for (size_t i = 0; i < size && args.size() < 64; ++i) {
    if (data[i] == 0) {
      args.push_back(current);
      current.clear();
    } else {
      current.push_back(static_cast<char>(data[i]));
    }
  }
  args.push_back(current);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  balance::server::ServerConfig config;
  bool help = false;
  std::string error;
  const bool ok =
      balance::server::ParseConfig(static_cast<int>(argv.size()), argv.data(), &config, &help,
                                   &error);
  if (ok && !help && !config.IsValid(&error)) std::abort();  // accepted but invalid
  if (!ok && error.empty()) std::abort();                    // refused without a reason
  return 0;
}
