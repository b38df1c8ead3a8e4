// Clients that speak below the typed stubs, for the bad-input corpus: a raw
// TCP connection (to send malformed HTTP, trickle bytes or hang up
// mid-body), a gRPC call by method name with raw bytes, and the process's
// resident memory.
#pragma once

#include <chrono>
#include <string>

#include <grpcpp/grpcpp.h>

namespace balance::e2e {

/// One TCP connection to 127.0.0.1:port. Every call is bounded by the
/// timeout given; nothing throws.
class RawConnection {
 public:
  explicit RawConnection(int port);
  ~RawConnection();
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;

  bool connected() const { return fd_ >= 0; }
  /// Writes all of `bytes`; false when the peer has gone.
  bool Send(const std::string& bytes);
  /// Reads until the peer closes, `timeout` passes, or a full HTTP response
  /// (headers plus Content-Length bytes) has arrived; returns what came.
  std::string ReadResponse(std::chrono::milliseconds timeout);
  /// True when the server closed the connection within `timeout`.
  bool ClosedByPeer(std::chrono::milliseconds timeout);
  void Close();

 private:
  int fd_ = -1;
};

/// The status code of a raw HTTP response ("HTTP/1.1 413 ..."), 0 if none.
int HttpStatusOf(const std::string& response);
/// The body after the blank line of a raw HTTP response.
std::string HttpBodyOf(const std::string& response);

/// A unary gRPC call of /balance.v1.BalanceService/<method> with `request`
/// as the message bytes, as-is (valid or not).
grpc::Status CallRaw(const std::shared_ptr<grpc::Channel>& channel, const std::string& method,
                     const std::string& request, std::string* response,
                     std::chrono::milliseconds deadline = std::chrono::seconds(60));

/// VmRSS of this process in KiB (/proc/self/status), -1 if unreadable.
long ResidentKiB();

}  // namespace balance::e2e
