// MakeClient: the transport the options name, retried with exponential
// back-off while the server is unreachable or answers UNAVAILABLE (HTTP 503).
#include <chrono>
#include <thread>

#include "clients/transport/balance_client.h"

namespace balance::clients {
namespace {

class RetryingClient final : public BalanceClient {
 public:
  RetryingClient(std::unique_ptr<BalanceClient> inner, int retries, double backoff_s)
      : inner_(std::move(inner)), retries_(retries), backoff_s_(backoff_s) {}

  CallStatus Call(const std::string& method, const google::protobuf::Message& request,
                  google::protobuf::Message* response) override {
    double wait_s = backoff_s_;
    for (int attempt = 0;; ++attempt) {
      CallStatus status = inner_->Call(method, request, response);
      if (!status.Transient() || attempt >= retries_) return status;
      std::this_thread::sleep_for(std::chrono::duration<double>(wait_s));
      wait_s = std::min(wait_s * 2.0, 8.0);
    }
  }

  std::string Describe() const override { return inner_->Describe(); }

 private:
  std::unique_ptr<BalanceClient> inner_;
  const int retries_;
  const double backoff_s_;
};

}  // namespace

std::unique_ptr<BalanceClient> MakeClient(const ConnectionOptions& options) {
  auto inner = options.rest_url.empty() ? MakeGrpcClient(options) : MakeRestClient(options);
  return std::make_unique<RetryingClient>(std::move(inner), options.retries, options.retry_backoff_s);
}

}  // namespace balance::clients
