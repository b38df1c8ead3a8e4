// Whether the client of a REST request has gone, while its handler computes.
//
// cpp-httplib (0.11) gives a handler neither the socket nor a "connection
// closed" query, but it does give the connection's four-tuple. The accepted
// socket with that local and peer address is this request's connection, and
// it stays open until the handler returns, so its descriptor cannot be
// reused meanwhile. poll() with POLLRDHUP on it reports the peer's FIN or
// RST without reading any of its data.
//
// A client that half-closes (shutdown(SHUT_WR)) after sending its request
// but still waits for the answer reads as gone; HTTP clients (curl,
// browsers, httplib, Python requests) do not do that.
#pragma once

#include <mutex>
#include <string>

namespace balance::server {

class ConnectionWatch {
 public:
  ConnectionWatch(std::string local_addr, int local_port, std::string remote_addr,
                  int remote_port);

  /// True once the peer has closed or reset the connection. The socket is
  /// looked up on the first call (so requests that finish without polling
  /// pay nothing); if it cannot be found the answer is always false.
  /// Thread-safe (a core loop may poll from several workers).
  bool PeerGone();

 private:
  std::mutex mutex_;
  std::string local_addr_, remote_addr_;
  int local_port_, remote_port_;
  bool looked_up_ = false;
  int fd_ = -1;
  bool gone_ = false;
};

/// The descriptor of this process's socket bound to (local_addr,
/// local_port) and connected to (remote_addr, remote_port); -1 if none.
int FindConnectedSocket(const std::string& local_addr, int local_port,
                        const std::string& remote_addr, int remote_port);

}  // namespace balance::server
