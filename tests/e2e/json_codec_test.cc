// The fast simdjson decoder must produce exactly the message protobuf's own
// JSON parser produces (the reference), and must fail where it fails; the
// fast encoder must write the same values protobuf's printer writes.
#include <cmath>
#include <limits>
#include <random>

#include <google/protobuf/any.pb.h>
#include <google/protobuf/descriptor.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"

#include "balance/v1/balance.pb.h"
#include "server/transport/json_codec.h"
#include "tests/e2e/test_server.h"

namespace balance::e2e {
namespace {

using server::DecodeJsonFast;
using server::DecodeJsonReference;

template <class M>
void ExpectSame(const std::string& json) {
  M fast, ref;
  const auto fs = DecodeJsonFast(json, &fast);
  const auto rs = DecodeJsonReference(json, &ref);
  ASSERT_TRUE(rs.ok()) << "reference rejected: " << rs.message() << "\n" << json.substr(0, 300);
  ASSERT_TRUE(fs.ok()) << "fast rejected: " << fs.message() << "\n" << json.substr(0, 300);
  // Byte equality (not MessageDifferencer, for which NaN != NaN).
  EXPECT_EQ(fast.SerializeAsString(), ref.SerializeAsString()) << json.substr(0, 300);
}

template <class M>
void ExpectBothReject(const std::string& json) {
  M fast, ref;
  EXPECT_FALSE(DecodeJsonReference(json, &ref).ok()) << "reference accepted: " << json;
  const auto fs = DecodeJsonFast(json, &fast);
  EXPECT_FALSE(fs.ok()) << "fast accepted: " << json;
  EXPECT_EQ(fs.code(), server::Code::kInvalidArgument);
  EXPECT_FALSE(fs.violations().empty());
}

TEST(JsonCodec, RoundTripsOfRealRequestsAreIdentical) {
  Eigen::MatrixXd A(3, 3);
  A << 0.9, 0.05, 0, -0.05, 0.8, 0.1, 0, 0, 0.7;
  balance::v1::IdentifySystemRequest r;
  *r.mutable_recording() = SimulateAr1(A, 4, 500, 21);
  r.mutable_recording()->add_channel_names("q1");
  r.mutable_recording()->add_channel_names("q2");
  r.mutable_recording()->add_channel_names("dq1");
  r.set_estimator(balance::v1::ESTIMATOR_OLS);
  r.set_jackknife(true);
  r.mutable_options()->set_bypass_cache(true);
  // Extremes of the double range and signed zero survive both decoders.
  r.mutable_recording()->mutable_trials(0)->set_data(0, 1.7976931348623157e308);
  r.mutable_recording()->mutable_trials(0)->set_data(1, 4.9406564584124654e-324);
  r.mutable_recording()->mutable_trials(0)->set_data(2, -0.0);
  ExpectSame<balance::v1::IdentifySystemRequest>(server::EncodeJson(r));
  // Original proto field names are accepted too.
  std::string proto_names;
  google::protobuf::util::JsonPrintOptions o;
  o.preserve_proto_field_names = true;
  ASSERT_TRUE(google::protobuf::util::MessageToJsonString(r, &proto_names, o).ok());
  ExpectSame<balance::v1::IdentifySystemRequest>(proto_names);

  balance::v1::SimulateTrialsRequest sim;
  sim.mutable_pendulum()->set_lqr_case(balance::v1::LQR_CASE_2);
  sim.set_seed(18446744073709551615ull);
  sim.set_trial_count(5);
  ExpectSame<balance::v1::SimulateTrialsRequest>(server::EncodeJson(sim));

  balance::v1::CohortRequest cohort;
  cohort.set_correlation_id("p-001 \"quoted\" \\ \u00e9");
  *cohort.mutable_identify_system() = r;
  ExpectSame<balance::v1::CohortRequest>(server::EncodeJson(cohort));
}

TEST(JsonCodec, HandWrittenVariantsAreIdentical) {
  using Req = balance::v1::IdentifySystemRequest;
  ExpectSame<Req>("{}");
  ExpectSame<Req>(" { \"maxLag\" : 3 , \"estimator\" : 2 } ");
  ExpectSame<Req>("{\"max_lag\":\"7\",\"estimator\":\"ESTIMATOR_CR\"}");
  ExpectSame<Req>("{\"maxLag\":5.0}");
  ExpectSame<Req>("{\"recording\":null,\"maxLag\":1}");
  ExpectSame<Req>("{\"recording\":{\"trials\":[{\"data\":[1,\"2.5\",\"NaN\",\"Infinity\",\"-Infinity\",-1e-300,3E2]}]}}");
  ExpectSame<Req>("{\"recording\":{\"channelNames\":[\"a\",\"\\u00e9\\n\"],\"trials\":[]}}");
  ExpectSame<Req>("{\"autoLag\":true,\"keepMean\":false}");
  ExpectSame<balance::v1::SimulateTrialsRequest>("{\"seed\":\"123\",\"scalar\":{\"a\":0.5}}");
  ExpectSame<balance::v1::SimulateTrialsRequest>("{\"seed\":42}");
}

TEST(JsonCodec, BothRejectTheSameBadBodies) {
  using Req = balance::v1::IdentifySystemRequest;
  ExpectBothReject<Req>("");
  ExpectBothReject<Req>("{");
  ExpectBothReject<Req>("[]");
  ExpectBothReject<Req>("3");
  ExpectBothReject<Req>("{\"maxLag\":1} trailing");
  ExpectBothReject<Req>("{\"recording\":{\"trials\":[{\"data\":[1,NaN]}]}}");
  ExpectBothReject<Req>("{\"recording\":{\"trials\":[{\"data\":[1,Infinity]}]}}");
  ExpectBothReject<Req>("{\"recording\":{\"trials\":[{\"data\":[1,\"abc\"]}]}}");
  ExpectBothReject<Req>("{\"recording\":{\"trials\":[{\"data\":[1,true]}]}}");
  ExpectBothReject<Req>("{\"recording\":{\"channelCount\":\"two\"}}");
  ExpectBothReject<Req>("{\"recording\":{\"channelCount\":-1}}");
  ExpectBothReject<Req>("{\"recording\":{\"channelCount\":1.5}}");
  ExpectBothReject<Req>("{\"recording\":{\"channelCount\":99999999999}}");
  ExpectBothReject<Req>("{\"maxLag\":true}");
  ExpectBothReject<Req>("{\"autoLag\":1}");
  ExpectBothReject<Req>("{\"unknownField\":1}");
  ExpectBothReject<Req>("{\"estimator\":\"ESTIMATOR_MAGIC\"}");
  ExpectBothReject<Req>("{\"recording\":[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]}");
  ExpectBothReject<balance::v1::SimulateTrialsRequest>(
      "{\"scalar\":{\"a\":0.5},\"pendulum\":{}}");  // two oneof members
  ExpectBothReject<balance::v1::SimulateTrialsRequest>("{\"seed\":-1}");
}

// protobuf 3.21's parser flattens nested arrays and takes a lone object for
// a repeated field; the proto3 JSON mapping allows neither, so the fast
// decoder rejects them (documented in docs/api.md).
TEST(JsonCodec, FastDecoderIsStricterThanTheReferenceOnNonCanonicalArrays) {
  using Req = balance::v1::IdentifySystemRequest;
  for (const std::string json : {"{\"recording\":{\"trials\":[{\"data\":[1,[2]]}]}}",
                                 "{\"recording\":{\"trials\":{\"data\":[1]}}}"}) {
    Req r;
    EXPECT_FALSE(DecodeJsonFast(json, &r).ok()) << json;
  }
}

TEST(JsonCodec, FastDecoderNamesTheFieldPath) {
  balance::v1::IdentifySystemRequest r;
  auto s = DecodeJsonFast("{\"recording\":{\"trials\":[{\"data\":[1]},{\"data\":[1,\"x\"]}]}}", &r);
  ASSERT_FALSE(s.ok());
  ASSERT_EQ(s.violations().size(), 1u);
  EXPECT_EQ(s.violations()[0].field, "recording.trials[1].data");
  s = DecodeJsonFast("{\"recording\":{\"channelCount\":\"two\"}}", &r);
  EXPECT_EQ(s.violations()[0].field, "recording.channel_count");
  s = DecodeJsonFast("{\"recording\":{\"bogus\":1}}", &r);
  EXPECT_EQ(s.violations()[0].field, "recording.bogus");
  s = DecodeJsonFast("{\"recording\":{", &r);
  EXPECT_EQ(s.violations()[0].field, "body");
  std::string deep = "{\"recording\":" + std::string(200000, '[');
  s = DecodeJsonFast(deep, &r);
  EXPECT_FALSE(s.ok());
}

// ---- Encoder: EncodeJsonFast against protobuf's MessageToJsonString ----

namespace pb = google::protobuf;

// Doubles every encoder must get right: NaN and the infinities (strings in
// proto3 JSON), signed zero, the smallest denormal and one in the middle of
// the denormal range, the extremes, integers beyond 2^53, decimal fractions
// without an exact binary form.
const double kEdgeDoubles[] = {
    std::numeric_limits<double>::quiet_NaN(),
    std::numeric_limits<double>::infinity(),
    -std::numeric_limits<double>::infinity(),
    -0.0, 0.0, 1e-320, 4.9406564584124654e-324, 2.2250738585072014e-308,
    1.7976931348623157e308, -1.7976931348623157e308, 123456789012345678.0,
    9007199254740993.0, 1e22, 1e21, 0.1, 1.0 / 3.0, -2.5e-7, 100.0};

const char* const kEdgeStrings[] = {
    "", "q1", "quote \" backslash \\ slash /", "tab\tnew\nline\rcr\b\f",
    "\x01\x1f\x7f control", "\u00e9\u00fc \u6f22\u5b57 \U0001F600 \u2028",
    "</script><!--", "end"};

class RandomFiller {
 public:
  explicit RandomFiller(std::uint64_t seed) : rng_(seed) {}

  void Fill(pb::Message* m, int depth) {
    const pb::Descriptor* d = m->GetDescriptor();
    if (d->full_name() == "google.protobuf.Any") {
      google::rpc::BadRequest bad;
      auto* v = bad.add_field_violations();
      v->set_field(Pick(kEdgeStrings));
      v->set_description(Pick(kEdgeStrings));
      static_cast<pb::Any*>(m)->PackFrom(bad);
      return;
    }
    const pb::Reflection* r = m->GetReflection();
    for (int i = 0; i < d->oneof_decl_count(); ++i) {
      const pb::OneofDescriptor* o = d->oneof_decl(i);
      if (o->is_synthetic()) continue;
      const int choice = Uniform(0, o->field_count());  // == count: none set
      if (choice < o->field_count()) Set(m, r, o->field(choice), depth);
    }
    for (int i = 0; i < d->field_count(); ++i) {
      const pb::FieldDescriptor* f = d->field(i);
      if (f->real_containing_oneof() != nullptr) continue;
      if (Uniform(0, 4) == 0) continue;  // leave some fields at default
      Set(m, r, f, depth);
    }
  }

 private:
  using FD = pb::FieldDescriptor;

  int Uniform(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  template <typename T, std::size_t N>
  T Pick(const T (&values)[N]) { return values[Uniform(0, N - 1)]; }

  double Double() {
    if (Uniform(0, 2) == 0) return Pick(kEdgeDoubles);
    std::normal_distribution<double> normal(0.0, 1.0);
    return std::ldexp(normal(rng_), Uniform(-60, 60));
  }
  std::int64_t Int64() {
    const std::int64_t edge[] = {0, 1, -1, std::numeric_limits<std::int64_t>::min(),
                                 std::numeric_limits<std::int64_t>::max()};
    return Uniform(0, 1) ? Pick(edge) : static_cast<std::int64_t>(rng_());
  }
  std::uint64_t UInt64() {
    const std::uint64_t edge[] = {0, 1, std::numeric_limits<std::uint64_t>::max(),
                                  1ull << 53, (1ull << 53) + 1};
    return Uniform(0, 1) ? Pick(edge) : rng_();
  }
  int EnumValue(const FD* f) {
    const pb::EnumDescriptor* e = f->enum_type();
    if (Uniform(0, 9) == 0) return 1000 + Uniform(0, 9);  // open enum: unknown number
    return e->value(Uniform(0, e->value_count() - 1))->number();
  }

  void Set(pb::Message* m, const pb::Reflection* r, const FD* f, int depth) {
    if (f->is_repeated()) {
      int n = Uniform(0, f->cpp_type() == FD::CPPTYPE_DOUBLE ? 40 : 3);
      if (f->cpp_type() == FD::CPPTYPE_MESSAGE && depth >= 3) n = 0;
      for (int i = 0; i < n; ++i) Add(m, r, f, depth);
      return;
    }
    switch (f->cpp_type()) {
      case FD::CPPTYPE_DOUBLE: r->SetDouble(m, f, Double()); break;
      case FD::CPPTYPE_FLOAT: r->SetFloat(m, f, static_cast<float>(Double())); break;
      case FD::CPPTYPE_INT32: r->SetInt32(m, f, static_cast<std::int32_t>(Int64())); break;
      case FD::CPPTYPE_UINT32: r->SetUInt32(m, f, static_cast<std::uint32_t>(UInt64())); break;
      case FD::CPPTYPE_INT64: r->SetInt64(m, f, Int64()); break;
      case FD::CPPTYPE_UINT64: r->SetUInt64(m, f, UInt64()); break;
      case FD::CPPTYPE_BOOL: r->SetBool(m, f, Uniform(0, 1) == 1); break;
      case FD::CPPTYPE_ENUM: r->SetEnumValue(m, f, EnumValue(f)); break;
      case FD::CPPTYPE_STRING: r->SetString(m, f, Pick(kEdgeStrings)); break;
      case FD::CPPTYPE_MESSAGE:
        // Empty nested messages are kept at the depth limit ("{}").
        if (depth < 3) Fill(r->MutableMessage(m, f), depth + 1); else r->MutableMessage(m, f);
        break;
    }
  }

  void Add(pb::Message* m, const pb::Reflection* r, const FD* f, int depth) {
    switch (f->cpp_type()) {
      case FD::CPPTYPE_DOUBLE: r->AddDouble(m, f, Double()); break;
      case FD::CPPTYPE_FLOAT: r->AddFloat(m, f, static_cast<float>(Double())); break;
      case FD::CPPTYPE_INT32: r->AddInt32(m, f, static_cast<std::int32_t>(Int64())); break;
      case FD::CPPTYPE_UINT32: r->AddUInt32(m, f, static_cast<std::uint32_t>(UInt64())); break;
      case FD::CPPTYPE_INT64: r->AddInt64(m, f, Int64()); break;
      case FD::CPPTYPE_UINT64: r->AddUInt64(m, f, UInt64()); break;
      case FD::CPPTYPE_BOOL: r->AddBool(m, f, Uniform(0, 1) == 1); break;
      case FD::CPPTYPE_ENUM: r->AddEnumValue(m, f, EnumValue(f)); break;
      case FD::CPPTYPE_STRING: r->AddString(m, f, Pick(kEdgeStrings)); break;
      case FD::CPPTYPE_MESSAGE: Fill(r->AddMessage(m, f), depth + 1); break;
    }
  }

  std::mt19937_64 rng_;
};

// Same JSON values: objects with the same keys, arrays of the same length,
// strings byte-equal, numbers equal as doubles, exactly (both encoders print
// a double as text that parses back to it: protobuf with %.17g when %.15g
// does not round-trip, the fast one the shortest such text).
void ExpectSameJson(const nlohmann::json& fast, const nlohmann::json& ref,
                    const std::string& path) {
  if (fast.is_number() && ref.is_number()) {
    EXPECT_EQ(fast.get<double>(), ref.get<double>()) << path;
    if (fast.is_number_integer() && ref.is_number_integer()) {
      EXPECT_EQ(fast.dump(), ref.dump()) << path;  // int32/uint32: exact digits
    }
    return;
  }
  ASSERT_EQ(fast.type_name(), std::string(ref.type_name())) << path;
  if (fast.is_object()) {
    for (const auto& [key, value] : ref.items()) {
      ASSERT_TRUE(fast.contains(key)) << path << "." << key << " missing";
    }
    for (const auto& [key, value] : fast.items()) {
      ASSERT_TRUE(ref.contains(key)) << path << "." << key << " extra";
      ExpectSameJson(value, ref.at(key), path + "." + key);
    }
  } else if (fast.is_array()) {
    ASSERT_EQ(fast.size(), ref.size()) << path;
    for (std::size_t i = 0; i < fast.size(); ++i) {
      ExpectSameJson(fast[i], ref[i], path + "[" + std::to_string(i) + "]");
    }
  } else {
    EXPECT_EQ(fast, ref) << path;
  }
}

void ExpectEncodersAgree(const pb::Message& m) {
  const std::string fast = server::EncodeJsonFast(m);
  const std::string ref = server::EncodeJsonReference(m);
  ASSERT_FALSE(ref.empty()) << m.GetDescriptor()->full_name();
  const auto fast_json = nlohmann::json::parse(fast, nullptr, false);
  ASSERT_FALSE(fast_json.is_discarded()) << "invalid JSON: " << fast.substr(0, 400);
  ExpectSameJson(fast_json, nlohmann::json::parse(ref), m.GetDescriptor()->full_name());
  if (::testing::Test::HasFailure()) {
    ADD_FAILURE() << "fast: " << fast.substr(0, 600) << "\nref:  " << ref.substr(0, 600);
  }
}

// Every message type reachable from the service's methods: each response
// (and request) with everything nested in it, google.rpc.Status included.
std::vector<const pb::Descriptor*> ServiceMessageTypes() {
  const pb::FileDescriptor* file = balance::v1::Capabilities::descriptor()->file();
  std::vector<const pb::Descriptor*> types;
  for (int s = 0; s < file->service_count(); ++s) {
    for (int i = 0; i < file->service(s)->method_count(); ++i) {
      types.push_back(file->service(s)->method(i)->output_type());
      types.push_back(file->service(s)->method(i)->input_type());
    }
  }
  types.push_back(google::rpc::Status::descriptor());
  return types;
}

TEST(JsonEncode, AgreesWithProtobufOnRandomMessagesOfEveryServiceType) {
  const auto types = ServiceMessageTypes();
  ASSERT_GE(types.size(), 10u);
  pb::MessageFactory* factory = pb::MessageFactory::generated_factory();
  int checked = 0;
  for (const pb::Descriptor* d : types) {
    for (int seed = 0; seed < 40; ++seed) {
      std::unique_ptr<pb::Message> m(factory->GetPrototype(d)->New());
      RandomFiller(1000 * seed + checked).Fill(m.get(), 0);
      ExpectEncodersAgree(*m);
      if (HasFailure()) return;
      ++checked;
    }
  }
}

TEST(JsonEncode, EdgeValuesOfEveryKind) {
  balance::v1::SimulateTrialsResponse sim;
  auto* trial = sim.mutable_recording()->add_trials();
  for (double d : kEdgeDoubles) trial->add_data(d);
  sim.mutable_recording()->add_trials();  // empty repeated field inside
  for (const char* s : kEdgeStrings) sim.mutable_recording()->add_channel_names(s);
  sim.mutable_true_closed_loop();  // present but empty nested message
  ExpectEncodersAgree(sim);
  const std::string text = server::EncodeJsonFast(sim);
  EXPECT_NE(text.find("\"NaN\",\"Infinity\",\"-Infinity\",-0,0,1e-320,5e-324"),
            std::string::npos) << text.substr(0, 300);

  balance::v1::SimulateTrialsRequest request;
  request.set_seed(std::numeric_limits<std::uint64_t>::max());  // as a string
  request.mutable_pendulum()->set_lqr_case(balance::v1::LQR_CASE_2);  // oneof
  ExpectEncodersAgree(request);
  EXPECT_NE(server::EncodeJsonFast(request).find("\"18446744073709551615\""),
            std::string::npos);

  // google.rpc.Status with Any details inside a oneof: the Any goes through
  // protobuf's printer (its "@type" form) and is spliced in.
  balance::v1::CohortResult cohort;
  auto* error = cohort.mutable_error();
  error->set_code(3);
  error->set_message("bad \"request\" \u00e9");
  google::rpc::BadRequest bad;
  bad.add_field_violations()->set_field("recording.trials[2].data");
  error->add_details()->PackFrom(bad);
  ExpectEncodersAgree(cohort);
  EXPECT_NE(server::EncodeJsonFast(cohort).find("\"@type\""), std::string::npos);

  ExpectEncodersAgree(balance::v1::SimulateTrialsResponse());  // {}
  EXPECT_EQ(server::EncodeJsonFast(balance::v1::SimulateTrialsResponse()), "{}");
}

TEST(JsonEncode, LargeResponseRoundTripsThroughTheFastDecoder) {
  // Shortest round-trip text: decoding gives back the identical doubles.
  balance::v1::SimulateTrialsResponse sim;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 0.01);
  for (int i = 0; i < 5; ++i) {
    auto* data = sim.mutable_recording()->add_trials()->mutable_data();
    for (int t = 0; t < 4 * 9000; ++t) data->Add(normal(rng));
  }
  sim.mutable_recording()->set_channel_count(4);
  balance::v1::SimulateTrialsResponse back;
  ASSERT_TRUE(DecodeJsonFast(server::EncodeJson(sim), &back).ok());
  EXPECT_EQ(back.SerializeAsString(), sim.SerializeAsString());
  ExpectEncodersAgree(sim);
}

// Every magnitude a double takes, written by the encoder and read back by
// the fast decoder: powers of two from 2^-1074 to 2^1023, 1e300, the
// largest finite double and the neighbours of 1e±308.
TEST(JsonEncode, DoublesOfEveryMagnitudeRoundTripThroughTheFastDecoder) {
  balance::v1::FitDelayedPdRequest request;
  auto* tilt = request.add_trials()->mutable_tilt_rad();
  for (int e = -1074; e <= 1023; ++e) tilt->Add(std::ldexp(1.0, e));
  for (double x = 1e-3; x < 1e300; x *= 2) tilt->Add(x);
  for (double x : {1e300, -1e300, std::numeric_limits<double>::max(), 1e308, 1e-308,
                   std::nextafter(1e308, 0.0), 2.2250738585072014e-308}) {
    tilt->Add(x);
  }
  balance::v1::FitDelayedPdRequest back;
  const auto s = DecodeJsonFast(server::EncodeJson(request), &back);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(back.trials(0).tilt_rad_size(), tilt->size());
  for (int i = 0; i < tilt->size(); ++i) {
    ASSERT_EQ(back.trials(0).tilt_rad(i), tilt->Get(i)) << "element " << i;
  }
}

// Valid JSON numbers simdjson refuses for a whole body: integers beyond 64
// bits are read as doubles for a double field (as protobuf's parser reads
// them), and 1e999 is refused by its field's path, never as "body".
TEST(JsonCodec, IntegersBeyond64BitsAndNumbersBeyondADouble) {
  const std::string wide =
      R"({"recording":{"channelCount":1,"trials":[{"data":[18446744073709551616,-9223372036854775809,1e-400,"x"]}]}})";
  balance::v1::IdentifySystemRequest fast, reference;
  // A string in a string-free array: both refuse the body, at the same field.
  EXPECT_FALSE(DecodeJsonFast(wide, &fast).ok());
  const std::string numbers =
      R"({"recording":{"channelCount":1,"trials":[{"data":[18446744073709551616,-9223372036854775809,1e-400]}]}})";
  const auto decoded = DecodeJsonFast(numbers, &fast);
  ASSERT_TRUE(decoded.ok()) << decoded.message();
  ASSERT_TRUE(DecodeJsonReference(numbers, &reference).ok());
  EXPECT_EQ(fast.SerializeAsString(), reference.SerializeAsString());
  ASSERT_EQ(fast.recording().trials(0).data_size(), 3);
  EXPECT_EQ(fast.recording().trials(0).data(0), 0x1p64);
  EXPECT_EQ(fast.recording().trials(0).data(1), -0x1p63);
  EXPECT_EQ(fast.recording().trials(0).data(2), 0.0);

  const auto beyond = DecodeJsonFast(R"({"recording":{"samplePeriodS":-1e999}})", &fast);
  ASSERT_FALSE(beyond.ok());
  ASSERT_EQ(beyond.violations().size(), 1u);
  EXPECT_EQ(beyond.violations()[0].field, "recording.sample_period_s");
  // The patch is only for numbers: the same text inside a string is a string.
  balance::v1::IdentifySystemRequest named;
  ASSERT_TRUE(DecodeJsonFast(R"({"recording":{"channelNames":["1e999"]}})", &named).ok());
  EXPECT_EQ(named.recording().channel_names(0), "1e999");
  // A string field given such a number is refused by name too.
  const auto as_string = DecodeJsonFast(R"({"recording":{"channelNames":[1e999]}})", &named);
  ASSERT_FALSE(as_string.ok());
  EXPECT_EQ(as_string.violations()[0].field, "recording.channel_names");
}

// One field twice, by either name: refused by the fast decoder (found by
// json_decode_fuzz: protobuf keeps the first value when the second is
// null, the fast decoder took the last).
TEST(JsonCodec, AFieldGivenTwiceIsRefusedByName) {
  balance::v1::LookupResultRequest r;
  for (const char* body : {R"({"cacheKey":"a","cache_key":null})", R"({"cacheKey":"a","cacheKey":"b"})"}) {
    const auto s = DecodeJsonFast(body, &r);
    ASSERT_FALSE(s.ok()) << body;
    ASSERT_EQ(s.violations().size(), 1u);
    EXPECT_EQ(s.violations()[0].field, "cache_key");
    EXPECT_NE(s.violations()[0].description.find("more than once"), std::string::npos);
  }
  balance::v1::IdentifySystemRequest nested;
  const auto s = DecodeJsonFast(R"({"recording":{"channelCount":1,"channel_count":2}})", &nested);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.violations()[0].field, "recording.channel_count");
}

}  // namespace
}  // namespace balance::e2e
