#include "clients/cli/output.h"
#include "clients/io/text_format.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/util/json_util.h>

#include <cstdio>
#include <ostream>

namespace balance::clients {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

std::string Short(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%.6g", v);
  return buffer;
}

std::string Scalar(const Message& m, const FieldDescriptor* f, int index, bool exact) {
  const Reflection* r = m.GetReflection();
  const bool rep = f->is_repeated();
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_DOUBLE: {
      const double v = rep ? r->GetRepeatedDouble(m, f, index) : r->GetDouble(m, f);
      return exact ? Exact(v) : Short(v);
    }
    case FieldDescriptor::CPPTYPE_FLOAT: {
      const double v = rep ? r->GetRepeatedFloat(m, f, index) : r->GetFloat(m, f);
      return exact ? Exact(v) : Short(v);
    }
    case FieldDescriptor::CPPTYPE_INT32: return std::to_string(rep ? r->GetRepeatedInt32(m, f, index) : r->GetInt32(m, f));
    case FieldDescriptor::CPPTYPE_INT64: return std::to_string(rep ? r->GetRepeatedInt64(m, f, index) : r->GetInt64(m, f));
    case FieldDescriptor::CPPTYPE_UINT32: return std::to_string(rep ? r->GetRepeatedUInt32(m, f, index) : r->GetUInt32(m, f));
    case FieldDescriptor::CPPTYPE_UINT64: return std::to_string(rep ? r->GetRepeatedUInt64(m, f, index) : r->GetUInt64(m, f));
    case FieldDescriptor::CPPTYPE_BOOL: return (rep ? r->GetRepeatedBool(m, f, index) : r->GetBool(m, f)) ? "true" : "false";
    case FieldDescriptor::CPPTYPE_ENUM: return (rep ? r->GetRepeatedEnum(m, f, index) : r->GetEnum(m, f))->name();
    case FieldDescriptor::CPPTYPE_STRING: return rep ? r->GetRepeatedString(m, f, index) : r->GetString(m, f);
    default: return "";
  }
}

bool IsMatrix(const Message& m) { return m.GetDescriptor()->full_name() == "balance.v1.Matrix"; }

struct Visitor {
  bool exact;
  size_t max_repeated;  // 0 = all
  std::vector<std::pair<std::string, std::string>>* rows;

  void Visit(const Message& m, const std::string& prefix) {
    if (IsMatrix(m)) {
      const auto* d = m.GetDescriptor();
      const Reflection* r = m.GetReflection();
      const uint32_t rows_n = r->GetUInt32(m, d->FindFieldByName("rows"));
      const uint32_t cols = r->GetUInt32(m, d->FindFieldByName("cols"));
      const FieldDescriptor* data = d->FindFieldByName("data");
      const size_t n = static_cast<size_t>(r->FieldSize(m, data));
      if (max_repeated > 0 && n > max_repeated) {
        rows->emplace_back(prefix, std::to_string(rows_n) + " x " + std::to_string(cols) + " matrix");
        return;
      }
      for (size_t k = 0; k < n && cols > 0; ++k) {
        rows->emplace_back(prefix + "[" + std::to_string(k / cols) + "][" + std::to_string(k % cols) + "]",
                           Scalar(m, data, static_cast<int>(k), exact));
      }
      return;
    }
    std::vector<const FieldDescriptor*> fields;
    m.GetReflection()->ListFields(m, &fields);
    for (const FieldDescriptor* f : fields) {
      const std::string path = prefix.empty() ? f->name() : prefix + "." + f->name();
      const Reflection* r = m.GetReflection();
      if (f->is_repeated()) {
        const int n = r->FieldSize(m, f);
        if (f->cpp_type() != FieldDescriptor::CPPTYPE_MESSAGE && max_repeated > 0 &&
            static_cast<size_t>(n) > max_repeated) {
          rows->emplace_back(path, "<" + std::to_string(n) + " values>");
          continue;
        }
        for (int k = 0; k < n; ++k) {
          const std::string item = path + "[" + std::to_string(k) + "]";
          if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
            Visit(r->GetRepeatedMessage(m, f, k), item);
          } else {
            rows->emplace_back(item, Scalar(m, f, k, exact));
          }
        }
      } else if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
        Visit(r->GetMessage(m, f), path);
      } else {
        rows->emplace_back(path, Scalar(m, f, 0, exact));
      }
    }
  }
};

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string quoted = "\"";
  for (char c : s) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

}  // namespace

std::string ToJson(const Message& message) {
  std::string json;
  google::protobuf::util::JsonPrintOptions options;
  google::protobuf::util::MessageToJsonString(message, &json, options);
  return json;
}

std::vector<std::pair<std::string, std::string>> Flatten(const Message& message) {
  std::vector<std::pair<std::string, std::string>> rows;
  Visitor{true, 0, &rows}.Visit(message, "");
  return rows;
}

void PrintTable(const Message& message, std::ostream& out) {
  std::vector<std::pair<std::string, std::string>> rows;
  Visitor{false, 12, &rows}.Visit(message, "");
  size_t width = 0;
  for (const auto& [key, value] : rows) width = std::max(width, key.size());
  for (const auto& [key, value] : rows) {
    out << key << std::string(width + 2 - key.size(), ' ') << value << "\n";
  }
}

void PrintMessage(const Message& message, OutputFormat format, std::ostream& out) {
  switch (format) {
    case OutputFormat::kJson: out << ToJson(message) << "\n"; break;
    case OutputFormat::kCsv:
      out << "field,value\n";
      for (const auto& [key, value] : Flatten(message)) out << CsvField(key) << "," << CsvField(value) << "\n";
      break;
    case OutputFormat::kTable: PrintTable(message, out); break;
  }
}

void PrintCallError(const CallStatus& status, const std::string& method, std::ostream& err) {
  err << "error: " << method << ": " << status.code;
  if (!status.message.empty()) err << ": " << status.message;
  err << "\n";
  for (const auto& [field, description] : status.field_violations) {
    err << "  " << field << ": " << description << "\n";
  }
}

int ExitStatusFor(const CallStatus& status) {
  if (status.ok) return kExitOk;
  return status.unreachable || status.code == "UNAVAILABLE" ? kExitUnreachable : kExitServer;
}

int CallAndPrint(Context& context, const std::string& method, const Message& request,
                 Message* response) {
  const CallStatus status = context.client().Call(method, request, response);
  if (!status.ok) {
    PrintCallError(status, method, context.err);
    return ExitStatusFor(status);
  }
  PrintMessage(*response, context.global.output, context.out);
  return kExitOk;
}

}  // namespace balance::clients
