#include "clients/cli/flag_checks.h"

#include <google/protobuf/util/json_util.h>

#include <charconv>
#include <cmath>

#include "clients/io/atomic_file.h"
#include "clients/io/input_error.h"
#include "clients/io/recording_reader.h"

namespace balance::clients {
namespace {

bool ValidPort(const std::string& port) {
  if (port.empty() || port.size() > 5) return false;
  for (char c : port) {
    if (c < '0' || c > '9') return false;
  }
  const int value = std::stoi(port);
  return value >= 1 && value <= 65535;
}

// "" when host:port is valid, else the reason.
std::string CheckHostPort(const std::string& value) {
  size_t colon = std::string::npos;
  std::string host;
  if (!value.empty() && value.front() == '[') {
    const size_t close = value.find(']');
    if (close == std::string::npos || close + 1 >= value.size() || value[close + 1] != ':') {
      return "expected [ipv6]:port";
    }
    host = value.substr(1, close - 1);
    colon = close + 1;
  } else {
    colon = value.rfind(':');
    if (colon == std::string::npos) return "expected host:port";
    host = value.substr(0, colon);
  }
  if (host.empty()) return "the host is empty";
  for (char c : host) {
    if (c == '/' || c == ' ' || c == '@') return "the host is not a host name or address";
  }
  if (!ValidPort(value.substr(colon + 1))) return "the port must be a number in 1-65535";
  return "";
}

CLI::Validator NumberAtLeast(bool allow_zero) {
  return CLI::Validator(
      [allow_zero](std::string& text) {
        double value = 0.0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
        const bool number = !text.empty() && ec == std::errc() && end == text.data() + text.size() &&
                            std::isfinite(value);
        if (number && (value > 0.0 || (allow_zero && value == 0.0))) return std::string();
        return "'" + text + "' is not a " + (allow_zero ? "non-negative" : "positive") + " number";
      },
      allow_zero ? "NONNEGATIVE" : "POSITIVE");
}

}  // namespace

CLI::Validator PositiveNumber() { return NumberAtLeast(false); }
CLI::Validator NonNegativeNumber() { return NumberAtLeast(true); }

CLI::Validator HostPortValidator() {
  return CLI::Validator(
      [](std::string& value) {
        const std::string reason = CheckHostPort(value);
        return reason.empty() ? std::string() : "'" + value + "': " + reason;
      },
      "HOST:PORT");
}

std::string NormalizeRestUrl(const std::string& value) {
  if (value.rfind("http://", 0) == 0 || value.rfind("https://", 0) == 0) return value;
  return "http://" + value;
}

CLI::Validator RestUrlValidator() {
  return CLI::Validator(
      [](std::string& value) {
        const std::string url = NormalizeRestUrl(value);
        std::string rest = url.substr(url.find("://") + 3);
        while (!rest.empty() && rest.back() == '/') rest.pop_back();
        if (rest.find('/') != std::string::npos) return "'" + value + "': a base URL has no path";
        if (rest.empty()) return "'" + value + "': the host is empty";
        const bool has_port = rest.find(':') != std::string::npos && rest.back() != ']';
        const std::string reason = CheckHostPort(has_port ? rest : rest + ":80");
        return reason.empty() ? std::string() : "'" + value + "': " + reason;
      },
      "URL");
}

std::vector<double> ParseNumberList(const std::string& text, const std::string& flag,
                                    size_t expected) {
  std::vector<double> values;
  size_t start = 0;
  for (;;) {
    const size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? comma : comma - start);
    double value = 0.0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), value);
    if (item.empty() || ec != std::errc() || end != item.data() + item.size() || !std::isfinite(value)) {
      throw InputError(flag + ": '" + text + "' is not a comma-separated list of numbers");
    }
    values.push_back(value);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (expected > 0 && values.size() != expected) {
    throw InputError(flag + ": expected " + std::to_string(expected) + " numbers, got " +
                     std::to_string(values.size()));
  }
  return values;
}

void LoadRequestJson(const std::string& path, google::protobuf::Message* request) {
  const std::string text = ReadWholeFile(path);
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto status = google::protobuf::util::JsonStringToMessage(text, request, options);
  if (!status.ok()) {
    // Only the unknown-field reason is passed on: the parser's other
    // messages may quote values, and a request may hold a recording.
    const std::string reason(status.message());
    throw InputError(path + ": not a valid " + request->GetDescriptor()->full_name() +
                     " in proto3 JSON" +
                     (reason.rfind("Cannot find field", 0) == 0 ? " (" + reason + ")" : ""));
  }
}

void SaveRequestJson(const std::string& path, const google::protobuf::Message& request) {
  std::string json;
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  google::protobuf::util::MessageToJsonString(request, &json, options);
  WriteFileAtomically(path, json);
}

}  // namespace balance::clients
