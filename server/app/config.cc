#include "server/app/config.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <functional>
#include <vector>

namespace balance::server {
namespace {

// One flag: its name, help line (default in brackets) and how it binds to
// its ServerConfig field in a CLI::App.
struct Flag {
  const char* name;
  const char* help;
  bool is_bool;
  std::function<CLI::Option*(CLI::App&, const std::string&, ServerConfig*)> bind;
};

// strtoll, which CLI11 converts with, also takes " 12", "+12", "0x1f" and
// "010" (octal 8). A flag value is decimal digits with an optional minus
// sign and nothing else; leading zeros are dropped before the conversion,
// so "010" is ten.
const CLI::Validator& DecimalInteger() {
  static const CLI::Validator v(
      [](std::string& s) -> std::string {
        const size_t first = !s.empty() && s[0] == '-' ? 1 : 0;
        if (s.size() == first) return "must be a whole number, got '" + s + "'";
        for (size_t i = first; i < s.size(); ++i) {
          if (!std::isdigit(static_cast<unsigned char>(s[i]))) {
            return "must be a whole number (decimal digits only), got '" + s + "'";
          }
        }
        const size_t zeros = std::min(s.find_first_not_of('0', first), s.size() - 1) - first;
        s.erase(first, zeros);
        return "";
      },
      "INT");
  return v;
}

template <class T>
auto Integer(T ServerConfig::*field) {
  return [field](CLI::App& app, const std::string& name, ServerConfig* c) {
    return app.add_option(name, c->*field)->transform(DecimalInteger());
  };
}

auto Text(std::string ServerConfig::*field) {
  return [field](CLI::App& app, const std::string& name, ServerConfig* c) {
    return app.add_option(name, c->*field);
  };
}

auto Boolean(bool ServerConfig::*field) {
  return [field](CLI::App& app, const std::string& name, ServerConfig* c) {
    return app.add_flag(name, c->*field);
  };
}

const std::vector<Flag>& Flags() {
  using C = ServerConfig;
  static const std::vector<Flag> flags = {
      {"rest-addr", "REST listen address host:port (port 0 = any) [127.0.0.1:8080]", false, Text(&C::rest_addr)},
      {"grpc-addr", "gRPC listen address host:port (port 0 = any) [127.0.0.1:50051]", false, Text(&C::grpc_addr)},
      {"cache", "SQLite result cache file; parent dir is created [./var/balance-id.sqlite]", false, Text(&C::cache_path)},
      {"no-cache", "disable the result cache", true, Boolean(&C::no_cache)},
      {"cache-max-mb", "cache size cap in MiB, LRU eviction [256]", false, Integer(&C::cache_max_mb)},
      {"cache-ttl-seconds", "cache entry lifetime, 0 = forever [0]", false, Integer(&C::cache_ttl_seconds)},
      {"max-body-mb", "largest request (REST body and gRPC message) in MiB [64]", false, Integer(&C::max_body_mb)},
      {"threads", "REST worker threads, 0 = max(32, 4 x cores) [0]", false, Integer(&C::threads)},
      {"max-concurrent", "computations at once; more queue (8x) then get RESOURCE_EXHAUSTED/429, 0 = cores [0]", false, Integer(&C::max_concurrent)},
      {"token-file", "file holding the bearer token; enables auth on both transports", false, Text(&C::token_file)},
      {"tls-cert", "PEM certificate chain; with --tls-key enables TLS on both transports", false, Text(&C::tls_cert)},
      {"tls-key", "PEM private key", false, Text(&C::tls_key)},
      {"auth-exempt-health", "serve /healthz, /readyz, /metrics without a token [true]", true, Boolean(&C::auth_exempt_health)},
      {"grace-seconds", "on SIGTERM/SIGINT: time to finish in-flight calls [10]", false, Integer(&C::grace_seconds)},
      {"access-log", "one stderr line per request (no bodies, no ids) [true]", true, Boolean(&C::access_log)},
      {"ports-file", "write {\"rest\":port,\"grpc\":port} here once listening", false, Text(&C::ports_file)},
  };
  return flags;
}

std::string EnvName(const std::string& flag) {
  std::string env = "BALANCE_ID_";
  for (char c : flag) env.push_back(c == '-' ? '_' : static_cast<char>(std::toupper(c)));
  return env;
}

// "host:port" with a non-empty host (IPv6 as [addr]) and a port of decimal
// digits in 0..65535.
bool IsHostPort(const std::string& address) {
  const size_t colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0) return false;
  const char* first = address.data() + colon + 1;
  const char* last = address.data() + address.size();
  int port = -1;
  const auto [end, ec] = std::from_chars(first, last, port);
  return first != last && ec == std::errc() && end == last && port >= 0 && port <= 65535 &&
         std::isdigit(static_cast<unsigned char>(*first));
}

}  // namespace

std::string ConfigHelp() {
  std::string out =
      "balance-id-server: balance analysis over REST and gRPC with a SQLite "
      "result cache.\n\nUsage: balance-id-server [--flag=value ...]\n\n"
      "Every flag can also be set by the environment variable shown (flags "
      "win).\n\n";
  for (const Flag& f : Flags()) {
    std::string left = std::string("  --") + f.name + (f.is_bool ? "[=bool]" : "=VALUE");
    out += left + "\n      " + f.help + "\n      env " + EnvName(f.name) + "\n";
  }
  out += "  --help\n      print this text\n";
  return out;
}

bool ParseConfig(int argc, char** argv, ServerConfig* config, bool* help,
                 std::string* error) {
  *help = false;
  CLI::App app("balance-id-server");
  app.set_help_flag();  // --help prints ConfigHelp(), not CLI11's layout
  app.add_flag("--help,-h", *help);
  app.allow_extras(false);
  for (const Flag& f : Flags()) {
    f.bind(app, std::string("--") + f.name, config)->envname(EnvName(f.name));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    *error = std::string(e.what()) + " (see --help)";
    return false;
  }
  if (*help) return true;
  return config->IsValid(error);
}

bool ServerConfig::IsValid(std::string* error) const {
  auto fail = [error](const std::string& m) { *error = m; return false; };
  if (!IsHostPort(rest_addr)) {
    return fail("--rest-addr must be host:port with a port in 0..65535, got '" + rest_addr + "'");
  }
  if (!IsHostPort(grpc_addr)) {
    return fail("--grpc-addr must be host:port with a port in 0..65535, got '" + grpc_addr + "'");
  }
  if (max_body_mb < 1 || max_body_mb > 1024) return fail("--max-body-mb must be in [1, 1024]");
  if (cache_max_mb < 1 || cache_max_mb > (int64_t{1} << 20)) {
    return fail("--cache-max-mb must be in [1, 1048576]");
  }
  if (cache_ttl_seconds < 0) return fail("--cache-ttl-seconds must be >= 0");
  if (threads < 0 || threads > 1024) return fail("--threads must be in [0, 1024]");
  if (max_concurrent < 0 || max_concurrent > 1024) return fail("--max-concurrent must be in [0, 1024]");
  if (grace_seconds < 0 || grace_seconds > 3600) return fail("--grace-seconds must be in [0, 3600]");
  if (tls_cert.empty() != tls_key.empty()) return fail("--tls-cert and --tls-key go together");
  if (!no_cache && cache_path.empty()) return fail("--cache must not be empty (use --no-cache)");
  return true;
}

}  // namespace balance::server
