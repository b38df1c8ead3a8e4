// Server flag parsing: numbers are plain decimal, addresses host:port with a
// port in 0..65535, limits in range; every error names the flag; the
// environment is read and flags win over it; --help lists every flag with
// its default and variable.
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "server/app/config.h"

namespace balance::server {
namespace {

struct Parsed {
  bool ok;
  bool help;
  std::string error;
  ServerConfig config;
};

Parsed Parse(std::vector<std::string> args) {
  args.insert(args.begin(), "balance-id-server");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  Parsed p;
  p.ok = ParseConfig(static_cast<int>(argv.size()), argv.data(), &p.config, &p.help, &p.error);
  return p;
}

TEST(ConfigFlags, DefaultsWithoutFlags) {
  const Parsed p = Parse({});
  ASSERT_TRUE(p.ok) << p.error;
  const ServerConfig defaults;
  EXPECT_EQ(p.config.rest_addr, defaults.rest_addr);
  EXPECT_EQ(p.config.grpc_addr, defaults.grpc_addr);
  EXPECT_EQ(p.config.max_body_mb, 64);
  EXPECT_TRUE(p.config.access_log);
}

TEST(ConfigFlags, AcceptsEveryFlagSpelling) {
  const Parsed p = Parse({"--rest-addr=0.0.0.0:0", "--grpc-addr", "[::1]:65535", "--threads=8",
                          "--max-concurrent", "3", "--no-cache", "--access-log=false",
                          "--auth-exempt-health=0", "--cache-ttl-seconds=-0", "--grace-seconds=0"});
  ASSERT_TRUE(p.ok) << p.error;
  EXPECT_EQ(p.config.rest_addr, "0.0.0.0:0");
  EXPECT_EQ(p.config.grpc_addr, "[::1]:65535");
  EXPECT_EQ(p.config.threads, 8);
  EXPECT_EQ(p.config.max_concurrent, 3);
  EXPECT_TRUE(p.config.no_cache);
  EXPECT_FALSE(p.config.access_log);
  EXPECT_FALSE(p.config.auth_exempt_health);
  EXPECT_EQ(p.config.grace_seconds, 0);
  // Decimal, not octal: strtoll base 0 would read 8.
  EXPECT_EQ(Parse({"--threads=010"}).config.threads, 10);
  EXPECT_EQ(Parse({"--threads=0"}).config.threads, 0);
  EXPECT_EQ(Parse({"--cache-ttl-seconds=000"}).config.cache_ttl_seconds, 0);
}

TEST(ConfigFlags, RejectsBadValuesNamingTheFlag) {
  struct Case {
    std::vector<std::string> args;
    std::string flag;  // named in the error
  };
  const std::vector<Case> cases = {
      {{"--rest-addr=h:abc"}, "--rest-addr"},
      {{"--rest-addr=h:80x"}, "--rest-addr"},
      {{"--rest-addr=h:65536"}, "--rest-addr"},
      {{"--rest-addr=h:-1"}, "--rest-addr"},
      {{"--rest-addr=h:"}, "--rest-addr"},
      {{"--rest-addr=:8080"}, "--rest-addr"},
      {{"--rest-addr=localhost"}, "--rest-addr"},
      {{"--rest-addr=h:+80"}, "--rest-addr"},
      {{"--grpc-addr=h:99999999999"}, "--grpc-addr"},
      {{"--grpc-addr=h: 80"}, "--grpc-addr"},
      {{"--threads=8x"}, "--threads"},
      {{"--threads=0x10"}, "--threads"},
      {{"--threads= 8"}, "--threads"},
      {{"--threads=+8"}, "--threads"},
      {{"--threads=1.5"}, "--threads"},
      {{"--threads="}, "--threads"},
      {{"--threads=-1"}, "--threads"},
      {{"--threads=1025"}, "--threads"},
      {{"--threads=99999999999"}, "--threads"},  // over int
      {{"--max-concurrent=-4"}, "--max-concurrent"},
      {{"--max-body-mb=0"}, "--max-body-mb"},
      {{"--max-body-mb=1025"}, "--max-body-mb"},
      {{"--max-body-mb=9223372036854775808"}, "--max-body-mb"},  // over int64
      {{"--cache-max-mb=-1"}, "--cache-max-mb"},
      {{"--cache-max-mb=99999999999999"}, "--cache-max-mb"},  // MiB -> bytes overflows
      {{"--cache-ttl-seconds=-5"}, "--cache-ttl-seconds"},
      {{"--grace-seconds=3601"}, "--grace-seconds"},
      {{"--access-log=maybe"}, "--access-log"},
      {{"--threads"}, "--threads"},  // no value
      {{"--threads=1", "--threads=2"}, "--threads"},
      {{"--no-such-flag=1"}, "--no-such-flag"},
      {{"stray"}, "stray"},
      {{"--tls-cert=a.pem"}, "--tls-cert"},
      {{"--cache="}, "--cache"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args[0]);
    const Parsed p = Parse(c.args);
    EXPECT_FALSE(p.ok);
    EXPECT_NE(p.error.find(c.flag), std::string::npos) << p.error;
  }
}

TEST(ConfigFlags, EnvironmentIsStrictAndFlagsWin) {
  ::setenv("BALANCE_ID_THREADS", "12", 1);
  ::setenv("BALANCE_ID_REST_ADDR", "127.0.0.1:9000", 1);
  Parsed p = Parse({});
  ASSERT_TRUE(p.ok) << p.error;
  EXPECT_EQ(p.config.threads, 12);
  EXPECT_EQ(p.config.rest_addr, "127.0.0.1:9000");
  p = Parse({"--threads=4"});
  ASSERT_TRUE(p.ok) << p.error;
  EXPECT_EQ(p.config.threads, 4);
  ::setenv("BALANCE_ID_THREADS", "12abc", 1);
  p = Parse({});
  EXPECT_FALSE(p.ok);
  EXPECT_NE(p.error.find("threads"), std::string::npos) << p.error;
  ::unsetenv("BALANCE_ID_THREADS");
  ::setenv("BALANCE_ID_REST_ADDR", "127.0.0.1:abc", 1);
  p = Parse({});
  EXPECT_FALSE(p.ok);
  EXPECT_NE(p.error.find("--rest-addr"), std::string::npos) << p.error;
  ::unsetenv("BALANCE_ID_REST_ADDR");
}

TEST(ConfigFlags, HelpListsEveryFlagWithItsDefaultAndVariable) {
  const Parsed p = Parse({"--help"});
  ASSERT_TRUE(p.ok);
  EXPECT_TRUE(p.help);
  EXPECT_TRUE(Parse({"-h"}).help);
  const std::string help = ConfigHelp();
  for (const char* line :
       {"  --rest-addr=VALUE\n      REST listen address host:port (port 0 = any) [127.0.0.1:8080]\n"
        "      env BALANCE_ID_REST_ADDR\n",
        "  --grpc-addr=VALUE\n", "[127.0.0.1:50051]", "  --cache=VALUE\n",
        "[./var/balance-id.sqlite]", "  --no-cache[=bool]\n", "  --cache-max-mb=VALUE\n",
        "LRU eviction [256]", "  --cache-ttl-seconds=VALUE\n", "0 = forever [0]",
        "  --max-body-mb=VALUE\n", "in MiB [64]", "  --threads=VALUE\n", "4 x cores) [0]",
        "  --max-concurrent=VALUE\n", "0 = cores [0]", "  --token-file=VALUE\n",
        "  --tls-cert=VALUE\n", "  --tls-key=VALUE\n", "  --auth-exempt-health[=bool]\n",
        "without a token [true]", "  --grace-seconds=VALUE\n", "in-flight calls [10]",
        "  --access-log[=bool]\n", "no ids) [true]", "  --ports-file=VALUE\n",
        "env BALANCE_ID_PORTS_FILE\n", "  --help\n      print this text\n"}) {
    EXPECT_NE(help.find(line), std::string::npos) << line;
  }
}

}  // namespace
}  // namespace balance::server
