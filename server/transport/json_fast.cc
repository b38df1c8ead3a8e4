// Schema-driven proto3 JSON decoder on simdjson's DOM parser. It walks the
// message descriptor while it walks the parsed tape, so packed `repeated
// double` arrays go straight from simdjson's tape into the message's
// RepeatedField<double> with no other intermediate (~1 GB/s on this machine,
// bench/server). Semantics follow the proto3 JSON mapping as implemented by
// google::protobuf::util::JsonStringToMessage (checked against it in
// tests/e2e/json_codec_test.cc); errors name the field path.
#include <simdjson.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <unordered_map>
#include <vector>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/reflection.h>

#include "server/transport/json_codec.h"

namespace balance::server {
namespace {

namespace pb = google::protobuf;
namespace dom = simdjson::dom;
using FD = pb::FieldDescriptor;

// Field lookup by JSON name or proto name, cached per descriptor.
const FD* FindField(const pb::Descriptor* d, std::string_view key) {
  thread_local std::unordered_map<const pb::Descriptor*,
                                  std::unordered_map<std::string, const FD*>>
      cache;
  auto it = cache.find(d);
  if (it == cache.end()) {
    std::unordered_map<std::string, const FD*> names;
    for (int i = 0; i < d->field_count(); ++i) {
      names.emplace(d->field(i)->json_name(), d->field(i));
      names.emplace(d->field(i)->name(), d->field(i));
    }
    it = cache.emplace(d, std::move(names)).first;
  }
  auto f = it->second.find(std::string(key));
  return f == it->second.end() ? nullptr : f->second;
}

// Messages the fast path handles: no maps, bytes, groups or well-known types
// (those go to the reference decoder).
bool FastDecodable(const pb::Descriptor* d, int depth = 0) {
  thread_local std::unordered_map<const pb::Descriptor*, bool> memo;
  if (auto it = memo.find(d); it != memo.end()) return it->second;
  if (depth > 32) return false;
  if (d->file()->package() == "google.protobuf") return memo[d] = false;
  memo[d] = true;  // provisional, for recursive types
  bool ok = true;
  for (int i = 0; i < d->field_count() && ok; ++i) {
    const FD* f = d->field(i);
    if (f->is_map() || f->type() == FD::TYPE_BYTES || f->type() == FD::TYPE_GROUP) ok = false;
    if (f->type() == FD::TYPE_MESSAGE && !FastDecodable(f->message_type(), depth + 1)) ok = false;
  }
  return memo[d] = ok;
}

// What a number no double holds (1e400) becomes when the body is patched:
// a JSON string (written with \u0001 escapes, so no raw request text
// equals it) that every field refuses by its path.
constexpr std::string_view kBeyondDouble = "\x01" "beyond the range of a double" "\x01";
constexpr std::string_view kBeyondDoubleJson = "\"\\u0001beyond the range of a double\\u0001\"";

// simdjson refuses, for the whole body, a number no double holds (1e400)
// and an integer beyond 64 bits (2^64, -2^63 - 1). Both are valid JSON:
// the patched copy has the integer as a double ("...0.0", then taken by a
// double field or refused by an integer field's range, naming it) and the
// overflowing number as kBeyondDoubleJson. False when nothing needed it.
bool PatchUnparsableNumbers(std::string_view body, std::string* out) {
  out->clear();
  bool patched = false;
  size_t copied = 0;
  bool in_string = false;
  for (size_t i = 0; i < body.size(); ++i) {
    const char c = body[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
      continue;
    }
    if (c != '-' && (c < '0' || c > '9')) continue;
    size_t end = i + 1;
    while (end < body.size() && (std::isdigit(static_cast<unsigned char>(body[end])) ||
                                 body[end] == '.' || body[end] == 'e' || body[end] == 'E' ||
                                 body[end] == '+' || body[end] == '-')) {
      ++end;
    }
    const std::string token(body.substr(i, end - i));
    const bool integer = token.find_first_of(".eE") == std::string::npos;
    const double value = std::strtod(token.c_str(), nullptr);
    const bool overflow = std::isinf(value);
    // Beyond what simdjson reads as an integer: uint64 for a positive,
    // int64 for a negative one (decided on the digits, not the rounded value).
    bool wide_integer = false;
    if (integer && !overflow) {
      const char* first = token.data();
      const char* last = first + token.size();
      if (token[0] == '-') {
        int64_t unused = 0;
        wide_integer = std::from_chars(first, last, unused).ec == std::errc::result_out_of_range;
      } else {
        uint64_t unused = 0;
        wide_integer = std::from_chars(first, last, unused).ec == std::errc::result_out_of_range;
      }
    }
    if (overflow || wide_integer) {
      out->append(body.substr(copied, i - copied));
      if (overflow) {
        out->append(kBeyondDoubleJson);
      } else {
        out->append(token);
        out->append(".0");
      }
      copied = end;
      patched = true;
    }
    i = end - 1;
  }
  if (patched) out->append(body.substr(copied));
  return patched;
}

class Decoder {
 public:
  Status Error(const std::string& path, const std::string& rule) {
    const std::string field = path.empty() ? "body" : path;
    return Status(Code::kInvalidArgument,
                  "request body is not valid proto3 JSON: " + field + ": " + rule,
                  {FieldViolation{field, rule}});
  }
  Status Syntax(simdjson::error_code e) {
    return Error("", std::string("malformed JSON (") + simdjson::error_message(e) + ")");
  }

  Status Message(dom::element v, pb::Message* m, const std::string& path, int depth) {
    if (depth > kMaxJsonDepth) {
      return Error(path, "nesting deeper than " + std::to_string(kMaxJsonDepth));
    }
    dom::object obj;
    if (v.get_object().get(obj)) return Error(path, "expected a JSON object");
    const pb::Descriptor* d = m->GetDescriptor();
    const pb::Reflection* r = m->GetReflection();
    // A field given twice (as "cacheKey" and "cache_key", or one name
    // repeated) is refused: JSON leaves duplicate names undefined, and
    // decoders disagree on which one wins (protobuf's keeps the first
    // value when the second is null).
    std::vector<const FD*> seen;
    for (dom::key_value_pair kv : obj) {
      const FD* f = FindField(d, kv.key);
      const std::string fpath =
          (path.empty() ? "" : path + ".") + (f ? f->name() : std::string(kv.key));
      if (f == nullptr) return Error(fpath, "unknown field of " + d->full_name());
      if (std::find(seen.begin(), seen.end(), f) != seen.end()) {
        return Error(fpath, "is given more than once");
      }
      seen.push_back(f);
      if (kv.value.is_null()) {
        r->ClearField(m, f);
        continue;
      }
      if (const pb::OneofDescriptor* o = f->containing_oneof()) {
        const FD* set = r->GetOneofFieldDescriptor(*m, o);
        if (set != nullptr && set != f) {
          return Error(fpath, "more than one field of oneof " + o->name() + " is set");
        }
      }
      Status s = f->is_repeated() ? Repeated(kv.value, m, f, fpath, depth)
                                  : Singular(kv.value, m, f, fpath, depth);
      if (!s.ok()) return s;
    }
    return Status::Ok();
  }

 private:
  // Numbers: JSON numbers, or strings holding numbers; doubles also accept
  // "NaN", "Infinity", "-Infinity" (the proto3 JSON mapping).
  Status Double(dom::element v, const std::string& path, double* out) {
    if (!v.get_double().get(*out)) return Status::Ok();
    std::string_view s;
    if (v.get_string().get(s)) return Error(path, "expected a number");
    if (s == kBeyondDouble) return Error(path, "is beyond the range of a double");
    if (s == "NaN") { *out = std::numeric_limits<double>::quiet_NaN(); return Status::Ok(); }
    if (s == "Infinity") { *out = std::numeric_limits<double>::infinity(); return Status::Ok(); }
    if (s == "-Infinity") { *out = -std::numeric_limits<double>::infinity(); return Status::Ok(); }
    std::string tmp(s);
    if (tmp.empty() || std::isspace(static_cast<unsigned char>(tmp[0]))) {
      return Error(path, "expected a number");
    }
    char* end = nullptr;
    *out = std::strtod(tmp.c_str(), &end);
    if (end != tmp.c_str() + tmp.size()) return Error(path, "expected a number");
    return Status::Ok();
  }

  struct IntRange {
    bool is_unsigned;
    double min, max;
  };
  static IntRange RangeOf(const FD* f) {
    switch (f->cpp_type()) {
      case FD::CPPTYPE_INT32:
        return {false, static_cast<double>(std::numeric_limits<int32_t>::min()),
                static_cast<double>(std::numeric_limits<int32_t>::max())};
      case FD::CPPTYPE_UINT32:
        return {true, 0.0, static_cast<double>(std::numeric_limits<uint32_t>::max())};
      case FD::CPPTYPE_INT64:
        return {false, static_cast<double>(std::numeric_limits<int64_t>::min()),
                static_cast<double>(std::numeric_limits<int64_t>::max())};
      default:
        return {true, 0.0, static_cast<double>(std::numeric_limits<uint64_t>::max())};
    }
  }

  Status Integer(dom::element v, const std::string& path, const IntRange& range,
                 int64_t* si, uint64_t* ui) {
    int64_t i64;
    uint64_t u64;
    double dbl;
    switch (v.type()) {
      case dom::element_type::INT64:
        i64 = v.get_int64().value_unsafe();
        if (range.is_unsigned) {
          if (i64 < 0) return Error(path, "expected a non-negative integer");
          *ui = static_cast<uint64_t>(i64);
          if (static_cast<double>(*ui) > range.max) return Error(path, "integer out of range");
        } else {
          if (i64 < range.min || i64 > range.max) return Error(path, "integer out of range");
          *si = i64;
        }
        return Status::Ok();
      case dom::element_type::UINT64:
        u64 = v.get_uint64().value_unsafe();
        if (!range.is_unsigned || static_cast<double>(u64) > range.max) {
          return Error(path, "integer out of range");
        }
        *ui = u64;
        return Status::Ok();
      case dom::element_type::DOUBLE:
        dbl = v.get_double().value_unsafe();
        return FromDouble(dbl, path, range, si, ui);
      case dom::element_type::STRING: {
        std::string tmp(v.get_string().value_unsafe());
        if (tmp == kBeyondDouble) return Error(path, "is beyond the range of a double");
        if (tmp.empty() || std::isspace(static_cast<unsigned char>(tmp[0]))) {
          return Error(path, "expected an integer");
        }
        char* end = nullptr;
        errno = 0;
        if (tmp.find_first_of(".eE") != std::string::npos) {
          dbl = std::strtod(tmp.c_str(), &end);
          if (end != tmp.c_str() + tmp.size()) return Error(path, "expected an integer");
          return FromDouble(dbl, path, range, si, ui);
        }
        if (range.is_unsigned) {
          if (tmp[0] == '-') return Error(path, "expected a non-negative integer");
          *ui = std::strtoull(tmp.c_str(), &end, 10);
          if (errno || end != tmp.c_str() + tmp.size() || static_cast<double>(*ui) > range.max) {
            return Error(path, "expected an integer in range");
          }
        } else {
          *si = std::strtoll(tmp.c_str(), &end, 10);
          if (errno || end != tmp.c_str() + tmp.size() || *si < range.min || *si > range.max) {
            return Error(path, "expected an integer in range");
          }
        }
        return Status::Ok();
      }
      default:
        return Error(path, "expected an integer");
    }
  }

  Status FromDouble(double d, const std::string& path, const IntRange& range, int64_t* si,
                    uint64_t* ui) {
    if (!std::isfinite(d) || d != std::floor(d) || d < range.min || d > range.max) {
      return Error(path, "expected an integer in range");
    }
    if (range.is_unsigned) *ui = static_cast<uint64_t>(d); else *si = static_cast<int64_t>(d);
    return Status::Ok();
  }

  Status Enum(dom::element v, const FD* f, const std::string& path, int* out) {
    std::string_view name;
    if (!v.get_string().get(name)) {
      const pb::EnumValueDescriptor* ev = f->enum_type()->FindValueByName(std::string(name));
      if (ev == nullptr) return Error(path, "unknown value of enum " + f->enum_type()->full_name());
      *out = ev->number();
      return Status::Ok();
    }
    int64_t n = 0;
    uint64_t unused = 0;
    const IntRange range{false, static_cast<double>(std::numeric_limits<int32_t>::min()),
                         static_cast<double>(std::numeric_limits<int32_t>::max())};
    if (v.type() == dom::element_type::STRING || !Integer(v, path, range, &n, &unused).ok()) {
      return Error(path, "expected an enum name or number");
    }
    *out = static_cast<int>(n);
    return Status::Ok();
  }

  Status Singular(dom::element v, pb::Message* m, const FD* f, const std::string& path,
                  int depth) {
    const pb::Reflection* r = m->GetReflection();
    switch (f->cpp_type()) {
      case FD::CPPTYPE_DOUBLE: {
        double d;
        Status s = Double(v, path, &d);
        if (s.ok()) r->SetDouble(m, f, d);
        return s;
      }
      case FD::CPPTYPE_FLOAT: {
        double d;
        Status s = Double(v, path, &d);
        if (!s.ok()) return s;
        if (std::isfinite(d) && std::abs(d) > std::numeric_limits<float>::max()) {
          return Error(path, "float out of range");
        }
        r->SetFloat(m, f, static_cast<float>(d));
        return s;
      }
      case FD::CPPTYPE_INT32: case FD::CPPTYPE_INT64: case FD::CPPTYPE_UINT32:
      case FD::CPPTYPE_UINT64: {
        int64_t si = 0;
        uint64_t ui = 0;
        Status s = Integer(v, path, RangeOf(f), &si, &ui);
        if (!s.ok()) return s;
        switch (f->cpp_type()) {
          case FD::CPPTYPE_INT32: r->SetInt32(m, f, static_cast<int32_t>(si)); break;
          case FD::CPPTYPE_INT64: r->SetInt64(m, f, si); break;
          case FD::CPPTYPE_UINT32: r->SetUInt32(m, f, static_cast<uint32_t>(ui)); break;
          default: r->SetUInt64(m, f, ui); break;
        }
        return s;
      }
      case FD::CPPTYPE_BOOL: {
        bool b;
        if (v.get_bool().get(b)) return Error(path, "expected true or false");
        r->SetBool(m, f, b);
        return Status::Ok();
      }
      case FD::CPPTYPE_STRING: {
        std::string_view s;
        if (v.get_string().get(s) || s == kBeyondDouble) return Error(path, "expected a string");
        r->SetString(m, f, std::string(s));
        return Status::Ok();
      }
      case FD::CPPTYPE_ENUM: {
        int n;
        Status s = Enum(v, f, path, &n);
        if (s.ok()) r->SetEnumValue(m, f, n);
        return s;
      }
      case FD::CPPTYPE_MESSAGE:
        return Message(v, r->MutableMessage(m, f), path, depth + 1);
    }
    return Error(path, "unsupported field type");
  }

  Status Repeated(dom::element v, pb::Message* m, const FD* f, const std::string& path,
                  int depth) {
    dom::array arr;
    if (v.get_array().get(arr)) return Error(path, "expected a JSON array");
    const pb::Reflection* r = m->GetReflection();
    if (f->cpp_type() == FD::CPPTYPE_DOUBLE) {
      // The hot path: packed samples straight from the tape into the field.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
      pb::RepeatedField<double>* out = r->MutableRepeatedField<double>(m, f);
#pragma GCC diagnostic pop
      out->Reserve(out->size() + static_cast<int>(arr.size()));
      for (dom::element ev : arr) {
        double d;
        if (ev.get_double().get(d)) {
          if (ev.is_null()) return Error(path, "null is not a valid array element");
          Status s = Double(ev, path, &d);
          if (!s.ok()) return s;
        }
        out->AddAlreadyReserved(d);
      }
      return Status::Ok();
    }
    int index = 0;
    for (dom::element ev : arr) {
      if (ev.is_null()) return Error(path, "null is not a valid array element");
      Status s;
      switch (f->cpp_type()) {
        case FD::CPPTYPE_MESSAGE:
          s = Message(ev, r->AddMessage(m, f), path + "[" + std::to_string(index) + "]", depth + 1);
          break;
        case FD::CPPTYPE_STRING: {
          std::string_view sv;
          if (ev.get_string().get(sv) || sv == kBeyondDouble) return Error(path, "expected strings");
          r->AddString(m, f, std::string(sv));
          break;
        }
        case FD::CPPTYPE_FLOAT: {
          double d;
          s = Double(ev, path, &d);
          if (s.ok()) r->AddFloat(m, f, static_cast<float>(d));
          break;
        }
        case FD::CPPTYPE_BOOL: {
          bool b;
          if (ev.get_bool().get(b)) return Error(path, "expected true or false");
          r->AddBool(m, f, b);
          break;
        }
        case FD::CPPTYPE_ENUM: {
          int n;
          s = Enum(ev, f, path, &n);
          if (s.ok()) r->AddEnumValue(m, f, n);
          break;
        }
        default: {
          int64_t si = 0;
          uint64_t ui = 0;
          s = Integer(ev, path, RangeOf(f), &si, &ui);
          if (!s.ok()) return s;
          switch (f->cpp_type()) {
            case FD::CPPTYPE_INT32: r->AddInt32(m, f, static_cast<int32_t>(si)); break;
            case FD::CPPTYPE_INT64: r->AddInt64(m, f, si); break;
            case FD::CPPTYPE_UINT32: r->AddUInt32(m, f, static_cast<uint32_t>(ui)); break;
            default: r->AddUInt64(m, f, ui); break;
          }
        }
      }
      if (!s.ok()) return s;
      ++index;
    }
    return Status::Ok();
  }
};

}  // namespace

Status DecodeJsonFast(std::string_view body, pb::Message* out) {
  if (!FastDecodable(out->GetDescriptor())) return DecodeJsonReference(body, out);
  // simdjson reads up to SIMDJSON_PADDING bytes past the end: copy into a
  // reused, padded per-thread buffer (a memcpy is ~10x faster than parsing).
  thread_local std::string buffer;
  buffer.reserve(body.size() + simdjson::SIMDJSON_PADDING);
  buffer.assign(body.data(), body.size());
  // The DOM parser dispatches at run time to the best kernel of this CPU
  // (haswell/icelake), unlike On Demand whose kernel is fixed by compile
  // flags; stage 2 converts every number while building the tape.
  thread_local dom::parser parser;
  Decoder decoder;
  dom::element root;
  Status s;
  auto e = parser.parse(buffer.data(), buffer.size(), false).get(root);
  if (e == simdjson::NUMBER_ERROR) {
    // Rare: parse a patched copy, so the number's field is named.
    thread_local std::string patched;
    if (PatchUnparsableNumbers(body, &patched)) {
      buffer.reserve(patched.size() + simdjson::SIMDJSON_PADDING);
      buffer.assign(patched);
      e = parser.parse(buffer.data(), buffer.size(), false).get(root);
    }
    if (patched.capacity() > (8u << 20)) std::string().swap(patched);
  }
  if (e) {
    s = decoder.Syntax(e);
  } else {
    s = decoder.Message(root, out, "", 0);
  }
  if (!s.ok()) out->Clear();
  // Large requests: do not keep huge buffers per worker thread.
  if (buffer.capacity() > (8u << 20)) {
    std::string().swap(buffer);
    parser = dom::parser();
  }
  return s;
}

}  // namespace balance::server
