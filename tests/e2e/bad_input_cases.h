// The bad-input corpus as data: each case is a name, what is sent and the
// answer it must get (code, the field the first violation names and a
// piece of its rule). bad_input_corpus_test.cc runs them on a live server.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <google/protobuf/message.h>

#include "balance/v1/identification.pb.h"
#include "server/service/status.h"

namespace balance::e2e {

/// A request message sent over gRPC, REST JSON and REST binary protobuf.
struct MessageCase {
  std::string name;
  std::string method;  ///< rpc name, e.g. "IdentifySystem"
  std::function<std::unique_ptr<google::protobuf::Message>()> build;
  server::Code code;
  std::string field;  ///< first field violation
  std::string rule;   ///< a piece of its description
};

/// A REST body as sent (only REST can carry it: not JSON, wrong type...).
struct RestCase {
  std::string name;
  std::string route;
  std::string content_type;  ///< empty = no Content-Type header
  std::string body;
  int http;
  std::string status;  ///< error.status
  std::string field;   ///< empty = no field violation required
  std::string rule;
};

/// Raw message bytes over gRPC.
struct GrpcBytesCase {
  std::string name;
  std::string method;
  std::string bytes;
  server::Code code;
  std::string field;
  std::string rule;
};

/// An NDJSON ScoreCohort body: HTTP 200, and item `error_item` of the
/// answer is an error naming `field`.
struct NdjsonCase {
  std::string name;
  std::string body;
  size_t error_item;
  server::Code code;
  std::string field;
  std::string rule;
};

/// Bytes written to a raw TCP connection to the REST port.
struct RawHttpCase {
  std::string name;
  std::string bytes;
  bool hang_up;        ///< close right after sending, read nothing
  int http;            ///< expected status when not hanging up
  std::string status;  ///< error.status for http >= 400
};

std::vector<MessageCase> MessageCases();
std::vector<RestCase> RestCases();
std::vector<GrpcBytesCase> GrpcBytesCases();
std::vector<NdjsonCase> NdjsonCases();
std::vector<RawHttpCase> RawHttpCases();

/// A small valid identification, uncached, for "still serving" checks.
balance::v1::IdentifySystemRequest StillServingRequest();

}  // namespace balance::e2e
