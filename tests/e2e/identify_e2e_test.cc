// IdentifySystem end to end: the same request over gRPC, REST JSON and REST
// protobuf gives identical results; cache miss then hit, independent of the
// encoding and field order, surviving a restart.
#include <cmath>
#include <complex>

#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include "core/common/eigen_decompositions.h"
#include "server/transport/json_codec.h"
#include "tests/e2e/test_server.h"

namespace balance::e2e {
namespace {

using balance::v1::IdentifySystemRequest;
using balance::v1::IdentifySystemResponse;
using google::protobuf::util::MessageDifferencer;

// The known closed-loop matrix the data are simulated from (stable,
// eigenvalues 0.9 +- 0.1i), two channels.
Eigen::MatrixXd TrueA() {
  Eigen::MatrixXd A(2, 2);
  A << 0.9, 0.1, -0.1, 0.9;
  return A;
}

IdentifySystemRequest MakeRequest(uint32_t seed = 7) {
  IdentifySystemRequest r;
  *r.mutable_recording() = SimulateAr1(TrueA(), 5, 4000, seed);
  r.set_estimator(balance::v1::ESTIMATOR_CR);
  r.set_max_lag(10);
  return r;
}

// Compares everything but metadata.cache (which differs by design).
bool SameResult(IdentifySystemResponse a, IdentifySystemResponse b) {
  a.mutable_metadata()->clear_cache();
  b.mutable_metadata()->clear_cache();
  return MessageDifferencer::Equals(a, b);
}

IdentifySystemResponse PostJson(httplib::Client& c, const std::string& body,
                                std::string* x_cache) {
  auto res = c.Post("/v1:identifySystem", body, "application/json");
  EXPECT_TRUE(res);
  if (!res) return {};
  EXPECT_EQ(res->status, 200) << res->body;
  if (x_cache) *x_cache = res->get_header_value("X-Cache");
  IdentifySystemResponse out;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(res->body, &out).ok());
  return out;
}

TEST(IdentifyE2e, SameAnswerOverGrpcRestJsonAndRestProtobuf) {
  TempDir dir;
  TestServer server(TestConfig(dir.path()));
  IdentifySystemRequest request = MakeRequest();
  request.mutable_options()->set_bypass_cache(true);  // compute every time

  auto stub = server.Stub();
  grpc::ClientContext ctx;
  IdentifySystemResponse via_grpc;
  grpc::Status gs = stub->IdentifySystem(&ctx, request, &via_grpc);
  ASSERT_TRUE(gs.ok()) << gs.error_message();
  EXPECT_EQ(via_grpc.metadata().cache(), balance::v1::CACHE_STATUS_BYPASS);

  auto rest = server.Rest();
  const IdentifySystemResponse via_json =
      PostJson(*rest, server::EncodeJson(request), nullptr);

  httplib::Headers accept{{"Accept", "application/x-protobuf"}};
  auto res = rest->Post("/v1:identifySystem", accept, request.SerializeAsString(),
                        "application/x-protobuf");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/x-protobuf");
  IdentifySystemResponse via_proto;
  ASSERT_TRUE(via_proto.ParseFromString(res->body));

  EXPECT_TRUE(SameResult(via_grpc, via_json));
  EXPECT_TRUE(SameResult(via_grpc, via_proto));

  // The estimate itself: CR(10) on 5 x 4000 samples of a known A. The
  // per-entry sampling SD of a lag-regression estimate is ~1/sqrt(N n_T)
  // ~ 0.007 here; 0.05 is > 5 SD, so this cannot fail by chance but does
  // fail if the transport scrambles channels or the row-major layout.
  ASSERT_EQ(via_grpc.closed_loop().rows(), 2u);
  ASSERT_EQ(via_grpc.closed_loop().cols(), 2u);
  const Eigen::MatrixXd A = TrueA();
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      EXPECT_NEAR(via_grpc.closed_loop().data(i * 2 + j), A(i, j), 0.05);
    }
  }
  EXPECT_EQ(via_grpc.diagnostics().lag_used(), 10u);
  EXPECT_NEAR(via_grpc.diagnostics().spectral_radius(), std::abs(std::complex<double>(0.9, 0.1)), 0.05);
  EXPECT_EQ(via_grpc.diagnostics().eigenvalues_size(), 2);
  EXPECT_FALSE(via_grpc.metadata().algorithm_version().empty());
}

TEST(IdentifyE2e, CacheMissThenHitAcrossEncodingsFieldOrderAndRestart) {
  TempDir dir;
  const IdentifySystemRequest request = MakeRequest(11);
  IdentifySystemResponse first;
  {
    TestServer server(TestConfig(dir.path()));
    auto rest = server.Rest();
    std::string x_cache;
    first = PostJson(*rest, server::EncodeJson(request), &x_cache);
    EXPECT_EQ(x_cache, "MISS");
    EXPECT_EQ(first.metadata().cache(), balance::v1::CACHE_STATUS_MISS);

    // Same request, binary over gRPC: a hit (key is encoding-independent).
    auto stub = server.Stub();
    grpc::ClientContext ctx;
    IdentifySystemResponse again;
    ASSERT_TRUE(stub->IdentifySystem(&ctx, request, &again).ok());
    EXPECT_EQ(again.metadata().cache(), balance::v1::CACHE_STATUS_HIT);
    EXPECT_TRUE(SameResult(first, again));
    auto it = ctx.GetServerInitialMetadata().find("x-cache");
    ASSERT_NE(it, ctx.GetServerInitialMetadata().end());
    EXPECT_EQ(std::string(it->second.data(), it->second.size()), "HIT");

    // Same request with the JSON members in another order and with the
    // defaults spelled out (estimator, identity H): still a hit.
    IdentifySystemRequest spelled = request;
    spelled.set_estimator(balance::v1::ESTIMATOR_CR);
    auto* h = spelled.mutable_measurement_matrix();
    h->set_rows(2);
    h->set_cols(2);
    for (double v : {1.0, 0.0, 0.0, 1.0}) h->add_data(v);
    std::string body = server::EncodeJson(spelled);
    // Move "recording" to the end of the object.
    const std::string rec_key = "\"recording\":";
    const size_t start = body.find(rec_key);
    ASSERT_NE(start, std::string::npos);
    int depth = 0;
    size_t end = start + rec_key.size();
    for (; end < body.size(); ++end) {
      if (body[end] == '{') ++depth;
      if (body[end] == '}' && --depth == 0) { ++end; break; }
    }
    std::string rec = body.substr(start, end - start);
    body.erase(start, end - start + (body[end] == ',' ? 1 : 0));
    body.insert(body.size() - 1, (body.size() > 2 ? "," : "") + rec);
    PostJson(*rest, body, &x_cache);
    EXPECT_EQ(x_cache, "HIT") << body.substr(0, 200);

    // A different request is a miss.
    IdentifySystemRequest other = request;
    other.set_max_lag(5);
    PostJson(*rest, server::EncodeJson(other), &x_cache);
    EXPECT_EQ(x_cache, "MISS");
  }
  // A new server process on the same file serves the stored result.
  TestServer restarted(TestConfig(dir.path()));
  auto rest = restarted.Rest();
  std::string x_cache;
  const IdentifySystemResponse after = PostJson(*rest, server::EncodeJson(request), &x_cache);
  EXPECT_EQ(x_cache, "HIT");
  EXPECT_TRUE(SameResult(first, after));
}

TEST(IdentifyE2e, NoCacheFlagServesUncached) {
  TempDir dir;
  auto config = TestConfig(dir.path());
  config.no_cache = true;
  TestServer server(config);
  auto rest = server.Rest();
  std::string x_cache;
  PostJson(*rest, server::EncodeJson(MakeRequest()), &x_cache);
  EXPECT_EQ(x_cache, "UNAVAILABLE");
  PostJson(*rest, server::EncodeJson(MakeRequest()), &x_cache);
  EXPECT_EQ(x_cache, "UNAVAILABLE");
}

// App. 5 over the API: Poincare-section states of 12 "cycles" recordings
// from a known return map A_p (multiplier 0.6 +- 0.3i, modulus 0.6708).
// The reported multiplier is the largest-modulus eigenvalue of the returned
// CR(m) map (second computation, 1e-12) and lies within 4 jackknife SEs of
// the truth (a ~1e-4 false-alarm rate for a normal estimate).
TEST(IdentifyE2e, FloquetMultiplierOfPoincareSections) {
  TempDir dir;
  TestServer server(TestConfig(dir.path()));
  Eigen::MatrixXd Ap(2, 2);
  Ap << 0.6, 0.3, -0.3, 0.6;
  IdentifySystemRequest r;
  *r.mutable_recording() = SimulateAr1(Ap, 12, 300, 41);
  r.set_poincare_sections(true);
  r.set_jackknife(true);
  auto stub = server.Stub();
  grpc::ClientContext ctx;
  IdentifySystemResponse out;
  ASSERT_TRUE(stub->IdentifySystem(&ctx, r, &out).ok());
  ASSERT_TRUE(out.has_floquet());
  const auto& f = out.floquet();
  Eigen::MatrixXd A(2, 2);
  for (int i = 0; i < 4; ++i) A(i / 2, i % 2) = out.closed_loop().data(i);
  const double largest = A.eigenvalues().cwiseAbs().maxCoeff();
  EXPECT_NEAR(f.modulus(), largest, 1e-12);
  EXPECT_NEAR(std::hypot(f.multiplier().real(), f.multiplier().imag()), f.modulus(), 1e-12);
  ASSERT_TRUE(std::isfinite(f.modulus_standard_error()));
  EXPECT_GT(f.modulus_standard_error(), 0.0);
  EXPECT_NEAR(f.modulus(), std::hypot(0.6, 0.3), 4 * f.modulus_standard_error());
  EXPECT_TRUE(f.orbitally_stable());

  // Over REST the same bytes; with OLS the flag is refused by name.
  auto rest = server.Rest();
  IdentifySystemRequest again = r;
  std::string x_cache;
  const IdentifySystemResponse via_rest = PostJson(*rest, server::EncodeJson(again), &x_cache);
  EXPECT_TRUE(SameResult(via_rest, out));
  r.set_estimator(balance::v1::ESTIMATOR_OLS);
  auto res = rest->Post("/v1:identifySystem", server::EncodeJson(r), "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  const auto violations = RestFieldViolations(res->body);
  ASSERT_FALSE(violations.empty());
  EXPECT_EQ(violations[0].first, "poincare_sections");
}

// -0.0 samples: binary keeps the sign, JSON "-0" reads as 0. Both must be
// the same request: the JSON call after the gRPC one is a cache hit with the
// same key and bytes (found when FitDelayedPd's AP trials, theta = -1 * 0,
// computed twice).
TEST(IdentifyE2e, NegativeZeroSamplesAreOneRequestOverBothTransports) {
  TempDir dir;
  TestServer server(TestConfig(dir.path()));
  IdentifySystemRequest request = MakeRequest(31);
  auto* data = request.mutable_recording()->mutable_trials(0)->mutable_data();
  for (int i = 0; i < 40; ++i) data->Set(i, -0.0);
  request.set_max_lag(3);
  ASSERT_NE(server::EncodeJson(request).find("-0"), std::string::npos);
  auto stub = server.Stub();
  grpc::ClientContext ctx;
  IdentifySystemResponse via_grpc;
  ASSERT_TRUE(stub->IdentifySystem(&ctx, request, &via_grpc).ok());
  EXPECT_EQ(via_grpc.metadata().cache(), balance::v1::CACHE_STATUS_MISS);
  auto rest = server.Rest();
  std::string x_cache;
  const IdentifySystemResponse via_rest = PostJson(*rest, server::EncodeJson(request), &x_cache);
  EXPECT_EQ(x_cache, "HIT");
  EXPECT_EQ(via_rest.metadata().cache_key(), via_grpc.metadata().cache_key());
  EXPECT_TRUE(SameResult(via_rest, via_grpc));
}

// A miss returns its cache key; LookupResult with that key gives the same
// result over gRPC and REST without the samples; a bypass has no key; a
// wrong, malformed or foreign key is refused with the field named.
TEST(IdentifyE2e, LookupResultByCacheKeyOverBothTransports) {
  TempDir dir;
  TestServer server(TestConfig(dir.path()));
  auto stub = server.Stub();
  auto rest = server.Rest();
  const IdentifySystemRequest request = MakeRequest(21);
  grpc::ClientContext ctx;
  IdentifySystemResponse first;
  ASSERT_TRUE(stub->IdentifySystem(&ctx, request, &first).ok());
  ASSERT_EQ(first.metadata().cache(), balance::v1::CACHE_STATUS_MISS);
  const std::string key = first.metadata().cache_key();
  // The key is the service's XXH3-128 of the normalized request.
  IdentifySystemRequest normalized = request;
  const auto* method = server.app().service().FindMethod("IdentifySystem");
  ASSERT_TRUE(method->normalize(&normalized, server.app().service().limits()).ok());
  EXPECT_EQ(key, server.app().service().CacheKey(*method, normalized));

  balance::v1::LookupResultRequest lookup;
  lookup.set_method("IdentifySystem");
  lookup.set_cache_key(key);
  grpc::ClientContext lctx;
  balance::v1::CohortResult found;
  ASSERT_TRUE(stub->LookupResult(&lctx, lookup, &found).ok());
  ASSERT_TRUE(found.has_identify_system());
  EXPECT_EQ(found.identify_system().metadata().cache(), balance::v1::CACHE_STATUS_HIT);
  EXPECT_EQ(found.identify_system().metadata().cache_key(), key);
  EXPECT_TRUE(SameResult(found.identify_system(), first));

  auto res = rest->Post("/v1:lookupResult", server::EncodeJson(lookup), "application/json");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  balance::v1::CohortResult via_rest;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(res->body, &via_rest).ok());
  EXPECT_EQ(via_rest.SerializeAsString(), found.SerializeAsString());

  IdentifySystemRequest bypass = request;
  bypass.mutable_options()->set_bypass_cache(true);
  grpc::ClientContext bctx;
  IdentifySystemResponse computed;
  ASSERT_TRUE(stub->IdentifySystem(&bctx, bypass, &computed).ok());
  EXPECT_TRUE(computed.metadata().cache_key().empty());

  // A key that was never stored: NOT_FOUND / 404 naming cache_key.
  balance::v1::LookupResultRequest missing = lookup;
  missing.set_cache_key(std::string(32, '0'));
  grpc::ClientContext mctx;
  balance::v1::CohortResult none;
  EXPECT_EQ(stub->LookupResult(&mctx, missing, &none).error_code(), grpc::StatusCode::NOT_FOUND);
  res = rest->Post("/v1:lookupResult", server::EncodeJson(missing), "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 404);
  EXPECT_NE(res->body.find("cache_key"), std::string::npos);
  // The right key under another method's name is not that method's result.
  balance::v1::LookupResultRequest other = lookup;
  other.set_method("DesignLqr");
  grpc::ClientContext octx;
  EXPECT_EQ(stub->LookupResult(&octx, other, &none).error_code(), grpc::StatusCode::NOT_FOUND);
  // Malformed key and unknown method: 400 with both fields named.
  balance::v1::LookupResultRequest bad;
  bad.set_method("NoSuchMethod");
  bad.set_cache_key("ABC");
  res = rest->Post("/v1:lookupResult", server::EncodeJson(bad), "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  EXPECT_NE(res->body.find("\"method\""), std::string::npos) << res->body;
  EXPECT_NE(res->body.find("\"cache_key\""), std::string::npos) << res->body;
}

TEST(IdentifyE2e, CohortStreamMatchesUnaryCalls) {
  TempDir dir;
  TestServer server(TestConfig(dir.path()));
  auto stub = server.Stub();
  grpc::ClientContext ctx;
  auto stream = stub->ScoreCohort(&ctx);
  for (uint32_t s = 0; s < 3; ++s) {
    balance::v1::CohortRequest item;
    item.set_correlation_id("subject-" + std::to_string(s));
    *item.mutable_identify_system() = MakeRequest(100 + s);
    ASSERT_TRUE(stream->Write(item));
  }
  balance::v1::CohortRequest bad;
  bad.set_correlation_id("bad");
  bad.mutable_identify_system()->mutable_recording()->set_channel_count(2);
  ASSERT_TRUE(stream->Write(bad));
  std::vector<balance::v1::CohortResult> results;
  ASSERT_TRUE(FinishCohort(stream.get(), &results).ok());
  ASSERT_EQ(results.size(), 4u);
  for (uint32_t s = 0; s < 3; ++s) {
    EXPECT_EQ(results[s].correlation_id(), "subject-" + std::to_string(s));
    ASSERT_TRUE(results[s].has_identify_system());
    grpc::ClientContext uctx;
    IdentifySystemResponse unary;
    ASSERT_TRUE(stub->IdentifySystem(&uctx, MakeRequest(100 + s), &unary).ok());
    EXPECT_TRUE(SameResult(results[s].identify_system(), unary));
  }
  ASSERT_TRUE(results[3].has_error());
  EXPECT_EQ(results[3].error().code(), static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));

  // The same cohort over REST NDJSON.
  std::string ndjson;
  for (uint32_t s = 0; s < 2; ++s) {
    balance::v1::CohortRequest item;
    item.set_correlation_id("s" + std::to_string(s));
    *item.mutable_identify_system() = MakeRequest(100 + s);
    ndjson += server::EncodeJson(item) + "\n";
  }
  ndjson += "{not json}\n";
  auto rest = server.Rest();
  auto res = rest->Post("/v1:scoreCohort", ndjson, "application/x-ndjson");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  std::vector<std::string> lines;
  size_t b = 0;
  while (b < res->body.size()) {
    size_t e = res->body.find('\n', b);
    lines.push_back(res->body.substr(b, e - b));
    b = e + 1;
  }
  ASSERT_EQ(lines.size(), 3u);
  balance::v1::CohortResult first;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(lines[0], &first).ok());
  EXPECT_TRUE(SameResult(first.identify_system(), results[0].identify_system()));
  balance::v1::CohortResult third;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(lines[2], &third).ok());
  EXPECT_TRUE(third.has_error());
}

}  // namespace
}  // namespace balance::e2e
