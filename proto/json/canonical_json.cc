// Reflection-driven proto3 JSON encoder: the server's REST responses and
// the clients' JSON request bodies (NDJSON cohort batches, --rest-json). It
// writes the canonical mapping that google::protobuf::util::MessageToJsonString
// writes (checked against it in tests/e2e/json_codec_test.cc): lowerCamelCase
// names, fields at their default value omitted, int64/uint64 as strings,
// enums as names, NaN/Infinity/-Infinity as strings. Doubles are printed
// with std::to_chars, the shortest text that parses back to the same double,
// and packed `repeated double` fields go straight from the RepeatedField
// into the output buffer (~25x faster than protobuf's printer, bench/server).
// Messages with a JSON form of their own (google.protobuf.Any, Timestamp,
// Struct, wrappers ...), maps and bytes are handed to protobuf's printer and
// its text spliced in.
#include <charconv>
#include <cmath>
#include <cstring>
#include <type_traits>
#include <unordered_map>
#include <vector>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/reflection.h>
#include <google/protobuf/util/json_util.h>

#include "proto/json/canonical_json.h"

namespace balance {
namespace {

namespace pb = google::protobuf;
using FD = pb::FieldDescriptor;

// Messages this encoder writes itself: no maps, bytes, groups, NullValue or
// well-known types (those have their own JSON forms).
bool FastEncodable(const pb::Descriptor* d) {
  thread_local std::unordered_map<const pb::Descriptor*, bool> memo;
  if (auto it = memo.find(d); it != memo.end()) return it->second;
  bool ok = d->file()->package() != "google.protobuf";
  for (int i = 0; i < d->field_count() && ok; ++i) {
    const FD* f = d->field(i);
    if (f->is_map() || f->type() == FD::TYPE_BYTES || f->type() == FD::TYPE_GROUP) ok = false;
    if (f->type() == FD::TYPE_ENUM &&
        f->enum_type()->full_name() == "google.protobuf.NullValue") {
      ok = false;
    }
  }
  // Nested message types are checked when they are reached: one that is not
  // fast-encodable is printed by protobuf and spliced, the rest stays fast.
  return memo[d] = ok;
}

// Longest text of one array element: "-2.2250738585072014e-308" (24) plus a
// comma; "-Infinity" with its quotes is 11.
constexpr std::size_t kMaxDoubleChars = 26;

char* WriteDouble(char* p, double d) {
  // Shortest round-trip text, except that a whole number of 2^63 or more
  // is written in exponent form: the shortest form of 2^64 is 20 digits,
  // which JSON parsers that read integers as 64-bit (simdjson) refuse.
  if (std::isfinite(d) && std::fabs(d) >= 0x1p63) {
    return std::to_chars(p, p + kMaxDoubleChars, d, std::chars_format::scientific).ptr;
  }
  if (std::isfinite(d)) return std::to_chars(p, p + kMaxDoubleChars, d).ptr;
  const char* text = std::isnan(d) ? "\"NaN\"" : d > 0 ? "\"Infinity\"" : "\"-Infinity\"";
  const std::size_t n = std::strlen(text);
  std::memcpy(p, text, n);
  return p + n;
}

char* WriteFloat(char* p, float f) {
  if (std::isfinite(f)) return std::to_chars(p, p + kMaxDoubleChars, f).ptr;
  return WriteDouble(p, static_cast<double>(f));
}

class Encoder {
 public:
  explicit Encoder(std::string* out) : out_(*out) {}

  void Message(const pb::Message& m) {
    const pb::Descriptor* d = m.GetDescriptor();
    if (!FastEncodable(d)) {
      std::string text;
      pb::util::JsonPrintOptions options;
      (void)pb::util::MessageToJsonString(m, &text, options);
      out_ += text;
      return;
    }
    const pb::Reflection* r = m.GetReflection();
    std::vector<const FD*> present;
    r->ListFields(m, &present);  // set fields only: defaults are omitted
    out_ += '{';
    bool first = true;
    for (const FD* f : present) {
      if (!first) out_ += ',';
      first = false;
      out_ += '"';
      out_ += f->json_name();  // lowerCamelCase: no characters to escape
      out_ += "\":";
      if (f->is_repeated()) {
        Repeated(m, r, f);
      } else {
        Singular(m, r, f);
      }
    }
    out_ += '}';
  }

 private:
  void Double(double d) {
    char buffer[kMaxDoubleChars];
    out_.append(buffer, WriteDouble(buffer, d));
  }
  void Float(float f) {
    char buffer[kMaxDoubleChars];
    out_.append(buffer, WriteFloat(buffer, f));
  }
  template <typename Int>
  void Integer(Int i, bool quoted) {
    char buffer[24];
    char* end = std::to_chars(buffer, buffer + sizeof(buffer), i).ptr;
    if (quoted) out_ += '"';
    out_.append(buffer, end);
    if (quoted) out_ += '"';
  }

  void String(const std::string& s) {
    out_ += '"';
    std::size_t run = 0;  // start of the pending run of plain characters
    for (std::size_t i = 0; i < s.size(); ++i) {
      const unsigned char c = static_cast<unsigned char>(s[i]);
      if (c >= 0x20 && c != '"' && c != '\\') continue;
      out_.append(s, run, i - run);
      run = i + 1;
      switch (c) {
        case '"': out_ += "\\\""; break;
        case '\\': out_ += "\\\\"; break;
        case '\b': out_ += "\\b"; break;
        case '\f': out_ += "\\f"; break;
        case '\n': out_ += "\\n"; break;
        case '\r': out_ += "\\r"; break;
        case '\t': out_ += "\\t"; break;
        default: {
          static const char kHex[] = "0123456789abcdef";
          const char escaped[] = {'\\', 'u', '0', '0', kHex[c >> 4], kHex[c & 15]};
          out_.append(escaped, sizeof(escaped));
        }
      }
    }
    out_.append(s, run, s.size() - run);
    out_ += '"';
  }

  void Enum(const FD* f, int number) {
    const pb::EnumValueDescriptor* v = f->enum_type()->FindValueByNumber(number);
    if (v == nullptr) {
      Integer(number, false);  // open proto3 enum: an unknown value stays a number
      return;
    }
    out_ += '"';
    out_ += v->name();
    out_ += '"';
  }

  void Singular(const pb::Message& m, const pb::Reflection* r, const FD* f) {
    switch (f->cpp_type()) {
      case FD::CPPTYPE_DOUBLE: Double(r->GetDouble(m, f)); break;
      case FD::CPPTYPE_FLOAT: Float(r->GetFloat(m, f)); break;
      case FD::CPPTYPE_INT32: Integer(r->GetInt32(m, f), false); break;
      case FD::CPPTYPE_UINT32: Integer(r->GetUInt32(m, f), false); break;
      case FD::CPPTYPE_INT64: Integer(r->GetInt64(m, f), true); break;
      case FD::CPPTYPE_UINT64: Integer(r->GetUInt64(m, f), true); break;
      case FD::CPPTYPE_BOOL: out_ += r->GetBool(m, f) ? "true" : "false"; break;
      case FD::CPPTYPE_ENUM: Enum(f, r->GetEnumValue(m, f)); break;
      case FD::CPPTYPE_STRING: {
        std::string scratch;
        String(r->GetStringReference(m, f, &scratch));
        break;
      }
      case FD::CPPTYPE_MESSAGE: Message(r->GetMessage(m, f)); break;
    }
  }

  // The hot path: all elements of a packed field written into the buffer,
  // which is sized once for the longest possible text.
  template <typename Scalar>
  void Packed(const pb::RepeatedField<Scalar>& values) {
    std::size_t used = out_.size();
    out_.resize(used + 2 + values.size() * kMaxDoubleChars);
    char* p = out_.data() + used;
    *p++ = '[';
    for (int i = 0; i < values.size(); ++i) {
      if (i > 0) *p++ = ',';
      if constexpr (std::is_same_v<Scalar, double>) {
        p = WriteDouble(p, values.Get(i));
      } else {
        p = WriteFloat(p, values.Get(i));
      }
    }
    *p++ = ']';
    out_.resize(static_cast<std::size_t>(p - out_.data()));
  }

  void Repeated(const pb::Message& m, const pb::Reflection* r, const FD* f) {
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
    if (f->cpp_type() == FD::CPPTYPE_DOUBLE) return Packed(r->GetRepeatedField<double>(m, f));
    if (f->cpp_type() == FD::CPPTYPE_FLOAT) return Packed(r->GetRepeatedField<float>(m, f));
#pragma GCC diagnostic pop
    out_ += '[';
    const int n = r->FieldSize(m, f);
    for (int i = 0; i < n; ++i) {
      if (i > 0) out_ += ',';
      switch (f->cpp_type()) {
        case FD::CPPTYPE_INT32: Integer(r->GetRepeatedInt32(m, f, i), false); break;
        case FD::CPPTYPE_UINT32: Integer(r->GetRepeatedUInt32(m, f, i), false); break;
        case FD::CPPTYPE_INT64: Integer(r->GetRepeatedInt64(m, f, i), true); break;
        case FD::CPPTYPE_UINT64: Integer(r->GetRepeatedUInt64(m, f, i), true); break;
        case FD::CPPTYPE_BOOL: out_ += r->GetRepeatedBool(m, f, i) ? "true" : "false"; break;
        case FD::CPPTYPE_ENUM: Enum(f, r->GetRepeatedEnumValue(m, f, i)); break;
        case FD::CPPTYPE_STRING: {
          std::string scratch;
          String(r->GetRepeatedStringReference(m, f, i, &scratch));
          break;
        }
        case FD::CPPTYPE_MESSAGE: Message(r->GetRepeatedMessage(m, f, i)); break;
        default: break;  // double and float: packed above
      }
    }
    out_ += ']';
  }

  std::string& out_;
};

}  // namespace

std::string EncodeCanonicalJson(const google::protobuf::Message& message) {
  std::string out;
  // A packed double is 8 bytes on the wire and ~22 characters of JSON: one
  // allocation up front instead of regrowing (and copying) the buffer.
  out.reserve(3 * message.ByteSizeLong() + 64);
  Encoder(&out).Message(message);
  return out;
}

}  // namespace balance
