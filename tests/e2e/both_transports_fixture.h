// Test fixture for calling one method over gRPC and REST JSON and checking
// that both transports give the same response.
#pragma once

#include <memory>
#include <string>

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include "server/transport/json_codec.h"
#include "tests/e2e/test_server.h"

namespace balance::e2e {

class BothTransportsTest : public ::testing::Test {
 protected:
  using Stub = balance::v1::BalanceService::Stub;

  void SetUp() override {
    server_ = std::make_unique<TestServer>(TestConfig(dir_.path()));
    stub_ = server_->Stub();
    rest_ = server_->Rest();
  }

  // Calls over gRPC and REST JSON, expects OK on both and equal responses
  // (metadata.cache aside), returns the gRPC one.
  template <class Req, class Resp>
  Resp Both(grpc::Status (Stub::*method)(grpc::ClientContext*, const Req&, Resp*),
            const std::string& route, const Req& request) {
    grpc::ClientContext ctx;
    Resp via_grpc;
    grpc::Status gs = (stub_.get()->*method)(&ctx, request, &via_grpc);
    EXPECT_TRUE(gs.ok()) << route << ": " << gs.error_message();
    auto res = rest_->Post(route, server::EncodeJson(request), "application/json");
    EXPECT_TRUE(res);
    Resp via_rest;
    if (res) {
      EXPECT_EQ(res->status, 200) << res->body.substr(0, 400);
      EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(res->body, &via_rest).ok());
    }
    Resp a = via_grpc, b = via_rest;
    a.mutable_metadata()->clear_cache();
    b.mutable_metadata()->clear_cache();
    // Bytes, not MessageDifferencer: identical down to the last bit (the
    // JSON encoder prints doubles with round-trip precision).
    EXPECT_EQ(a.SerializeAsString(), b.SerializeAsString()) << route;
    return via_grpc;
  }

  // Expects INVALID_ARGUMENT (HTTP 400) whose first violation is `field`,
  // on both transports.
  template <class Req, class Resp>
  void ExpectFieldError(grpc::Status (Stub::*method)(grpc::ClientContext*, const Req&, Resp*),
                        const std::string& route, const Req& request, const std::string& field) {
    SCOPED_TRACE(route + " " + field);
    grpc::ClientContext ctx;
    Resp out;
    const grpc::Status gs = (stub_.get()->*method)(&ctx, request, &out);
    EXPECT_EQ(gs.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << gs.error_message();
    const auto gv = GrpcFieldViolations(gs);
    ASSERT_FALSE(gv.empty()) << gs.error_message();
    EXPECT_EQ(gv[0].first, field) << gv[0].second;
    auto res = rest_->Post(route, server::EncodeJson(request), "application/json");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 400) << res->body.substr(0, 400);
    EXPECT_EQ(RestErrorStatus(res->body), "INVALID_ARGUMENT");
    const auto rv = RestFieldViolations(res->body);
    ASSERT_FALSE(rv.empty());
    EXPECT_EQ(rv[0].first, field);
  }

  TempDir dir_;
  std::unique_ptr<TestServer> server_;
  std::unique_ptr<Stub> stub_;
  std::unique_ptr<httplib::Client> rest_;
};

}  // namespace balance::e2e
