#include "server/transport/rest_transport.h"

#include <httplib.h>
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cctype>
#include <charconv>

#include "server/transport/connection_watch.h"
#include "server/transport/json_codec.h"
#include "server/transport/openapi.h"

namespace balance::server {
namespace {

using Clock = std::chrono::steady_clock;
namespace pb = google::protobuf;

// Per-request state: one request is handled start to finish on one worker
// thread, from the pre-routing handler to the logger.
struct RequestState {
  Clock::time_point start;
  std::string request_id;
  std::string method = "other";
  std::string code = "OK";
  std::string cache;
  bool stop_reading = false;  // answered before the body was read
};
thread_local RequestState t_state;

enum class BodyFormat { kJson, kProtobuf, kCsv, kUnsupported };

std::string MediaType(const std::string& header) {
  std::string t = header.substr(0, header.find(';'));
  t.erase(std::remove_if(t.begin(), t.end(),
                         [](unsigned char c) { return std::isspace(c); }),
          t.end());
  std::transform(t.begin(), t.end(), t.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return t;
}

BodyFormat RequestFormat(const httplib::Request& req) {
  const std::string t = MediaType(req.get_header_value("Content-Type"));
  if (t == "application/json") return BodyFormat::kJson;
  if (t == "application/x-protobuf" || t == "application/protobuf") {
    return BodyFormat::kProtobuf;
  }
  if (t == "text/csv" || t == "text/tab-separated-values") return BodyFormat::kCsv;
  return BodyFormat::kUnsupported;
}

bool WantsProtobuf(const httplib::Request& req) {
  const std::string accept = req.get_header_value("Accept");
  return accept.find("application/x-protobuf") != std::string::npos ||
         accept.find("application/protobuf") != std::string::npos;
}

// The status line and the body's "code" are the same number: the code's
// HTTP mapping unless the transport itself decided (413, 415, 404).
void SendError(const Status& s, httplib::Response& res, int http_status = 0) {
  t_state.code = ToString(s.code());
  res.status = http_status > 0 ? http_status : HttpStatusFor(s.code());
  res.set_content(s.ToHttpJson(res.status), "application/json");
}

Status UnsupportedMediaType(const std::string& expected) {
  return Status(Code::kInvalidArgument, "Content-Type must be " + expected,
                {FieldViolation{"Content-Type", "unsupported media type"}});
}

// A response sent from the pre-routing handler goes out before httplib reads
// the body; on a kept-alive connection the unread body would then be parsed
// as the next request (request smuggling behind a proxy). So once that
// response is written (the logger runs after the write) the connection
// stops reading: shutdown(SHUT_RD) makes the next read EOF and httplib
// closes it. Not before the write: httplib 0.11 checks that the socket is
// readable-alive (MSG_PEEK) before it writes.
//
// Closing with body bytes still unread makes the kernel answer the client
// with a reset, and a client that is still sending its body then loses the
// response (it sees "connection reset", not the 413). So the close lingers
// as nginx's does: send FIN after the response, discard what the client
// still sends until it closes, for at most kLingerTime in total.
constexpr auto kLingerTime = std::chrono::milliseconds(2000);

void DrainUntilClosed(int fd) {
  ::shutdown(fd, SHUT_WR);
  const auto deadline = std::chrono::steady_clock::now() + kLingerTime;
  char discard[64 * 1024];
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) return;
    const ssize_t n = ::recv(fd, discard, sizeof(discard), MSG_DONTWAIT);
    if (n == 0) return;  // the client closed: nothing left to reset
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return;
  }
}

void StopReading(const httplib::Request& req) {
  const int fd =
      FindConnectedSocket(req.local_addr, req.local_port, req.remote_addr, req.remote_port);
  if (fd < 0) return;
  DrainUntilClosed(fd);
  ::shutdown(fd, SHUT_RD);
}

void CloseAfterResponse(httplib::Response& res) {
  res.set_header("Connection", "close");
  t_state.stop_reading = true;
}

bool HasBody(const httplib::Request& req) {
  return req.has_header("Transfer-Encoding") ||
         (req.has_header("Content-Length") && req.get_header_value("Content-Length") != "0");
}

// The body's framing, checked from the headers before httplib reads the
// body. httplib itself would take "Content-Length: abc" as 0 (and the body
// as the next request), wrap "-5" to 2^64 - 5, read and discard a body over
// the limit byte by byte before answering 413 (a declared 10^15 bytes holds
// the worker until the client gives up), and buffer a chunked body of any
// size. Returns the HTTP status to refuse with (0 = fine).
int CheckBodyFraming(const httplib::Request& req, const MethodSpec* m, uint64_t max_bytes,
                     Status* refusal) {
  const size_t lengths = req.get_header_value_count("Content-Length");
  const bool chunked = req.has_header("Transfer-Encoding");
  if (lengths > 1 || (lengths == 1 && chunked)) {
    *refusal = Status(Code::kInvalidArgument,
                      "give one Content-Length or Transfer-Encoding: chunked, not several",
                      {FieldViolation{"Content-Length", "must appear at most once, without "
                                                        "Transfer-Encoding"}});
    return 400;
  }
  if (chunked) {
    // The NDJSON stream reads its body as it comes, line by line (bounded);
    // a unary body is buffered whole, so its size must be known up front.
    if (m != nullptr && m->kind == MethodSpec::Kind::kItemStream) return 0;
    *refusal = Status(Code::kInvalidArgument,
                      "a unary method needs a Content-Length (chunked bodies are streamed "
                      "only by ScoreCohort)",
                      {FieldViolation{"Content-Length", "is required"}});
    return 411;
  }
  if (lengths == 0) return 0;
  const std::string value = req.get_header_value("Content-Length");
  uint64_t length = 0;
  const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), length);
  if (value.empty() || ec == std::errc::invalid_argument || end != value.data() + value.size() ||
      value[0] == '-' || value[0] == '+') {
    *refusal = Status(Code::kInvalidArgument, "Content-Length must be a decimal byte count",
                      {FieldViolation{"Content-Length", "must be a decimal byte count"}});
    return 400;
  }
  if (ec == std::errc::result_out_of_range || length > max_bytes) {
    *refusal = Status(Code::kResourceExhausted,
                      "request body exceeds the limit of " + std::to_string(max_bytes) +
                          " bytes (--max-body-mb)",
                      {FieldViolation{"body", "too large"}});
    return 413;
  }
  return 0;
}

// One unary method: decode (JSON or binary protobuf), call, encode.
void ServeUnary(TransportContext* ctx, const MethodSpec& m,
                const httplib::Request& req, httplib::Response& res) {
  std::unique_ptr<pb::Message> request(m.request_prototype->New());
  std::unique_ptr<pb::Message> response(m.response_prototype->New());
  if (m.rest_verb == "POST") {
    switch (RequestFormat(req)) {
      case BodyFormat::kJson: {
        Status s = DecodeJson(req.body, request.get());
        if (!s.ok()) return SendError(s, res);
        break;
      }
      case BodyFormat::kProtobuf:
        if (!request->ParseFromString(req.body)) {
          return SendError(
              Status(Code::kInvalidArgument,
                     "body is not a serialized " + request->GetDescriptor()->full_name(),
                     {FieldViolation{"body", "must be a valid binary protobuf"}}),
              res);
        }
        break;
      case BodyFormat::kCsv:
        if (m.decode_csv) {
          Status s = m.decode_csv(req.body, req.params, request.get());
          if (!s.ok()) return SendError(s, res);
          break;
        }
        [[fallthrough]];
      case BodyFormat::kUnsupported:
        return SendError(UnsupportedMediaType(m.decode_csv ? "application/json, "
                                                             "application/x-protobuf or text/csv"
                                                           : "application/json or "
                                                             "application/x-protobuf"),
                         res, 415);
    }
  }
  // Long computations poll this, so a client that hangs up stops its work.
  auto watch = std::make_shared<ConnectionWatch>(req.local_addr, req.local_port,
                                                 req.remote_addr, req.remote_port);
  CallContext call{[watch] { return watch->PeerGone(); }, t_state.request_id};
  CallOutcome outcome;
  Status s = ctx->service->Call(m, request.get(), response.get(), call, &outcome);
  t_state.cache = CacheHeader(outcome.cache);
  if (!t_state.cache.empty()) res.set_header("X-Cache", t_state.cache);
  if (!s.ok()) return SendError(s, res);
  if (WantsProtobuf(req)) {
    res.set_content(response->SerializeAsString(), "application/x-protobuf");
  } else {
    res.set_content(EncodeJson(*response), "application/json");
  }
}

// A stream method over NDJSON: one request item per line in, one result
// per line out, in order, written as each item finishes (chunked), so
// memory holds one line, not the body. Line numbers count every line of the
// body, blank ones included (they are skipped). A client that goes away
// stops the work at the next item.
class NdjsonItemStream {
 public:
  NdjsonItemStream(TransportContext* ctx, const MethodSpec* m, std::string request_id)
      : ctx_(ctx), m_(m), request_id_(std::move(request_id)) {}

  // Reads the body through `reader`, writing results to `sink`.
  void Run(const httplib::ContentReader& reader, httplib::DataSink& sink) {
    sink_ = &sink;
    const size_t max_line = ctx_->service->limits().max_request_bytes;
    const bool read = reader([&](const char* data, size_t n) {
      // Search only the new bytes for '\n': a line of megabytes arrives in
      // thousands of small reads, and rescanning it each time is quadratic.
      size_t scan_from = pending_.size();
      pending_.append(data, n);
      size_t begin = 0;
      for (size_t end; (end = pending_.find('\n', scan_from)) != std::string::npos;
           begin = scan_from = end + 1) {
        if (!Answer(std::string_view(pending_).substr(begin, end - begin))) {
          stopped_ = true;
          return false;
        }
      }
      pending_.erase(0, begin);
      if (pending_.size() > max_line) {
        WriteError(Status(Code::kResourceExhausted,
                          "line " + std::to_string(line_no_ + 1) + " exceeds " +
                              std::to_string(max_line) + " bytes",
                          {FieldViolation{Line(line_no_), "too long"}}));
        stopped_ = true;
        return false;
      }
      return true;
    });
    if (read && !pending_.empty()) Answer(pending_);
    if (!read && writable_ && !stopped_) {
      WriteError(Status(Code::kResourceExhausted,
                        "the body could not be read to its end (over " +
                            std::to_string(max_line) +
                            " bytes, or the connection broke); later lines were not scored",
                        {FieldViolation{"body", "too large or truncated"}}));
    }
    sink.done();
  }

 private:
  static std::string Line(int index) { return "lines[" + std::to_string(index) + "]"; }

  // False when the client is gone.
  bool Answer(std::string_view line) {
    const int index = line_no_++;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.find_first_not_of(" \t") == std::string_view::npos) return true;
    std::unique_ptr<pb::Message> item(m_->request_prototype->New());
    std::unique_ptr<pb::Message> result(m_->response_prototype->New());
    Status s = DecodeJson(line, item.get());
    if (!s.ok()) {
      WriteError(Status(s.code(), "line " + std::to_string(index + 1) + ": " + s.message(),
                        {FieldViolation{Line(index), "must be a valid " +
                                                         item->GetDescriptor()->name() +
                                                         " JSON object"}}));
      return writable_;
    }
    CallContext call{[this] { return !writable_ || !sink_->is_writable(); }, request_id_};
    m_->answer_item(item.get(), result.get(), call);
    Write(*result);
    return writable_;
  }

  void WriteError(const Status& s) {
    balance::v1::CohortResult result;
    *result.mutable_error() = s.ToProto();
    Write(result);
  }

  void Write(const pb::Message& result) {
    std::string out = EncodeJson(result);
    out.push_back('\n');
    writable_ = writable_ && sink_->write(out.data(), out.size());
  }

  TransportContext* ctx_;
  const MethodSpec* m_;
  std::string request_id_;
  httplib::DataSink* sink_ = nullptr;
  std::string pending_;
  int line_no_ = 0;
  bool writable_ = true;
  bool stopped_ = false;  // we ended the read (client gone, line too long)
};

void ServeItemStream(TransportContext* ctx, const MethodSpec& m,
                     const httplib::Request& req, httplib::Response& res,
                     const httplib::ContentReader& reader) {
  const std::string t = MediaType(req.get_header_value("Content-Type"));
  if (t != "application/x-ndjson" && t != "application/json") {
    return SendError(UnsupportedMediaType("application/x-ndjson"), res, 415);
  }
  // The provider runs after this handler returns, while the connection is
  // still being served, so the body is read as results are written.
  auto stream = std::make_shared<NdjsonItemStream>(ctx, &m, t_state.request_id);
  res.set_chunked_content_provider(
      "application/x-ndjson", [stream, reader](size_t, httplib::DataSink& sink) {
        stream->Run(reader, sink);
        return true;
      });
}

}  // namespace

RestTransport::RestTransport(TransportContext* ctx) : ctx_(ctx) {}

RestTransport::~RestTransport() { Stop(); }

void RestTransport::Stop() {
  if (server_) server_->stop();
  if (listener_.joinable()) listener_.join();
}

bool RestTransport::Start(const RestOptions& options, std::string* error) {
  const bool tls = !options.tls_cert_file.empty() || !options.tls_key_file.empty();
  if (tls) {
    auto ssl = std::make_unique<httplib::SSLServer>(options.tls_cert_file.c_str(),
                                                    options.tls_key_file.c_str());
    if (!ssl->is_valid()) {
      *error = "--tls-cert/--tls-key: cannot load the certificate or key for REST";
      return false;
    }
    server_ = std::move(ssl);
  } else {
    server_ = std::make_unique<httplib::Server>();
  }
  const size_t colon = options.address.rfind(':');
  if (colon == std::string::npos) {
    *error = "--rest-addr must be host:port, got " + options.address;
    return false;
  }
  const std::string host = options.address.substr(0, colon);
  // The whole port must be a number in [0, 65535]: "h:abc" or "h:80x" is an
  // error, never port 0 (any) by accident.
  int port = -1;
  {
    const char* first = options.address.c_str() + colon + 1;
    const char* last = options.address.c_str() + options.address.size();
    const auto [end, ec] = std::from_chars(first, last, port);
    if (ec != std::errc() || end != last || first == last || port < 0 || port > 65535) {
      *error = "--rest-addr must be host:port with a port in 0..65535, got " + options.address;
      return false;
    }
  }
  const int threads = options.threads > 0
                          ? options.threads
                          : std::max(32u, 4 * std::thread::hardware_concurrency());
  server_->new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  // Without TCP_NODELAY and keep-alive every small request pays ~40 ms
  // (Nagle + delayed ACK) or a new connection.
  server_->set_tcp_nodelay(true);
  server_->set_keep_alive_max_count(100000);
  server_->set_keep_alive_timeout(5);  // bounds how long Stop() waits for idle connections
  server_->set_read_timeout(30, 0);
  server_->set_write_timeout(30, 0);
  server_->set_payload_max_length(ctx_->service->limits().max_request_bytes);
  openapi_ = BuildOpenApiJson(*ctx_->service);
  RegisterRoutes();
  port_ = port == 0 ? server_->bind_to_any_port(host.c_str())
                    : (server_->bind_to_port(host.c_str(), port) ? port : -1);
  if (port_ <= 0) {
    *error = "cannot listen on REST address " + options.address;
    port_ = 0;
    return false;
  }
  listener_ = std::thread([this] {
    server_->listen_after_bind();
    listener_done_ = true;
  });
  // httplib's stop() does nothing until the listener thread has marked the
  // server running, so a Stop() right after Start() was lost and its join
  // waited forever in accept(). Return only once the server runs.
  while (!server_->is_running() && !listener_done_) {
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  return true;
}

void RestTransport::RegisterRoutes() {
  httplib::Server& svr = *server_;
  TransportContext* ctx = ctx_;

  svr.set_pre_routing_handler([ctx](const httplib::Request& req,
                                    httplib::Response& res) {
    t_state = RequestState{};
    t_state.start = Clock::now();
    t_state.request_id = MakeRequestId(req.get_header_value("X-Request-Id"));
    ctx->metrics->BeginRequest();
    res.set_header("X-Request-Id", t_state.request_id);
    const bool health = req.path == "/healthz" || req.path == "/readyz" ||
                        req.path == "/metrics";
    if (ctx->auth.enabled() && !(health && ctx->auth_exempt_health) &&
        !ctx->auth.Check(req.get_header_value("Authorization"))) {
      res.set_header("WWW-Authenticate", "Bearer");
      SendError(Status(Code::kUnauthenticated, "missing or invalid bearer token"),
                res);
      if (HasBody(req)) CloseAfterResponse(res);
      return httplib::Server::HandlerResponse::Handled;
    }
    Status refusal;
    if (const int http = CheckBodyFraming(req, ctx->service->FindRestRoute(req.method, req.path),
                                          ctx->service->limits().max_request_bytes, &refusal)) {
      SendError(refusal, res, http);
      CloseAfterResponse(res);
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });

  svr.set_logger([ctx](const httplib::Request& req, const httplib::Response& res) {
    const double seconds =
        std::chrono::duration<double>(Clock::now() - t_state.start).count();
    if (const MethodSpec* m = ctx->service->FindRestRoute(req.method, req.path)) {
      t_state.method = m->name;
    } else if (req.path == "/healthz" || req.path == "/readyz" ||
               req.path == "/metrics" || req.path == "/v1/openapi.json") {
      t_state.method = req.path;
    }
    if (res.status >= 400 && t_state.code == "OK") t_state.code = "HTTP_ERROR";
    ctx->metrics->EndRequest();
    ctx->metrics->Record("rest", t_state.method, std::to_string(res.status),
                         seconds, req.body.size(), res.body.size());
    ctx->access_log->Write("rest", req.method + " " + t_state.method, res.status,
                           t_state.code, seconds, req.body.size(),
                           res.body.size(), t_state.cache, t_state.request_id);
    if (t_state.stop_reading) StopReading(req);
  });

  // Errors httplib raises itself (404, 405, 413, 400) get the same JSON body.
  svr.set_error_handler(httplib::Server::HandlerWithResponse(
      [ctx](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
    Status s;
    switch (res.status) {
      case 404:
        s = Status(Code::kNotFound, "no route " + req.method + " " + req.path);
        break;
      case 413:
        s = Status(Code::kResourceExhausted,
                   "request body exceeds the limit of " +
                       std::to_string(ctx->service->limits().max_request_bytes) +
                       " bytes (--max-body-mb)",
                   {FieldViolation{"body", "too large"}});
        break;
      default:
        s = Status(Code::kInvalidArgument,
                   "malformed HTTP request (status " + std::to_string(res.status) + ")");
    }
    SendError(s, res, res.status);  // keep 413/404 as httplib decided
    return httplib::Server::HandlerResponse::Handled;
  }));

  svr.set_exception_handler([](const httplib::Request&, httplib::Response& res,
                               std::exception_ptr) {
    SendError(Status(Code::kInternal, "internal error (request id " +
                                          t_state.request_id + ")"),
              res);
  });

  svr.Get("/healthz", [](const httplib::Request&, httplib::Response& res) {
    res.set_content("{\"status\":\"SERVING\"}", "application/json");
  });
  svr.Get("/readyz", [this](const httplib::Request&, httplib::Response& res) {
    if (ready_) {
      res.set_content("{\"status\":\"SERVING\"}", "application/json");
    } else {
      res.status = 503;
      res.set_content("{\"status\":\"NOT_SERVING\"}", "application/json");
    }
  });
  svr.Get("/metrics", [ctx](const httplib::Request&, httplib::Response& res) {
    res.set_content(ctx->metrics->Render(*ctx->service),
                    "text/plain; version=0.0.4; charset=utf-8");
  });
  svr.Get("/v1/openapi.json", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(openapi_, "application/json");
  });

  for (const MethodSpec& spec : ctx->service->methods()) {
    const MethodSpec* m = &spec;
    if (m->kind == MethodSpec::Kind::kItemStream) {
      svr.Post(m->rest_path, [ctx, m](const httplib::Request& req, httplib::Response& res,
                                      const httplib::ContentReader& reader) {
        ServeItemStream(ctx, *m, req, res, reader);
      });
    } else if (m->rest_verb == "GET") {
      svr.Get(m->rest_path, [ctx, m](const httplib::Request& req, httplib::Response& res) {
        ServeUnary(ctx, *m, req, res);
      });
    } else {
      svr.Post(m->rest_path, [ctx, m](const httplib::Request& req, httplib::Response& res) {
        ServeUnary(ctx, *m, req, res);
      });
    }
  }
}

}  // namespace balance::server
